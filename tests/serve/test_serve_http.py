"""`svg360 serve` over HTTP as clients meet it (issue 38 §4): refusals (413, 400, 404, 401, 403),
path traversal, tokens, 50 uploads at once with two jobs, kill -9 and a restart, and 1,000 GETs.

Run by ctest (serve_http) as: SVG360=build/svg360 SVG360_DATA=../shared/data python3 -m pytest tests/serve
The figures (latency, memory, queue) are printed with -s and written to $SVG360_SERVE_REPORT.
"""
import http.client
import json
import os
import pathlib
import signal
import socket
import subprocess
import tempfile
import threading
import time

import pytest

BIN = os.environ.get("SVG360", "build/svg360")
SHARED = pathlib.Path(os.environ.get("SVG360_DATA", "../shared/data"))
REPORT = os.environ.get("SVG360_SERVE_REPORT", "")
HERE = pathlib.Path(__file__).resolve().parent
EXAMPLE = (HERE / "../../examples/dolphin.svg").resolve()
FIGURES = {}


def dev_svgs():
    files = sorted((SHARED / "dev").glob("*.svg"))
    return files or [EXAMPLE]


class Server:
    """A `svg360 serve` child on a free port with its own data folder."""

    def __init__(self, data, *args, env=None):
        self.data = data
        self.proc = subprocess.Popen([BIN, "serve", "--port", "0", "--data", str(data), *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                     env=dict(os.environ, **(env or {})))
        line = self.proc.stdout.readline()
        assert "http://" in line, self.proc.stderr.read()
        self.port = int(line.split("http://")[1].split("/")[0].rsplit(":", 1)[1])
        self.headers = {}

    def request(self, method, path, body=None, headers=None, raw_path=False):
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
        h = dict(self.headers, **(headers or {}))
        if isinstance(body, (dict, list)):
            body = json.dumps(body)
            h.setdefault("Content-Type", "application/json")
        conn.request(method, path, body=body, headers=h)
        r = conn.getresponse()
        data = r.read()
        conn.close()
        return r.status, data, dict(r.getheaders())

    def json(self, method, path, body=None, headers=None):
        status, data, _ = self.request(method, path, body, headers)
        return status, json.loads(data) if data else None

    def upload(self, path):
        return self.json("POST", "/api/families?name=" + pathlib.Path(path).name, pathlib.Path(path).read_bytes(),
                         {"Content-Type": "image/svg+xml"})

    def wait(self, fid, timeout=120, revision=None):
        end = time.time() + timeout
        while time.time() < end:
            status, f = self.json("GET", "/api/families/" + fid)
            if f["status"] in ("done", "failed") and f["pending"] == 0 and (revision is None or f["revision"] >= revision):
                return f
            time.sleep(0.02)
        raise AssertionError("family %s did not finish" % fid)

    def stop(self, sig=signal.SIGTERM):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            self.proc.wait(timeout=30)


@pytest.fixture
def server(tmp_path):
    s = Server(tmp_path / "data", "--size", "128", "--max-upload", "200000")
    yield s
    s.stop()


def test_refusals_and_traversal(server):
    status, body = server.json("POST", "/api/families", b"x" * 300000, {"Content-Type": "image/svg+xml"})
    assert status == 413
    status, body = server.json("POST", "/api/families", b"hello", {"Content-Type": "image/svg+xml"})
    assert status == 400 and "not valid XML" in body["error"]
    status, body = server.json("POST", "/api/families", b"<html/>", {"Content-Type": "image/svg+xml"})
    assert status == 400 and "svg" in body["error"].lower()
    status, body = server.json("POST", "/api/families", b"<svg/>", {"Content-Type": "text/plain"})
    assert status == 400
    assert server.json("GET", "/api/families/0123456789abcdef")[0] == 404
    assert server.json("GET", "/api/families/not-an-id")[0] == 404
    status, f = server.upload(EXAMPLE)
    assert status == 202
    fid = f["id"]
    assert server.wait(fid)["status"] == "done"
    assert server.request("GET", "/api/families/%s/files/manifest.json" % fid)[0] == 200
    # Files outside the revision: none reachable, however spelled.
    (server.data / "families" / fid / "r0001" / "escape.json").symlink_to(server.data / "serve.jsonl")
    for path in ["../serve.jsonl", "..%2fserve.jsonl", "%2e%2e/%2e%2e/serve.jsonl", "views/../../input/dolphin.svg",
                 "%2fetc%2fpasswd", "/etc/passwd", "escape.json", "views/..", "..\\serve.jsonl", "%252e%252e/serve.jsonl",
                 "views/000_yaw000_pitch+00.svg%00.json", "nope.svg"]:
        status, data, _ = server.request("GET", "/api/families/%s/files/%s" % (fid, path))
        assert status == 404, (path, status, data[:80])
    status, data, headers = server.request("GET", "/api/families/%s/files/source/dolphin.svg" % fid)
    assert status == 200 and "sandbox" in headers["Content-Security-Policy"]  # the upload itself is never run
    # Bad edits: 400 with a reason; unknown family 404.
    for edit in [{"part": "p001", "depth": 0}, {"part": "nope", "fill": "#fff"}, {"part": "p001", "shape": "blob"}, "x"]:
        status, body = server.json("POST", "/api/families/%s/edits" % fid, edit)
        assert status == 400, edit
    assert server.json("POST", "/api/families/0123456789abcdef/edits", {"part": "p001", "depth": 2})[0] == 404
    # Cross-site requests and foreign Host headers are refused (CSRF, DNS rebinding).
    status, _ = server.json("POST", "/api/families/%s/edits" % fid, {"part": "p001", "depth": 2},
                            {"Origin": "http://evil.example", "Sec-Fetch-Site": "cross-site"})
    assert status == 403
    assert server.json("DELETE", "/api/families/" + fid, None, {"Origin": "http://evil.example"})[0] == 403
    assert server.json("GET", "/api/families", None, {"Host": "evil.example:8360"})[0] == 403
    status, page, headers = server.request("GET", "/")
    assert status == 200 and "script-src 'self'" in headers["Content-Security-Policy"]
    assert server.json("DELETE", "/api/families/" + fid)[0] == 200
    assert server.json("GET", "/api/families/" + fid)[0] == 404
    assert not (server.data / "families" / fid).exists()


def test_tokens(tmp_path):
    refused = subprocess.run([BIN, "serve", "--host", "0.0.0.0", "--port", "0", "--data", str(tmp_path / "d")],
                             capture_output=True, text=True, timeout=30)
    assert refused.returncode == 2 and "--token" in refused.stderr
    s = Server(tmp_path / "data", "--size", "128", env={"SVG360_TOKEN": "correct-horse-battery"})
    try:
        assert s.json("GET", "/api/families")[0] == 401
        assert s.json("GET", "/api/families", None, {"Authorization": "Bearer wrong"})[0] == 401
        assert s.json("GET", "/api/families", None, {"Authorization": "Bearer correct-horse-battery"})[0] == 200
        status, _, headers = s.request("GET", "/?token=correct-horse-battery")
        assert status == 303 and "HttpOnly" in headers["Set-Cookie"] and "SameSite=Strict" in headers["Set-Cookie"]
        cookie = headers["Set-Cookie"].split(";")[0]
        assert s.json("GET", "/api/families", None, {"Cookie": cookie})[0] == 200
        assert s.json("POST", "/api/families", b"<svg/>", {"Content-Type": "image/svg+xml"})[0] == 401
    finally:
        s.stop()
    # As the container runs it (deploy/Dockerfile): every address, the token from the environment.
    exposed = Server(tmp_path / "exposed", "--host", "0.0.0.0", env={"SVG360_TOKEN": "correct-horse-battery"})
    try:
        assert exposed.json("GET", "/api/health")[0] == 401
        assert exposed.json("GET", "/api/health", None, {"Authorization": "Bearer correct-horse-battery",
                                                         "Host": "svg360.example:8360"})[0] == 200
    finally:
        exposed.stop()


def tree_rss(pid):
    """Resident memory of a process and its descendants, bytes."""
    total, todo = 0, [pid]
    children = {}
    for stat in pathlib.Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
        except (OSError, IndexError, ValueError):
            pass
    while todo:
        p = todo.pop()
        try:
            for line in pathlib.Path("/proc/%d/status" % p).read_text().splitlines():
                if line.startswith("VmRSS:"):
                    total += int(line.split()[1]) * 1024
        except OSError:
            pass
        todo += children.get(p, [])
    return total


def test_fifty_uploads_at_once_with_two_jobs(tmp_path):
    s = Server(tmp_path / "data", "--size", "256", "--jobs", "2")
    done = threading.Event()
    try:
        svgs = dev_svgs()
        files = [svgs[i % len(svgs)] for i in range(50)]
        ids, peak, most_queued = [], [0], [0]

        def sample():
            while not done.is_set():
                peak[0] = max(peak[0], tree_rss(s.proc.pid))
                time.sleep(0.05)

        sampler = threading.Thread(target=sample, daemon=True)  # never keeps pytest alive after a failure
        sampler.start()
        start = time.time()
        results = [None] * len(files)

        def send(i):
            results[i] = s.upload(files[i])

        threads = [threading.Thread(target=send, args=(i,)) for i in range(len(files))]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert all(r[0] == 202 for r in results), [r for r in results if r[0] != 202][:3]
        ids = [r[1]["id"] for r in results]
        running_seen = 0
        while True:
            _, listing = s.json("GET", "/api/families")
            states = [f["status"] for f in listing["families"]]
            most_queued[0] = max(most_queued[0], states.count("queued"))
            running_seen = max(running_seen, states.count("running"))
            if all(x in ("done", "failed") for x in states):
                break
            assert time.time() - start < 600
            time.sleep(0.05)
        seconds = time.time() - start
        done.set()
        sampler.join()
        _, listing = s.json("GET", "/api/families")
        assert len(listing["families"]) == 50
        failed = [f for f in listing["families"] if f["status"] != "done"]
        assert not failed, failed[:3]
        assert running_seen <= 2, running_seen
        assert most_queued[0] >= 20, most_queued  # the queue held them (48 on an idle 2-core machine)
        assert peak[0] <= 1 << 30, peak[0]
        FIGURES["fifty_uploads"] = {"seconds": round(seconds, 1), "peak_rss_mib": round(peak[0] / 2**20, 1),
                                    "most_queued": most_queued[0], "most_running": running_seen}
    finally:
        done.set()
        s.stop()


def test_kill_minus_nine_and_restart(tmp_path):
    data = tmp_path / "data"
    s = Server(data, "--size", "256", "--jobs", "1")
    svgs = dev_svgs()
    ids = [s.upload(svgs[i % len(svgs)])[1]["id"] for i in range(6)]
    first = s.wait(ids[0])
    assert first["status"] == "done"
    # Kill while the next ones run or wait.
    while s.json("GET", "/api/families/" + ids[1])[1]["status"] != "running":
        time.sleep(0.01)
    s.proc.kill()
    s.proc.wait()
    time.sleep(0.3)  # the children die with it (PR_SET_PDEATHSIG)
    again = Server(data, "--size", "256", "--jobs", "1")
    try:
        _, listing = again.json("GET", "/api/families")
        by_id = {f["id"]: f for f in listing["families"]}
        assert set(by_id) == set(ids)
        finished = [i for i in ids if by_id[i]["status"] == "done"]
        assert ids[0] in finished
        for i in ids:
            f = by_id[i]
            if f["status"] == "done":
                assert f["revision"] >= 1
                assert again.request("GET", "/api/families/%s/files/manifest.json" % i)[0] == 200
            else:
                assert f["status"] == "failed" and "server stopped" in f["message"], f
        # Nothing half-written: every folder is the input or a finished revision with its manifest.
        for folder in (data / "families").iterdir():
            for entry in folder.iterdir():
                assert entry.name == "input" or (entry / "manifest.json").is_file(), entry
        leftovers = [p for p in (data / "families").rglob(".*tmp*")]
        assert not leftovers, leftovers
        # The failed ones can be uploaded again; the server works on.
        status, f = again.upload(svgs[1])
        assert status == 202 and again.wait(f["id"])["status"] == "done"
        FIGURES["kill_restart"] = {"finished_before_kill": len(finished), "marked_failed": len(ids) - len(finished)}
    finally:
        again.stop()


def test_a_thousand_gets(server):
    _, f = server.upload(EXAMPLE)
    server.wait(f["id"])
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=30)
    latencies = []
    paths = ["/api/families/%s/files/manifest.json" % f["id"], "/api/families/%s" % f["id"],
             "/api/families/%s/files/views/006_yaw090_pitch+00.svg" % f["id"], "/api/families"]
    for i in range(1000):
        t = time.perf_counter()
        conn.request("GET", paths[i % len(paths)])
        r = conn.getresponse()
        r.read()
        latencies.append(time.perf_counter() - t)
        assert r.status == 200
    conn.close()
    latencies.sort()
    FIGURES["thousand_gets_ms"] = {"p50": round(latencies[500] * 1000, 2), "p99": round(latencies[990] * 1000, 2),
                                   "max": round(latencies[-1] * 1000, 2)}


