// A client for the Trompe render service: an ES module with no dependencies, for Node 18+ (global
// fetch) and browsers.
//
//   import { Client, TrompeError } from "./trompe-client.mjs";
//   const trompe = new Client("http://127.0.0.1:8080");
//   const png = await trompe.render(scene);                  // a Uint8Array
//   const score = await trompe.compare(scene, studentPng, { mask: true, metrics: ["psnr", "ssim"] });
//
// Errors are the service's problem+json answers (SCENE-FORMAT.md, HTTP API), thrown as TrompeError
// with every problem and its JSON Pointer. A 503 (queue full, draining) is retried after its
// Retry-After, `retries` times. Every POST carries X-Trompe-Scene-Hash, the SHA-256 of its body,
// by which a load balancer sends identical scenes to the same instance (deploy/scale-out/).

const PNG_SIGNATURE = [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a];

export class TrompeError extends Error {
  constructor(status, problem, retryAfter = null) {
    const where = problem.pointer ? ` at ${problem.pointer}` : "";
    super(`${status} ${problem.title ?? ""}${where}${problem.detail ? ": " + problem.detail : ""}`);
    this.name = "TrompeError";
    this.status = status;
    this.problem = problem;
    this.title = problem.title ?? "";
    this.detail = problem.detail ?? "";
    this.pointer = problem.pointer ?? null;
    this.errors = problem.errors ?? [];
    this.offset = problem.offset ?? null;
    this.retryAfter = retryAfter;
  }
}

function base64Of(bytes) {
  if (typeof Buffer !== "undefined") return Buffer.from(bytes).toString("base64");
  let text = "";
  for (let i = 0; i < bytes.length; i += 0x8000) text += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(text);
}

// The PNG (a Uint8Array or ArrayBuffer) as a data URI; a string that already is one is returned as it is.
export function pngDataUri(png) {
  if (typeof png === "string") {
    if (!png.startsWith("data:")) throw new TypeError("a PNG given as text must be a data: URI");
    return png;
  }
  const bytes = png instanceof Uint8Array ? png : new Uint8Array(png);
  if (bytes.length < 8 || PNG_SIGNATURE.some((b, i) => bytes[i] !== b))
    throw new TypeError("not a PNG (its first 8 bytes are not the PNG signature)");
  return "data:image/png;base64," + base64Of(bytes);
}

function sceneBody(scene) {
  if (typeof scene === "string" || scene instanceof Uint8Array) return scene;
  // JSON.stringify writes NaN and Infinity as null, which would render something else: refuse them.
  return JSON.stringify(scene, (key, value) => {
    if (typeof value === "number" && !Number.isFinite(value)) throw new TypeError(`${key || "a value"} is ${value}: every number must be finite`);
    return value;
  });
}

function compareBody(expected, { metrics, mask = false, threshold, heatmap = false, pass, objectPass, objects = false, legend = false } = {}) {
  const isPng = (v) => typeof v === "string" || v instanceof Uint8Array || v instanceof ArrayBuffer;
  const body = { expected: isPng(expected) ? pngDataUri(expected) : expected };
  if (metrics !== undefined) body.metrics = [...metrics];
  if (mask === true) body.mask = true;
  else if (isPng(mask)) body.mask = pngDataUri(mask);
  else if (mask) body.mask = { objects: [...mask] };
  if (threshold !== undefined) body.threshold = threshold;
  if (heatmap) body.heatmap = true;
  if (pass !== undefined) body.pass = pass;
  if (objects) body.objects = true;
  if (legend) body.legend = true;
  if (objectPass !== undefined) body.object_pass = objectPass;
  return body;
}

export class Client {
  constructor(baseUrl = "http://127.0.0.1:8080", { retries = 2, timeoutMs = 120000, sleep = (s) => new Promise((r) => setTimeout(r, s * 1000)) } = {}) {
    this.baseUrl = baseUrl.replace(/\/+$/, "");
    this.retries = retries;
    this.timeoutMs = timeoutMs;
    this.sleep = sleep;
    this.lastHeaders = null; // the Headers of the last answer (X-Request-Id, ETag, Server-Timing)
  }

  // The scene (an object, or its JSON text) as PNG bytes.
  async render(scene, { requestId } = {}) {
    const answer = await this.#call("POST", "/v1/render", sceneBody(scene), "image/png", requestId);
    return new Uint8Array(await answer.arrayBuffer());
  }

