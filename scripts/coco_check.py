#!/usr/bin/env python3
"""Check a camsim COCO sequence against its instance maps, with pycocotools.

Usage: python coco_check.py SEQUENCE_DIR

SEQUENCE_DIR holds annotations.json (COCO detection + keypoints, compressed-RLE
segmentations, camsim_* extensions) and, for every image, the folder named by the
parent of its file_name (e.g. "frame_000000" for "frame_000000/image.png") holding
instance.png: 16-bit (or 8-bit) greyscale instance ids, 0 = background.

For every annotation it checks, exactly:
  - pycocotools' coco.annToMask(ann) == (instance.png == ann["camsim_instance_id"]);
  - ann["bbox"] == pycocotools.mask.toBbox(segmentation);
  - ann["area"] == the mask's pixel count (and pycocotools.mask.area);
  - the segmentation size is the image's [height, width];
  - keypoints: whole (x, y, v) triplets, as many as the category's keypoint names,
    v in {0, 1, 2}, v = 0 written as 0, 0, 0, labelled ones inside the image and equal
    to camsim_keypoints_px (u + 0.5, v + 0.5), num_keypoints == count of v > 0;
  - 0 <= camsim_visible_fraction <= 1;
and per category with keypoints: as many camsim_kpt_oks_sigmas as keypoint names, skeleton
pairs within 1..n, and pycocotools' COCOeval in keypoint mode, run per category
(params.catIds = [id], params.kpt_oks_sigmas = the category's camsim_kpt_oks_sigmas) with
the truth itself as the detections (score 1), gives AP = 1. Categories differ in their
keypoint counts, so one evaluation over all categories cannot run (COCOeval has one
sigma array); this is the per-category recipe of docs/ground-truth.md.

Prints one summary line (and one line per problem, naming the image, the annotation
id and what differed) and exits 0 when everything matches, 1 on any mismatch, 2 on a
usage error. Requirements: numpy, pycocotools, pypng (see NOTES.md).
"""

import contextlib
import io
import os
import sys

import numpy as np
import png
from pycocotools import mask as mask_utils
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval


def read_instance_png(path):
    """The raw grey values of a greyscale PNG (no alpha, no palette) as a uint16 array."""
    width, height, rows, info = png.Reader(filename=path).read()
    if not info.get("greyscale") or info.get("alpha") or info.get("palette"):
        raise ValueError(f"{path}: not a plain greyscale PNG (instance ids must be grey values)")
    return np.vstack([np.asarray(r, dtype=np.uint16) for r in rows]).reshape(height, width)


def check_keypoints(ann, img, category, problems, where):
    kp = ann.get("keypoints", [])
    if len(kp) % 3:
        problems.append(f"{where}: {len(kp)} keypoint values are not whole triplets")
        return
    triplets = np.asarray(kp, dtype=np.float64).reshape(-1, 3)
    names = category.get("keypoints", []) if category else []
    if len(triplets) and len(triplets) != len(names):
        problems.append(f"{where}: {len(triplets)} keypoints but the category names {len(names)}")
    v = triplets[:, 2]
    if not np.isin(v, (0, 1, 2)).all():
        problems.append(f"{where}: keypoint visibilities {sorted(set(v.tolist()))} not in {{0, 1, 2}}")
    if (triplets[v == 0] != 0).any():
        problems.append(f"{where}: a keypoint with v = 0 is not written as 0, 0, 0")
    labelled = triplets[v > 0]
    x, y = labelled[:, 0], labelled[:, 1]
    if ((x < 0) | (x >= img["width"]) | (y < 0) | (y >= img["height"])).any():
        problems.append(f"{where}: a labelled keypoint lies outside the image")
    if ann.get("num_keypoints", 0) != int((v > 0).sum()):
        problems.append(f"{where}: num_keypoints {ann.get('num_keypoints')} but {int((v > 0).sum())} have v > 0")
    px = ann.get("camsim_keypoints_px")
    if px is not None:
        px = np.asarray(px, dtype=np.float64).reshape(-1, 3)
        if len(px) > len(triplets):
            problems.append(f"{where}: {len(px)} camsim_keypoints_px but {len(triplets)} keypoints")
        else:
            idx = np.nonzero(v[: len(px)] > 0)[0]
            want = px[idx, :2] + 0.5
            if not np.array_equal(triplets[idx, :2], want):
                problems.append(f"{where}: keypoints are not camsim_keypoints_px + 0.5")
            if (v[len(px):] > 0).any():
                problems.append(f"{where}: a padding keypoint (beyond camsim_keypoints_px) is labelled")