def test_events_carry_each_runs_progress(server):
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=60)
    conn.request("GET", "/api/events")
    stream = conn.getresponse()
    assert stream.status == 200 and stream.getheader("Content-Type").startswith("text/event-stream")
    _, f = server.upload(EXAMPLE)
    seen, progress = [], []
    end = time.time() + 60
    while time.time() < end:
        line = stream.fp.readline().decode()
        if line.startswith("data: "):
            event = json.loads(line[6:])
            if event.get("id") != f["id"]:
                continue
            seen.append(event["status"])
            if "progress" in event:
                progress.append(event["progress"])
            if event["status"] == "done":
                break
    conn.close()
    assert seen[0] == "queued" and "running" in seen and seen[-1] == "done", seen
    assert progress and all(":" in p for p in progress), progress  # the child's -v lines (every 0.25 s at most)
    assert not any(str(server.data) in p for p in progress)  # no server paths in events


def test_edits_and_undo_keep_serving(server):
    _, f = server.upload(EXAMPLE)
    fid = f["id"]
    server.wait(fid)
    status, r = server.json("POST", "/api/families/%s/edits" % fid, {"part": "p001", "depth": 2})
    assert status == 202 and r["revision"] == 2
    # Meanwhile the last good revision is served.
    assert server.request("GET", "/api/families/%s/files/manifest.json" % fid)[0] == 200
    f = server.wait(fid, revision=2)
    assert f["revision"] == 2 and f["manifest"]["parts"][0]["depth"] == 2
    server.json("POST", "/api/families/%s/edits" % fid, {"part": "p003", "fill": "#ff0000"})
    f = server.wait(fid, revision=3)
    p3 = [p for p in f["manifest"]["parts"] if p["id"] == "p003"][0]
    assert p3["color"] == "#ff0000" and f["manifest"]["parts"][0]["depth"] == 2
    server.json("POST", "/api/families/%s/edits" % fid, {"part": "p001", "name": "body"})
    f = server.wait(fid, revision=4)
    assert f["manifest"]["parts"][0]["name"] == "body"
    # A re-lift keeps the colour and the name.
    server.json("POST", "/api/families/%s/edits" % fid, {"part": "p001", "depth": 0.5})
    f = server.wait(fid, revision=5)
    parts = {p["id"]: p for p in f["manifest"]["parts"]}
    assert parts["p001"]["depth"] == 0.5 and parts["p001"]["name"] == "body" and parts["p003"]["color"] == "#ff0000"
    status, f = server.json("POST", "/api/families/%s/undo" % fid)
    assert status == 200 and f["revision"] == 4
    status, data, headers = server.request("GET", "/api/families/%s/download/model.glb" % fid)
    assert status == 200 and data[:4] == b"glTF"
    status, data, headers = server.request("GET", "/api/families/%s/download/sprites.png" % fid)
    assert status == 200 and data[:8] == b"\x89PNG\r\n\x1a\n"


def teardown_module():
    if FIGURES:
        print("\nserve figures: " + json.dumps(FIGURES))
        if REPORT:
            pathlib.Path(REPORT).write_text(json.dumps(FIGURES, indent=2) + "\n")
