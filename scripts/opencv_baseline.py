#!/usr/bin/env python3
"""OpenCV's classical detectors on a camsim dataset, written in camsim's prediction formats.

Usage: opencv_baseline.py --dataset DIR --out PRED [--tasks edges,corners,...]
                          [--queries QUERIES.json] [--flow-method farneback|dis] [--threads 2]

The baseline that `camsim eval TASK --dataset DIR --predictions PRED` scores against camsim's
own algorithms (scripts/opencv_check.py runs both and compares the headlines). The formats,
frame discovery and pairing are those of docs/evaluation.md: every folder `frame_NNNNNN` below
DIR holding image.png, truth.exr and labels.json is a frame; its predictions go to PRED/KEY/;
the pairs are consecutive frames (in key order) of one folder. Images are read with
cv2.IMREAD_GRAYSCALE (8-bit); OpenCV's pixel coordinates are camsim's (centre of the top-left
pixel at (0, 0)), so every position is written unchanged.

What each task runs (the usual OpenCV recipe; every choice is an option below):

  edges       cv2.Canny is binary, so the soft map is made the BSDS way: Canny (L2gradient,
              aperture 3, low = high / 2) on the image blurred with a Gaussian of sigma 1 px
              (radius ceil(3 sigma), reflect-101: Canny's own smoothing, which cv2.Canny
              leaves out) at every high threshold t = 5, 10, ..., 255. edges.png (8-bit) holds,
              per pixel, the highest t at which it is still an edge (0 = never), so
              thresholding the PNG at >= t reproduces Canny at high threshold t exactly
              (Canny's edge sets shrink as both thresholds grow; the script counts violations).
  corners     cv2.goodFeaturesToTrack(useHarrisDetector, k 0.04, blockSize 3, qualityLevel
              0.01, minDistance 5, no count limit), refined by cv2.cornerSubPix (window 11 x 11,
              40 iterations or 0.001 px); score = cv2.cornerHarris (blockSize 3, ksize 3,
              k 0.04) at the detected integer pixel (the response goodFeaturesToTrack ranks).
  blobs       cv2.SimpleBlobDetector with its default parameters except filterByColor = False
              (the defaults find dark blobs only; camsim's disc truth has any shade).
              KeyPoint.size is a diameter, so radius = size / 2 and
              sigma_px = radius / sqrt(2) = size / (2 sqrt 2). SimpleBlobDetector sets no
              response, so blobs.csv has no score column (header x,y,sigma_px).
  matches     cv2.SIFT_create() (defaults) per frame, cv2.BFMatcher(NORM_L2).knnMatch k = 2,
              Lowe's ratio test at 0.8 -> matches.csv for the pair (KEY, next); keypoints.csv
              holds each frame's SIFT keypoint positions (duplicates from multiple
              orientations removed).
  homography  for each planar object of frame KEY (labels.json homography_to_next not null):
              the ratio-test matches whose KEY point lies in the object's mask (instance.png,
              16-bit, at the rounded position), cv2.findHomography(RANSAC, 3.0 px); at least
              4 matches, else the object gets no prediction -> homography.json.
  lines       cv2.Canny (blurred as for edges, thresholds 50 / 100, L2gradient) then
              cv2.HoughLines(rho 1 px, theta 1 deg, threshold 30 votes at 320 x 240, scaled
              with the image diagonal) -> lines.json, (rho, theta) as returned.
  template    for each query of QUERIES.json (written by `camsim eval template`): the size x
              size patch of frame centred at (x, y), cv2.matchTemplate over the next frame
              (TM_CCOEFF_NORMED), cv2.minMaxLoc, then a 1D parabola through the maximum and
              its two neighbours in x and in y (camsim's refinement); centre = location +
              offset + (size - 1) / 2 -> template.json in the query frame's folder.
  tracks      for each sequence (a folder of frames holding the track truth tracks.npz, from
              `camsim render` / `camsim generate`), its query points by TAP-Vid's protocol:
              each point starts at its query frame query_points[n, 0] at (x, y) =
              (query_points[n, 2], query_points[n, 1]) and is followed frame by frame forward
              to the last frame and backward to frame 0 with cv2.calcOpticalFlowPyrLK
              (winSize 15 x 15 = camsim's 7 px half window, maxLevel 3 = 4 levels as
              camsim's, criteria 30 iterations or 0.01 px, no initial guess), every point
              live at a frame in one call. A step is kept when status = 1, the position lies
              inside [0, w - 1] x [0, h - 1] (camsim's LeftImage end), and the point tracked
              back (the same call from b to a, from no guess) returns within --fb-max-px
              (default 1 px: Kalal et al.'s forward-backward check, camsim's default).
              Once lost in a direction a point stays lost (occluded = True) there, at its last
              good position; at the query frame it is the query, visible. -> SEQ/tracks.npz
              (np.savez_compressed: tracks [N, T, 2] float32 (x, y), occluded [N, T] bool, N
              in the truth's order). A sequence without tracks.npz gets no prediction (said).
  flow        for every pair (frame KEY, next): forward flow from KEY to next on the grey
              images, one method per predictions folder (--flow-method):
                farneback  cv2.calcOpticalFlowFarneback(pyr_scale 0.5, levels 3, winsize 15,
                           iterations 3, poly_n 5, poly_sigma 1.2, flags 0) (OpenCV's
                           documented example values);
                dis        cv2.DISOpticalFlow_create(DISOPTICAL_FLOW_PRESET_MEDIUM).calc.
              -> KEY/flow.flo (Middlebury: float32 202021.25, int32 width, int32 height, then
              u, v interleaved float32 row by row; u right, v down, pixels).

cv2.setNumThreads(--threads, default 2: camsim's benchmark setting). Prints one line per task.
Exit status: 0 done, 2 bad usage or unreadable input (message names the file).
"""

