"""The Python client against a real palletdockd on a free loopback port.

usage: python_client_test.py PALLETDOCKD SOURCE_DIR   (PYTHONPATH holds the built package)

Checks answers against what is known independently of the server: the
simulated scene's truth file, the docking goal computed from that truth
(conventions: `standoff` metres before the front face along the pallet's x
axis) and the path's end integrated here from its segments.
"""

import json
import math
import os
import re
import socket
import subprocess
import sys
import tempfile
import unittest

import palletdock

PALLETDOCKD = sys.argv[1] if len(sys.argv) > 1 else None
SOURCE_DIR = sys.argv[2] if len(sys.argv) > 2 else None
SCENE = os.path.join(SOURCE_DIR or ".", "deploy", "examples", "scene-clean.json")
TRUTH = os.path.join(SOURCE_DIR or ".", "deploy", "examples", "scene-clean.truth.json")
ROS_SCENE = os.path.join(SOURCE_DIR or ".", "tests", "client", "data",
                         "rosbridge-scene-clean.json")


def angle_difference(a, b):
    return math.atan2(math.sin(a - b), math.cos(a - b))


class PythonClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.log = tempfile.TemporaryFile()
        # Port 0: the kernel picks a free port; palletdockd prints the one it got.
        cls.server = subprocess.Popen(
            [PALLETDOCKD, "--listen", "127.0.0.1:0", "--metrics", "127.0.0.1:0"],
            stdout=subprocess.PIPE, stderr=cls.log, text=True)
        line = cls.server.stdout.readline()
        marker = "listening on "
        if marker not in line:
            cls.server.kill()
            cls.log.seek(0)
            raise RuntimeError("palletdockd did not start: %r %s" % (line, cls.log.read()))
        cls.address = line.split(marker, 1)[1].split(",", 1)[0].strip()
        cls.client = palletdock.Client(cls.address, timeout=60.0)
        with open(TRUTH) as f:
            cls.truth = json.load(f)["pallets"][0]

    @classmethod
    def tearDownClass(cls):
        cls.client.close()
        cls.server.terminate()
        try:
            cls.server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            cls.server.kill()
            cls.server.wait()
        cls.server.stdout.close()
        cls.log.close()

    def assert_truth(self, pose, position_m=0.03, heading_deg=2.0):
        self.assertLess(math.hypot(pose.x - self.truth["x"], pose.y - self.truth["y"]),
                        position_m, pose)
        self.assertLess(abs(math.degrees(angle_difference(pose.theta, self.truth["theta"]))),
                        heading_deg, pose)

    def test_health_is_serving(self):
        self.assertEqual(self.client.health(), "SERVING")
        self.assertEqual(self.client.health("palletdock.v1.Palletdock"), "SERVING")

    def test_localize_file_finds_the_true_pallet(self):
        found = self.client.localize_file(SCENE, seed=1)
        self.assertTrue(found.accepted, found.reason)
        self.assert_truth(found.pose)
        self.assertEqual(len(found.covariance), 9)
        self.assertGreater(found.match_ratio, 0.5)
        self.assertEqual(found.diagnostics.scans, 10)

    def test_ros_shaped_scans_find_the_true_pallet(self):
        with open(ROS_SCENE) as f:
            request = json.load(f)
        # As a ROS node would build it from its LaserScan callbacks, with
        # rosbridge's envelope still on.
        ros = palletdock.request_from_ros_scans(
            [{"op": "publish", "topic": "/scan", "msg": s} for s in request["scans"]],
            prior=(request["prior"]["x"], request["prior"]["y"], request["prior"]["theta"]),
            search=request["search"])
        found = self.client.localize_request(ros, seed=1)
        self.assertTrue(found.accepted, found.reason)
        self.assert_truth(found.pose)

    def test_a_bare_laser_scan_file_is_a_one_scan_request(self):
        # One scan as rosbridge prints it, bare and in its envelope, saved as
        # the request file (palletctl reads the same files: palletctl_ros_scan_test).
        with open(ROS_SCENE) as f:
            scan = json.load(f)["scans"][0]
        with tempfile.TemporaryDirectory() as directory:
            for name, message in [("bare.json", scan),
                                  ("envelope.json", {"op": "publish", "topic": "/scan",
                                                     "msg": scan})]:
                path = os.path.join(directory, name)
                with open(path, "w") as f:
                    json.dump(message, f)
                found = self.client.localize_file(path, seed=1)
                self.assertTrue(found.accepted, (name, found.reason))
                self.assert_truth(found.pose)

    def test_plan_to_the_pallet_ends_at_its_docking_goal(self):
        found = self.client.localize_file(SCENE, seed=1)
        self.assertTrue(found.accepted, found.reason)
        standoff = 0.3
        plan = self.client.plan(pallet=found.pose, standoff=standoff)
        self.assertTrue(plan.feasible, plan.reason)
        t = self.truth
        expected = (t["x"] - standoff * math.cos(t["theta"]),
                    t["y"] - standoff * math.sin(t["theta"]), t["theta"])
        end = plan.end()
        # The goal is planned to the localized pose, which is within the
        # localization's tolerance of the truth.
        self.assertLess(math.hypot(end.x - expected[0], end.y - expected[1]), 0.04, end)
        self.assertLess(abs(math.degrees(angle_difference(end.theta, expected[2]))), 2.0, end)
        self.assertLess(abs(end.kappa), 1e-6)
        # The segments reach the goal the server reports, to the solver's accuracy.
        self.assertLess(math.hypot(end.x - plan.goal.x, end.y - plan.goal.y), 1e-3)
        self.assertLess(abs(angle_difference(end.theta, plan.goal.theta)), 1e-3)
        last = plan.samples[-1]
        self.assertLess(math.hypot(last.x - end.x, last.y - end.y), 1e-3)
        self.assertGreater(plan.duration, 0.0)

    def test_plan_to_a_goal_posture(self):
        goal = (4.41, 0.98, 0.85, 0.1)
        plan = self.client.plan(goal=goal)
        self.assertTrue(plan.feasible, plan.reason)
        end = plan.end()
        self.assertLess(math.hypot(end.x - goal[0], end.y - goal[1]), 1e-3, end)
        self.assertLess(abs(angle_difference(end.theta, goal[2])), 1e-3, end)
        self.assertLess(abs(end.kappa - goal[3]), 1e-3, end)

    def test_bad_request_is_a_server_error_naming_the_field(self):
        call = palletdock.localize_call_from_request({"scans": []})
        with self.assertRaises(palletdock.ServerError) as raised:
            self.client.localize(call)
        self.assertEqual(raised.exception.code.name, "INVALID_ARGUMENT")
        self.assertIn("scans", raised.exception.details)

    def test_unknown_field_in_a_file_is_a_request_error_naming_the_file(self):
        with tempfile.NamedTemporaryFile("w", suffix=".json") as f:
            json.dump({"scans": [], "priors": {}}, f)
            f.flush()
            with self.assertRaises(palletdock.RequestError) as raised:
                palletdock.load_request_file(f.name)
            self.assertIn(f.name, str(raised.exception))
            self.assertIn("priors", str(raised.exception))

    def test_the_example_runs(self):
        example = os.path.join(SOURCE_DIR, "client", "python", "examples",
                               "wms_localize_and_plan.py")
        run = subprocess.run([sys.executable, example, "--server", self.address, "--seed", "1",
                              SCENE], capture_output=True, text=True, timeout=120)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertIn("SERVING", run.stdout)
        found = re.search(r"pallet at x ([-0-9.]+) m, y ([-0-9.]+) m", run.stdout)
        self.assertIsNotNone(found, run.stdout)
        self.assertLess(math.hypot(float(found.group(1)) - self.truth["x"],
                                   float(found.group(2)) - self.truth["y"]), 0.03, run.stdout)
        self.assertIn("path of", run.stdout)

    def test_an_address_without_port_is_refused(self):
        with self.assertRaises(ValueError) as raised:
            palletdock.Client("127.0.0.1")
        self.assertIn("HOST:PORT", str(raised.exception))

    def test_no_server_is_a_connection_error(self):
        # A port nothing listens on (free a moment ago).
        probe = socket.socket()
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
        probe.close()
        with palletdock.Client("127.0.0.1:%d" % port, timeout=5.0) as absent:
            with self.assertRaises(palletdock.ConnectionError):
                absent.health()


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
