#!/usr/bin/env python3
"""`cmake --install` of the build tree, then an out-of-tree project against it.

Usage: installed_package_test.py CMAKE BUILD_DIR SOURCE_DIR WORK_DIR [COMPILER_LAUNCHER]

1. Installs BUILD_DIR into WORK_DIR/prefix and checks that the C++ client is
   there: its headers, the generated headers they include, the libraries, the
   CMake package, palletdock-health-probe.
2. Configures and builds client/examples (find_package(palletdock CONFIG),
   palletdock::client) against that prefix alone, as an integrator would.
3. Runs the installed palletdockd, palletdock-health-probe and palletctl
   simulate-scan, then the example: its localization must match the scene's
   truth file (the simulator's, not the localizer's) and its Dock stream must
   end DOCKED.
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

CMAKE, BUILD, SOURCE, WORK = sys.argv[1:5]
LAUNCHER = sys.argv[5] if len(sys.argv) > 5 else ""
PREFIX = os.path.join(WORK, "prefix")


def run(args, **kwargs):
    result = subprocess.run(args, capture_output=True, text=True, timeout=600, **kwargs)
    if result.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s\n%s" % (" ".join(args), result.returncode,
                                                          result.stdout[-4000:],
                                                          result.stderr[-4000:]))
    return result


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def install():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    run([CMAKE, "--install", BUILD, "--prefix", PREFIX])
    for path in ["bin/palletdockd", "bin/palletctl", "bin/palletdock-health-probe",
                 "include/palletdock/client/lib/palletdock_client.h",
                 "include/palletdock/client/lib/resumable_dock_stream.h",
                 "include/palletdock/palletdock/v1/palletdock_service.grpc.pb.h",
                 "include/palletdock/palletdock/v1/localize.pb.h",
                 "lib/libpalletdock_client.a", "lib/libpalletdock_grpc.a",
                 "lib/libpalletdock_messages.a",
                 "lib/cmake/palletdock/palletdockConfig.cmake",
                 "lib/cmake/palletdock/palletdockConfigVersion.cmake",
                 "share/palletdock/proto/palletdock/v1/palletdock_service.proto"]:
        check(os.path.exists(os.path.join(PREFIX, path)), "not installed: " + path)
    # Self-contained: every quoted include of an installed header is installed.
    include_root = os.path.join(PREFIX, "include/palletdock")
    for directory, _, files in os.walk(include_root):
        for name in files:
            with open(os.path.join(directory, name)) as header:
                for included in re.findall(r'#include "([^"]+)"', header.read()):
                    check(os.path.exists(os.path.join(include_root, included)),
                          "%s includes %s, which is not installed" % (name, included))


def build_example():
    build = os.path.join(WORK, "example-build")
    configure = [CMAKE, "-S", os.path.join(SOURCE, "client/examples"), "-B", build,
                 "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_PREFIX_PATH=" + PREFIX,
                 # Nothing of the build tree: the package must be found in PREFIX.
                 "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF"]
    if LAUNCHER:
        configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=" + LAUNCHER)
    run(configure)
    run([CMAKE, "--build", build, "-j2"])
    return os.path.join(build, "localize_and_dock")


class Server:
    """The installed palletdockd on free loopback ports."""

    def __init__(self):
        self.log = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            [os.path.join(PREFIX, "bin/palletdockd"), "--listen", "127.0.0.1:0",
             "--metrics", "127.0.0.1:0"], stdout=subprocess.PIPE, stderr=self.log, text=True)
        banner = self.process.stdout.readline()
        match = re.search(r"listening on (\S+?),? ", banner)
        if not match:
            self.stop()
            raise RuntimeError("palletdockd did not start: %r" % banner)
        self.address = match.group(1)

    def stop(self):
        self.process.terminate()
        try:
            self.process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()
        self.log.close()


def angle_difference(a, b):
    return math.atan2(math.sin(a - b), math.cos(a - b))


def main():
    install()
    example = build_example()
    scenes = os.path.join(WORK, "scenes")
    run([os.path.join(PREFIX, "bin/palletctl"), "simulate-scan", "--kind", "clean", "--seed", "4",
         "--out", scenes])
    with open(os.path.join(scenes, "scene-0001.truth.json")) as f:
        truth = json.load(f)["pallets"][0]
    server = Server()
    try:
        run([os.path.join(PREFIX, "bin/palletdock-health-probe"), server.address, "10"])
        out = run([example, server.address, os.path.join(scenes, "scene-0001.json")]).stdout
    finally:
        server.stop()
    print(out)
    found = re.search(r"^localized (\S+) (\S+) (\S+)$", out, re.M)
    check(found, "no localization printed")
    x, y, theta = map(float, found.groups())
    check(math.hypot(x - truth["x"], y - truth["y"]) < 0.05,
          "localized (%.3f, %.3f), truth (%.3f, %.3f)" % (x, y, truth["x"], truth["y"]))
    check(abs(angle_difference(theta, truth["theta"])) < 0.05, "theta %.3f, truth %.3f"
          % (theta, truth["theta"]))
    check(re.search(r"^state DOCK_STATE_FOLLOWING", out, re.M), "never FOLLOWING")
    check(re.search(r"^final DOCK_STATE_DOCKED ", out, re.M), "not DOCKED")
    print("installed package: OK")


if __name__ == "__main__":
    main()