import argparse
import csv
import json
import math
import os
import sys

try:
    import cv2
    import numpy as np
except ImportError as e:  # a clear message instead of a traceback
    sys.exit(f"opencv_baseline.py: {e}; install scripts/requirements.txt (opencv-python-headless, numpy)")

TASKS = ("edges", "corners", "blobs", "matches", "homography", "lines", "template", "tracks", "flow")
FLOW_METHODS = ("farneback", "dis")
TRACK_TRUTH = "tracks.npz"  # the sequence's track truth (and the prediction's file name)
FLO_MAGIC = 202021.25  # Middlebury .flo tag
FRAME_FILES = ("image.png", "truth.exr", "labels.json")


class UsageError(Exception):
    """Bad arguments or unreadable input: exit status 2 with the message."""


# ---------------------------------------------------------------------------------------------
# Dataset


def find_frames(dataset):
    """Frames as docs/evaluation.md defines them (camsim's src/eval/dataset.rs walk): folders
    named frame_* holding image.png, truth.exr and labels.json, not looked into further; other
    folders (except `eval`, camsim's default output) searched up to 8 levels down.
    Returns {key: folder}, key = path relative to DIR with `/`, sorted by key."""
    frames = {}

    def walk(folder, depth):
        if depth > 8:
            return
        try:
            subs = sorted(e.path for e in os.scandir(folder) if e.is_dir())
        except OSError:
            return
        for sub in subs:
            name = os.path.basename(sub)
            if name.startswith("frame_") and all(os.path.isfile(os.path.join(sub, f)) for f in FRAME_FILES):
                frames[os.path.relpath(sub, dataset).replace(os.sep, "/")] = sub
            elif name != "eval":
                walk(sub, depth + 1)

    walk(dataset, 0)
    return dict(sorted(frames.items()))


def frame_pairs(keys):
    """Consecutive frames in key order that share a folder: [(key_a, key_b)] (camsim's pairs)."""
    keys = list(keys)
    return [(a, b) for a, b in zip(keys, keys[1:]) if os.path.dirname(a) == os.path.dirname(b)]


