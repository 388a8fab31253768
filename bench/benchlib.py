"""What the Python benchmarks share: a free loopback port, a `trompe serve` started and waited
for until /readyz answers 200, and renders per second over concurrent connections."""
import http.client, os, socket, subprocess, threading, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TROMPE = os.path.join(ROOT, "build", "trompe")


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Server:
    """build/trompe serve on a free port with `flags`; stop() ends it."""

    def __init__(self, *flags, binary=TROMPE):
        self.port = free_port()
        self.proc = subprocess.Popen([binary, "serve", "--port", str(self.port), *flags], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(300):
            try:
                c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=2)
                c.request("GET", "/readyz")
                if c.getresponse().status == 200:
                    return
            except OSError:
                pass
            time.sleep(0.05)
        self.stop()
        raise SystemExit("trompe serve did not become ready")

    def stop(self):
        self.proc.terminate()
        self.proc.wait()


def throughput(port, body, connections, per_connection):
    """POST /v1/render of `body` from `connections` keep-alive clients at once, `per_connection` each:
    the 200 answers per second of wall time."""
    done = []

    def client():
        c = http.client.HTTPConnection("127.0.0.1", port)
        for _ in range(per_connection):
            c.request("POST", "/v1/render", body, {"Content-Type": "application/json"})
            r = c.getresponse()
            r.read()
            done.append(r.status)

    threads = [threading.Thread(target=client) for _ in range(connections)]
    t = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - t
    return sum(1 for s in done if s == 200) / wall
