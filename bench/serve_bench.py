#!/usr/bin/env python3
"""`make bench-serve`: how long a designer waits in `svg360 serve` (issue 38's targets).

For every SVG given (default: ../shared/data/dev), one after another as a designer works: drop it
(POST /api/families), wait for the family, load its manifest and every view as the page does
(first views); then move the thickness of its first body to x2 (POST .../edits) and wait for the
new revision's views (new views after a control change). A server with the given flags runs
throughout (default size 512, 2 jobs). Prints medians and writes bench/serve.json.

Usage: bench/serve_bench.py [--bin build/svg360] [--out bench/serve.json] [SVG|DIR ...]
"""
import argparse
import http.client
import json
import pathlib
import platform
import statistics
import subprocess
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/svg360")
    ap.add_argument("--out", default="bench/serve.json")
    ap.add_argument("--jobs", default="2")
    ap.add_argument("inputs", nargs="*", default=["../shared/data/dev"])
    args = ap.parse_args()
    svgs = []
    for i in args.inputs:
        p = pathlib.Path(i)
        svgs += sorted(p.glob("*.svg")) if p.is_dir() else [p]
    with tempfile.TemporaryDirectory() as data:
        proc = subprocess.Popen([args.bin, "serve", "--port", "0", "--data", data, "--jobs", args.jobs],
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        port = int(proc.stdout.readline().split("http://")[1].split("/")[0].rsplit(":", 1)[1])
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)

        def call(method, path, body=None, headers=None):
            conn.request(method, path, body=body, headers=headers or {})
            r = conn.getresponse()
            data = r.read()
            return r.status, data

        def wait(fid, revision):
            while True:
                _, data = call("GET", "/api/families/" + fid)
                f = json.loads(data)
                if f["pending"] == 0 and f["status"] in ("done", "failed") and (f["revision"] >= revision or f["status"] == "failed"):
                    return f
                time.sleep(0.005)

        def load_views(f):
            for v in f["manifest"]["views"]:
                status, _ = call("GET", "/api/families/%s/files/%s?revision=%d" % (f["id"], v["file"], f["revision"]))
                assert status == 200

        rows = []
        try:
            for svg in svgs:
                t0 = time.perf_counter()
                status, data = call("POST", "/api/families?name=" + svg.name, svg.read_bytes(), {"Content-Type": "image/svg+xml"})
                assert status == 202, data
                fid = json.loads(data)["id"]
                f = wait(fid, 1)
                if f["status"] != "done":
                    rows.append({"svg": svg.name, "failed": f["message"]})
                    continue
                load_views(f)
                first = time.perf_counter() - t0
                body = next((p["id"] for p in f["manifest"]["parts"] if p["role"] == "body"), None)
                t1 = time.perf_counter()
                status, data = call("POST", "/api/families/%s/edits" % fid, json.dumps({"part": body, "depth": 2}),
                                    {"Content-Type": "application/json"})
                assert status == 202, data
                g = wait(fid, 2)
                load_views(g)
                edit = time.perf_counter() - t1
                rows.append({"svg": svg.name, "first_views_s": round(first, 3), "edit_views_s": round(edit, 3), "edit_ok": g["status"] == "done"})
                print("%-45s first views %.2f s, after the edit %.2f s" % (svg.name, first, edit), file=sys.stderr)
        finally:
            proc.terminate()
            proc.wait()
    ok = [r for r in rows if "first_views_s" in r]
    summary = {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": "%s, %s cores" % (platform.processor() or platform.machine(), __import__("os").cpu_count()),
        "svgs": len(rows), "failed": len(rows) - len(ok),
        "first_views_median_s": round(statistics.median(r["first_views_s"] for r in ok), 3),
        "first_views_max_s": max(r["first_views_s"] for r in ok),
        "edit_views_median_s": round(statistics.median(r["edit_views_s"] for r in ok), 3),
        "edit_views_max_s": max(r["edit_views_s"] for r in ok),
        "rows": rows,
    }
    pathlib.Path(args.out).write_text(json.dumps(summary, indent=1) + "\n")
    print("first views: median %.2f s (max %.2f); new views after a thickness change: median %.2f s (max %.2f); %d SVGs, %d failed"
          % (summary["first_views_median_s"], summary["first_views_max_s"], summary["edit_views_median_s"],
             summary["edit_views_max_s"], len(rows), summary["failed"]))


if __name__ == "__main__":
    main()