class Dataset:
    def __init__(self, root):
        self.root = root
        self.frames = find_frames(root)
        self.pairs = frame_pairs(self.frames)
        self._grey = {}
        self._labels = {}

    def grey(self, key):
        if key not in self._grey:
            path = os.path.join(self.frames[key], "image.png")
            img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
            if img is None:
                raise UsageError(f"{path}: cannot read the image")
            self._grey[key] = img
        return self._grey[key]

    def labels(self, key):
        if key not in self._labels:
            path = os.path.join(self.frames[key], "labels.json")
            try:
                with open(path) as f:
                    self._labels[key] = json.load(f)
            except (OSError, ValueError) as e:
                raise UsageError(f"{path}: {e}")
        return self._labels[key]

    def instance(self, key):
        """instance.png (16-bit ids), or None with a message when it is missing."""
        path = os.path.join(self.frames[key], "instance.png")
        if not os.path.exists(path):
            return None
        ids = cv2.imread(path, cv2.IMREAD_UNCHANGED)
        if ids is None or ids.ndim != 2:
            raise UsageError(f"{path}: expected a 16-bit single-channel PNG")
        return ids


def out_dir(args, key):
    d = os.path.join(args.out, *key.split("/"))
    os.makedirs(d, exist_ok=True)
    return d


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")


def fmt(v):
    return f"{float(v):.4f}"


def gaussian(img, sigma):
    """Gaussian blur with camsim's radius ceil(3 sigma) and reflect-101 borders."""
    if sigma <= 0:
        return img
    r = max(1, math.ceil(3 * sigma))
    return cv2.GaussianBlur(img, (2 * r + 1, 2 * r + 1), sigma, sigmaY=sigma, borderType=cv2.BORDER_REFLECT_101)


# ---------------------------------------------------------------------------------------------
# Tasks


def task_edges(ds, args):
    ladder = list(range(args.canny_step, 256, args.canny_step))
    violations = 0
    for key in ds.frames:
        img = gaussian(ds.grey(key), args.canny_sigma)
        level = np.zeros(img.shape, np.uint8)
        previous = None
        for t in ladder:  # ascending, so the last write is the highest t
            e = cv2.Canny(img, t / 2.0, float(t), apertureSize=3, L2gradient=True) > 0
            if previous is not None:
                violations += int(np.count_nonzero(e & ~previous))
            level[e] = t
            previous = e
        cv2.imwrite(os.path.join(out_dir(args, key), "edges.png"), level)
    note = "" if violations == 0 else f"; WARNING: {violations} pixel(s) edge at t but not below (non-nested)"
    return (f"edges.png x {len(ds.frames)} (value = highest Canny high threshold still an edge, "
            f"{len(ladder)} levels {ladder[0]}..{ladder[-1]}, low = high/2, L2, aperture 3, "
            f"blur sigma {args.canny_sigma}){note}")


def task_corners(ds, args):
    total = 0
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 0.001)
    for key in ds.frames:
        img = ds.grey(key)
        pts = cv2.goodFeaturesToTrack(img, maxCorners=0, qualityLevel=0.01, minDistance=5, blockSize=3,
                                      useHarrisDetector=True, k=0.04)
        rows = []
        if pts is not None and len(pts):
            response = cv2.cornerHarris(img, blockSize=3, ksize=3, k=0.04)
            ij = np.rint(pts.reshape(-1, 2)).astype(int)
            scores = response[ij[:, 1], ij[:, 0]]
            refined = cv2.cornerSubPix(img, pts.astype(np.float32).copy(), (args.subpix_half, args.subpix_half),
                                       (-1, -1), criteria).reshape(-1, 2)
            rows = [(fmt(x), fmt(y), f"{float(s):.6g}") for (x, y), s in zip(refined, scores)]
        write_csv(os.path.join(out_dir(args, key), "corners.csv"), ["x", "y", "score"], rows)
        total += len(rows)
    return (f"corners.csv x {len(ds.frames)} ({total} corners: goodFeaturesToTrack Harris k 0.04, quality 0.01, "
            f"minDistance 5, blockSize 3, cornerSubPix {2 * args.subpix_half + 1}x{2 * args.subpix_half + 1}; "
            f"score = cornerHarris)")


