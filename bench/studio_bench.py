"""What the studio's gate (Host, Origin, the signed visit, the body's bound) adds to a
request: the gate alone, timed in this process, against a whole request to a real server
(`snhc-gl serve`, one worker) measured in the same run. Goal (issue 35): at most 5 ms added.

    python bench/studio_bench.py
"""

from __future__ import annotations

import http.client
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

N_GATE, N_HTTP = 20_000, 300


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def gate_alone(state: Path, port: int) -> float:
    """Seconds the gate takes for one API request with a valid visit."""
    from starlette.requests import Request
    from snhc_gl.app.studio_gate import Gate
    gate = Gate(state, "127.0.0.1", port, None)
    cookie = f"{gate.cookie}={gate.new_visit()}".encode()
    scope = {"type": "http", "method": "GET", "path": "/api/clips", "query_string": b"",
             "headers": [(b"host", f"127.0.0.1:{port}".encode()), (b"cookie", cookie),
                         (b"origin", f"http://127.0.0.1:{port}".encode()),
                         (b"sec-fetch-site", b"same-origin")]}
    t = time.perf_counter()
    for _ in range(N_GATE):
        assert gate.visitor(Request(scope))
    return (time.perf_counter() - t) / N_GATE


def whole_request(state: Path, port: int) -> float:
    """Seconds of one GET /api/clips, keep-alive, to a real server."""
    proc = subprocess.Popen([sys.executable, "-m", "snhc_gl.app.cli", "serve", "--port",
                             str(port), "--state", str(state), "--workers", "1"],
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 60
        while True:
            try:
                conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
                conn.request("GET", "/")
                r = conn.getresponse()
                r.read()
                break
            except OSError:
                assert time.time() < deadline, "the studio did not start"
                time.sleep(0.3)
        cookie = r.getheader("set-cookie").split(";")[0]
        t = time.perf_counter()
        for _ in range(N_HTTP):
            conn.request("GET", "/api/clips", headers={"Cookie": cookie})
            answer = conn.getresponse()
            answer.read()
            assert answer.status == 200
        return (time.perf_counter() - t) / N_HTTP
    finally:
        proc.terminate()
        proc.wait(30)


def main() -> None:
    with tempfile.TemporaryDirectory() as scratch:
        port = free_port()
        gate = gate_alone(Path(scratch), port)
        whole = whole_request(Path(scratch), port)
    print(f"studio gate: {gate * 1e3:.3f} ms a request (goal: at most 5 ms added); a whole "
          f"GET /api/clips {whole * 1e3:.2f} ms, of which the gate is "
          f"{gate / whole:.1%}")


if __name__ == "__main__":
    main()
