#!/usr/bin/env python3
"""camsim's COCO box evaluation against pycocotools' COCOeval on the same files.

Two modes, both exiting 1 when any of the 12 stats (overall or of one category) differs by
more than --tolerance (default 1e-4, the issue's agreement target) and printing a table:

  --self-test --camsim-example PATH
      builds random annotation/result files (fixed numpy seeds; several images, 3 categories
      with non-contiguous ids, crowd boxes, truths in every area range with `area` != w*h,
      duplicates, confusions, background false alarms, an image with > 100 detections, an
      image with detections and no truth, scores rounded to 2 decimals so that ties occur),
      runs pycocotools and `PATH GT.json RESULTS.json` (examples/coco_eval.rs) on them; also
      checks camsim's VOC all-point AP50 against voc_ap_reference below (the devkit's
      algorithm with the continuous IoU).

  --gt GT.json --results RESULTS.json --metrics METRICS.json [--key-path metrics]
      compares pycocotools with a camsim metrics.json whose object at --key-path holds
      {"coco": {12 stats}, "per_category": {"<category name>": {"coco": {12 stats}}}}.

pycocotools (`pip install pycocotools`) is in the .venv that scripts/test.sh creates.
"""

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

NAMES = ["ap", "ap50", "ap75", "ap_small", "ap_medium", "ap_large",
         "ar1", "ar10", "ar100", "ar_small", "ar_medium", "ar_large"]


def pycoco_stats(gt_path, results_path):
    """{"overall": {name: value}, "per_category": {id: {name: value}}} from COCOeval."""
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    with contextlib.redirect_stdout(io.StringIO()):
        gt = COCO(gt_path)
        with open(results_path) as f:
            results = json.load(f)
        if not results:
            raise SystemExit("pycocotools' loadRes cannot read an empty results file")
        dt = gt.loadRes(results_path)

        def run(cat_ids=None):
            e = COCOeval(gt, dt, "bbox")
            if cat_ids is not None:
                e.params.catIds = cat_ids
            e.evaluate()
            e.accumulate()
            e.summarize()
            return dict(zip(NAMES, (float(v) for v in e.stats)))

        out = {"overall": run(), "per_category": {}}
        for c in sorted(gt.getCatIds()):
            out["per_category"][c] = run([c])
    return out, {c["id"]: c["name"] for c in gt.dataset["categories"]}


def voc_ap_reference(gt, dets, cat, threshold=0.5):
    """VOCevaldet.m + VOCap.m with the continuous COCO IoU; crowds play VOC's "difficult"."""
    def iou(a, b):
        w = min(a[0] + a[2], b[0] + b[2]) - max(a[0], b[0])
        h = min(a[1] + a[3], b[1] + b[3]) - max(a[1], b[1])
        if w <= 0 or h <= 0:
            return 0.0
        return w * h / (a[2] * a[3] + b[2] * b[3] - w * h)

    truths = {}
    for a in gt["annotations"]:
        if a["category_id"] == cat:
            truths.setdefault(a["image_id"], []).append([a, False])
    n_pos = sum(1 for a in gt["annotations"] if a["category_id"] == cat and not a.get("iscrowd", 0))
    if n_pos == 0:
        return -1.0
    ranked = sorted((d for d in dets if d["category_id"] == cat), key=lambda d: -d["score"])
    tp, fp = [], []
    for d in ranked:
        cands = truths.get(d["image_id"], [])
        overlaps = [iou(d["bbox"], g[0]["bbox"]) for g in cands]
        j = int(np.argmax(overlaps)) if overlaps else -1
        if j >= 0 and overlaps[j] >= threshold:
            if cands[j][0].get("iscrowd", 0):
                continue
            tp.append(0 if cands[j][1] else 1)
            fp.append(1 if cands[j][1] else 0)
            cands[j][1] = True
        else:
            tp.append(0)
            fp.append(1)
    tp, fp = np.cumsum(tp), np.cumsum(fp)
    rec = np.concatenate([[0.0], tp / n_pos, [1.0]])
    prec = np.concatenate([[0.0], tp / np.maximum(tp + fp, 1e-300), [0.0]])
    for i in range(len(prec) - 2, -1, -1):
        prec[i] = max(prec[i], prec[i + 1])
    i = np.where(rec[1:] != rec[:-1])[0] + 1
    return float(np.sum((rec[i] - rec[i - 1]) * prec[i]))