def task_blobs(ds, args):
    params = cv2.SimpleBlobDetector_Params()
    params.filterByColor = False
    detector = cv2.SimpleBlobDetector_create(params)
    total = 0
    for key in ds.frames:
        kps = detector.detect(ds.grey(key))
        rows = [(fmt(k.pt[0]), fmt(k.pt[1]), fmt(k.size / (2 * math.sqrt(2)))) for k in kps]
        write_csv(os.path.join(out_dir(args, key), "blobs.csv"), ["x", "y", "sigma_px"], rows)
        total += len(rows)
    return (f"blobs.csv x {len(ds.frames)} ({total} blobs: SimpleBlobDetector defaults, filterByColor off; "
            f"sigma_px = size / (2 sqrt 2))")


class Sift:
    """SIFT keypoints and descriptors per frame, and the ratio-test matches per pair (cached:
    matches and homography share them)."""

    def __init__(self, ds, ratio):
        self.ds = ds
        self.ratio = ratio
        self.sift = cv2.SIFT_create()
        self.matcher = cv2.BFMatcher(cv2.NORM_L2)
        self._features = {}
        self._matches = {}

    def features(self, key):
        if key not in self._features:
            kps, desc = self.sift.detectAndCompute(self.ds.grey(key), None)
            self._features[key] = (kps, desc)
        return self._features[key]

    def matches(self, a, b):
        """(N, 4) float array of x_a, y_a, x_b, y_b."""
        if (a, b) not in self._matches:
            ka, da = self.features(a)
            kb, db = self.features(b)
            rows = []
            if da is not None and db is not None and len(da) and len(db) >= 2:
                for pair in self.matcher.knnMatch(da, db, k=2):
                    if len(pair) == 2 and pair[0].distance < self.ratio * pair[1].distance:
                        m = pair[0]
                        rows.append(ka[m.queryIdx].pt + kb[m.trainIdx].pt)
            self._matches[(a, b)] = np.array(rows, np.float64).reshape(-1, 4)
        return self._matches[(a, b)]


def task_matches(ds, args):
    sift = args.sift
    n_kp = n_m = 0
    for key in ds.frames:
        kps, _ = sift.features(key)
        unique = sorted({(k.pt[0], k.pt[1]) for k in kps})
        write_csv(os.path.join(out_dir(args, key), "keypoints.csv"), ["x", "y"], [(fmt(x), fmt(y)) for x, y in unique])
        n_kp += len(unique)
    for a, b in ds.pairs:
        m = sift.matches(a, b)
        write_csv(os.path.join(out_dir(args, a), "matches.csv"), ["x_a", "y_a", "x_b", "y_b"],
                  [[fmt(v) for v in row] for row in m])
        n_m += len(m)
    return (f"matches.csv x {len(ds.pairs)} pair(s) ({n_m} matches: SIFT, BFMatcher L2 knn 2, ratio {args.ratio}), "
            f"keypoints.csv x {len(ds.frames)} ({n_kp} keypoints)")


def task_homography(ds, args):
    sift = args.sift
    n_obj = n_fit = 0
    notes = []
    for a, b in ds.pairs:
        planar = [o for o in ds.labels(a).get("objects", []) if o.get("homography_to_next") is not None]
        out = []
        ids = ds.instance(a) if planar else None
        if planar and ids is None:
            notes.append(f"{a}: no instance.png, its {len(planar)} planar object(s) skipped")
            planar = []
        m = sift.matches(a, b)
        for o in planar:
            n_obj += 1
            inside = np.zeros(len(m), bool)
            if len(m):
                x = np.clip(np.rint(m[:, 0]).astype(int), 0, ids.shape[1] - 1)
                y = np.clip(np.rint(m[:, 1]).astype(int), 0, ids.shape[0] - 1)
                inside = ids[y, x] == int(o["instance_id"])
            sel = m[inside]
            if len(sel) < 4:
                continue
            H, _ = cv2.findHomography(sel[:, :2], sel[:, 2:], cv2.RANSAC, args.ransac_px)
            if H is None:
                continue
            out.append({"instance_id": int(o["instance_id"]), "H": [[float(v) for v in row] for row in H]})
            n_fit += 1
        write_json(os.path.join(out_dir(args, a), "homography.json"), {"homographies": out})
    line = (f"homography.json x {len(ds.pairs)} pair(s) ({n_fit} of {n_obj} planar object(s) fitted: "
            f"SIFT matches in the mask, findHomography RANSAC {args.ransac_px} px, >= 4 matches)")
    return "; ".join([line] + notes)


