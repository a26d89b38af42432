#!/usr/bin/env python3
"""Loads a flight.html in headless Chromium (software WebGL: SwiftShader) and checks it.

    browser_check.py FLIGHT_HTML RESULTS_DIR [--screenshot PNG] [--fps SECONDS] [--timeout S]

Talks to the browser over the DevTools protocol on a pipe (--remote-debugging-pipe: no port,
no websocket library). Checks: window.formationView has exactly its documented members; its
controllers and uavs are those of RESULTS_DIR/states.csv; after seek(t) at several sample
times and show(controller) for every controller, positions(controller) equals the states.csv
rows at t to 1e-6 m; no console error or uncaught exception; no request but file://, data:
and blob: URLs (the page opens offline); the 3-D canvas is not blank (more
than a few colours). Prints the load time (navigation start to the page's
"formation-view-ready" mark) and, with --fps, the frames per second while playing.
Exit status: 0 passed, 1 failed, 77 skipped (no Chromium).
"""
import argparse
import base64
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77


def load_average():
    try:
        return "%.1f" % os.getloadavg()[0]
    except OSError:
        return "?"


class Browser:
    def __init__(self, exe, timeout):
        self.timeout = timeout
        self.profile = tempfile.mkdtemp(prefix="formation-chromium-")
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def fds():  # the child's fd 3 reads the commands, its fd 4 writes the answers
            r, w = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(r, 3)
            os.dup2(w, 4)
        args = [exe, "--headless=new", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader", "--remote-debugging-pipe", "--user-data-dir=" + self.profile,
                "--no-first-run", "--no-default-browser-check", "--disable-extensions",
                "--disable-background-networking", "--disable-dev-shm-usage", "--window-size=1280,800",
                "--allow-file-access-from-files", "about:blank"]
        self.proc = subprocess.Popen(args, preexec_fn=fds, pass_fds=(3, 4),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf = b""
        self._id = 0
        self.events = []
        self.session = None

    def close(self):
        try:
            self.send("Browser.close", browser=True, wait=False)
        except OSError:
            pass
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._w)
        os.close(self._r)
        shutil.rmtree(self.profile, ignore_errors=True)

    def _read_message(self, deadline):
        import select
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from Chromium in %.0f s" % self.timeout)
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise OSError("Chromium closed its DevTools pipe (exit status %s)" % self.proc.poll())
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, browser=False, wait=True, **params):
        self._id += 1
        m = {"id": self._id, "method": method, "params": params}
        if self.session and not browser:
            m["sessionId"] = self.session
        os.write(self._w, json.dumps(m).encode() + b"\0")
        if not wait:
            return None
        deadline = time.monotonic() + self.timeout
        while True:
            r = self._read_message(deadline)
            if r.get("id") == self._id:
                if "error" in r:
                    raise RuntimeError("%s: %s" % (method, r["error"].get("message")))
                return r.get("result", {})
            self.events.append(r)

    def wait_event(self, name):
        deadline = time.monotonic() + self.timeout
        for i, e in enumerate(self.events):
            if e.get("method") == name:
                del self.events[i]
                return e
        while True:
            e = self._read_message(deadline)
            if e.get("method") == name:
                return e
            self.events.append(e)

    def attach(self):
        targets = self.send("Target.getTargets", browser=True)["targetInfos"]
        page = [t for t in targets if t["type"] == "page"][0]
        self.session = self.send("Target.attachToTarget", browser=True, targetId=page["targetId"],
                                 flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(domain + ".enable")

    def js(self, expr, await_promise=False):
        r = self.send("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=await_promise)
        if "exceptionDetails" in r:
            d = r["exceptionDetails"]
            raise RuntimeError("%s: %s" % (expr, d.get("exception", {}).get("description", d.get("text"))))
        return r["result"].get("value")

    def errors(self):
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                out.append("exception: " + d.get("exception", {}).get("description", d.get("text", "")))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append("console.error: " + " ".join(str(a.get("value", a.get("description"))) for a in p["args"]))
            elif m == "Log.entryAdded" and p["entry"].get("level") == "error":
                out.append("log: " + p["entry"].get("text", ""))
            elif m == "Network.requestWillBeSent":
                url = p.get("request", {}).get("url", "")
                if not url.startswith(("file://", "data:", "blob:", "about:")):
                    out.append("a network request (the page must open offline): " + url)
        return out


def tree_cpu_seconds(root):
    """CPU time (user + system, s) of the process `root` and its descendants (Linux /proc; 0
    elsewhere): what the page cost the browser, whatever else the machine was running."""
    stats = {}
    try:
        names = os.listdir("/proc")
    except OSError:
        return 0.0
    for name in names:
        if not name.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % name) as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        stats[int(name)] = (int(fields[1]), int(fields[11]) + int(fields[12]))  # ppid, utime + stime
    keep, total, grown = {root}, 0, True
    while grown:
        grown = False
        for pid, (ppid, _) in stats.items():
            if ppid in keep and pid not in keep:
                keep.add(pid)
                grown = True
    for pid in keep:
        total += stats.get(pid, (0, 0))[1]
    return total / os.sysconf("SC_CLK_TCK")


def states_at(results):
    """{controller: {t_text: {uav: (x, y, z)}}} from states.csv, and the controllers in order."""
    rows, order = {}, []
    with open(os.path.join(results, "states.csv"), newline="") as f:
        r = csv.DictReader(f)
        for row in r:
            c = row["controller"]
            if c not in rows:
                rows[c] = {}
                order.append(c)
            rows[c].setdefault(row["t"], {})[int(row["uav"])] = (float(row["x"]), float(row["y"]), float(row["z"]))
    return rows, order


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("html")
    ap.add_argument("results")
    ap.add_argument("--screenshot")
    ap.add_argument("--fps", type=float, default=0.0)
    ap.add_argument("--timeout", type=float, default=60.0)
    ap.add_argument("--times", type=int, default=5, help="how many sample times to check")
    ap.add_argument("--camera", default=None, help="camera preset for the screenshot")
    ap.add_argument("--at", type=float, default=None, help="time shown in the screenshot")
    ap.add_argument("--show", default=None, help="controller shown in the screenshot")
    a = ap.parse_args()
    exe = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
    if not exe:
        print("SKIP: no Chromium installed (Debian: apt-get install chromium); the viewer was not loaded")
        return SKIP
    expected, order = states_at(a.results)
    b = Browser(exe, a.timeout)
    failures = []
    try:
        b.attach()
        url = "file://" + os.path.abspath(a.html)
        cpu0 = tree_cpu_seconds(b.proc.pid)
        t0 = time.monotonic()
        b.send("Page.navigate", url=url)
        b.wait_event("Page.loadEventFired")
        while not b.js("typeof window.formationView === 'object'"):
            if time.monotonic() - t0 > a.timeout:
                raise TimeoutError("window.formationView never appeared")
            time.sleep(0.05)
        ready = b.js("performance.getEntriesByName('formation-view-ready')[0].startTime")
        cpu = tree_cpu_seconds(b.proc.pid) - cpu0
        marks = b.js("performance.getEntriesByType('mark').map(function (m) { return m.name + ' ' + m.startTime.toFixed(0); }).join(', ')")
        print("marks: " + marks)
        print("load: %.0f ms from navigation start to formation-view-ready (%.2f s wall, %.2f s CPU of the "
              "browser's processes, %.2f MB; load average %s)" % (ready, time.monotonic() - t0, cpu,
                                                                  os.path.getsize(a.html) / 1e6, load_average()))
        keys = b.js("Object.keys(window.formationView).sort()")
        want = sorted(["controllers", "uavs", "duration", "time", "seek", "show", "positions"])
        if keys != want:
            failures.append("formationView has %s, not exactly %s" % (keys, want))
        ctrls = b.js("window.formationView.controllers")
        if ctrls != order:
            failures.append("controllers %s, states.csv has %s" % (ctrls, order))
        nu = b.js("window.formationView.uavs")
        n_csv = max(len(v) for v in expected[order[0]].values())
        if nu != n_csv:
            failures.append("uavs %s, states.csv has %d" % (nu, n_csv))
        checked = 0
        for c in order:
            b.js("window.formationView.show(%s)" % json.dumps(c))
            times = list(expected[c].keys())
            picks = sorted(set([times[0], times[-1]] + [times[(i * len(times)) // max(a.times, 1)]
                                                          for i in range(1, a.times)]), key=float)
            for t in picks:
                b.js("window.formationView.seek(%s)" % t)
                shown = b.js("window.formationView.time")
                if abs(shown - float(t)) > 1e-9:
                    failures.append("%s: seek(%s) shows t = %r" % (c, t, shown))
                got = b.js("window.formationView.positions(%s)" % json.dumps(c))
                got_default = b.js("window.formationView.positions()")
                if got_default != got:
                    failures.append("%s t=%s: positions() is not positions(shown controller)" % (c, t))
                for u, p in expected[c][t].items():
                    err = max(abs(g - e) for g, e in zip(got[u - 1], p))
                    checked += 1
                    if not err <= 1e-6:
                        failures.append("%s t=%s uav %d: drawn %s, states.csv %s (%.3g m)" % (c, t, u, got[u - 1], p, err))
        print("positions: %d UAV samples checked at %d controllers" % (checked, len(order)))
        if len(order) > 1:
            b.js("window.formationView.show('*all*')")
        if a.show:
            b.js("window.formationView.show(%s)" % json.dumps(a.show))
        if a.camera:
            b.js("document.getElementById('camera').value = %s; document.getElementById('camera').dispatchEvent(new Event('change'))" % json.dumps(a.camera))
        b.js("window.formationView.seek(%s)" % (a.at if a.at is not None else "window.formationView.duration / 2"))
        colours = b.js("""(function () {
            var src = document.querySelector('#view canvas');
            if (!src) return 0;
            var c = document.createElement('canvas'); c.width = 160; c.height = 100;
            var g = c.getContext('2d'); g.drawImage(src, 0, 0, 160, 100);
            var d = g.getImageData(0, 0, 160, 100).data, seen = {};
            for (var i = 0; i < d.length; i += 4) seen[(d[i] >> 3) + ',' + (d[i+1] >> 3) + ',' + (d[i+2] >> 3)] = 1;
            return Object.keys(seen).length; })()""")
        print("3-D canvas: %d distinct colours" % colours)
        if colours < 8:
            failures.append("the 3-D canvas is blank (%d colours)" % colours)
        shot = b.send("Page.captureScreenshot", format="png")["data"]
        if a.screenshot:
            with open(a.screenshot, "wb") as f:
                f.write(base64.b64decode(shot))
        if a.fps > 0:  # one controller shown (the first, or --show), the follow camera
            b.js("window.formationView.show(%s)" % json.dumps(a.show or order[0]))
            cpu0, w0 = tree_cpu_seconds(b.proc.pid), time.monotonic()
            fps = b.js("""new Promise(function (done) {
                var view = window.formationView; view.seek(0);
                document.getElementById('play').click();
                var n = 0, t0 = performance.now();
                function f(now) { n++; if (now - t0 < %f) requestAnimationFrame(f);
                    else { document.getElementById('play').click(); done(n * 1000 / (now - t0)); } }
                requestAnimationFrame(f); })""" % (a.fps * 1000), await_promise=True)
            cpu = tree_cpu_seconds(b.proc.pid) - cpu0
            print("playing %s: %.1f frames per second over %.0f s (%.2f s CPU of the browser's processes in %.2f s; "
                  "load average %s)" % (a.show or order[0], fps, a.fps, cpu, time.monotonic() - w0, load_average()))
        time.sleep(0.2)
        b.js("1")  # collect the events sent meanwhile
        errs = b.errors()
        failures += errs
    except (TimeoutError, OSError, RuntimeError) as e:
        failures.append(str(e))
    finally:
        b.close()
    for f in failures:
        print("FAIL: " + f)
    if not failures:
        print("viewer OK: %s" % a.html)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