def check_annotation(coco, ann, seq_dir, instance_cache, problems):
    img = coco.imgs.get(ann["image_id"])
    where = f"annotation {ann['id']} (image {ann['image_id']})"
    if img is None:
        problems.append(f"{where}: image_id is not in images")
        return
    where = f"annotation {ann['id']} (image {img['id']} {img['file_name']})"
    frame_dir = os.path.dirname(img["file_name"])
    path = os.path.join(seq_dir, frame_dir, "instance.png")
    if path not in instance_cache:
        try:
            instance_cache[path] = read_instance_png(path)
        except (OSError, ValueError, png.Error) as e:
            instance_cache[path] = e
    inst = instance_cache[path]
    if isinstance(inst, Exception):
        problems.append(f"{where}: cannot read {path}: {inst}")
        return
    h, w = img["height"], img["width"]
    if inst.shape != (h, w):
        problems.append(f"{where}: {path} is {inst.shape[1]} x {inst.shape[0]}, the image entry says {w} x {h}")
        return
    seg = ann["segmentation"]
    if not isinstance(seg, dict) or list(seg.get("size", [])) != [h, w]:
        problems.append(f"{where}: segmentation is not an RLE of size [{h}, {w}]")
        return
    rle = coco.annToRLE(ann)
    mask = coco.annToMask(ann).astype(bool)
    want = inst == ann["camsim_instance_id"]
    if not np.array_equal(mask, want):
        diff = int((mask != want).sum())
        problems.append(f"{where}: mask differs from instance.png == {ann['camsim_instance_id']} at {diff} pixels")
    box = mask_utils.toBbox(rle).tolist()
    if [float(b) for b in ann["bbox"]] != box:
        problems.append(f"{where}: bbox {ann['bbox']} but toBbox gives {box}")
    area = int(mask.sum())
    if ann["area"] != area or int(mask_utils.area(rle)) != area:
        problems.append(f"{where}: area {ann['area']} but the mask has {area} pixels")
    if ann.get("iscrowd", 0) != 0:
        problems.append(f"{where}: iscrowd is {ann['iscrowd']}, camsim writes 0")
    vf = ann.get("camsim_visible_fraction", 0.0)
    if not 0.0 <= vf <= 1.0:
        problems.append(f"{where}: camsim_visible_fraction {vf} is outside [0, 1]")
    check_keypoints(ann, img, coco.cats.get(ann["category_id"]), problems, where)


def check_keypoint_eval(coco, problems):
    """Per category with keypoints: sigmas and skeleton well-formed, and COCOeval's keypoint
    mode with the truth as detections scores AP = 1. Returns the categories evaluated."""
    evaluated = []
    for cat in coco.loadCats(coco.getCatIds()):
        names = cat.get("keypoints", [])
        where = f"category {cat['id']} ({cat['name']})"
        sigmas = cat.get("camsim_kpt_oks_sigmas", [])
        if len(sigmas) != len(names):
            problems.append(f"{where}: {len(sigmas)} camsim_kpt_oks_sigmas for {len(names)} keypoints")
            continue
        if any(not (1 <= a <= len(names) and 1 <= b <= len(names)) for a, b in cat.get("skeleton", [])):
            problems.append(f"{where}: a skeleton pair names a keypoint outside 1..{len(names)}")
        if not names:
            continue
        anns = [a for a in coco.loadAnns(coco.getAnnIds(catIds=[cat["id"]])) if a.get("num_keypoints", 0) > 0]
        if not anns:
            continue
        dets = [{"image_id": a["image_id"], "category_id": a["category_id"], "keypoints": a["keypoints"],
                 "score": 1.0} for a in anns]
        with contextlib.redirect_stdout(io.StringIO()):  # COCOeval prints progress and tables
            dt = coco.loadRes(dets)
            ev = COCOeval(coco, dt, "keypoints")
            ev.params.catIds = [cat["id"]]
            ev.params.kpt_oks_sigmas = np.asarray(sigmas, dtype=np.float64)
            ev.evaluate()
            ev.accumulate()
            ev.summarize()
        ap = float(ev.stats[0])
        if abs(ap - 1.0) > 1e-9:
            problems.append(f"{where}: keypoint AP of the truth against itself is {ap}, expected 1")
        evaluated.append(f"{cat['name']} ({len(names)} keypoints, {len(anns)} annotations): AP {ap:.3f}")
    return evaluated


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    seq_dir = argv[1]
    ann_path = os.path.join(seq_dir, "annotations.json")
    if not os.path.isfile(ann_path):
        print(f"coco_check: {ann_path}: no such file", file=sys.stderr)
        return 2
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # COCO() prints progress
            coco = COCO(ann_path)
    except Exception as e:  # pycocotools raises bare exceptions and asserts on bad files
        print(f"coco_check: {ann_path}: cannot load: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    problems, cache = [], {}
    for ann in coco.dataset.get("annotations", []):
        try:
            check_annotation(coco, ann, seq_dir, cache, problems)
        except Exception as e:  # a malformed annotation must not stop the other checks
            problems.append(f"annotation {ann.get('id')}: cannot check: {type(e).__name__}: {e}")
    try:
        evaluated = check_keypoint_eval(coco, problems)
    except Exception as e:  # pycocotools raises on files its keypoint mode cannot take
        evaluated = []
        problems.append(f"keypoint evaluation per category failed: {type(e).__name__}: {e}")
    for p in problems:
        print(p)
    for e in evaluated:
        print(f"coco_check: keypoint evaluation per category: {e}")
    n_img, n_ann = len(coco.imgs), len(coco.anns)
    verdict = "OK" if not problems else f"{len(problems)} mismatches"
    print(f"coco_check: {seq_dir}: {n_img} images, {n_ann} annotations, {len(coco.cats)} categories: {verdict}")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