def task_lines(ds, args):
    total = 0
    votes_used = set()
    for key in ds.frames:
        img = gaussian(ds.grey(key), args.canny_sigma)
        h, w = img.shape
        votes = max(1, round(args.hough_votes * math.hypot(w, h) / 400.0))  # 400 = diagonal of 320 x 240
        votes_used.add(votes)
        edges = cv2.Canny(img, args.lines_low, args.lines_high, apertureSize=3, L2gradient=True)
        found = cv2.HoughLines(edges, 1, np.pi / 180, votes)
        lines = [] if found is None else [{"rho_px": float(r), "theta_rad": float(t)} for r, t in found[:, 0, :2]]
        write_json(os.path.join(out_dir(args, key), "lines.json"), {"lines": lines})
        total += len(lines)
    return (f"lines.json x {len(ds.frames)} ({total} lines: Canny {args.lines_low:g}/{args.lines_high:g} L2 "
            f"blur sigma {args.canny_sigma}, HoughLines 1 px, 1 deg, {sorted(votes_used)} votes)")


def parabola(left, centre, right):
    """Offset of the vertex of the parabola through (-1, left), (0, centre), (1, right); 0 when
    the three points do not make a maximum."""
    d = left - 2 * centre + right
    if not np.isfinite(d) or d >= 0:
        return 0.0
    return float(np.clip(0.5 * (left - right) / d, -0.5, 0.5))


def load_queries(path):
    try:
        with open(path) as f:
            doc = json.load(f)
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror} (write it with `camsim eval template --dataset DIR --out O`: "
                         f"O/queries.json)")
    except ValueError as e:
        raise UsageError(f"{path}: not JSON: {e}")
    queries = doc.get("queries") if isinstance(doc, dict) else None
    if not isinstance(queries, list):
        raise UsageError(f'{path}: expected {{"queries": [...]}}')
    for i, q in enumerate(queries):
        missing = [k for k in ("query", "frame", "next", "x", "y", "size") if k not in q]
        if missing:
            raise UsageError(f"{path}: query {i} lacks {missing}")
    return queries


def task_template(ds, args):
    queries = load_queries(args.queries)
    by_frame = {}
    skipped = []
    for q in queries:
        if q["frame"] not in ds.frames or q["next"] not in ds.frames:
            skipped.append(f"query {q['query']}: frame {q['frame']} or {q['next']} not in the dataset")
            continue
        a, b = ds.grey(q["frame"]), ds.grey(q["next"])
        size, x, y = int(q["size"]), int(round(q["x"])), int(round(q["y"]))
        half = (size - 1) // 2
        if size % 2 == 0 or x - half < 0 or y - half < 0 or x + half >= a.shape[1] or y + half >= a.shape[0] \
                or size > b.shape[0] or size > b.shape[1]:
            skipped.append(f"query {q['query']}: the {size} x {size} patch at ({x}, {y}) leaves the image")
            continue
        patch = a[y - half:y + half + 1, x - half:x + half + 1]
        r = np.nan_to_num(cv2.matchTemplate(b, patch, cv2.TM_CCOEFF_NORMED), nan=-1.0)
        _, _, _, (mx, my) = cv2.minMaxLoc(r)
        dx = parabola(r[my, mx - 1], r[my, mx], r[my, mx + 1]) if 0 < mx < r.shape[1] - 1 else 0.0
        dy = parabola(r[my - 1, mx], r[my, mx], r[my + 1, mx]) if 0 < my < r.shape[0] - 1 else 0.0
        by_frame.setdefault(q["frame"], []).append(
            {"query": q["query"], "x": mx + dx + (size - 1) / 2, "y": my + dy + (size - 1) / 2})
    for key, matches in by_frame.items():
        write_json(os.path.join(out_dir(args, key), "template.json"), {"matches": matches})
    line = (f"template.json x {len(by_frame)} frame(s) ({sum(map(len, by_frame.values()))} of {len(queries)} "
            f"queries: matchTemplate TM_CCOEFF_NORMED + parabolic sub-pixel)")
    if skipped:
        line += f"; skipped {len(skipped)}: " + "; ".join(skipped[:3]) + (" ..." if len(skipped) > 3 else "")
    return line


