"""Issue 26, row 1, in a real browser: a page that runs
`new WebSocket('ws://127.0.0.1:PORT/')` against palletdockd's metrics port
(headless Chromium, Debian's chromium) gets its connection refused, and the
server lives on and still answers /metrics. Before the fix this request
killed the whole process (SIGSEGV in civetweb).
usage: websocket_browser_test.py PALLETDOCKD
"""
import os
import re
import subprocess
import sys
import tempfile
import time
import urllib.request

PALLETDOCKD = sys.argv[1]
CHROMIUM = "/usr/bin/chromium"

PAGE = """<!doctype html><html><body>waiting<script>
const results = [];
for (const path of ['/', '/metrics', '/fleet.json']) {
  const ws = new WebSocket('ws://127.0.0.1:%d' + path);
  ws.onopen = () => { results.push(path + ' open'); };
  ws.onclose = (e) => {
    results.push(path + ' closed ' + e.code);
    document.body.textContent = results.join('; ');
  };
}
</script></body></html>"""


def main():
    log = tempfile.TemporaryFile()
    server = subprocess.Popen([PALLETDOCKD, "--listen", "127.0.0.1:0", "--metrics", "127.0.0.1:0"],
                              stdout=subprocess.PIPE, stderr=log, text=True)
    try:
        banner = server.stdout.readline()
        port = int(re.search(r"metrics on port (\d+)", banner).group(1))
        with tempfile.TemporaryDirectory() as tmp:
            page = os.path.join(tmp, "ws.html")
            with open(page, "w") as f:
                f.write(PAGE % port)
            # The DOM is dumped when the virtual time budget ends; on a loaded
            # machine the three refusals may not all have arrived by then, so
            # the browser runs again (at most 5 times) until each was seen.
            dom = ""
            for attempt in range(5):
                chromium = subprocess.run(
                    [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                     "--no-first-run", "--disable-background-networking",
                     "--disable-component-update", "--disable-sync",
                     "--user-data-dir=" + os.path.join(tmp, "profile%d" % attempt),
                     "--virtual-time-budget=5000", "--dump-dom", "file://" + page],
                    capture_output=True, text=True, timeout=120)
                dom += chromium.stdout
                if all(p + " closed" in dom for p in ("/", "/metrics", "/fleet.json")):
                    break
        print("browser:", re.sub(r"<[^>]+>", "", dom).strip()[:300])
        time.sleep(0.3)
        failures = []
        if server.poll() is not None:
            failures.append("palletdockd died (exit %s)" % server.returncode)
        for path in ("/", "/metrics", "/fleet.json"):
            if path + " closed" not in dom:
                failures.append("the browser saw no refusal for " + path)
            if path + " open" in dom:
                failures.append("a WebSocket opened on " + path)
        if server.poll() is None:
            with urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=10) as r:
                if b"palletdock_build_info" not in r.read():
                    failures.append("/metrics does not answer after the WebSockets")
    finally:
        if server.poll() is None:
            server.terminate()
            server.wait(timeout=30)
    if failures:
        log.seek(0)
        print("FAIL:", "; ".join(failures), "\nserver log:", log.read().decode()[-2000:])
        return 1
    print("PASS: WebSocket refused, palletdockd alive, /metrics answers")
    return 0


if __name__ == "__main__":
    sys.exit(main())
