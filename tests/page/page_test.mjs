// The page at / in real headless Chromium (Debian's), driven by playwright-core, against a real
// `trompe serve`: every example renders, an error is shown at its line and column and marks the
// image stale, a student's PNG is compared (the numbers those of /v1/compare itself), the page asks
// nothing of any other origin, and the layout rule holds at a phone's and a desktop's width: the
// image in view, the header at most 15 % of the height, nothing wider than the screen.
// usage: TROMPE_BINARY=build/trompe SCREENSHOTS=DIR node --test tests/page/page_test.mjs
import { after, before, test } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { mkdirSync, writeFileSync } from "node:fs";
import { createServer } from "node:net";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { chromium } from "playwright-core";

const binary = process.env.TROMPE_BINARY;
const shots = process.env.SCREENSHOTS || join(tmpdir(), "trompe-page");
mkdirSync(shots, { recursive: true });

const freePort = () => new Promise((done) => {
  const s = createServer();
  s.listen(0, "127.0.0.1", () => { const { port } = s.address(); s.close(() => done(port)); });
});

let server, browser, base;
const foreign = [];

before(async () => {
  const port = await freePort();
  base = `http://127.0.0.1:${port}`;
  server = spawn(binary, ["serve", "--port", String(port), "--workers", "2"], { stdio: "ignore" });
  for (let i = 0; ; i++) {
    try { if ((await fetch(base + "/readyz")).ok) break; } catch { /* not yet */ }
    if (i > 600) throw new Error("the service did not start");
    await new Promise((r) => setTimeout(r, 50));
  }
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"] });
});

after(async () => {
  await browser?.close();
  server?.kill("SIGINT");
});

async function open(width, height) {
  const context = await browser.newContext({ viewport: { width, height } });
  const page = await context.newPage();
  page.on("request", (r) => { if (!r.url().startsWith(base) && !r.url().startsWith("data:") && !r.url().startsWith("blob:")) foreign.push(r.url()); });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(base + "/");
  await page.waitForFunction(() => document.body.dataset.rendered === "ok");
  return { page, context, errors };
}

async function renderAndWait(page) {
  await page.evaluate(() => { delete document.body.dataset.rendered; });
  await page.click("#render");
  await page.waitForFunction(() => document.body.dataset.rendered);
  return page.evaluate(() => document.body.dataset.rendered);
}