# ---------------------------------------------------------------------------------------------
# Tracks and flow


def sequences(ds):
    """Runs of frames in one folder, as camsim's eval walks them: [(seq key, folder, [frame keys])],
    seq key "" for frames in DIR itself (a `camsim render` output)."""
    out = []
    for key in ds.frames:
        parent = os.path.dirname(key)
        if out and out[-1][0] == parent:
            out[-1][2].append(key)
        else:
            folder = os.path.join(ds.root, *parent.split("/")) if parent else ds.root
            out.append((parent, folder, [key]))
    return out


def read_queries(path):
    """query_points [N, 3] (frame, y, x) of a tracks.npz, as float64."""
    try:
        with np.load(path) as z:
            q = np.asarray(z["query_points"], np.float64)
    except (OSError, ValueError, KeyError) as e:
        raise UsageError(f"{path}: cannot read query_points ({type(e).__name__}: {e})")
    if q.ndim != 2 or q.shape[1] != 3:
        raise UsageError(f"{path}: query_points has shape {q.shape}, expected [N, 3]")
    return q


def lk_step(a, b, pts, args):
    """Track pts [M, 2] float32 from grey image a to b: (new positions [M, 2], kept [M] bool)
    with the status, inside-the-image and forward-backward checks of the tracks task."""
    p0 = pts.reshape(-1, 1, 2).astype(np.float32)
    lk = dict(winSize=(args.lk_window, args.lk_window), maxLevel=args.lk_max_level, criteria=args.lk_criteria)
    p1, st1, _ = cv2.calcOpticalFlowPyrLK(a, b, p0, None, **lk)
    back, st2, _ = cv2.calcOpticalFlowPyrLK(b, a, p1, None, **lk)
    p1, back = p1.reshape(-1, 2), back.reshape(-1, 2)
    h, w = b.shape
    with np.errstate(invalid="ignore"):
        fb = np.linalg.norm(back - pts, axis=1)
        kept = ((st1.ravel() == 1) & (st2.ravel() == 1) & np.isfinite(p1).all(axis=1)
                & (p1[:, 0] >= 0) & (p1[:, 0] <= w - 1) & (p1[:, 1] >= 0) & (p1[:, 1] <= h - 1)
                & (fb <= args.fb_max_px))
    return p1, kept


def track_queries(frames, queries, args):
    """TAP-Vid protocol on grey frames [T] for queries [N, 3] (frame, y, x): (tracks [N, T, 2]
    float32, occluded [N, T] bool, lost steps forward + backward)."""
    n, t_count = len(queries), len(frames)
    qf = np.rint(queries[:, 0]).astype(int)
    qxy = queries[:, [2, 1]].astype(np.float32)
    tracks = np.repeat(qxy[:, None, :], t_count, axis=1)
    occluded = np.ones((n, t_count), bool)
    inside = (qf >= 0) & (qf < t_count)
    occluded[np.flatnonzero(inside), qf[inside]] = False
    lost = 0
    for step in (1, -1):
        live = np.zeros(n, bool)
        pos = qxy.copy()
        order = range(t_count) if step == 1 else range(t_count - 1, -1, -1)
        for t in order:
            live |= inside & (qf == t)  # points join at their query frame
            nxt = t + step
            if not 0 <= nxt < t_count or not live.any():
                continue
            idx = np.flatnonzero(live)
            p1, kept = lk_step(frames[t], frames[nxt], pos[idx], args)
            good, bad = idx[kept], idx[~kept]
            pos[good] = p1[kept]
            tracks[good, nxt] = p1[kept]
            occluded[good, nxt] = False
            # lost: stays lost in this direction, at its last good position (pos unchanged)
            tracks[bad, nxt] = pos[bad]
            live[bad] = False
            lost += len(bad)
        # the frames after a loss in this direction keep the last good position
        for i in range(n):
            if not inside[i]:
                continue
            rng = range(qf[i] + step, t_count if step == 1 else -1, step)
            last = tracks[i, qf[i]]
            for t in rng:
                if occluded[i, t]:
                    tracks[i, t] = last
                else:
                    last = tracks[i, t]
    return tracks.astype(np.float32), occluded, lost


