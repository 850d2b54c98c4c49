"""Hardening, third round (issue 35): the studio as a service every web page the user opens
can reach. A real server (`snhc-gl serve`) driven by raw HTTP and by Chromium on another
origin and on a rebinding host name; each hostile request is made here."""

import errno
import functools
import http.client
import json
import logging
import os
import socket
import threading
import time

import pytest

pytest.importorskip("starlette")
from test_studio import ARGS, CHROMIUM, FIXTURES, Server, free_port, ready  # noqa: E402

from snhc_gl.app import studio, studio_gate, studio_jobs  # noqa: E402
from snhc_gl.app.studio_store import EXPIRE_SECONDS, Store  # noqa: E402

pytestmark = pytest.mark.cluster  # a studio server: its scheduler and workers


class Http:
    """Raw requests to a server, with or without its visit's cookie."""

    def __init__(self, server: Server):
        self.server, self.cookie = server, ""

    def request(self, method, path, body=None, headers=None, host=None, timeout=30):
        conn = http.client.HTTPConnection(self.server.host, self.server.port, timeout=timeout)
        sent = {"Host": host or f"{self.server.host}:{self.server.port}", **(headers or {})}
        if self.cookie:
            sent["Cookie"] = self.cookie
        conn.request(method, path, body=body, headers=sent)
        r = conn.getresponse()
        data = r.read()
        conn.close()
        return r.status, r.getheader("set-cookie") or "", data

    def visit(self):
        status, cookie, _ = self.request("GET", "/")
        assert status == 200 and cookie.startswith(f"snhc_studio_{self.server.port}=")
        self.cookie = cookie.split(";")[0]
        return self

    def post(self, path, fields, files=None, headers=None, timeout=30):
        boundary = "snhcboundary"
        parts = [f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'
                 .encode() for k, v in fields.items()]
        for k, (name, data) in (files or {}).items():
            parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"; '
                         f'filename="{name}"\r\n\r\n'.encode() + data + b"\r\n")
        body = b"".join(parts) + f"--{boundary}--\r\n".encode()
        status, _, data = self.request("POST", path, body, {
            "Content-Type": f"multipart/form-data; boundary={boundary}", **(headers or {})},
            timeout=timeout)
        return status, json.loads(data or b"{}")


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    state = tmp_path_factory.mktemp("hostile")
    (state / "clips").mkdir()
    (state / "clips" / "mine.txt").write_text("the user's own file")
    os.utime(state / "clips" / "mine.txt", (0, 0))  # older than any expiry
    s = Server(state)
    yield s
    s.stop()


def stored(server) -> set:
    return {p.name for p in (server.state / "uploads").iterdir()}


# ---- 1, 2: other sites, rebinding, other ports ---------------------------------------------

def test_an_api_call_without_the_visits_session_is_refused(server):
    anon = Http(server)
    photo = {"photo": ("a.jpg", (FIXTURES / "astronaut.jpg").read_bytes())}
    assert anon.post("/api/faces", {}, photo)[0] == 403
    assert anon.request("GET", "/api/options")[0] == 403
    anon.cookie = f"snhc_studio_{server.port}=chosen-by-me.0123456789abcdef0123456789abcdef"
    status, body = anon.post("/api/clips", {"text": "hello"})
    assert status == 403 and "open the studio's page first" in body["error"]
    assert stored(server) == set()


@pytest.mark.parametrize("headers", [{"Origin": "http://evil.example"},
                                     {"Origin": "http://127.0.0.1:9100"},  # another port
                                     {"Origin": "null"},
                                     {"Sec-Fetch-Site": "same-site"},
                                     {"Sec-Fetch-Site": "cross-site"}])
def test_a_request_from_another_origin_is_refused(server, headers):
    me = Http(server).visit()
    status, body = me.post("/api/clips", {"text": "hello"}, headers=headers)
    assert status == 403 and "another site" in body["error"]
    assert me.request("GET", "/api/options", headers=headers)[0] == 403


@pytest.mark.parametrize("host", ["evil.example.com:{port}", "evil.example.com",
                                  "127.0.0.1:1", "localhost.evil.com:{port}"])
