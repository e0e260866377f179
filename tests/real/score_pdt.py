#!/usr/bin/env python3
"""Scores palletdock's detection on requests made by pdt_requests.py (real EmaroLab/PDT scans).

Usage:
  score_pdt.py --palletctl build/client/palletctl --requests DIR [--model FILE] [--jobs N]
               [-- EXTRA palletctl localize FLAGS]

Runs `palletctl localize --local --json` on every class1-*/class2-* request in DIR and prints:
- Class1 (a pallet in view): the share with a pallet accepted;
- Class2 (no pallet): the share with nothing accepted;
- when DIR also holds the per-frame requests (pdt_requests.py --frames): the share of Class1 frames
  whose own best pallet agrees with the all-frames answer within 3 cm and 1.5 deg (the data has no
  true pose: agreement across frames, and the pictures of `localize --plot`, are the evidence), and
  the frame NEES over those frames: the frame's pose minus its file's all-frames pose, normalised by
  3/4 of the frame's reported covariance (a single frame's difference from the mean of four has 3/4
  of a frame's variance when the frames are independent), averaged; an honest covariance gives about
  3 (three degrees of freedom). A half-turn symmetric pallet's pose and its half-turn equivalent
  (the same pallet from its far face) are one pallet: the nearer of the two is compared;
- the elapsed time per all-frames request: median, p90, p99, max.
The figures are for your own reading: the dataset is for research use, so neither the requests nor
the results are committed.
"""
import argparse
import glob
import json
import math
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


def localize(palletctl, files, extra):
    out = subprocess.run([palletctl, "localize", "--local", "--json", *extra, *files],
                         capture_output=True, text=True)
    if out.returncode not in (0,):
        sys.exit(f"palletctl failed ({out.returncode}): {out.stderr.strip()}")
    return [json.loads(line) for line in out.stdout.splitlines() if line.strip()]


def run_all(palletctl, files, extra, jobs):
    chunks = [files[k::jobs] for k in range(jobs)]
    with ThreadPoolExecutor(jobs) as pool:
        results = list(pool.map(lambda c: localize(palletctl, c, extra) if c else [], chunks))
    return {os.path.basename(r["file"]): r for chunk in results for r in chunk}


def percentile(values, q):
    values = sorted(values)
    if not values:
        return float("nan")
    k = min(len(values) - 1, max(0, math.ceil(q / 100.0 * len(values)) - 1))
    return values[k]


def best_pose(result):
    if not result.get("accepted"):
        return None
    return result["pose"]


def wrap(angle):
    return (angle + math.pi) % (2 * math.pi) - math.pi


def half_turn(pose, depth):
    """The same pallet's pose from its far face: a half turn about the footprint centre."""
    c, s = math.cos(pose["theta"]), math.sin(pose["theta"])
    return {"x": pose["x"] + c * depth, "y": pose["y"] + s * depth, "theta": wrap(pose["theta"] + math.pi)}


def difference(a, b, depth):
    """a - b as (dx, dy, dtheta), b taken as whichever of itself and its half-turn twin is nearer."""
    best = None
    for other in (b, half_turn(b, depth)) if depth > 0 else (b,):
        e = (a["x"] - other["x"], a["y"] - other["y"], wrap(a["theta"] - other["theta"]))
        if best is None or math.hypot(e[0], e[1]) < math.hypot(best[0], best[1]):
            best = e
    return best


def agrees(a, b, depth):
    e = difference(a, b, depth)
    return math.hypot(e[0], e[1]) <= 0.03 and math.degrees(abs(e[2])) <= 1.5