def task_tracks(ds, args):
    n_seq = n_pts = n_lost = 0
    notes = []
    for seq, folder, keys in sequences(ds):
        truth = os.path.join(folder, TRACK_TRUTH)
        label = seq or "."
        if not os.path.isfile(truth):
            notes.append(f"{label}: no {TRACK_TRUTH} (render with the ground truth on), no prediction")
            continue
        queries = read_queries(truth)
        frames = [ds.grey(k) for k in keys]
        tracks, occluded, lost = track_queries(frames, queries, args)
        d = os.path.join(args.out, *seq.split("/")) if seq else args.out
        os.makedirs(d, exist_ok=True)
        np.savez_compressed(os.path.join(d, TRACK_TRUTH), tracks=tracks, occluded=occluded)
        n_seq += 1
        n_pts += len(queries)
        n_lost += lost
    line = (f"tracks.npz x {n_seq} sequence(s) ({n_pts} query points, {n_lost} lost in a step: "
            f"calcOpticalFlowPyrLK {args.lk_window}x{args.lk_window}, maxLevel {args.lk_max_level}, "
            f"{args.lk_criteria[1]} it / {args.lk_criteria[2]} px, forward-backward <= {args.fb_max_px:g} px)")
    return "; ".join([line] + notes)


def write_flo(path, flow):
    """Middlebury .flo of flow [H, W, 2] (u, v) float32."""
    flow = np.ascontiguousarray(flow, np.float32)
    h, w = flow.shape[:2]
    with open(path, "wb") as f:
        np.array([FLO_MAGIC], np.float32).tofile(f)
        np.array([w, h], np.int32).tofile(f)
        flow.tofile(f)


def flow_function(method):
    """(flow of grey uint8 images a -> b as [H, W, 2] float32, its description)."""
    if method == "farneback":
        return (lambda a, b: cv2.calcOpticalFlowFarneback(a, b, None, 0.5, 3, 15, 3, 5, 1.2, 0),
                "calcOpticalFlowFarneback pyr_scale 0.5, levels 3, winsize 15, iterations 3, poly_n 5, "
                "poly_sigma 1.2")
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    return (lambda a, b: dis.calc(a, b, None), "DISOpticalFlow PRESET_MEDIUM")


def task_flow(ds, args):
    fn, what = flow_function(args.flow_method)
    for a, b in ds.pairs:
        write_flo(os.path.join(out_dir(args, a), "flow.flo"), fn(ds.grey(a), ds.grey(b)))
    return f"flow.flo x {len(ds.pairs)} pair(s) ({args.flow_method}: {what})"


RUN = {"edges": task_edges, "corners": task_corners, "blobs": task_blobs, "matches": task_matches,
       "homography": task_homography, "lines": task_lines, "template": task_template,
       "tracks": task_tracks, "flow": task_flow}