def test_a_host_name_that_is_not_the_studios_is_refused(server, host):
    me = Http(server).visit()
    status, _, body = me.request("GET", "/api/options", host=host.format(port=server.port))
    assert status == 421 and b"its own address" in body
    for name in ("localhost", "127.0.0.1"):
        assert me.request("GET", "/api/options", host=f"{name}:{server.port}")[0] == 200


def test_a_token_given_on_loopback_is_required(tmp_path):
    s = Server(tmp_path / "state", token="s3cret")
    try:
        assert "?token=s3cret" in s.banner
        anon = Http(s)
        assert anon.request("GET", "/")[0] == 401
        status, cookie, _ = anon.request("GET", "/?token=s3cret")
        assert status == 200 and "s3cret" not in cookie  # the cookie is a visit, not the token
        anon.cookie = cookie.split(";")[0]
        assert anon.request("GET", "/api/options")[0] == 200
    finally:
        s.stop()


# ---- 4, 6: bodies, connections, the queue ----------------------------------------------------

def test_a_chunked_body_cannot_pass_the_upload_limit(server):
    me = Http(server).visit()
    sock = socket.create_connection((server.host, server.port))
    sock.sendall(f"POST /api/faces HTTP/1.1\r\nHost: {server.host}:{server.port}\r\nCookie: "
                 f"{me.cookie}\r\nTransfer-Encoding: chunked\r\nContent-Type: multipart/"
                 "form-data; boundary=b\r\n\r\n".encode())
    head = b'--b\r\nContent-Disposition: form-data; name="photo"; filename="a.jpg"\r\n\r\n'
    chunk = b"\xff" * 2 ** 20
    try:
        sock.sendall(b"%x\r\n%s\r\n" % (len(head), head))
        for _ in range(60):  # 60 MB, no length given
            sock.sendall(b"%x\r\n%s\r\n" % (len(chunk), chunk))
    except OSError:
        pass  # the server stopped reading
    sock.settimeout(20)
    assert sock.recv(64).startswith(b"HTTP/1.1 413")
    sock.close()
    assert stored(server) == set()


def test_a_form_of_a_thousand_fields_is_refused(server):
    me = Http(server).visit()
    status, _ = me.post("/api/clips", {f"f{k}": "x" * 100 for k in range(1000)})
    assert status == 400


def test_slow_and_surplus_connections_are_closed(server, monkeypatch):
    socks = []
    for _ in range(studio_gate.MAX_CONNECTIONS + 10):
        s = socket.create_connection((server.host, server.port))
        s.sendall(b"GET / HTTP/1.1\r\nHost: x\r\n")  # headers that never end
        socks.append(s)
    time.sleep(0.5)

    def closed(s, wait):
        s.settimeout(wait)
        try:
            return s.recv(16) == b""
        except TimeoutError:
            return False
        except OSError:
            return True
    assert sum(closed(s, 0.05) for s in socks) >= 10  # past the bound: closed at once
    t = time.monotonic()
    assert closed(socks[0], studio_gate.HEADER_SECONDS + 5)  # the slow ones, in time
    assert time.monotonic() - t < studio_gate.HEADER_SECONDS + 2
    for s in socks:
        s.close()
    time.sleep(0.3)
    assert Http(server).request("GET", "/page/studio.css")[0] == 200  # and it still serves


def test_progress_streams_are_bounded_for_the_whole_server(server):
    me = Http(server).visit()
    status, body = me.post("/api/clips", {"text": "A clip to follow for a while. " * 10})
    assert status == 200
    socks, answers = [], []
    for _ in range(studio.MAX_STREAMS + 3):
        s = socket.create_connection((server.host, server.port))
        s.sendall(f"GET /api/clips/{body['clip']}/events HTTP/1.1\r\nHost: {server.host}:"
                  f"{server.port}\r\nCookie: {me.cookie}\r\n\r\n".encode())
        s.settimeout(10)
        answers.append(s.recv(20))
        socks.append(s)
    for s in socks:
        s.close()
    assert sum(a.startswith(b"HTTP/1.1 200") for a in answers) == studio.MAX_STREAMS
    assert all(a.startswith(b"HTTP/1.1 503") for a in answers[studio.MAX_STREAMS:])