  // {png: "data:image/png;base64,...", stats: {...}}
  async renderJson(scene, { requestId } = {}) {
    return (await this.#call("POST", "/v1/render", sceneBody(scene), "application/json", requestId)).json();
  }

  // A scene's images (format 1.1: several views, extra buffers), in view order, from the JSON
  // answer: {viewName: {images: {buffer: Uint8Array, in the order asked}, near, far}}. A scene
  // with a single colour image gives {"default" (or its one view's name): {images: {color}}} too.
  async renderViews(scene, { requestId } = {}) {
    const body = sceneBody(scene);
    const answer = await (await this.#call("POST", "/v1/render", body, "application/json", requestId)).json();
    const bytesOf = (uri) => {
      if (!uri.startsWith("data:image/png;base64,")) throw new Error("not a PNG data URI");
      return new Uint8Array(Buffer.from(uri.slice("data:image/png;base64,".length), "base64"));
    };
    const views = {};
    if (!answer.views) {
      const name = JSON.parse(body).views?.[0]?.name ?? "default";
      views[name] = { images: { color: bytesOf(answer.png) }, near: null, far: null };
      return views;
    }
    for (const view of answer.views) {
      const images = {};
      for (const [buffer, uri] of Object.entries(view.images)) images[buffer] = bytesOf(uri);
      views[view.name] = { images, near: view.stats.near ?? null, far: view.stats.far ?? null };
    }
    return views;
  }

  // Scores `actual` (a PNG) against `expected`: a scene object (rendered by the service) or a PNG.
  // With `pass` ({psnr: {min: 35}, pixels_over_fraction: {max: 0.01}}) the answer has a verdict.
  // mask: true (the reference's object pixels), a mask PNG (white counts) or an array of object
  // indices and names; objects: scores per object of a reference scene; legend: the heatmap's legend;
// objectPass: conditions on every object's own scores (failures name the object).
  async compare(expected, actual, options = {}) {
    const body = compareBody(expected, options);
    body.actual = pngDataUri(actual);
    return (await this.#call("POST", "/v1/compare", sceneBody(body), "application/json")).json();
  }

  // A class against one reference in one request: submissions is {id: PNG} or an array of PNGs (at
  // most 256); the answer lists them under "submissions" (each with "id", metrics, "verdict",
  // "objects", "heatmap", or "error") with a "summary".
  async grade(expected, submissions, options = {}) {
    const body = compareBody(expected, options);
    body.actual = Array.isArray(submissions)
      ? submissions.map((png) => pngDataUri(png))
      : Object.entries(submissions).map(([id, png]) => ({ id, png: pngDataUri(png) }));
    return (await this.#call("POST", "/v1/compare", sceneBody(body), "application/json")).json();
  }

  async schema() { return (await this.#call("GET", "/v1/schema")).json(); }
  async openapi() { return (await this.#call("GET", "/v1/openapi.json")).json(); }
  async examples() { return (await this.#call("GET", "/v1/examples")).json(); }
  async example(name) { return (await this.#call("GET", "/v1/examples/" + encodeURIComponent(name))).json(); }
  async healthy() { return this.#probe("/healthz"); }
  async ready() { return this.#probe("/readyz"); } // true once a worker's GL context is up

  async #probe(path) {
    try {
      await this.#call("GET", path, undefined, "application/json", undefined, 0);
      return true;
    } catch {
      return false;
    }
  }

  async #call(method, path, body, accept = "application/json", requestId, retries = this.retries) {
    const headers = { Accept: accept };
    if (body !== undefined) {
      headers["Content-Type"] = "application/json";
      // A routing hint for a load balancer (deploy/scale-out/): identical bodies reach the same
      // instance, whose response cache answers them. The service ignores it.
      const hash = await sceneHash(body);
      if (hash) headers["X-Trompe-Scene-Hash"] = hash;
    }
    if (requestId) headers["X-Request-Id"] = requestId;
    for (let attempt = 0; ; ++attempt) {
      const answer = await fetch(this.baseUrl + path, { method, headers, body, signal: AbortSignal.timeout(this.timeoutMs) });
      this.lastHeaders = answer.headers;
      if (answer.ok) return answer;
      const error = await errorOf(answer);
      if (error.status === 503 && attempt < retries) {
        await this.sleep(error.retryAfter ?? 1);
        continue;
      }
      throw error;
    }
  }
}

// The SHA-256 of a request body in hex, or null where Web Crypto is missing (a page not served
// from a secure context). Node 18 has it only as node:crypto's webcrypto, not as a global.
export async function sceneHash(body) {
  const subtle = globalThis.crypto?.subtle ?? (await nodeWebCrypto())?.subtle;
  if (!subtle) return null;
  const bytes = typeof body === "string" ? new TextEncoder().encode(body) : body;
  const digest = new Uint8Array(await subtle.digest("SHA-256", bytes));
  return Array.from(digest, (b) => b.toString(16).padStart(2, "0")).join("");
}

async function nodeWebCrypto() {
  try {
    return (await import("node:crypto")).webcrypto;
  } catch {
    return null; // a browser
  }
}

async function errorOf(answer) {
  let problem = {};
  try {
    const parsed = JSON.parse(await answer.text());
    if (parsed && typeof parsed === "object" && !Array.isArray(parsed)) problem = parsed;
  } catch {
    // not JSON: keep the status line
  }
  problem.status ??= answer.status;
  problem.title ??= answer.statusText;
  const retry = answer.headers.get("Retry-After");
  const seconds = retry === null ? NaN : Number(retry);
  return new TrompeError(answer.status, problem, Number.isFinite(seconds) ? seconds : null);
}
