#!/usr/bin/env python3
"""camsim's window classifier against scikit-learn's on the same crops (a scripts/test.sh step).

Usage: window_check.py --crops DIR --camsim-report MODEL.json [--json OUT.json] [--workers N]

DIR is what `camsim crops` wrote (crops.csv, crops.json, CATEGORY/{pos,neg}/NNNNNN.png) and
MODEL.json what `camsim train --model window-svm --crops DIR --out MODEL.json` wrote from it.
For each category this script repeats camsim's experiment with the ecosystem's tools:

  features  skimage.feature.hog(image / 255, orientations=9, pixels_per_cell=(8, 8),
            cells_per_block=(2, 2), block_norm='L2-Hys', channel_axis=-1) of every crop
            (Dalal & Triggs' layout; skimage bins hard in orientation and space where camsim's
            default interpolates trilinearly, so the features differ slightly by design);
  learner   sklearn.svm.LinearSVC(loss='hinge', dual=True, intercept_scaling=B) with camsim's
            bias B, tolerance and epoch limit (both wrap liblinear's dual coordinate descent),
            one fit per C of MODEL.json's grid on the `train` split, the C with the best
            accuracy on the `val` split kept (ties to the smaller C, as camsim's select_c);
  score     accuracy on the `test` split.

camsim passes a category (and overall, pooled over categories) when
    acc_camsim >= acc_sklearn - 2 * sqrt(pa (1 - pa) / n + pb (1 - pb) / n),
n being the number of test windows (the same windows for both). That standard error treats
the two accuracies as independent samples; they are paired (the same windows, and the two
classifiers mostly agree on each), so the true SE of the difference is smaller and the test
is conservative (lenient to camsim).

Exit status: 0 all pass, 1 a comparison fails, 2 bad input (files missing or disagreeing).
"""

import argparse
import csv
import json
import math
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np

try:
    from skimage.feature import hog
    from skimage.io import imread
    from sklearn.svm import LinearSVC
except ImportError as e:  # pragma: no cover
    print(f"window_check: needs scikit-image and scikit-learn ({e}); "
          "pip install scikit-image scikit-learn", file=sys.stderr)
    sys.exit(2)


def hog_of(path):
    img = imread(path)
    if img.ndim == 2:
        img = np.stack([img] * 3, axis=-1)
    img = img[..., :3].astype(np.float64) / 255.0
    return hog(img, orientations=9, pixels_per_cell=(8, 8), cells_per_block=(2, 2),
               block_norm="L2-Hys", channel_axis=-1).astype(np.float32)


def features(root, rows, workers):
    paths = [os.path.join(root, r["file"]) for r in rows]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        feats = list(pool.map(hog_of, paths, chunksize=64))
    x = np.stack(feats) if feats else np.zeros((0, 0), np.float32)
    y = np.array([1 if r["label"] == "1" else -1 for r in rows], dtype=np.int8)
    return x, y


def se_diff(pa, pb, n):
    return math.sqrt(pa * (1 - pa) / n + pb * (1 - pb) / n) if n else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--crops", required=True)
    ap.add_argument("--camsim-report", required=True)
    ap.add_argument("--json", help="write the comparison here")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()

    csv_path = os.path.join(args.crops, "crops.csv")
    for p in (csv_path, args.camsim_report):
        if not os.path.isfile(p):
            print(f"window_check: {p}: no such file", file=sys.stderr)
            return 2
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    with open(args.camsim_report) as f:
        report = json.load(f)
    if report.get("model") != "window-svm":
        print(f"window_check: {args.camsim_report}: not a window-svm model", file=sys.stderr)
        return 2
    grid = report["c_grid"]
    svm = report["svm"]
    if report["hog"]["orientations"] != 9 or report["hog"]["cell_px"] != 8 or report["hog"]["block_cells"] != 2:
        print("window_check: camsim's HOG options are not Dalal-Triggs' 9 / 8x8 / 2x2", file=sys.stderr)
        return 2

    results, failed = [], False
    tot = {"n": 0, "camsim": 0, "sklearn": 0}
    print(f"{'category':<12} {'n':>6} {'camsim':>8} {'sklearn':>8} {'C cs':>7} {'C sk':>7} "
          f"{'2 SE':>7}  verdict")
    for cat_report in report["categories"]:
        cat = cat_report["category"]
        split = {s: [r for r in rows if r["category"] == cat and r["split"] == s]
                 for s in ("train", "val", "test")}
        (tx, ty), (vx, vy), (sx, sy) = (features(args.crops, split[s], args.workers)
                                        for s in ("train", "val", "test"))
        n = len(sy)
        if n != cat_report["test_n"]:
            print(f"window_check: {cat}: {n} test crops in crops.csv, camsim reports "
                  f"{cat_report['test_n']}", file=sys.stderr)
            return 2
        best = None
        for c in grid:
            clf = LinearSVC(loss="hinge", C=c, dual=True, tol=svm["tolerance"],
                            max_iter=svm["max_epochs"], intercept_scaling=svm["bias"],
                            random_state=0)
            clf.fit(tx, ty)
            acc = float(np.mean(clf.predict(vx) == vy))
            if best is None or acc > best[1]:
                best = (c, acc, clf)
        c_sk, _, clf = best
        correct_sk = int(np.sum(clf.predict(sx) == sy))
        pb = correct_sk / n
        pa = cat_report["test_accuracy"]
        slack = 2 * se_diff(pa, pb, n)
        ok = pa >= pb - slack
        failed |= not ok
        tot["n"] += n
        tot["camsim"] += cat_report["test_correct"]
        tot["sklearn"] += correct_sk
        print(f"{cat:<12} {n:>6} {pa:>8.4f} {pb:>8.4f} {cat_report['c']:>7g} {c_sk:>7g} "
              f"{slack:>7.4f}  {'ok' if ok else 'FAIL'}")
        results.append({"category": cat, "n": n, "camsim_accuracy": pa, "sklearn_accuracy": pb,
                        "camsim_c": cat_report["c"], "sklearn_c": c_sk, "two_se": slack, "pass": ok})
    n = tot["n"]
    pa, pb = tot["camsim"] / n, tot["sklearn"] / n
    slack = 2 * se_diff(pa, pb, n)
    ok = pa >= pb - slack
    failed |= not ok
    print(f"{'overall':<12} {n:>6} {pa:>8.4f} {pb:>8.4f} {'':>7} {'':>7} {slack:>7.4f}  "
          f"{'ok' if ok else 'FAIL'}")
    results.append({"category": "overall", "n": n, "camsim_accuracy": pa,
                    "sklearn_accuracy": pb, "two_se": slack, "pass": ok})
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)
    print("window_check: " + ("FAIL: camsim's window accuracy is more than 2 SE below "
                              "scikit-learn's" if failed else "camsim within 2 SE of scikit-learn"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