def rle_counts(mask):
    from pycocotools import mask as mask_utils
    rle = mask_utils.encode(np.asfortranarray(mask.astype(np.uint8)))
    return rle["counts"].decode("ascii")


def random_files(rng, directory, trial):
    """A random annotation file and results file in `directory`; returns their paths."""
    width, height = 320, 240
    cat_ids = [1, 3, 7]
    images, anns, dets = [], [], []
    n_images = 8
    for image_id in range(1, n_images + 1):
        images.append({"id": image_id, "file_name": f"frame_{image_id:06d}/image.png",
                       "width": width, "height": height})
        if image_id == n_images:
            # Detections but no truth; (image n_images - 1 gets neither, see below).
            for _ in range(5):
                dets.append(random_det(rng, image_id, rng.choice(cat_ids), width, height))
            continue
        if image_id == n_images - 1:
            continue
        for _ in range(int(rng.integers(0, 12))):
            cat = int(rng.choice(cat_ids))
            side = float(np.exp(rng.uniform(np.log(6), np.log(180))))
            aspect = float(rng.uniform(0.5, 2.0))
            w = max(2.0, min(width - 1.0, round(side * np.sqrt(aspect), 1)))
            h = max(2.0, min(height - 1.0, round(side / np.sqrt(aspect), 1)))
            x = round(float(rng.uniform(0, width - w)), 1)
            y = round(float(rng.uniform(0, height - h)), 1)
            crowd = int(rng.random() < 0.08)
            # COCO's area is the mask's, below the box's; it decides the area range.
            area = round(w * h * float(rng.uniform(0.55, 1.0)), 1)
            mask = np.zeros((height, width), np.uint8)
            mask[int(y):int(y + h), int(x):int(x + w)] = 1
            anns.append({"id": len(anns) + 1, "image_id": image_id, "category_id": cat,
                         "bbox": [x, y, w, h], "area": area, "iscrowd": crowd,
                         "segmentation": {"size": [height, width], "counts": rle_counts(mask)}})
            n_dets = int(rng.choice([0, 1, 1, 1, 2, 3])) if not crowd else int(rng.integers(1, 4))
            for _ in range(n_dets):
                s = float(rng.choice([0.03, 0.1, 0.2, 0.35]))
                jx, jy = rng.normal(0, s * w), rng.normal(0, s * h)
                jw, jh = np.exp(rng.normal(0, s)), np.exp(rng.normal(0, s))
                dcat = cat if rng.random() > 0.1 else int(rng.choice(cat_ids))
                dets.append({"image_id": image_id, "category_id": dcat,
                             "bbox": [round(x + jx, 2), round(y + jy, 2),
                                      round(w * jw, 2), round(h * jh, 2)],
                             # Closer boxes score higher (on average), so AP spans (0, 1).
                             "score": round(float(np.clip(1.0 - 1.5 * s + rng.normal(0, 0.2), 0, 1)), 2)})
        n_background = 130 if image_id == 2 else int(rng.integers(0, 6))
        for _ in range(n_background):
            dets.append(random_det(rng, image_id, rng.choice(cat_ids), width, height))
    gt = {"info": {"description": f"coco_eval_check self-test {trial}"}, "licenses": [],
          "images": images,
          "categories": [{"id": c, "name": f"class{c}", "supercategory": ""} for c in cat_ids],
          "annotations": anns}
    rng.shuffle(dets)
    gt_path = os.path.join(directory, f"gt_{trial}.json")
    res_path = os.path.join(directory, f"results_{trial}.json")
    with open(gt_path, "w") as f:
        json.dump(gt, f)
    with open(res_path, "w") as f:
        json.dump(dets, f)
    return gt_path, res_path


def random_det(rng, image_id, cat, width, height):
    w = float(np.exp(rng.uniform(np.log(5), np.log(150))))
    h = w * float(rng.uniform(0.5, 2.0))
    return {"image_id": image_id, "category_id": int(cat),
            "bbox": [round(float(rng.uniform(-10, width)), 2), round(float(rng.uniform(-10, height)), 2),
                     round(w, 2), round(h, 2)],
            "score": round(float(rng.random()) * 0.8, 2)}


