"""A client for the Trompe render service, in Python's standard library alone.

    from trompe_client import Client, TrompeError

    trompe = Client("http://127.0.0.1:8080")
    png = trompe.render(scene)                      # a dict, or the scene's JSON text
    views = trompe.render_views(turntable)          # {"front": {"images": {"color": b"...", "depth": b"..."}, ...}}
    score = trompe.compare(scene, student_png, mask=True, metrics=["psnr", "ssim"])
    try:
        trompe.render({"version": 1, "meshes": {}, "objects": [{"mesh": "x"}]})
    except TrompeError as e:
        print(e.status, e.pointer, e.detail)     # 422 /objects/0/mesh ...

Errors are the service's problem+json answers (SCENE-FORMAT.md, HTTP API), raised as TrompeError
with every problem and its JSON Pointer. A 503 (queue full, draining) is retried after its
Retry-After, `retries` times. Every POST carries X-Trompe-Scene-Hash, the SHA-256 of its body, by
which a load balancer sends identical scenes to the same instance (deploy/scale-out/). Nothing here is specific to one version of Python 3 beyond 3.9.
"""

from __future__ import annotations

import base64
import email
import email.policy
import hashlib
import http.client
import json
import time
import urllib.error
import urllib.request
from typing import Any, Callable, Iterable, Optional, Union

__all__ = ["Client", "TrompeError", "png_data_uri"]

Scene = Union[dict, str, bytes]
Png = Union[bytes, str]  # the PNG's bytes, or a data:image/png;base64, URI

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class TrompeError(Exception):
    """An answer other than 2xx. `problem` is the whole problem+json body when there is one."""

    def __init__(self, status: int, problem: dict, retry_after: Optional[float] = None):
        self.status = status
        self.problem = problem
        self.title = problem.get("title", "")
        self.detail = problem.get("detail", "")
        self.pointer = problem.get("pointer")
        self.errors = problem.get("errors", [])
        self.offset = problem.get("offset")
        self.retry_after = retry_after
        where = f" at {self.pointer}" if self.pointer else ""
        super().__init__(f"{status} {self.title}{where}: {self.detail}" if self.detail else f"{status} {self.title}{where}")


def png_data_uri(png: Png) -> str:
    """The PNG as a data URI; a string that already is one is returned as it is."""
    if isinstance(png, str):
        if not png.startswith("data:"):
            raise ValueError("a PNG given as text must be a data: URI")
        return png
    if not bytes(png[:8]) == _PNG_SIGNATURE:
        raise ValueError("not a PNG (its first 8 bytes are not the PNG signature)")
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _scene_body(scene: Scene) -> bytes:
    if isinstance(scene, bytes):
        return scene
    if isinstance(scene, str):
        return scene.encode("utf-8")
    # allow_nan=False: the service refuses NaN and Infinity (400), so fail here, before sending.
    return json.dumps(scene, allow_nan=False, separators=(",", ":")).encode("utf-8")


