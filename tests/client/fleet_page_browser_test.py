"""The fleet page in a real browser: headless Chromium (Debian's chromium and
chromium-driver, driven over the W3C WebDriver protocol with the standard
library only) against a real palletdockd while `palletctl dock --simulate
--realtime` docks a truck.

usage: fleet_page_browser_test.py PALLETDOCKD PALLETCTL ARTEFACT_DIR

Checks what the page shows (the truck id, its state, the drawings) and that
it updates by itself when the state changes (no reload: a marker set in the
page survives), that /fleet.json reports what is independently known (the
simulated truck's true pallet pose, the palletctl's own count of
localizations, the session's states in order), that /metrics still answers
beside it, and that --fleet-page=false and the config key turn the page off.
Screenshots go to ARTEFACT_DIR (fleet-page-following.png, -docked.png,
-phone.png).
"""

import base64
import json
import math
import os
import re
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.error
import urllib.request

PALLETDOCKD, PALLETCTL, ARTEFACTS = (sys.argv[1:4] + [None] * 3)[:3]
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
TRUCK = "fleet-browser-1"
# `palletctl dock --simulate` defaults: the true pallet in the truck's start
# frame, which is the odometry frame the session plans in.
TRUE_PALLET = (3.0, 0.4, 0.15)


def in_entry_frame(x, y):
    """A point of the truck's start frame in the true pallet's entry frame
    (x into the pallet, y to the left as the truck approaches)."""
    px, py, theta = TRUE_PALLET
    dx, dy = x - px, y - py
    return (math.cos(theta) * dx + math.sin(theta) * dy,
            -math.sin(theta) * dx + math.cos(theta) * dy)


# A 0.2 m square box (x, y, theta, size_x, size_y) turned as the pallet is,
# 0.8 m before the entry face and 0.45 m to its right: inside the truck-wide
# approach corridor (docs/method.md), outside the truck's view of the face.
BLOCKING_BOX = (2.276, -0.165, 0.15, 0.2, 0.2)
_centre = in_entry_frame(*BLOCKING_BOX[:2])
# Its extent in the entry frame: nearest and farthest distance before the
# face, rightmost and leftmost lateral offset.
BLOCKING_BOX_IN_ENTRY_FRAME = (-_centre[0] - 0.1, -_centre[0] + 0.1, _centre[1] - 0.1,
                               _centre[1] + 0.1)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http_get(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, r.headers.get("Content-Type", ""), r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers.get("Content-Type", ""), e.read()


def wait_for(what, condition, seconds):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError("timed out after %s s waiting for %s" % (seconds, what))


class Server:
    """palletdockd on free loopback ports; `flags` added."""

    def __init__(self, *flags):
        self.log = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            [PALLETDOCKD, "--listen", "127.0.0.1:0", "--metrics", "127.0.0.1:0", *flags],
            stdout=subprocess.PIPE, stderr=self.log, text=True)
        banner = self.process.stdout.readline()
        match = re.search(r"listening on (\S+?),? .*metrics on port (\d+)", banner)
        if not match:
            self.stop()
            self.log.seek(0)
            raise RuntimeError("palletdockd did not start: %r %s" % (banner, self.log.read()))
        self.address = match.group(1)
        self.http = "http://127.0.0.1:%s" % match.group(2)

    def stop(self):
        self.process.terminate()
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()
        self.log.close()


