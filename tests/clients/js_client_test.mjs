// clients/js/trompe-client.mjs against a real `trompe serve` (node:test).
// usage: node js_client_test.mjs TROMPE_BINARY SOURCE_DIR
import { after, before, test } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { createHash } from "node:crypto";
import { createServer as createHttpServer } from "node:http";
import { createServer } from "node:net";
import path from "node:path";
import { pathToFileURL } from "node:url";

const [trompeBinary, sourceDir] = process.argv.slice(2);
const { Client, TrompeError, pngDataUri, sceneHash } = await import(pathToFileURL(path.join(sourceDir, "clients/js/trompe-client.mjs")));

const freePort = () =>
  new Promise((resolve) => {
    const s = createServer().listen(0, "127.0.0.1", () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });

async function startServer(...flags) {
  const port = await freePort();
  const child = spawn(trompeBinary, ["serve", "--port", String(port), ...flags], { env: { ...process.env, TROMPE_TEST_HOOKS: "1" }, stdio: "ignore" });
  const url = `http://127.0.0.1:${port}`;
  const client = new Client(url);
  const deadline = Date.now() + 30000;
  while (!(await client.ready())) {
    if (Date.now() > deadline) throw new Error("trompe serve did not become ready");
    await new Promise((r) => setTimeout(r, 50));
  }
  const stop = () => new Promise((resolve) => { child.once("exit", resolve); child.kill("SIGINT"); });
  const inFlight = async () => Number((await (await fetch(url + "/metrics")).text()).match(/^trompe_jobs_in_flight (\S+)$/m)?.[1] ?? -1);
  return { url, stop, inFlight };
}

const pngSize = (png) => {
  assert.deepEqual([...png.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a], "a PNG signature");
  const view = new DataView(png.buffer, png.byteOffset);
  return [view.getUint32(16), view.getUint32(20)];
};

const smallScene = (size, shading = "phong", radius = 1) => ({
  version: 1,
  output: { width: size, height: size },
  shading,
  materials: { blue: { diffuse: [0.2, 0.3, 0.9], specular: [1, 1, 1] } },
  meshes: { b: { primitive: "sphere", radius, slices: 16, stacks: 8 } },
  objects: [{ mesh: "b", material: "blue" }],
});

let server, trompe;
before(async () => {
  server = await startServer("--workers", "2");
  trompe = new Client(server.url);
});
after(() => server.stop());

test("render gives a PNG, and renderJson the same one", async () => {
  const scene = await trompe.example("phong-sphere");
  const png = await trompe.render(scene, { requestId: "grader-7" });
  assert.deepEqual(pngSize(png), [512, 512]);
  assert.equal(trompe.lastHeaders.get("x-request-id"), "grader-7");
  assert.ok(trompe.lastHeaders.get("etag"));
  const answer = await trompe.renderJson(JSON.stringify(scene, null, 2));
  assert.deepEqual(new Uint8Array(Buffer.from(answer.png.split(",")[1], "base64")), png, "the same scene gives the same bytes");
});

test("renderViews gives every view's images by name, each as the view rendered alone", async () => {
  const scene = {
    version: 1.1,
    output: { width: 20, height: 16, buffers: ["color", "object_id"] },
    views: [{ name: "front", camera: { eye: [0, 0, 4] } }, { name: "top", camera: { eye: [0, 4, 0], up: [0, 0, -1] } }],
    meshes: { b: { primitive: "torus" } },
    objects: [{ mesh: "b" }],
  };
  const views = await trompe.renderViews(scene);
  assert.deepEqual(Object.keys(views), ["front", "top"]);
  assert.deepEqual(Object.keys(views.front.images), ["color", "object_id"]);
  assert.ok(views.top.near > 0 && views.top.far > views.top.near);
  for (const view of scene.views) {
    const alone = { ...scene, camera: view.camera, output: { width: 20, height: 16 } };
    delete alone.views;
    assert.deepEqual(views[view.name].images.color, await trompe.render(alone), view.name);
  }
  assert.deepEqual(Object.keys(await trompe.renderViews({ ...scene, views: undefined, output: { width: 8, height: 8 } })), ["default"]);
  await assert.rejects(trompe.render(scene), (e) => e instanceof TrompeError && e.status === 406);
});

test("compare against a scene and against a PNG", async () => {
  const scene = smallScene(48);
  const png = await trompe.render(scene);
  const same = await trompe.compare(scene, png);
  assert.equal(same.rmse, 0);
  assert.equal(same.psnr, null, "psnr is null when the images are identical");
  const gouraud = await trompe.render(smallScene(48, "gouraud"));
  const score = await trompe.compare(png, gouraud, { metrics: ["psnr", "max_abs"], heatmap: true });
  // An opaque PNG's alpha cannot mask the objects: 422 at /mask, not a silent whole frame.
  await assert.rejects(trompe.compare(png, gouraud, { mask: true }), (e) => e instanceof TrompeError && e.status === 422 && e.pointer === "/mask");
  // A verdict from pass conditions: Gouraud against Phong passes 20 dB and fails 60 dB.
  assert.deepEqual((await trompe.compare(scene, gouraud, { pass: { psnr: { min: 20 } } })).verdict, { pass: true, failed: [] });
  const strict = await trompe.compare(scene, gouraud, { pass: { psnr: { min: 60 } } });
  assert.deepEqual(strict.verdict, { pass: false, failed: [{ quantity: "psnr", value: strict.psnr, min: 60 }] });
  assert.ok(score.max_abs > 0 && score.psnr > 20);
  assert.equal(score.rmse, undefined, "only the metrics asked for");
  assert.deepEqual(pngSize(new Uint8Array(Buffer.from(score.heatmap.split(",")[1], "base64"))), [48, 48]);
  // The threshold reaches the service: half a level above the largest difference counts nothing,
  // half a level below counts at least that pixel, 0 counts every changed pixel.
  const worst = score.max_abs;
  const above = await trompe.compare(png, gouraud, { metrics: ["pixels_over"], threshold: (worst + 0.5) / 255 });
  const below = await trompe.compare(png, gouraud, { metrics: ["pixels_over"], threshold: (worst - 0.5) / 255 });
  const every = await trompe.compare(png, gouraud, { metrics: ["pixels_over"], threshold: 0 });
  assert.equal(above.pixels_over, 0);
  assert.ok(below.pixels_over >= 1);
  assert.ok(every.pixels_over > below.pixels_over);
  await assert.rejects(trompe.compare(scene, await trompe.render(smallScene(40))), (e) => e instanceof TrompeError && e.status === 422 && e.pointer === "/actual");
});

test("grade a class: verdicts, scores per object, masks", async () => {
  const scene = smallScene(48);
  scene.objects[0].name = "ball";
  const phong = await trompe.render(scene), gouraud = await trompe.render(smallScene(48, "gouraud"));
  const graded = await trompe.grade(scene, { ann: phong, bo: gouraud, cy: await trompe.render(smallScene(40)) },
    { pass: { psnr: { min: 60 } }, objects: true, metrics: ["psnr", "max_abs"], legend: true });
  const [ann, bo, cy] = graded.submissions;
  assert.deepEqual([ann.id, bo.id, cy.id], ["ann", "bo", "cy"]);
  assert.deepEqual([ann.verdict.pass, bo.verdict.pass, cy.verdict.pass], [true, false, false]);
  assert.equal(cy.error.pointer, "/actual/2/png");
  assert.deepEqual(graded.summary, { submissions: 3, errors: 1, passed: 1, failed: 2 });
  assert.equal(ann.objects.ball.max_abs, 0);
  assert.ok(bo.objects.ball.max_abs > 0);
  assert.equal(graded.legend.scale, 8);
  const byName = await trompe.compare(scene, gouraud, { mask: ["ball"], metrics: ["psnr"] });
  assert.deepEqual(byName, await trompe.compare(scene, gouraud, { mask: [0], metrics: ["psnr"] }));
  assert.deepEqual([byName.pixels, byName.psnr], [bo.objects.ball.pixels, bo.objects.ball.psnr]);
  const white = await trompe.render({ ...scene, materials: { blue: { diffuse: [1, 1, 1], ambient: [1, 1, 1] } }, lights: [{ type: "ambient", color: [1, 1, 1] }] });
  assert.equal((await trompe.compare(scene, gouraud, { mask: white, metrics: ["psnr"] })).pixels, byName.pixels, "a white sphere on black masks the sphere");
  const strict = await trompe.grade(scene, { bo: gouraud }, { metrics: ["max_abs"], objectPass: { max_abs: { max: 0 } } });
  assert.equal(strict.submissions[0].verdict.failed[0].object, "ball");
  assert.deepEqual((await trompe.grade(phong, [phong, gouraud], { metrics: ["max_abs"] })).submissions.map((e) => e.id), ["0", "1"]);
});

test("problems are thrown with their pointers, and the next request is served", async () => {
  const bad = smallScene(16, "phong", -1);
  bad.objects.push({ mesh: "nothing" });
  await assert.rejects(trompe.render(bad), (e) => {
    assert.ok(e instanceof TrompeError);
    assert.equal(e.status, 422);
    assert.equal(e.pointer, "/meshes/b/radius");
    assert.deepEqual(e.errors.map((p) => p.pointer), ["/meshes/b/radius", "/objects/1/mesh"]);
    return true;
  });
  await assert.rejects(trompe.render('{"version": 1,'), (e) => e.status === 400 && e.offset !== null);
  await assert.rejects(trompe.render({ ...smallScene(16), extras: NaN }), TypeError, "NaN is refused before it is sent");
  await assert.rejects(trompe.example("no-such-example"), (e) => e.status === 404);
  assert.deepEqual(pngSize(await trompe.render(smallScene(16))), [16, 16]);
});

test("documents, probes and data URIs", async () => {
  assert.ok("$schema" in (await trompe.schema()));
  assert.match((await trompe.openapi()).openapi, /^3\.1/);
  assert.ok((await trompe.examples()).some((e) => e.name === "phong-sphere"));
  assert.equal(await trompe.healthy(), true);
  assert.equal(await new Client(`http://127.0.0.1:${await freePort()}`).healthy(), false, "nothing listens there");
  const bytes = new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 1, 2]);
  assert.equal(pngDataUri(bytes), "data:image/png;base64," + Buffer.from(bytes).toString("base64"));
  assert.throws(() => pngDataUri(new Uint8Array([0x47, 0x49, 0x46])), TypeError);
  assert.throws(() => pngDataUri("/etc/passwd"), TypeError);
});