class Client:
    """One Trompe service. Thread-safe: it keeps no connection state between calls."""

    def __init__(
        self,
        base_url: str = "http://127.0.0.1:8080",
        timeout: float = 120.0,
        retries: int = 2,
        sleep: Callable[[float], None] = time.sleep,
    ):
        self.base_url = base_url.rstrip("/")
        self.timeout = timeout
        self.retries = retries
        self._sleep = sleep
        # The headers of the last answer (X-Request-Id, ETag, Server-Timing), looked up by name
        # whatever its case (a proxy may send them in lower case).
        self.last_headers: http.client.HTTPMessage = http.client.HTTPMessage()

    # -- the API -------------------------------------------------------------------------------

    def render(self, scene: Scene, request_id: Optional[str] = None) -> bytes:
        """The scene as PNG bytes."""
        return self._call("POST", "/v1/render", _scene_body(scene), accept="image/png", request_id=request_id)

    def render_json(self, scene: Scene, request_id: Optional[str] = None) -> dict:
        """{"png": "data:image/png;base64,...", "stats": {...}}"""
        return json.loads(self._call("POST", "/v1/render", _scene_body(scene), accept="application/json", request_id=request_id))

    def render_views(self, scene: Scene, via: str = "multipart", request_id: Optional[str] = None) -> dict:
        """A scene's images (format 1.1: several views, extra buffers), in view order:
        {view name: {"images": {buffer: PNG bytes, in the order asked}, "near": float|None, "far": float|None}}.
        `via` picks the answer: "multipart" (multipart/mixed, raw PNG parts) or "json" (data URIs).
        A scene with a single colour image gives {"default" or its view's name: ...} too."""
        if via not in ("multipart", "json"):
            raise ValueError('via is "multipart" or "json"')
        body = _scene_body(scene)
        accept = "multipart/mixed, application/json;q=0.9, image/png;q=0.8" if via == "multipart" else "application/json"
        answer = self._call("POST", "/v1/render", body, accept=accept, request_id=request_id)
        kind = self.last_headers.get("Content-Type", "")
        views: dict[str, dict] = {}
        if kind.startswith("multipart/"):
            # The standard library's MIME parser reads the parts: name="<view>.<buffer>", X-Near, X-Far.
            head = f"Content-Type: {kind}\r\n\r\n".encode("ascii")
            message = email.message_from_bytes(head + answer, policy=email.policy.HTTP)
            for part in message.iter_parts():
                name = part.get_param("name", header="content-disposition")
                view, _, buffer = str(name).rpartition(".")
                entry = views.setdefault(view, {"images": {}, "near": _number(part["X-Near"]), "far": _number(part["X-Far"])})
                entry["images"][buffer] = part.get_payload(decode=True)
            return views
        parsed = json.loads(answer)
        if "views" not in parsed:  # one colour image: the version 1 answer
            name = (json.loads(body).get("views") or [{"name": "default"}])[0]["name"]
            return {name: {"images": {"color": _png_of(parsed["png"])}, "near": None, "far": None}}
        for view in parsed["views"]:
            views[view["name"]] = {"images": {b: _png_of(uri) for b, uri in view["images"].items()},
                                   "near": view["stats"].get("near"), "far": view["stats"].get("far")}
        return views

    def compare(
        self,
        expected: Union[dict, Png],
        actual: Png,
        metrics: Optional[Iterable[str]] = None,
        mask: Union[bool, Png, Iterable[Union[int, str]]] = False,
        threshold: Optional[float] = None,
        heatmap: bool = False,
        pass_conditions: Optional[dict] = None,
        objects: bool = False,
        legend: bool = False,
        object_pass_conditions: Optional[dict] = None,
    ) -> dict:
        """Scores `actual` (a PNG) against `expected`: a scene (a dict, rendered by the service) or a
        PNG. The answer is the metrics JSON; with heatmap=True its "heatmap" is a PNG data URI. With
        pass_conditions, e.g. {"psnr": {"min": 35}, "pixels_over_fraction": {"max": 0.01}}, it has a
        "verdict": {"pass": bool, "failed": [{"quantity", "value", "min"/"max"}, ...]}. mask: True
        (the reference's object pixels), a mask PNG (white counts) or object indices and names;
        objects=True adds scores per object of a reference scene; legend=True the heatmap's legend;
        object_pass_conditions puts conditions on every object's own scores (failures name the object)."""
        body = self._compare_body(expected, metrics, mask, threshold, heatmap, pass_conditions, objects, legend, object_pass_conditions)
        body["actual"] = png_data_uri(actual)
        return json.loads(self._call("POST", "/v1/compare", _scene_body(body), accept="application/json"))

    def grade(
        self,
        expected: Union[dict, Png],
        submissions: Union[dict, Iterable[Png]],
        pass_conditions: Optional[dict] = None,
        metrics: Optional[Iterable[str]] = None,
        mask: Union[bool, Png, Iterable[Union[int, str]]] = False,
        threshold: Optional[float] = None,
        heatmap: bool = False,
        objects: bool = False,
        legend: bool = False,
        object_pass_conditions: Optional[dict] = None,
    ) -> dict:
        """Scores a class against one reference in one request (the reference renders once):
        `submissions` is {id: PNG} or a list of PNGs (ids "0", "1", ...), at most 256. The answer has
        "submissions" in that order, each with "id", its metrics, "verdict" (with pass_conditions),
        "objects" and "heatmap" when asked, or "error": {"pointer", "detail"} for one that cannot be
        read; and a "summary" {"submissions", "errors", "passed", "failed"}."""
        body = self._compare_body(expected, metrics, mask, threshold, heatmap, pass_conditions, objects, legend, object_pass_conditions)
        if isinstance(submissions, dict):
            body["actual"] = [{"id": str(k), "png": png_data_uri(v)} for k, v in submissions.items()]
        else:
            body["actual"] = [png_data_uri(v) for v in submissions]
        return json.loads(self._call("POST", "/v1/compare", _scene_body(body), accept="application/json"))

    @staticmethod
    def _compare_body(expected, metrics, mask, threshold, heatmap, pass_conditions, objects, legend, object_pass_conditions=None) -> dict:
        body: dict[str, Any] = {"expected": expected if isinstance(expected, dict) else png_data_uri(expected)}
        if metrics is not None:
            body["metrics"] = list(metrics)
        if mask is True:
            body["mask"] = True
        elif isinstance(mask, (bytes, bytearray, str)):
            body["mask"] = png_data_uri(mask)
        elif mask is not False and mask is not None:
            body["mask"] = {"objects": list(mask)}
        if threshold is not None:
            body["threshold"] = threshold
        if heatmap:
            body["heatmap"] = True
        if pass_conditions is not None:
            body["pass"] = pass_conditions
        if objects:
            body["objects"] = True
        if legend:
            body["legend"] = True
        if object_pass_conditions is not None:
            body["object_pass"] = object_pass_conditions
        return body

    def schema(self) -> dict:
        return json.loads(self._call("GET", "/v1/schema"))

    def openapi(self) -> dict:
        return json.loads(self._call("GET", "/v1/openapi.json"))

    def examples(self) -> Any:
        return json.loads(self._call("GET", "/v1/examples"))

    def example(self, name: str) -> dict:
        return json.loads(self._call("GET", "/v1/examples/" + urllib.request.quote(name, safe="")))

    def healthy(self) -> bool:
        return self._probe("/healthz")

    def ready(self) -> bool:
        """True once a worker's GL context is up (GET /readyz)."""
        return self._probe("/readyz")

    def wait_ready(self, seconds: float = 10.0) -> None:
        """Waits until the service is ready; raises TimeoutError after `seconds`."""
        end = time.monotonic() + seconds
        while not self.ready():
            if time.monotonic() > end:
                raise TimeoutError(f"{self.base_url} is not ready after {seconds} s")
            self._sleep(0.05)

    # -- plumbing ------------------------------------------------------------------------------

    def _probe(self, path: str) -> bool:
        try:
            self._call("GET", path, retries=0)
            return True
        except (TrompeError, OSError):
            return False

    def _call(self, method: str, path: str, body: Optional[bytes] = None, accept: str = "application/json",
              request_id: Optional[str] = None, retries: Optional[int] = None) -> bytes:
        retries = self.retries if retries is None else retries
        headers = {"Accept": accept}
        if body is not None:
            headers["Content-Type"] = "application/json"
            # A routing hint for a load balancer (deploy/scale-out/): identical bodies reach the
            # same instance, whose response cache answers them. The service ignores it.
            headers["X-Trompe-Scene-Hash"] = hashlib.sha256(body).hexdigest()
        if request_id:
            headers["X-Request-Id"] = request_id
        for attempt in range(retries + 1):
            request = urllib.request.Request(self.base_url + path, data=body, method=method, headers=headers)
            try:
                with urllib.request.urlopen(request, timeout=self.timeout) as answer:
                    self.last_headers = answer.headers
                    return answer.read()
            except urllib.error.HTTPError as answer:
                self.last_headers = answer.headers if answer.headers else http.client.HTTPMessage()
                error = _error_of(answer)
                if error.status == 503 and attempt < retries:
                    self._sleep(error.retry_after if error.retry_after is not None else 1.0)
                    continue
                raise error from None
        raise AssertionError("unreachable")


def _number(text: Optional[str]) -> Optional[float]:
    return None if text is None else float(text)


def _png_of(data_uri: str) -> bytes:
    prefix = "data:image/png;base64,"
    if not data_uri.startswith(prefix):
        raise ValueError("not a PNG data URI")
    return base64.b64decode(data_uri[len(prefix):])


def _error_of(answer: urllib.error.HTTPError) -> TrompeError:
    text = answer.read()
    try:
        problem = json.loads(text) if text else {}
        if not isinstance(problem, dict):
            problem = {}
    except ValueError:
        problem = {}
    problem.setdefault("status", answer.code)
    problem.setdefault("title", answer.reason or "")
    retry_after = None
    value = answer.headers.get("Retry-After") if answer.headers else None
    if value is not None:
        try:
            retry_after = float(value)
        except ValueError:
            retry_after = None  # an HTTP date: the service never sends one
    return TrompeError(answer.code, problem, retry_after)