class WebDriver:
    """A headless Chromium session through chromedriver's WebDriver endpoint."""

    def __init__(self, width, height, phone=False):
        self.port = free_port()
        self.driver = subprocess.Popen([CHROMEDRIVER, "--port=%d" % self.port],
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.base = "http://127.0.0.1:%d" % self.port
        wait_for("chromedriver", self._ready, 30)
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": CHROMIUM, "args": [
                "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--hide-scrollbars", "--window-size=%d,%d" % (width, height)]}}}}
        if phone:  # a phone's viewport and pixel ratio (a desktop window has a minimum width)
            caps["capabilities"]["alwaysMatch"]["goog:chromeOptions"]["mobileEmulation"] = {
                "deviceMetrics": {"width": width, "height": height, "pixelRatio": 2.0}}
        self.session = self._call("POST", "/session", caps)["sessionId"]

    def _ready(self):
        try:
            return json.loads(http_get(self.base + "/status")[2])["value"]["ready"]
        except (OSError, ValueError, KeyError):
            return False

    def _call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(self.base + path, data=data, method=method,
                                         headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(request, timeout=60) as r:
            return json.loads(r.read())["value"]

    def open(self, url):
        self._call("POST", "/session/%s/url" % self.session, {"url": url})

    def js(self, script, *args):
        return self._call("POST", "/session/%s/execute/sync" % self.session,
                          {"script": script, "args": list(args)})

    def screenshot(self, file):
        png = base64.b64decode(self._call("GET", "/session/%s/screenshot" % self.session))
        with open(file, "wb") as f:
            f.write(png)
        return png

    def quit(self):
        try:
            self._call("DELETE", "/session/%s" % self.session)
        finally:
            self.driver.terminate()
            self.driver.wait(timeout=30)


# What the page shows of one truck, read from its DOM.
CARD = """
const card = document.querySelector(`article.truck[data-truck="${arguments[0]}"]`);
if (!card) return null;
const loc = card.querySelector('svg.localization'), map = card.querySelector('svg.map');
return {
  id: card.querySelector('h2 .id').textContent,
  state: card.dataset.state,
  badge: card.querySelector('.state').textContent,
  scan_points: loc ? loc.querySelectorAll('circle.point').length : 0,
  outline_blocks: loc ? loc.querySelectorAll('polygon').length : 0,
  path: map ? map.querySelectorAll('polyline.path').length : 0,
  trajectory: map ? map.querySelectorAll('polyline.trajectory').length : 0,
  updates: Number(document.body.dataset.updates),
  marker: window.__fleetTestMarker || null,
  events: [...document.querySelectorAll('#events li')].map((li) => li.textContent),
  overflow: document.documentElement.scrollWidth - window.innerWidth,
};
"""


# The plain-words parts of every card, and the summary tiles.
MIXED = """
const cards = [...document.querySelectorAll('article.truck')];
const fact = (card, name) => {
  for (const div of card.querySelectorAll('.facts div'))
    if (div.querySelector('dt').textContent === name) return div.querySelector('dd').textContent;
  return null;
};
const by = (f) => Object.fromEntries(cards.map((c) => [c.dataset.truck, f(c)]));
return {
  outcomes: by((c) => [c.dataset.outcome, c.querySelector('.outcome').textContent]),
  speed: by((c) => fact(c, 'speed')),
  why: by((c) => (c.querySelector('details.why') || {textContent: ''}).textContent),
  verdict_slots: document.querySelectorAll('article.truck p.verdict').length,
  verdicts: by((c) => [c.querySelector('p.verdict').dataset.verdict,
                       c.querySelector('p.verdict').textContent]),
  count_docking: document.getElementById('count-docking').textContent,
  count_docked: document.getElementById('count-docked').textContent,
  count_aborted: document.getElementById('count-aborted').textContent,
  rates: document.getElementById('rates').textContent,
};
"""


def angle_difference(a, b):
    return math.atan2(math.sin(a - b), math.cos(a - b))


class FleetPageBrowserTest(unittest.TestCase):
    def test_page_follows_a_docking_and_json_matches_the_session(self):
        server = Server()
        browser = WebDriver(1000, 1000)
        truck = None
        try:
            browser.open(server.http + "/")
            wait_for("the first update", lambda: browser.js(
                "return Number(document.body.dataset.updates) > 0"), 20)
            self.assertEqual(browser.js("return document.getElementById('no-trucks') !== null"),
                             True, "an idle server shows no truck")
            browser.js("window.__fleetTestMarker = 'not reloaded';")

            truck = subprocess.Popen(
                [PALLETCTL, "dock", "--server", server.address, "--simulate", "--realtime",
                 "--truck", TRUCK], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            moving = wait_for("the truck following its path on the page", lambda: (
                lambda c: c if c and c["state"] in ("following", "final_approach")
                and c["trajectory"] else None)(browser.js(CARD, TRUCK)), 60)
            self.assertEqual(moving["id"], TRUCK)
            self.assertIn(moving["badge"], ("following", "final approach"))
            self.assertGreater(moving["scan_points"], 20, moving)
            self.assertEqual(moving["outline_blocks"], 9 + 1, moving)  # euro blocks + the sensor
            self.assertEqual(moving["path"], 1, moving)
            if ARTEFACTS:
                browser.screenshot(os.path.join(ARTEFACTS, "fleet-page-following.png"))

            docked = wait_for("the page to show the truck docked", lambda: (
                lambda c: c if c and c["state"] == "docked" else None)(browser.js(CARD, TRUCK)), 90)
            self.assertEqual(docked["marker"], "not reloaded", "the page updated by itself")
            self.assertGreater(docked["updates"], moving["updates"])
            self.assertEqual(docked["badge"], "docked")
            self.assertTrue(any("docked" in e and "reached the goal" in e for e in docked["events"]),
                            docked["events"])
            if ARTEFACTS:
                png = browser.screenshot(os.path.join(ARTEFACTS, "fleet-page-docked.png"))
                self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")

            output, _ = truck.communicate(timeout=60)
            self.assertEqual(truck.returncode, 0, output)
            self.check_json(server, output)
            status, content_type, body = http_get(server.http + "/metrics")
            self.assertEqual(status, 200)
            self.assertIn(b"palletdock_dockings_total", body)
        finally:
            if truck and truck.poll() is None:
                truck.kill()
                truck.wait()
            browser.quit()
            server.stop()

    def check_json(self, server, palletctl_output):
        status, content_type, body = http_get(server.http + "/fleet.json")
        self.assertEqual(status, 200)
        self.assertTrue(content_type.startswith("application/json"), content_type)
        fleet = json.loads(body)
        self.assertLessEqual(abs(fleet["now"] - time.time()), 5.0)
        self.assertEqual(fleet["work"]["queued"], 0)
        self.assertGreaterEqual(fleet["work"]["workers"], 1)
        self.assertGreater(fleet["rates"]["requests_per_second"].get("Dock", 0.0), 0.0)
        [t] = [t for t in fleet["trucks"] if t["truck_id"] == TRUCK]
        self.assertEqual((t["state"], t["reason"], t["ended"], t["parked"]),
                         ("docked", "reached the goal", True, False))
        self.assertEqual(t["model"], "euro")
        # The pallet the session planned on, against the simulation's truth.
        x, y, theta = TRUE_PALLET
        self.assertLess(math.hypot(t["pallet"]["x"] - x, t["pallet"]["y"] - y), 0.02, t["pallet"])
        self.assertLess(abs(angle_difference(t["pallet"]["theta"], theta)), 0.01, t["pallet"])
        self.assertEqual(len(t["pallet_outline"]), 9)
        for block in t["pallet_outline"]:
            self.assertEqual(len(block), 4)
            for cx, cy in block:  # a euro pallet: 1.2 m deep, 0.8 m wide
                self.assertLess(math.hypot(cx - t["pallet"]["x"], cy - t["pallet"]["y"]), 1.3)
        # The session's localizations, as the truck counted them.
        counted = int(re.search(r"(\d+) localizations", palletctl_output).group(1))
        self.assertEqual(t["localizations"], counted, palletctl_output)
        self.assertEqual(t["localizations_accepted"], counted)
        loc = t["last_localization"]
        self.assertTrue(loc["accepted"])
        self.assertGreater(loc["match_ratio"], 0.8)
        self.assertEqual(loc["vision"], "off")
        self.assertLessEqual(len(loc["points"]), 720)
        self.assertGreater(loc["ellipse"]["major"], 0.0)
        self.assertLess(loc["ellipse"]["major"], 0.05)
        # The pallet seen from the truck's last pose, against the odometry-frame pallet.
        self.assertLessEqual(len(t["trajectory"]), 600)
        self.assertLessEqual(len(t["path"]), 400)
        end = t["path"][-1]
        self.assertLess(math.hypot(t["estimate"]["x"] - end[0], t["estimate"]["y"] - end[1]), 0.1)
        kinds = [(e["kind"], e["state"]) for e in reversed(fleet["events"])
                 if e["truck_id"] == TRUCK]
        self.assertEqual(kinds, [("started", "localizing"), ("state", "following"),
                                 ("state", "final_approach"), ("state", "docked")])

    def test_mixed_fleet_in_plain_words(self):
        """A docking truck, one aborted (a box stands in the corridor before its
        pallet's fork openings: the verdict is "blocked") and one docked: the
        page names each outcome and each verdict in plain words,
        counts them, shows the ended ones standing, and is photographed for
        the docs (docs/images/fleet-page.png is this test's screenshot)."""
        server = Server()
        browser = WebDriver(1200, 1250)
        live = None
        try:
            browser.open(server.http + "/")
            wait_for("the first update", lambda: browser.js(
                "return Number(document.body.dataset.updates) > 0"), 20)
            self.assertTrue(browser.js("return document.getElementById('legend').open"),
                            "the legend is open")
            ended = {
                # A 0.2 m box in the corridor the truck needs, 0.7-0.9 m before
                # the openings, clear of the truck's view of the pallet:
                # a pallet is there, but blocked.
                "blocked-1": ["--box", ",".join(map(str, BLOCKING_BOX))],
                "done-1": ["--pallet", "2.8,-0.3,-0.1"],
            }
            for truck, flags in ended.items():
                subprocess.run([PALLETCTL, "dock", "--server", server.address, "--simulate",
                                "--truck", truck, *flags], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL, timeout=120)
            live = subprocess.Popen(
                [PALLETCTL, "dock", "--server", server.address, "--simulate", "--realtime",
                 "--truck", "live-1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            wait_for("live-1 following on the page", lambda: (
                lambda c: c if c and c["state"] in ("following", "final_approach")
                and c["trajectory"] else None)(browser.js(CARD, "live-1")), 60)
            page = browser.js(MIXED)
            self.assertEqual(page["outcomes"]["blocked-1"],
                             ["pallet_not_found", "aborted: no pickable pallet where it was expected"],
                             page)
            # The verdict in words: blocked, not "no pallet", with what stands
            # where, against the box's placement.
            verdict, words = page["verdicts"]["blocked-1"]
            self.assertEqual(verdict, "blocked", page)
            near, far, right, left = BLOCKING_BOX_IN_ENTRY_FRAME
            match = re.fullmatch(r"pallet blocked: something (\d+\.\d\d) m wide stands "
                                 r"(\d+\.\d\d) m before its fork openings, (\d+\.\d\d) m "
                                 r"right of the middle", words)
            self.assertTrue(match, words)
            width, distance, offset = map(float, match.groups())
            self.assertTrue(0.1 <= width <= 0.3, words)
            self.assertTrue(near - 0.03 <= distance <= far + 0.03, words)
            self.assertTrue(-left <= offset <= -right, words)
            self.assertEqual(page["verdicts"]["done-1"][0], "pickable", page)
            self.assertEqual(page["verdicts"]["live-1"],
                             ["pickable", "pallet pickable: its fork openings are in view and free"],
                             page)
            self.assertEqual(page["outcomes"]["done-1"], ["docked", "docked: the forks are in"],
                             page)
            self.assertEqual(page["outcomes"]["live-1"][0], "docking", page)
            self.assertEqual(page["speed"]["blocked-1"], "0.00 m/s", page)
            self.assertEqual(page["speed"]["done-1"], "0.00 m/s", page)
            self.assertEqual((page["count_docking"], page["count_docked"], page["count_aborted"]),
                             ("1", "1", "1"), page)
            self.assertTrue(page["verdict_slots"] == 3, page)
            self.assertNotIn("Dock ", page["rates"], "rates in words, not RPC names")
            self.assertIn("dockings", page["rates"], page)
            # The server's sentence stays one click away, behind the words.
            self.assertIn("pallet not found after 3 localizations", page["why"]["blocked-1"])
            fleet = json.loads(http_get(server.http + "/fleet.json")[2])
            by_id = {t["truck_id"]: t for t in fleet["trucks"]}
            self.assertEqual(by_id["blocked-1"]["speed"], 0.0)
            blocked = by_id["blocked-1"]["last_localization"]
            self.assertEqual((blocked["verdict"], blocked["accepted"], blocked["entry_face"]),
                             ("blocked", False, "short"), blocked)
            self.assertTrue(near - 0.03 <= blocked["obstruction"]["distance"] <= far + 0.03,
                            blocked["obstruction"])
            self.assertTrue(right <= blocked["obstruction"]["lateral"] <= left,
                            blocked["obstruction"])
            self.assertEqual(by_id["done-1"]["last_localization"]["obstruction"], None)
            self.assertEqual(fleet["dockings"]["docked"], 1)
            self.assertEqual(fleet["dockings"]["aborted"], 1)
            if ARTEFACTS:
                browser.screenshot(os.path.join(ARTEFACTS, "fleet-page-mixed.png"))
        finally:
            if live and live.poll() is None:
                live.kill()
                live.wait()
            browser.quit()
            server.stop()

    def test_rate_window_stays_within_ten_seconds(self):
        """Rates are sampled when the page asks: after a quiet spell longer
        than the window they start anew instead of spanning the spell."""
        server = Server()
        try:
            window = lambda: json.loads(http_get(server.http + "/fleet.json")[2])[
                "rates"]["window_seconds"]
            self.assertEqual(window(), 0.0)
            time.sleep(11.5)
            self.assertLessEqual(window(), 10.0)
            time.sleep(1.5)
            self.assertGreater(window(), 0.0)
            self.assertLessEqual(window(), 10.0)
        finally:
            server.stop()

    def test_phone_width_needs_no_sideways_scrolling(self):
        server = Server()
        browser = WebDriver(390, 844, phone=True)
        truck = subprocess.Popen(
            [PALLETCTL, "dock", "--server", server.address, "--simulate", "--realtime",
             "--truck", "phone-1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            browser.open(server.http + "/")
            card = wait_for("a truck with a localization", lambda: (
                lambda c: c if c and c["scan_points"] else None)(browser.js(CARD, "phone-1")), 60)
            self.assertLessEqual(card["overflow"], 0, "the page is wider than the phone")
            width = browser.js("return document.querySelector('svg.map')"
                               ".getBoundingClientRect().width")
            self.assertGreater(width, 300, "drawings fill the phone's width (one column)")
            if ARTEFACTS:
                browser.screenshot(os.path.join(ARTEFACTS, "fleet-page-phone.png"))
        finally:
            truck.kill()
            truck.wait()
            browser.quit()
            server.stop()

    def test_fleet_page_off(self):
        config = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
        json.dump({"fleet_page": False}, config)
        config.close()
        try:
            for flags in (["--fleet-page=false"], ["--config", config.name]):
                server = Server(*flags)
                try:
                    for path in ("/", "/fleet.json", "/fleet.js"):
                        self.assertEqual(http_get(server.http + path)[0], 404, (flags, path))
                    self.assertEqual(http_get(server.http + "/metrics")[0], 200, flags)
                finally:
                    server.stop()
        finally:
            os.unlink(config.name)
        bad = subprocess.run([PALLETDOCKD, "--fleet-page", "off"], capture_output=True, text=True,
                             timeout=30)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("--fleet-page", bad.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
