#!/usr/bin/env python3
"""camsim's line detector against OpenCV's HoughLines and HoughLinesP on several datasets.

Usage: lines_opencv.py --camsim target/ci/camsim --out DIR DATASET [DATASET ...]

For each dataset (a folder `camsim generate` or `camsim render` wrote) it writes OpenCV's
lines as `lines.json` predictions and scores them, and camsim's own detector, with
`camsim eval lines` (so all three are scored the same way), then prints precision, recall and
F per dataset and the mean F per group of datasets (a dataset whose folder name starts with
`train_` is in the training group, `test_` in the held-out one, anything else on its own).

OpenCV (both on `cv2.Canny` of the image blurred with sigma 1 px, thresholds 50 / 100, L2, as
scripts/opencv_baseline.py does):
  HoughLines   rho 1 px, theta 1 deg, threshold 30 votes at 320 x 240 scaled with the
               diagonal (scripts/opencv_baseline.py's `lines` task, the baseline of
               scripts/opencv_check.py);
  HoughLinesP  rho 1 px, theta 1 deg, threshold 30 votes (scaled), minLineLength 20 px (the
               shortest truth segment scored), maxLineGap 5 px; each segment's supporting line
               is a prediction (collinear segments of one edge give near-duplicate lines, which
               one-to-one matching counts once as a hit and the rest as false alarms, so they
               are merged first: lines within 1 deg and 2 px of a longer one are dropped).

docs/evaluation.md ("How the line detector's defaults were chosen") lists one run. Needs
scripts/requirements.txt (opencv-python-headless, numpy).
"""

import argparse
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import opencv_baseline as base  # noqa: E402  (Dataset, gaussian, write_json)

cv2, np = base.cv2, base.np


def polar_of_segment(x1, y1, x2, y2):
    """(rho, theta) of the supporting line, theta in [0, pi) (metrics::lines::segment_to_polar)."""
    dx, dy = x2 - x1, y2 - y1
    n = math.hypot(dx, dy)
    nx, ny = -dy / n, dx / n
    rho, theta = nx * x1 + ny * y1, math.atan2(ny, nx)
    theta %= 2 * math.pi
    if theta >= math.pi:
        theta -= math.pi
        rho = -rho
    return rho, theta


def close(a, b):
    """Within 1 deg and 2 px (the matching tolerances), with the theta wrap."""
    (ra, ta), (rb, tb) = a, b
    d = ta - tb
    if d > math.pi / 2:
        rb, tb = -rb, tb + math.pi
    elif d < -math.pi / 2:
        rb, tb = -rb, tb - math.pi
    return abs(ta - tb) <= math.radians(1.0) and abs(ra - rb) <= 2.0


def opencv_lines(ds, out, probabilistic):
    for key in ds.frames:
        img = base.gaussian(ds.grey(key), 1.0)
        h, w = img.shape
        votes = max(1, round(30 * math.hypot(w, h) / 400.0))
        edges = cv2.Canny(img, 50, 100, apertureSize=3, L2gradient=True)
        lines = []
        if probabilistic:
            found = cv2.HoughLinesP(edges, 1, np.pi / 180, votes, minLineLength=20, maxLineGap=5)
            segs = [] if found is None else [tuple(float(v) for v in s) for s in found.reshape(-1, 4)]
            segs.sort(key=lambda s: -math.hypot(s[2] - s[0], s[3] - s[1]))
            kept = []
            for s in segs:
                p = polar_of_segment(*s)
                if not any(close(p, q) for q in kept):
                    kept.append(p)
            lines = [{"rho_px": r, "theta_rad": t} for r, t in kept]
        else:
            found = cv2.HoughLines(edges, 1, np.pi / 180, votes)
            if found is not None:
                lines = [{"rho_px": float(r), "theta_rad": float(t)} for r, t in found[:, 0, :2]]
        d = os.path.join(out, *key.split("/"))
        os.makedirs(d, exist_ok=True)
        base.write_json(os.path.join(d, "lines.json"), {"lines": lines})


def score(camsim, dataset, out, predictions=None):
    cmd = [camsim, "eval", "lines", "--dataset", dataset, "--out", out, "--quiet", "--overlays", "0"]
    if predictions:
        cmd += ["--predictions", predictions]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"lines_opencv.py: {' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
    with open(os.path.join(out, "metrics.json")) as f:
        m = json.load(f)["metrics"]
    return m


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--camsim", required=True, help="the camsim binary (e.g. target/ci/camsim)")
    ap.add_argument("--out", required=True, help="folder for predictions and reports")
    ap.add_argument("datasets", nargs="+")
    args = ap.parse_args(argv)
    methods = ("camsim", "HoughLines", "HoughLinesP")
    rows, groups = [], {}
    for d in args.datasets:
        name = os.path.basename(os.path.normpath(d))
        ds = base.Dataset(d)
        res = {}
        for m in methods:
            out = os.path.join(args.out, name, m)
            if m == "camsim":
                res[m] = score(args.camsim, d, out)
            else:
                pred = os.path.join(args.out, name, m + "_pred")
                opencv_lines(ds, pred, m == "HoughLinesP")
                res[m] = score(args.camsim, d, out, pred)
        rows.append((name, res))
        group = "train" if name.startswith("train_") else "test" if name.startswith("test_") else name
        groups.setdefault(group, []).append(res)
    print(f"{'dataset':<16} {'truth':>5}  " + "  ".join(f"{m:>20}" for m in methods))
    print(f"{'':<16} {'':>5}  " + "  ".join(f"{'P / R / F':>20}" for _ in methods))
    for name, res in rows:
        cells = [f"{r['precision']:.3f} / {r['recall']:.3f} / {r['f']:.3f}" for r in (res[m] for m in methods)]
        print(f"{name:<16} {res['camsim']['truth_lines']:>5}  " + "  ".join(f"{c:>20}" for c in cells))
    for g, rs in groups.items():
        means = [sum(r[m]["f"] for r in rs) / len(rs) for m in methods]
        print(f"mean F, {g} ({len(rs)}): " + ", ".join(f"{m} {v:.3f}" for m, v in zip(methods, means)))


if __name__ == "__main__":
    main()
