#!/usr/bin/env python3
"""Turns a fetched copy of the public EmaroLab/PDT dataset into palletdock localize requests.

PDT holds real 2D scans of EUR pallets in a warehouse (a SICK S3000-class scanner on a standing
robot): Pallet_Detection/AllData/Class1/ScanN.txt has a pallet in view, Class2/ScanN.txt has none.
Each file holds several frames of 761 lines `index range_m`; the beams run from -95 deg in steps of
190/761 deg (the dataset's AngleVector.mat). The dataset is for research use: the requests written
here stay on your machine and are never committed to this project.

Usage:
  pdt_requests.py --pdt DIR --out DIR [--split dev|acceptance|all] [--frames]

--pdt is either the dataset's AllData folder (with Class1/ and Class2/) or a git directory holding
the repository (as a mirror without a work tree), read with `git show`.
--split dev (the default) takes Class1 Scan1-170 and Class2 Scan1-112, the development split;
acceptance takes the rest, all takes both.
--frames also writes one request per frame (STEM.frameK.json), to check that each frame alone gives
the answer of all frames together.
Requests are detection requests (no prior) for the built-in `euro` model, written as
class1-scanN.json / class2-scanN.json.
"""
import argparse
import json
import math
import os
import subprocess
import sys

BEAMS = 761
ANGLE_MIN = math.radians(-95.0)
ANGLE_INCREMENT = math.radians(190.0 / BEAMS)
# The S3000's measuring range; the dataset has no no-return marker of its own.
RANGE_MIN = 0.05
RANGE_MAX = 49.0
DEV_LAST = {"Class1": 170, "Class2": 112}
COUNT = {"Class1": 340, "Class2": 225}


def read_text(pdt, cls, n):
    rel = f"{cls}/Scan{n}.txt"
    if os.path.isdir(os.path.join(pdt, cls)):
        with open(os.path.join(pdt, rel)) as f:
            return f.read()
    spec = f"HEAD:Pallet_Detection/AllData/{rel}"
    return subprocess.run(["git", "--git-dir", pdt, "show", spec], check=True,
                          capture_output=True, text=True).stdout


def parse_frames(text, where):
    ranges = []
    for line_no, line in enumerate(text.splitlines(), 1):
        fields = line.split()
        if not fields:
            continue
        if len(fields) != 2:
            raise ValueError(f"{where}:{line_no}: expected 'index range_m', got {line!r}")
        ranges.append(float(fields[1]))
    if not ranges or len(ranges) % BEAMS:
        raise ValueError(f"{where}: {len(ranges)} ranges, not a whole number of {BEAMS}-beam frames")
    return [ranges[k:k + BEAMS] for k in range(0, len(ranges), BEAMS)]


def scan(ranges):
    return {"angle_min": ANGLE_MIN, "angle_increment": ANGLE_INCREMENT,
            "range_min": RANGE_MIN, "range_max": RANGE_MAX, "ranges": ranges}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--pdt", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--split", choices=["dev", "acceptance", "all"], default="dev")
    parser.add_argument("--frames", action="store_true")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    written = 0
    for cls in ("Class1", "Class2"):
        for n in range(1, COUNT[cls] + 1):
            dev = n <= DEV_LAST[cls]
            if (args.split == "dev" and not dev) or (args.split == "acceptance" and dev):
                continue
            frames = parse_frames(read_text(args.pdt, cls, n), f"{cls}/Scan{n}.txt")
            stem = os.path.join(args.out, f"{cls.lower()}-scan{n}")
            with open(stem + ".json", "w") as f:
                json.dump({"scans": [scan(r) for r in frames], "model": "euro"}, f)
            written += 1
            if args.frames:
                for k, r in enumerate(frames):
                    with open(f"{stem}.frame{k}.json", "w") as f:
                        json.dump({"scans": [scan(r)], "model": "euro"}, f)
    print(f"wrote {written} requests to {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
