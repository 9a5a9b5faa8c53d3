#!/usr/bin/env python3
"""camsim's object detection end to end, against the ecosystem (a scripts/test.sh step).

Usage: detection_check.py --camsim PATH/TO/camsim [--spec scenes/detection.toml]
                          [--train N] [--test N] [--out DIR] [--threads 2] [--keep]

1. Data. `camsim generate` draws a training set and a held-out test set from the same
   dataset file with two seeds (--train and --test images; one image per sequence).
2. HOG against scikit-image (scripts/hog_check.py on a generated image): camsim's HOG in
   scikit-image's hard-binning mode equals skimage.feature.hog to float round-off.
3. Windows against scikit-learn (scripts/window_check.py): `camsim crops` exports the
   training set's window crops (positives padded to the window, flips, random negatives),
   `camsim train --model window-svm` trains camsim's HOG + linear SVM on them, and
   scikit-learn's LinearSVC on skimage's HOG of the same crops; camsim's test-window
   accuracy must reach sklearn's minus 2 standard errors.
4. Detection. `camsim train --model hog-svm` (per category two aspect components of root
   filters, hard-negative mining, box regression) and, with --dpm, `--model dpm` (the
   part-based model) on the training set; `camsim eval detection` on the test set; the APs
   are printed (`DETECTION: ...`) and the root-filter detector's AP50 must reach AP50_BAR.
5. COCO scoring against pycocotools (scripts/coco_eval_check.py): on camsim's own
   detections and on a perturbed copy of the truth (jittered boxes, dropped objects,
   duplicates, false alarms, random scores), pycocotools' 12 numbers on ground_truth.json
   equal camsim's metrics.json to 1e-4; the truth itself as predictions scores AP 1.0 and an
   empty results file AP 0.0.

Exit status: 0 all checks pass, 1 a check fails (or a camsim command fails), 2 bad usage.
"""

import argparse
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# The bar: AP50 >= 0.5 on a held-out test set of the training set's distribution.
# The detector's AP50 grows with the training set (seeds 1501 / 1502, 60 test images:
# 0.41 with 80 training images, 0.44 with 160, 0.51 with 240), hence the default --train.
AP50_BAR = 0.5
# Training sequences the window-classifier comparison (step 3) uses.
WINDOW_SEQUENCES = 80
PY = sys.executable


def run(cmd, quiet=False, **kw):
    """Runs cmd, failing the check on a non-zero exit; quiet hides its stdout (eval's table)."""
    print("+", " ".join(str(c) for c in cmd), flush=True)
    t = time.time()
    if quiet:
        kw["stdout"] = subprocess.DEVNULL
    r = subprocess.run([str(c) for c in cmd], **kw)
    if r.returncode != 0:
        print(f"FAIL: exit {r.returncode}: {' '.join(str(c) for c in cmd)}", flush=True)
        sys.exit(1)
    print(f"  ({time.time() - t:.1f} s)", flush=True)
    return r


def spec_copy(spec: Path, out: Path, seed: int, sequences: int) -> Path:
    """The dataset file with another seed and count, paths made absolute (it moves)."""
    text = spec.read_text()
    text = re.sub(r"(?m)^seed\s*=.*$", f"seed = {seed}", text, count=1)
    text = re.sub(r"(?m)^sequences\s*=.*$", f"sequences = {sequences}", text, count=1)
    base = spec.parent.resolve()
    text = re.sub(r'"((?:assets|textures|images)/[^"]+)"', lambda m: '"' + str(base / m.group(1)) + '"', text)
    out.write_text(text)
    return out


def metrics(path: Path) -> dict:
    return json.loads((path / "metrics.json").read_text())["metrics"]