test("every example renders from the picker, at its size", async () => {
  const { page, context, errors } = await open(1280, 800);
  const names = await page.$$eval("#examples option", (options) => options.map((o) => o.value));
  assert.ok(names.length >= 10, names.join());
  for (const name of names) {
    const scene = await (await fetch(`${base}/v1/examples/${name}`)).json();
    await page.evaluate(() => { delete document.body.dataset.rendered; });
    await page.selectOption("#examples", name);
    await page.waitForFunction(() => document.body.dataset.rendered);
    assert.equal(await page.evaluate(() => document.body.dataset.rendered), "ok", name + ": " + await page.textContent("#status"));
    const several = (scene.views && scene.views.length > 1) || (scene.output.buffers && scene.output.buffers.length > 1);
    if (several) {
      assert.ok(await page.$$eval("#views img", (imgs) => imgs.length) > 1, name);
    } else {
      const size = await page.$eval("#image", (img) => [img.naturalWidth, img.naturalHeight]);
      assert.deepEqual(size, [scene.output.width, scene.output.height], name);
      assert.equal(await page.getAttribute("#download-png", "aria-disabled"), "false");
      assert.equal(await page.getAttribute("#download-png", "download"), name + ".png");
    }
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test("a 422 is listed at its line and column, jumps there, and marks the image stale", async () => {
  const { page, context } = await open(1280, 800);
  const text = await page.inputValue("#scene");
  const lines = text.split("\n");
  // phong-sphere's mesh radius made negative, and an unknown key in its first object.
  const radiusLine = lines.findIndex((l) => l.includes('"radius"')) + 1;
  assert.ok(radiusLine > 0);
  const bad = text.replace(/"radius": [0-9.]+/, '"radius": -1').replace('"mesh": "ball"', '"mesh": "ball", "colour": 1');
  await page.fill("#scene", bad);
  assert.equal(await renderAndWait(page), "error");
  const items = await page.$$eval("#problems button", (bs) => bs.map((b) => ({ text: b.textContent, line: Number(b.dataset.line), index: Number(b.dataset.index) })));
  assert.equal(items.length, 2, JSON.stringify(items));
  const radius = items.find((p) => p.text.includes("/radius"));
  assert.equal(radius.line, radiusLine, radius.text);
  const column = bad.split("\n")[radiusLine - 1].indexOf('"radius"') + 1;
  assert.ok(radius.text.startsWith(`line ${radiusLine}, column ${column}: /meshes/`), radius.text);
  const colour = items.find((p) => p.text.includes("/colour"));
  const colourLine = bad.split("\n").findIndex((l) => l.includes('"colour"')) + 1;
  assert.equal(colour.line, colourLine, "an unknown key is shown at the key itself");
  assert.equal(await page.getAttribute("#shot", "class"), "stale", "the last good image is marked stale");
  assert.ok(await page.isVisible("#shot .stale-note"));
  const marked = await page.$$eval("#gutter .bad", (s) => s.map((e) => Number(e.textContent)).sort((a, b) => a - b));
  assert.deepEqual(marked, [radiusLine, colourLine].sort((a, b) => a - b));
  // Enter on a problem (keyboard) selects its line in the editor.
  await page.focus("#problems button >> nth=" + items.indexOf(radius));
  await page.keyboard.press("Enter");
  const selection = await page.$eval("#scene", (t) => [t.selectionStart, document.activeElement === t]);
  assert.deepEqual(selection, [radius.index, true]);
  await page.screenshot({ path: join(shots, "error-1280.png") });
  // A 400: the byte offset of the syntax error, as a line and column (the text has multi-byte characters before it).
  const broken = '{\n  "extras": "ünïcödé ✓",\n  "version": 1,\n  "meshes": {} ,,\n}';
  await page.fill("#scene", broken);
  assert.equal(await renderAndWait(page), "error");
  const syntax = await page.textContent("#problems button");
  // Byte 65 is the second comma (column 17); counting characters, not bytes, would say column 11.
  assert.match(syntax, /^line 4, column 17: \(document\): not valid JSON/, syntax);
  // Fixed again: the image is fresh, the problems gone.
  await page.fill("#scene", text);
  assert.equal(await renderAndWait(page), "ok");
  assert.equal(await page.getAttribute("#shot", "class"), "");
  assert.equal(await page.$$eval("#problems li", (l) => l.length), 0);
  await context.close();
});

test("a student's PNG is compared: verdict, metrics as /v1/compare gives them, heatmap, objects", async () => {
  const { page, context } = await open(1280, 900);
  const scene = await (await fetch(`${base}/v1/examples/shading-modes`)).json();
  await page.evaluate(() => { delete document.body.dataset.rendered; });
  await page.selectOption("#examples", "shading-modes");
  await page.waitForFunction(() => document.body.dataset.rendered === "ok");
  // The student did Phong as Gouraud.
  const student = structuredClone(scene);
  for (const o of student.objects) if (o.shading === "phong") o.shading = "gouraud";
  const png = Buffer.from(await (await fetch(`${base}/v1/render`, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(student) })).arrayBuffer());
  const file = join(shots, "student.png");
  writeFileSync(file, png);
  await page.setInputFiles("#student", file);
  await page.waitForFunction(() => document.body.dataset.compared);
  assert.equal(await page.textContent("#verdict"), "FAIL");
  const direct = await (await fetch(`${base}/v1/compare`, {
    method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify({ expected: scene, actual: "data:image/png;base64," + png.toString("base64"), objects: true, pass: { psnr: { min: 35 }, pixels_over_fraction: { max: 0.01 } } }),
  })).json();
  assert.equal(await page.textContent('#metrics td[data-metric="psnr"]'), direct.psnr.toFixed(4));
  assert.equal(await page.textContent('#metrics td[data-metric="max_abs"]'), String(direct.max_abs));
  assert.equal(direct.verdict.pass, false);
  assert.match(await page.textContent("#failed"), /psnr [0-9.]+ \(needs ≥ 35\)/);
  for (const id of ["#cmp-expected", "#cmp-actual", "#cmp-heatmap", "#cmp-legend"])
    assert.ok(await page.$eval(id, (img) => img.complete && img.naturalWidth > 0), id + " shows an image");
  const objects = await page.$$eval("#objects tr[data-object]", (rows) => rows.map((r) => [r.dataset.object, r.children[2].textContent]));
  assert.deepEqual(objects.map((o) => o[0]), ["flat", "gouraud", "phong", "unlit", "normals"]);
  assert.notEqual(objects.find((o) => o[0] === "phong")[1], "—", "the phong ball differs");
  assert.equal(objects.find((o) => o[0] === "flat")[1], "—", "the flat ball is identical (psnr null)");
  await page.screenshot({ path: join(shots, "compare-1280.png"), fullPage: true });
  await context.close();
});

for (const [width, height] of [[360, 740], [1280, 800]]) {
  test(`the layout at ${width}×${height}: image in view, header ≤ 15 % of the height, no sideways scroll`, async () => {
    const { page, context } = await open(width, height);
    const layout = await page.evaluate(() => {
      const box = (id) => document.getElementById(id).getBoundingClientRect();
      return { headerBox: document.querySelector("header").getBoundingClientRect().height, image: box("image"),
               scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth };
    });
    await page.screenshot({ path: join(shots, `page-${width}.png`) });
    assert.ok(layout.headerBox <= 0.15 * height, `header ${layout.headerBox} px of ${height}`);
    assert.ok(layout.image.height >= 50 && layout.image.width >= 50, JSON.stringify(layout.image));
    assert.ok(layout.image.top >= 0 && layout.image.bottom <= height && layout.image.left >= 0 && layout.image.right <= width, "the image is in view: " + JSON.stringify(layout.image));
    assert.ok(layout.scrollWidth <= layout.innerWidth, `page ${layout.scrollWidth} px wide in ${layout.innerWidth}`);
    await context.close();
  });
}

test("the page asked nothing of any other origin, and the service says so in its CSP", async () => {
  assert.deepEqual(foreign, []);
  const csp = (await fetch(base + "/")).headers.get("content-security-policy");
  assert.match(csp, /default-src 'none'/);
  assert.match(csp, /connect-src 'self'/);
});
