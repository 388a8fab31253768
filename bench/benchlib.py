"""What the Python benchmarks share: a free loopback port, and a `trompe serve` started and waited
for until /readyz answers 200."""
import http.client, os, socket, subprocess, time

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