def parse_args(argv):
    ap = argparse.ArgumentParser(
        description="Run OpenCV's classical detectors on a camsim dataset and write the predictions in "
                    "camsim's formats (docs/evaluation.md), for `camsim eval TASK --predictions PRED`.",
        epilog="The module docstring lists the exact OpenCV calls and parameters of each task.")
    ap.add_argument("--dataset", required=True, help="dataset folder (camsim render / generate output)")
    ap.add_argument("--out", required=True, help="predictions folder PRED (PRED/KEY/ per frame; created)")
    ap.add_argument("--tasks", default=None,
                    help=f"comma-separated subset of {','.join(TASKS)} (default: all; template only "
                         f"with --queries)")
    ap.add_argument("--queries", help="queries.json of `camsim eval template` (needed for the template task)")
    ap.add_argument("--threads", type=int, default=2, help="cv2.setNumThreads (default 2)")
    ap.add_argument("--canny-step", type=int, default=5,
                    help="edges: Canny high thresholds step, step..255 (default 5: 51 levels)")
    ap.add_argument("--canny-sigma", type=float, default=1.0,
                    help="edges, lines: Gaussian blur before Canny, px (default 1.0; 0 = none)")
    ap.add_argument("--subpix-half", type=int, default=5,
                    help="corners: cornerSubPix half window (default 5: 11 x 11)")
    ap.add_argument("--ratio", type=float, default=0.8, help="matches: Lowe ratio (default 0.8)")
    ap.add_argument("--ransac-px", type=float, default=3.0, help="homography: RANSAC threshold, px (default 3)")
    ap.add_argument("--lines-low", type=float, default=50.0, help="lines: Canny low threshold (default 50)")
    ap.add_argument("--lines-high", type=float, default=100.0, help="lines: Canny high threshold (default 100)")
    ap.add_argument("--hough-votes", type=int, default=30,
                    help="lines: HoughLines votes at 320 x 240, scaled with the diagonal (default 30)")
    ap.add_argument("--lk-window", type=int, default=15,
                    help="tracks: calcOpticalFlowPyrLK winSize (default 15: camsim's 7 px half window)")
    ap.add_argument("--lk-max-level", type=int, default=3,
                    help="tracks: calcOpticalFlowPyrLK maxLevel (default 3: 4 levels, as camsim's)")
    ap.add_argument("--fb-max-px", type=float, default=1.0,
                    help="tracks: forward-backward round trip above which a point is lost, px (default 1)")
    ap.add_argument("--flow-method", choices=FLOW_METHODS, default="farneback",
                    help="flow: farneback (default) or dis; one method per predictions folder")
    args = ap.parse_args(argv)
    args.lk_criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 0.01)
    explicit = args.tasks is not None
    tasks = [t.strip() for t in (args.tasks or ",".join(TASKS)).split(",") if t.strip()]
    unknown = [t for t in tasks if t not in TASKS]
    if unknown or not tasks:
        ap.error(f"unknown task(s) {unknown}; choose from {','.join(TASKS)}")
    if args.threads < 1 or not 1 <= args.canny_step <= 255 or args.subpix_half < 1:
        ap.error("--threads, --canny-step (1..255) and --subpix-half must be positive")
    if args.lk_window < 3 or args.lk_window % 2 == 0 or args.lk_max_level < 0 or not args.fb_max_px > 0:
        ap.error("--lk-window must be odd and >= 3, --lk-max-level >= 0, --fb-max-px > 0")
    if "template" in tasks and not args.queries:
        if explicit:
            ap.error("the template task needs --queries QUERIES.json (from `camsim eval template`)")
        tasks.remove("template")
        args.template_note = "template: skipped (no --queries; `camsim eval template` writes queries.json)"
    else:
        args.template_note = None
    args.task_list = tasks
    return args


def main(argv=None):
    args = parse_args(argv)
    if not os.path.isdir(args.dataset):
        print(f"opencv_baseline.py: {args.dataset}: no such folder", file=sys.stderr)
        return 2
    cv2.setNumThreads(args.threads)
    ds = Dataset(args.dataset)
    if not ds.frames:
        print(f"opencv_baseline.py: {args.dataset}: no frame folders (frame_NNNNNN with {', '.join(FRAME_FILES)}); "
              f"render with `camsim render SCENE --out DIR` (its ground truth on)", file=sys.stderr)
        return 2
    args.sift = Sift(ds, args.ratio)
    print(f"OpenCV {cv2.__version__}, {cv2.getNumThreads()} thread(s): {len(ds.frames)} frame(s), "
          f"{len(ds.pairs)} pair(s) from {args.dataset} -> {args.out}")
    os.makedirs(args.out, exist_ok=True)
    try:
        for t in args.task_list:
            print(f"{t}: {RUN[t](ds, args)}", flush=True)
    except UsageError as e:
        print(f"opencv_baseline.py: {e}", file=sys.stderr)
        return 2
    if args.template_note:
        print(args.template_note)
    return 0


if __name__ == "__main__":
    sys.exit(main())