def nees(e, covariance):
    """e^T (3/4 C)^-1 e for the 3-vector e and the 3 x 3 row-major covariance C (9 numbers)."""
    m = [[0.75 * covariance[3 * i + j] for j in range(3)] for i in range(3)]
    det = (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
           - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
           + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))
    if not det > 0:
        return float("nan")
    inv = [[(m[(j + 1) % 3][(i + 1) % 3] * m[(j + 2) % 3][(i + 2) % 3]
             - m[(j + 1) % 3][(i + 2) % 3] * m[(j + 2) % 3][(i + 1) % 3]) / det
            for j in range(3)] for i in range(3)]
    return sum(e[i] * inv[i][j] * e[j] for i in range(3) for j in range(3))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--palletctl", required=True)
    parser.add_argument("--requests", required=True)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--list", action="store_true", help="print each file's verdict")
    parser.add_argument("--half-turn-depth", type=float, default=1.2,
                        help="a half-turn symmetric model's depth along the entry direction, metres "
                             "(EUR: 1.2; 0 for a model without the symmetry)")
    parser.add_argument("extra", nargs="*", help="further palletctl localize flags, after --")
    args = parser.parse_args()
    key = lambda f: [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", f)]
    whole = sorted((f for f in glob.glob(os.path.join(args.requests, "class[12]-scan*.json"))
                    if re.fullmatch(r"class[12]-scan\d+\.json", os.path.basename(f))), key=key)
    frames = sorted(glob.glob(os.path.join(args.requests, "class1-scan*.frame*.json")), key=key)
    if not whole:
        sys.exit(f"no class1-scanN.json / class2-scanN.json requests in {args.requests}")
    results = run_all(args.palletctl, whole, args.extra, args.jobs)
    c1 = [r for f, r in results.items() if f.startswith("class1")]
    c2 = [r for f, r in results.items() if f.startswith("class2")]
    found = sum(r["accepted"] for r in c1)
    clear = sum(not r["accepted"] for r in c2)
    print(f"Class1 (pallet in view): {found} of {len(c1)} found ({100.0 * found / max(1, len(c1)):.1f} %)")
    print(f"Class2 (no pallet):      {clear} of {len(c2)} with nothing accepted "
          f"({100.0 * clear / max(1, len(c2)):.1f} %)")
    if args.list:
        for f in sorted(results, key=key):
            r = results[f]
            pose = r.get("pose")
            where = f"{pose['x']:.3f},{pose['y']:.3f},{math.degrees(pose['theta']):.1f}deg" if pose else ""
            print(f"  {f:24s} {'yes' if r['accepted'] else 'no ':3s} {where:26s} {r.get('reason', '')}")
    if frames:
        frame_results = run_all(args.palletctl, frames, args.extra, args.jobs)
        agree = total = 0
        frame_nees = []
        for f, r in frame_results.items():
            parent = results.get(re.sub(r"\.frame\d+\.json$", ".json", f))
            if not parent or not parent["accepted"]:
                continue
            total += 1
            pose = best_pose(r)
            if not (pose and agrees(pose, parent["pose"], args.half_turn_depth)):
                continue
            agree += 1
            frame_nees.append(nees(difference(pose, parent["pose"], args.half_turn_depth),
                                   r["covariance"]))
        print(f"Class1 frames alone agreeing with their file's answer within 3 cm / 1.5 deg: "
              f"{agree} of {total} ({100.0 * agree / max(1, total):.1f} %)")
        finite = sorted(v for v in frame_nees if math.isfinite(v))
        if finite:
            print(f"frame NEES (agreeing frames, against 3/4 of each frame's covariance; honest: 3): "
                  f"mean {sum(finite) / len(finite):.2f}, median {percentile(finite, 50):.2f}, "
                  f"p90 {percentile(finite, 90):.2f} over {len(finite)} frames"
                  + (f" ({len(frame_nees) - len(finite)} without a positive definite covariance)"
                     if len(finite) < len(frame_nees) else ""))
    times = [r["elapsed_ms"] for r in results.values()]
    print(f"elapsed per request (all frames): median {percentile(times, 50):.1f} ms, "
          f"p90 {percentile(times, 90):.1f} ms, p99 {percentile(times, 99):.1f} ms, "
          f"max {max(times):.1f} ms")


if __name__ == "__main__":
    main()