def compare(label, ref, ours, rows):
    """Appends (label, name, ref, ours, |diff|) rows; returns the largest difference."""
    worst = 0.0
    for name in NAMES:
        r, o = ref[name], ours.get(name)
        d = float("inf") if o is None else abs(r - o)
        worst = max(worst, d)
        rows.append((label, name, r, o, d))
    return worst


def print_table(rows, tolerance, only_bad=False):
    print(f"{'what':<22} {'stat':<10} {'pycocotools':>12} {'camsim':>12} {'|diff|':>10}")
    for label, name, r, o, d in rows:
        if only_bad and d <= tolerance:
            continue
        flag = "  <-- over tolerance" if d > tolerance else ""
        o_str = "missing" if o is None else f"{o:12.6f}"
        print(f"{label:<22} {name:<10} {r:12.6f} {o_str:>12} {d:10.2e}{flag}")


def self_test(args):
    worst = 0.0
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for trial in range(args.trials):
            rng = np.random.default_rng(args.seed + trial)
            gt_path, res_path = random_files(rng, d, trial)
            ref, _ = pycoco_stats(gt_path, res_path)
            run = subprocess.run([args.camsim_example, gt_path, res_path], capture_output=True, text=True)
            if run.returncode != 0:
                print(run.stderr, file=sys.stderr)
                raise SystemExit(f"{args.camsim_example} failed with exit code {run.returncode}")
            ours = json.loads(run.stdout)
            worst = max(worst, compare(f"trial {trial} overall", ref["overall"], ours["overall"], rows))
            for c, stats in ref["per_category"].items():
                got = ours["per_category"].get(str(c), {})
                worst = max(worst, compare(f"trial {trial} cat {c}", stats, got, rows))
            with open(gt_path) as f:
                gt = json.load(f)
            with open(res_path) as f:
                results = json.load(f)
            n_gt, n_dt = len(gt["annotations"]), len(results)
            for c in ref["per_category"]:
                r = voc_ap_reference(gt, results, c)
                o = ours["voc_ap50"].get(str(c))
                diff = float("inf") if o is None else abs(r - o)
                worst = max(worst, diff)
                rows.append((f"trial {trial} cat {c}", "voc_ap50", r, o, diff))
            print(f"trial {trial} (seed {args.seed + trial}): {n_gt} truths, {n_dt} detections")
    print_table([r for r in rows if "overall" in r[0] or r[1] == "voc_ap50"], args.tolerance)
    print_table(rows, args.tolerance, only_bad=True) if worst > args.tolerance else None
    print(f"max |camsim - reference| over {len(rows)} stats (pycocotools; voc_ap50: voc_ap_reference): "
          f"{worst:.3e} (tolerance {args.tolerance:g})")
    return worst


def metrics_mode(args):
    ref, names = pycoco_stats(args.gt, args.results)
    with open(args.metrics) as f:
        m = json.load(f)
    for key in args.key_path.split(".") if args.key_path else []:
        m = m[key]
    rows = []
    worst = compare("overall", ref["overall"], m["coco"], rows)
    for c, stats in ref["per_category"].items():
        name = names[c]
        got = m.get("per_category", {}).get(name, {}).get("coco")
        if got is None:
            if all(v == -1 for v in stats.values()):
                continue  # a category without truth: camsim may leave it out
            got = {}
        worst = max(worst, compare(f"category {name}", stats, got, rows))
    print_table(rows, args.tolerance)
    print(f"max |camsim - pycocotools| over {len(rows)} stats: {worst:.3e} (tolerance {args.tolerance:g})")
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--self-test", action="store_true")
    ap.add_argument("--camsim-example", help="the built examples/coco_eval binary")
    ap.add_argument("--seed", type=int, default=15)
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--gt")
    ap.add_argument("--results")
    ap.add_argument("--metrics")
    ap.add_argument("--key-path", default="metrics", help="dot-separated path to the metrics object")
    ap.add_argument("--tolerance", type=float, default=1e-4)
    args = ap.parse_args()
    if args.self_test:
        if not args.camsim_example:
            ap.error("--self-test needs --camsim-example")
        worst = self_test(args)
    elif args.gt and args.results and args.metrics:
        worst = metrics_mode(args)
    else:
        ap.error("give --self-test --camsim-example PATH, or --gt, --results and --metrics")
    sys.exit(0 if worst <= args.tolerance else 1)


if __name__ == "__main__":
    main()
