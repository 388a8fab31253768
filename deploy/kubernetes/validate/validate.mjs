// Validates Kubernetes manifests offline against the Kubernetes OpenAPI schemas, with the models
// of kubernetes-models (JSON Schema, ajv): every document of every file given, by its apiVersion
// and kind. A Kustomization is checked for its resources existing. Exit 1 on the first invalid one.
// Usage: node validate.mjs FILE.yaml ...
import { readFileSync, existsSync } from "node:fs";
import { dirname, join } from "node:path";
import { parseAllDocuments } from "yaml";

const kinds = {
  "apps/v1/Deployment": "kubernetes-models/apps/v1/Deployment",
  "v1/Service": "kubernetes-models/v1/Service",
  "autoscaling/v2/HorizontalPodAutoscaler": "kubernetes-models/autoscaling/v2/HorizontalPodAutoscaler",
  "policy/v1/PodDisruptionBudget": "kubernetes-models/policy/v1/PodDisruptionBudget",
  "batch/v1/Job": "kubernetes-models/batch/v1/Job",
};

let failed = 0;
for (const file of process.argv.slice(2)) {
  for (const doc of parseAllDocuments(readFileSync(file, "utf8"))) {
    if (doc.errors.length) {
      console.log(`${file}: not YAML: ${doc.errors[0].message}`);
      failed++;
      continue;
    }
    const object = doc.toJS();
    if (!object) continue;
    const key = `${object.apiVersion}/${object.kind}`;
    if (object.kind === "Kustomization") {
      for (const r of object.resources ?? []) if (!existsSync(join(dirname(file), r))) (failed++, console.log(`${file}: resource ${r} does not exist`));
      console.log(`${file}: Kustomization, ${object.resources?.length ?? 0} resources present`);
      continue;
    }
    if (!kinds[key]) {
      console.log(`${file}: ${key} has no schema here`);
      failed++;
      continue;
    }
    const { [object.kind]: Model } = await import(kinds[key]);
    try {
      new Model(object).validate();
      console.log(`${file}: ${key} ${object.metadata?.name} valid`);
    } catch (e) {
      console.log(`${file}: ${key} ${object.metadata?.name} INVALID: ${e.message.slice(0, 500)}`);
      failed++;
    }
  }
}
process.exit(failed ? 1 : 0);