def perturbed_truth(gt: dict, seed: int) -> list:
    """A plausible detector's output from the truth: jittered boxes, misses, duplicates,
    false alarms and confusions, with scores that only partly rank hits first."""
    rnd = random.Random(seed)
    cats = [c["id"] for c in gt["categories"]]
    out = []
    for a in gt["annotations"]:
        if rnd.random() < 0.15:
            continue
        x, y, w, h = a["bbox"]
        j = rnd.uniform(0.0, 0.3)
        box = [x + rnd.uniform(-j, j) * w, y + rnd.uniform(-j, j) * h, w * rnd.uniform(1 - j, 1 + j), h * rnd.uniform(1 - j, 1 + j)]
        cat = a["category_id"] if rnd.random() > 0.05 else rnd.choice(cats)
        out.append({"image_id": a["image_id"], "category_id": cat, "bbox": box, "score": round(rnd.uniform(0.3, 1.0), 3)})
        if rnd.random() < 0.1:
            out.append({"image_id": a["image_id"], "category_id": cat, "bbox": [v + 1.0 for v in box], "score": round(rnd.uniform(0.0, 0.8), 3)})
    for im in gt["images"]:
        for _ in range(rnd.randint(0, 4)):
            w, h = rnd.uniform(8, im["width"] / 2), rnd.uniform(8, im["height"] / 2)
            out.append({"image_id": im["id"], "category_id": rnd.choice(cats),
                        "bbox": [rnd.uniform(0, im["width"] - w), rnd.uniform(0, im["height"] - h), w, h],
                        "score": round(rnd.uniform(0.0, 0.7), 3)})
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--camsim", required=True)
    ap.add_argument("--spec", default=str(ROOT / "scenes" / "detection.toml"))
    ap.add_argument("--train", type=int, default=240)
    ap.add_argument("--test", type=int, default=60)
    ap.add_argument("--out")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--dpm", action="store_true", help="also train and score the part-based model (minutes)")
    ap.add_argument("--coco-example", help="the built examples/coco_eval binary, for pycocotools' self-test")
    args = ap.parse_args()
    camsim = Path(args.camsim).resolve()
    spec = Path(args.spec)
    if not camsim.is_file() or not spec.is_file():
        print(f"usage: no {camsim if not camsim.is_file() else spec}", file=sys.stderr)
        return 2
    work = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="camsim-detection-check-"))
    work.mkdir(parents=True, exist_ok=True)
    threads = ["--threads", str(args.threads)]
    failures = []

    # 1. Data.
    train, test = work / "train", work / "test"
    for name, seed, n in [("train", 1501, args.train), ("test", 1502, args.test)]:
        # --resume: a kept work folder (--out) is completed, not redrawn.
        run([camsim, "generate", spec_copy(spec, work / f"{name}.toml", seed, n), "--out", work / name, "--resume", "--quiet", *threads])

    # 2. HOG against scikit-image, on the first test image.
    first = sorted(test.glob("*/frame_*/image.png"))[0]
    run([PY, ROOT / "scripts" / "hog_check.py", "--camsim", camsim, first])

    # 3. Window classifier against scikit-learn, on the first WINDOW_SEQUENCES training
    # sequences (a folder of links: enough crops for the comparison, and sklearn stays quick).
    window_set = work / "train-windows"
    window_set.mkdir(exist_ok=True)
    for seq in sorted(train.glob("sequence_*"))[:WINDOW_SEQUENCES]:
        link = window_set / seq.name
        if not link.exists():
            link.symlink_to(seq.resolve(), target_is_directory=True)
    crops = work / "crops"
    run([camsim, "crops", "--dataset", window_set, "--out", crops, "--quiet"])
    run([camsim, "train", "--model", "window-svm", "--crops", crops, "--out", work / "windows.json", "--quiet", *threads])
    r = subprocess.run([PY, ROOT / "scripts" / "window_check.py", "--crops", crops, "--camsim-report", work / "windows.json"])
    if r.returncode != 0:
        failures.append("window accuracy below scikit-learn's")

    # 4. Detection.
    figures = {}
    for model in ["hog-svm", "dpm"] if args.dpm else ["hog-svm"]:
        path = work / f"{model}.safetensors"
        run([camsim, "train", "--model", model, "--dataset", train, "--out", path, "--quiet", *threads])
        res = work / f"eval-{model}"
        run([camsim, "eval", "detection", "--dataset", test, "--model", path, "--out", res, "--quiet", *threads], quiet=True)
        figures[model] = metrics(res)["coco"]
        r = subprocess.run([PY, ROOT / "scripts" / "coco_eval_check.py", "--gt", res / "ground_truth.json",
                            "--results", res / "detections.json", "--metrics", res / "metrics.json"])
        if r.returncode != 0:
            failures.append(f"pycocotools disagrees on {model}'s detections")
    root_ap50 = figures["hog-svm"]["ap50"]
    print("DETECTION: " + "; ".join(f"{m}: AP {f['ap']:.3f}, AP50 {f['ap50']:.3f}, AP75 {f['ap75']:.3f}, AR100 {f['ar100']:.3f}"
                                    for m, f in figures.items()) + f" (test set: {args.test} images)")
    if root_ap50 < AP50_BAR:
        failures.append(f"root-filter AP50 {root_ap50:.3f} < {AP50_BAR} on the held-out test set")

    # 5. COCO scoring against pycocotools: random files, a perturbed truth, truth and empty.
    if args.coco_example:
        r = subprocess.run([PY, ROOT / "scripts" / "coco_eval_check.py", "--self-test", "--camsim-example", args.coco_example])
        if r.returncode != 0:
            failures.append("pycocotools disagrees on the random self-test files")
    gt = json.loads((work / "eval-hog-svm" / "ground_truth.json").read_text())
    cases = {
        "perturbed": perturbed_truth(gt, 15),
        "truth": [{"image_id": a["image_id"], "category_id": a["category_id"], "bbox": a["bbox"], "score": 1.0}
                  for a in gt["annotations"]],
        "empty": [],
    }
    for name, dets in cases.items():
        f = work / f"results-{name}.json"
        f.write_text(json.dumps(dets))
        res = work / f"eval-{name}"
        run([camsim, "eval", "detection", "--dataset", test, "--predictions", f, "--out", res, "--quiet", *threads], quiet=True)
        m = metrics(res)["coco"]
        if name == "perturbed":
            r = subprocess.run([PY, ROOT / "scripts" / "coco_eval_check.py", "--gt", res / "ground_truth.json",
                                "--results", f, "--metrics", res / "metrics.json"])
            if r.returncode != 0:
                failures.append("pycocotools disagrees on the perturbed truth")
        elif name == "truth" and not (abs(m["ap"] - 1.0) < 1e-12 and abs(m["ar100"] - 1.0) < 1e-12):
            failures.append(f"truth as predictions: AP {m['ap']}, AR100 {m['ar100']} (expected 1)")
        elif name == "empty" and not (m["ap"] == 0.0 and m["ar100"] == 0.0):
            failures.append(f"empty predictions: AP {m['ap']}, AR100 {m['ar100']} (expected 0)")

    if not args.keep and not args.out:
        shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print("FAIL:", f)
    print("detection check:", "FAILED" if failures else "passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