def test_visits_cannot_fill_the_queue_past_the_servers_bound(server, monkeypatch):
    accepted, busy = 0, 0
    for k in range(studio_jobs.MAX_QUEUED + 4):  # a new visit each time: no per-visit limit
        status, body = Http(server).visit().post("/api/clips", {"text": f"Number {k}."})
        accepted += status == 200
        busy += status == 503 and "busy" in body["error"]
    assert accepted <= studio_jobs.MAX_QUEUED and busy >= 4
    status, body = Http(server).visit().post("/api/clips", {"text": "<break time='10s'/>" * 500,
                                                            "lang": "en-us"})
    assert status in (400, 503) and ("minutes" in body["error"] or "busy" in body["error"])
    status, body = Http(server).visit().post("/api/clips", {"text": "word " * 5000})
    assert status == 400 and "at most 20,000" in body["error"]


def test_fits_run_on_the_engine_a_few_at_once(server):
    pytest.importorskip("dlib")
    photo = {"photo": ("a.jpg", (FIXTURES / "astronaut.jpg").read_bytes())}
    answers, before = [], stored(server)

    def fit():
        answers.append(Http(server).visit().post("/api/faces", {}, photo, timeout=180))
    many = [threading.Thread(target=fit) for _ in range(studio.MAX_FITS + 2)]
    for t in many:
        t.start()
    for t in many:
        t.join(200)
    statuses = sorted(status for status, _ in answers)
    assert 1 <= statuses.count(200) <= studio.MAX_FITS and statuses.count(503) >= 2, answers
    assert all("busy fitting" in body["error"] for status, body in answers if status == 503)
    assert len(stored(server) - before) == 4 * statuses.count(200)  # photo, model, mesh, thumb


# ---- 5: the user's files --------------------------------------------------------------------

def test_expiry_removes_only_what_the_studio_made(tmp_path):
    state = tmp_path / "state"
    store = Store(state)
    (state / "uploads" / "holiday.jpg").write_bytes(b"the user's photo")
    os.utime(state / "uploads" / "holiday.jpg", (0, 0))
    ours = store.write(store.new("uploads", ".jpg"), b"an upload")
    later = store.write(store.new("uploads", ".jpg"), b"a newer upload")
    store.entries[f"uploads/{ours.name}"]["made"] = 0
    assert store.expire() == [ours]
    assert not ours.exists() and later.exists() and (state / "uploads" / "holiday.jpg").exists()
    again = Store(state)  # the manifest outlives the server
    assert again.owns(later) and not again.owns(state / "uploads" / "holiday.jpg")
    assert again.expire(time.time() + EXPIRE_SECONDS + 1) == [later]


def test_the_servers_first_request_deletes_none_of_the_users_files(server):
    Http(server).visit()
    assert (server.state / "clips" / "mine.txt").read_text() == "the user's own file"


# ---- 7, 8: a full disk, damaged records, bad numbers -----------------------------------------

def test_a_full_disk_fails_the_clip_and_frees_its_place(tmp_path, monkeypatch):
    renders = studio_jobs.Renders(None, Store(tmp_path))

    def full(*_):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(renders, "_render", full)
    clip = studio_jobs.Clip("abcdef012345", "me", "hello")
    renders.clips[clip.id] = clip
    renders._run(clip, None)
    assert clip.state == "failed" and "disk is full" in clip.error
    assert renders.active("me") == 0


def test_a_damaged_clip_record_is_skipped_and_the_studio_starts(tmp_path, caplog):
    store = Store(tmp_path)
    for name, record in (("aaaaaaaaaaaa", "{"), ("bbbbbbbbbbbb", '{"id": "bbbbbbbbbbbb", '
                         '"visitor": "v", "text": "t", "state": "done"}')):
        (tmp_path / "clips" / name).mkdir()
        store.write(tmp_path / "clips" / name / "job.json", record.encode())
    with caplog.at_level(logging.WARNING, logger="snhc_gl"):
        renders = studio_jobs.Renders(None, Store(tmp_path))
    assert list(renders.clips) == ["bbbbbbbbbbbb"] and "cannot be read" in caplog.text


