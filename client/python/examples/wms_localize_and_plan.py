#!/usr/bin/env python3
"""A WMS integration in a few lines: check the server, localize, plan.

usage: PYTHONPATH=build/python python3 client/python/examples/wms_localize_and_plan.py \
           --server 127.0.0.1:50051 deploy/examples/scene-clean.json

For each request file, prints the pallet's pose (metres, radians and
degrees) and the path to its fork-entry posture; exit status 1 when the
server is unreachable, 2 for a bad file.
"""

import argparse
import math
import sys

import palletdock


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", default="127.0.0.1:50051", help="palletdockd HOST:PORT")
    parser.add_argument("--seed", type=int, default=None, help="seed of the localizer's search")
    parser.add_argument("requests", nargs="+", help="localize request files (JSON)")
    args = parser.parse_args()

    with palletdock.Client(args.server) as server:
        try:
            print("palletdockd at %s: %s" % (args.server, server.health()))
        except palletdock.ConnectionError as e:
            print("cannot reach palletdockd at %s: %s" % (args.server, e.details),
                  file=sys.stderr)
            return 1
        for path in args.requests:
            try:
                found = server.localize_file(path, seed=args.seed)
            except palletdock.RequestError as e:
                print(e, file=sys.stderr)
                return 2
            if not found.accepted:
                print("%s: no pallet accepted: %s" % (path, found.reason))
                continue
            pose = found.pose
            print("%s: pallet at x %.3f m, y %.3f m, theta %.4f rad (%.2f deg), match %.2f" %
                  (path, pose.x, pose.y, pose.theta, math.degrees(pose.theta),
                   found.match_ratio))
            plan = server.plan(pallet=pose)
            if not plan.feasible:
                print("  no path: %s" % plan.reason)
                continue
            end = plan.end()
            print("  path of %.2f m in %d segment(s), %.1f s; ends at x %.3f m, y %.3f m, "
                  "theta %.4f rad" % (plan.length, len(plan.segments), plan.duration, end.x,
                                      end.y, end.theta))
    return 0


if __name__ == "__main__":
    sys.exit(main())
