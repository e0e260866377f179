"""What the fleet page costs a loaded server: palletdockd's CPU time while
`palletctl bench --rpc dock` docks N simulated trucks in real time, with the
fleet page open in headless Chromium (polling /fleet.json once a second)
against without. The two take turns in R rounds, so that a shared machine's
drift falls on both alike. Run by hand (not by ctest), from the build tree:

  python3 ../tests/benchmarks/fleet_page_cpu.py server/palletdockd client/palletctl \
      [--trucks 50] [--seconds 30] [--rounds 3]

Prints, per round and in total, the server's CPU seconds per wall second
(1.0 = one core busy) without and with the page, and the difference.
"""

import argparse
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "client"))
from fleet_page_browser_test import WebDriver  # noqa: E402  (chromedriver, headless chromium)

TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime


def bench(palletctl, address, trucks, seconds, server_pid):
    start_wall, start_cpu = time.monotonic(), cpu_seconds(server_pid)
    out = subprocess.run([palletctl, "bench", "--server", address, "--rpc", "dock",
                          "--concurrency", str(trucks), "--duration", str(seconds)],
                         capture_output=True, text=True, check=True).stdout
    wall, cpu = time.monotonic() - start_wall, cpu_seconds(server_pid) - start_cpu
    return cpu / wall, out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("palletdockd")
    parser.add_argument("palletctl")
    parser.add_argument("--trucks", type=int, default=50)
    parser.add_argument("--seconds", type=float, default=30)
    parser.add_argument("--rounds", type=int, default=3)
    a = parser.parse_args()
    server = subprocess.Popen([a.palletdockd, "--listen", "127.0.0.1:0", "--metrics",
                               "127.0.0.1:0"], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True)
    m = re.search(r"listening on (\S+?),? .*metrics on port (\d+)", server.stdout.readline())
    address, page = m.group(1), "http://127.0.0.1:%s/" % m.group(2)
    totals = {"without": [], "with": []}
    try:
        for r in range(1, a.rounds + 1):
            for mode in ("without", "with"):
                browser = None
                if mode == "with":
                    browser = WebDriver(1000, 1000)
                    browser.open(page)
                load, out = bench(a.palletctl, address, a.trucks, a.seconds, server.pid)
                updates = browser.js("return Number(document.body.dataset.updates)") if browser \
                    else 0
                if browser:
                    browser.quit()
                totals[mode].append(load)
                line = next((l for l in out.splitlines() if "command latency" in l), "")
                print("round %d, page %-7s: server %.4f CPU s per s; %s%s" % (
                    r, mode, load, line.strip(),
                    ", page updated %d times" % updates if browser else ""), flush=True)
    finally:
        server.terminate()
        server.wait(timeout=30)
    without = sum(totals["without"]) / len(totals["without"])
    with_page = sum(totals["with"]) / len(totals["with"])
    print("mean: without %.4f, with %.4f CPU s per s: the page adds %+.4f (%+.2f %% of one core, "
          "%+.2f %% of the server's load)" % (without, with_page, with_page - without,
                                              100 * (with_page - without),
                                              100 * (with_page - without) / without))


if __name__ == "__main__":
    main()