test("a full queue is retried after its Retry-After, then thrown", async () => {
  const s = await startServer("--workers", "1", "--queue", "1", "--deadline-ms", "1500");
  try {
    const hang = () =>
      fetch(s.url + "/v1/render", { method: "POST", headers: { "Content-Type": "application/json", "X-Trompe-Test": "hang" }, body: JSON.stringify(smallScene(8)) }).then((r) => r.status);
    const hung = [];
    for (const expected of [1, 2]) { // one running, one queued: the queue is full
      hung.push(hang());
      const deadline = Date.now() + 10000;
      while ((await s.inFlight()) !== expected && Date.now() < deadline) await new Promise((r) => setTimeout(r, 10));
      assert.equal(await s.inFlight(), expected);
    }
    const waits = [];
    const client = new Client(s.url, { retries: 2, sleep: async (seconds) => { waits.push(seconds); } });
    await assert.rejects(client.render(smallScene(8)), (e) => e.status === 503 && e.retryAfter === 1);
    assert.deepEqual(waits, [1, 1], "two retries, each after the Retry-After");
    assert.deepEqual(await Promise.all(hung), [504, 504]);
    assert.deepEqual(pngSize(await new Client(s.url, { retries: 0 }).render(smallScene(8))), [8, 8]);
  } finally {
    await s.stop();
  }
});

test("every POST carries the SHA-256 of its body, the load balancer's routing key", async () => {
  assert.equal(await sceneHash("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const seen = [];
  const capture = createHttpServer((request, response) => {
    const chunks = [];
    request.on("data", (c) => chunks.push(c));
    request.on("end", () => {
      seen.push({ hash: request.headers["x-trompe-scene-hash"], body: Buffer.concat(chunks) });
      response.writeHead(422, { "Content-Type": "application/problem+json" }).end('{"title": "captured"}');
    });
  });
  await new Promise((r) => capture.listen(0, "127.0.0.1", r));
  try {
    const client = new Client(`http://127.0.0.1:${capture.address().port}`);
    await assert.rejects(client.render(smallScene(8)), TrompeError);
    await assert.rejects(client.compare(smallScene(8), new Uint8Array([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a])), TrompeError);
    assert.equal(seen.length, 2);
    for (const { hash, body } of seen) assert.equal(hash, createHash("sha256").update(body).digest("hex"));
  } finally {
    capture.close();
  }
});