@pytest.mark.parametrize("index, message", [("²", "is not a number"),
                                            ("9" * 5000, "is not a number"),
                                            ("1e400", "is out of range")])
def test_a_face_number_that_is_no_number_is_one_line(server, index, message):
    me, before = Http(server).visit(), stored(server)
    photo = {"photo": ("a.jpg", (FIXTURES / "astronaut.jpg").read_bytes())}
    status, body = me.post("/api/faces", {"index": index}, photo, timeout=180)
    assert status == 400 and message in body["error"] and len(body["error"]) < 200
    assert stored(server) == before


def test_a_voice_is_only_one_of_the_studios_never_a_path(server):
    me = Http(server).visit()
    answers = {me.post("/api/clips", {"text": "hi", "voice": v})[1]["error"]
               .replace(v, "V") for v in ("piper:/etc/passwd", "piper:/nonexistent/x.onnx")}
    assert len(answers) == 1 and "not one of this studio's voices" in answers.pop()


# ---- a real page on another origin, and a rebinding host name ---------------------------------

EVIL = """<!doctype html><script>
const studio = "http://127.0.0.1:%d";
window.results = [];
async function tryAll() {
  const form = new FormData(); form.append("text", "Hacked.");
  for (const [path, init] of [["/api/clips", {method: "POST", body: form}],
                              ["/api/options", {}], ["/api/clips", {}]]) {
    try {
      const r = await fetch(studio + path, {...init, credentials: "include"});
      window.results.push(["read", path, r.status, await r.text()]);
    } catch (e) { window.results.push(["blocked", path]); }
    try {
      await fetch(studio + path, {...init, mode: "no-cors", credentials: "include"});
      window.results.push(["sent", path]);
    } catch (e) { window.results.push(["blocked", path]); }
  }
  window.done = true;
}
tryAll();
</script>"""


@pytest.mark.browser
@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason="Debian's chromium is not installed")
def test_a_page_on_another_origin_can_neither_read_nor_write(server, tmp_path):
    import http.server
    import playwright.sync_api as pw
    (tmp_path / "evil.html").write_text(EVIL % server.port)
    port = free_port("127.0.0.1")
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(tmp_path))
    evil = http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    threading.Thread(target=evil.serve_forever, daemon=True).start()
    clips_before = {p.name for p in (server.state / "clips").iterdir()}
    uploads_before = stored(server)
    with pw.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS + [
            "--host-resolver-rules=MAP rebind.test 127.0.0.1"])
        try:
            context = browser.new_context()
            own = context.new_page()
            own.goto(server.url)  # the user has the studio open: its cookie is in the browser
            ready(own)
            page = context.new_page()
            page.goto(f"http://127.0.0.1:{port}/evil.html")  # another port: another origin
            page.wait_for_function("() => window.done === true", timeout=30_000)
            results = page.evaluate("window.results")
            assert not any(r[0] == "read" and r[2] == 200 for r in results), results
            rebound = context.new_page()  # a name the attacker points at 127.0.0.1
            assert rebound.goto(f"http://rebind.test:{server.port}/").status == 421
            got = rebound.evaluate("fetch('/api/options').then(r => r.status)")
            assert got == 421
        finally:
            browser.close()
            evil.shutdown()
    assert {p.name for p in (server.state / "clips").iterdir()} == clips_before
    assert stored(server) == uploads_before


def test_what_went_wrong_is_said_in_the_users_words(server):
    import io
    from PIL import Image
    me = Http(server).visit()
    status, body = me.post("/api/clips", {"text": "   "})
    assert status == 400 and body["error"] == \
        "there is nothing to say: type a sentence, or give a recording"
    blank = io.BytesIO()
    Image.new("RGB", (320, 240), (90, 120, 160)).save(blank, "PNG")
    status, body = me.post("/api/faces", {}, {"photo": ("sky.png", blank.getvalue())},
                           timeout=180)  # a fit, on a busy machine, with the engine's start
    assert status == 400 and body["error"].startswith("no face was found in that photo")
    assert "feature points" not in body["error"] and "/" not in body["error"]
