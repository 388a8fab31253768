apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - deployment.yaml
  - service.yaml
  - hpa.yaml
  - pdb.yaml
# batch-job.yaml and hpa-queue-depth.yaml are applied on their own (kubectl apply -f).
