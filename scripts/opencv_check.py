#!/usr/bin/env python3
"""camsim's vision algorithms against OpenCV (a scripts/test.sh step).

Usage: opencv_check.py --camsim PATH/TO/camsim [--scene scenes/eval.toml] [--out DIR]
                       [--only filters|scores|tracking] [--tasks edges,corners,...]
                       [--tracking-spec scenes/tracking.toml] [--threads 2]

(a) Filters, value by value. A deterministic 160 x 120 8-bit test image (smooth ramps, a
    checkerboard, a disc, thin lines, black and white patches, seeded Gaussian noise; PNG) goes
    through `camsim filter OP --input IN.png --output OUT.exr` and through OpenCV:
      gaussian sigma 1, 2   cv2.GaussianBlur, ksize 2 ceil(3 sigma) + 1 (camsim's radius),
                            BORDER_REFLECT_101
      box radius 2          cv2.blur ksize 5, BORDER_REFLECT_101
      sobel-x, sobel-y      cv2.Sobel(CV_32F, ksize 3), BORDER_REFLECT_101
      median radius 1, 2    cv2.medianBlur ksize 3, 5 (its border replicates; camsim's may not)
    The EXR's channel Y is on camsim's scale (grey level g reads g / 255), so it is multiplied
    by 255. Pixels within the kernel radius of the border are left out (median's border modes
    differ; the whole-image figure is printed for the others). Two references, two tolerances:
      - OpenCV on the uint8 image: its 8-bit outputs are rounded, so max |diff| <= 1 grey
        level, or, where larger, OpenCV's own 8-bit error (its uint8 result against its
        float32 one, plus the float tolerance): GaussianBlur on 8-bit uses fixed-point weights
        with 8 fractional bits, off by up to 1.3 levels at sigma 2 on uniform noise (measured),
        so a bare 1-level bound would fail a correct camsim. Sobel to CV_32F is exact integer
        arithmetic, so it gets the float tolerance below;
      - OpenCV on the float32 image g / 255 (no rounding on either side): max |diff| <= 1e-3
        grey level, the f32 accumulation error with a 20x margin; if camsim wrote a half EXR,
        plus the half rounding of each value (|v| 2^-11).
(b) Scores. `camsim render SCENE` writes a small labelled dataset; scripts/opencv_baseline.py
    writes OpenCV's predictions for it; for each task `camsim eval TASK` scores camsim's own
    algorithm and `camsim eval TASK --predictions` OpenCV's, and the headlines of the two
    metrics.json files (`"headline": {"name", "value", "count"}`, higher is better, a
    fraction of `count` items) are tabulated. The template task runs camsim first: its
    queries.json is the baseline's input. camsim fails a task when it scores below OpenCV by
    more than 2 standard errors of the difference of the two proportions, Agresti-Caffo
    (each p estimated as (p n + 1) / (n + 2), so a score of exactly 0 or 1 on few items still
    has a non-zero error): slack = 2 sqrt(p1 (1 - p1) / (n1 + 2) + p2 (1 - p2) / (n2 + 2)).
    A headline without a count, or outside [0, 1], gets no slack (said in the table). Tasks
    in KNOWN_GAPS below are reported as `KNOWN GAP: ...` lines instead of failing.
(c) Tracking and flow. `camsim generate SPEC` (default scenes/tracking.toml: 3 sequences of
    8 frames at 320 x 240, moving camera and moving objects, textured; about 2 minutes with
    the scoring on 2 busy cores, most of it the render) writes a sequence set
    with its track truth (SEQ/tracks.npz) and flow truth; scripts/opencv_baseline.py writes
    OpenCV's tracks (calcOpticalFlowPyrLK from each query point, forward-backward checked) and
    its flow (Farneback, and DIS in a second folder). `camsim eval tracks` scores camsim's KLT
    and OpenCV's tracks by TAP-Vid's Average Jaccard; camsim fails when its average_jaccard
    trails OpenCV's by more than 2 standard errors of the paired difference over sequences
    (metrics.json "metrics"."sequences": d_i = AJ_camsim,i - AJ_OpenCV,i, SE = sd(d) /
    sqrt(n), the headline being the mean over sequences); with fewer than 3 sequences the
    binomial (Agresti-Caffo) slack of part (b) on the headline counts stands in. The measured
    gap is always printed (`TRACKS: ...`). `camsim eval flow` scores camsim's dense
    Lucas-Kanade (default) and Horn-Schunck and OpenCV's Farneback and DIS: EPE and KITTI
    Fl-all are tabulated and printed as a `FLOW: ...` line, with no gate.

Exit status: 0 all agree, 1 a filter differs or camsim trails OpenCV (scores, or tracks in
part (c); or a camsim command failed), 2 bad usage (a missing binary or scene file).
"""

import argparse
import json
import math
import os
import shutil
import subprocess
import sys

try:
    import cv2
    import numpy as np
    import OpenEXR
except ImportError as e:
    sys.exit(f"opencv_check.py: {e}; install scripts/requirements.txt (opencv-python-headless, numpy, OpenEXR)")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TASKS = ("edges", "corners", "blobs", "matches", "homography", "lines", "template")

# Tasks where camsim is known to trail OpenCV: {task: reason}. Each is printed as a visible
# `KNOWN GAP` line instead of failing the check. Empty: every gap fails.
KNOWN_GAPS = {}

FLOAT_TOL = 1e-3  # grey levels: float32 against float32 (see the docstring)
U8_TOL = 1.0  # grey levels: against OpenCV's rounded 8-bit outputs


# ---------------------------------------------------------------------------------------------
# (a) Filters


def test_image(w=160, h=120, seed=1):
    """Deterministic 8-bit test pattern: structure at every scale, saturated patches, noise."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    img = 40 + 120 * x / w + 40 * np.sin(y / 7.0)
    img = np.where(((x // 8 + y // 8) % 2 == 0) & (x > w * 0.55) & (y < h * 0.5), 230.0, img)
    img = np.where((x - 0.3 * w) ** 2 + (y - 0.65 * h) ** 2 < (0.15 * h) ** 2, 15.0, img)
    img = np.where((np.abs(x - y - 20) < 1) | (np.abs(x - 0.8 * w) < 1), 250.0, img)
    img[:10, :10] = 0
    img[-10:, -10:] = 255
    img = img + np.random.default_rng(seed).normal(0, 8, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)


def read_y(path):
    with OpenEXR.File(path, separate_channels=True) as f:
        ch = {n: np.asarray(c.pixels) for n, c in f.channels().items()}
    if "Y" not in ch:
        raise ValueError(f"{path}: no channel Y (has {sorted(ch)})")
    return ch["Y"]


def filter_cases():
    """(label, camsim filter arguments, margin, OpenCV function of an image (uint8 or float32),
    whether its uint8 output is rounded)."""
    r101 = cv2.BORDER_REFLECT_101
    cases = []
    for s in (1.0, 2.0):
        r = max(1, math.ceil(3 * s))
        cases.append((f"gaussian sigma {s:g}", ["gaussian", "--sigma-px", f"{s:g}"], r,
                      lambda im, r=r, s=s: cv2.GaussianBlur(im, (2 * r + 1, 2 * r + 1), s, sigmaY=s, borderType=r101),
                      True))
    cases.append(("box radius 2", ["box", "--radius-px", "2"], 2,
                  lambda im: cv2.blur(im, (5, 5), borderType=r101), True))
    cases.append(("sobel-x", ["sobel-x"], 1, lambda im: cv2.Sobel(im, cv2.CV_32F, 1, 0, ksize=3, borderType=r101), False))
    cases.append(("sobel-y", ["sobel-y"], 1, lambda im: cv2.Sobel(im, cv2.CV_32F, 0, 1, ksize=3, borderType=r101), False))
    for r in (1, 2):
        cases.append((f"median radius {r}", ["median", "--radius-px", str(r)], r,
                      lambda im, r=r: cv2.medianBlur(im, 2 * r + 1), True))
    return cases


def check_filters(camsim, work, image_path=None):
    os.makedirs(work, exist_ok=True)
    if image_path:
        img = cv2.imread(image_path, cv2.IMREAD_GRAYSCALE)
        if img is None:
            print(f"FAIL filters: cannot read {image_path}")
            return 1
    else:
        img = test_image()
        image_path = os.path.join(work, "filter_input.png")
        cv2.imwrite(image_path, img)
    print(f"== (a) filters: camsim filter vs OpenCV {cv2.__version__} on {image_path} "
          f"({img.shape[1]}x{img.shape[0]}), in grey levels, interior = margin of the kernel radius")
    img_f = img.astype(np.float32) / np.float32(255)
    failures = 0
    for label, op_args, margin, fn, rounded in filter_cases():
        out = os.path.join(work, f"filter_{label.replace(' ', '_')}.exr")
        cmd = [camsim, "filter", *op_args, "--input", image_path, "--output", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            print(f"FAIL {label}: `{' '.join(cmd)}` exited {p.returncode}: {tail(p.stderr or p.stdout)}")
            failures += 1
            continue
        try:
            y = read_y(out)
        except (OSError, ValueError, RuntimeError) as e:
            print(f"FAIL {label}: {e}")
            failures += 1
            continue
        if y.shape != img.shape:
            print(f"FAIL {label}: output is {y.shape[1]}x{y.shape[0]}, input {img.shape[1]}x{img.shape[0]}")
            failures += 1
            continue
        got = y.astype(np.float64) * 255
        inner = (slice(margin, img.shape[0] - margin), slice(margin, img.shape[1] - margin))
        ref8 = fn(img).astype(np.float64)
        ref32 = fn(img_f).astype(np.float64) * 255
        half = 2.0 ** -11 if y.dtype == np.float16 else 0.0
        tol32 = FLOAT_TOL + half * np.abs(ref32)  # per pixel
        own8 = np.abs(ref8 - ref32)  # OpenCV's own 8-bit error (rounding, fixed-point weights)
        tol8 = (np.maximum(U8_TOL, own8 + tol32) if rounded else FLOAT_TOL + half * np.abs(ref8))
        d8 = np.abs(got - ref8)
        d32 = np.abs(got - ref32)
        ok8 = bool(np.all(d8[inner] <= tol8[inner]))
        ok32 = bool(np.all(d32[inner] <= tol32[inner]))
        whole = "" if label.startswith("median") else f" (whole image {d32.max():.2g})"
        verdict = "ok" if ok8 and ok32 else "FAIL"
        bound8 = (f"<= {U8_TOL:g} or OpenCV's own 8-bit error, max {own8[inner].max():.3g}" if rounded
                  else f"<= {tol8[inner].max():.2g}")
        print(f"{verdict:4s} {label:18s} max |diff| vs uint8 {d8[inner].max():.3g} ({bound8}), "
              f"vs float32 {d32[inner].max():.2g} (<= {tol32[inner].max():.2g}){whole}"
              f"{'' if y.dtype == np.float32 else f'  [EXR {y.dtype}]'}")
        failures += verdict == "FAIL"
    return failures


# ---------------------------------------------------------------------------------------------
# (b) Scores


def tail(text, n=400):
    text = (text or "").strip().replace("\n", " | ")
    return text if len(text) <= n else "..." + text[-n:]


def run(cmd, what):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        print(f"FAIL {what}: `{' '.join(cmd)}` exited {p.returncode}: {tail(p.stderr or p.stdout)}")
    return p


def headline(folder):
    """(name, value, count or None) from folder/metrics.json, or a string saying what is wrong."""
    path = os.path.join(folder, "metrics.json")
    try:
        with open(path) as f:
            h = json.load(f)["headline"]
        count = h.get("count")
        return str(h["name"]), float(h["value"]), (int(count) if count is not None else None)
    except OSError as e:
        return f"{path}: {e.strerror}"
    except (ValueError, KeyError, TypeError) as e:
        return f'{path}: no "headline": {{"name", "value", "count"}} ({type(e).__name__}: {e})'


def slack(p1, n1, p2, n2):
    """2 standard errors of p1 - p2 (Agresti-Caffo), or None when it does not apply."""
    if n1 is None or n2 is None or n1 <= 0 or n2 <= 0 or not (0 <= p1 <= 1 and 0 <= p2 <= 1):
        return None
    a = (p1 * n1 + 1) / (n1 + 2)
    b = (p2 * n2 + 1) / (n2 + 2)
    return 2 * math.sqrt(a * (1 - a) / (n1 + 2) + b * (1 - b) / (n2 + 2))


def check_scores(camsim, scene, work, tasks, threads):
    ds, cv = os.path.join(work, "ds"), os.path.join(work, "cv")
    for d in [ds, cv] + [os.path.join(work, f"{w}_{t}") for w in ("camsim", "cv") for t in TASKS]:
        shutil.rmtree(d, ignore_errors=True)  # only the folders this check writes
    print(f"== (b) scores: camsim eval vs OpenCV {cv2.__version__} ({threads} threads) on {os.path.relpath(scene, ROOT)}")
    if run([camsim, "render", scene, "--out", ds, "--quiet"], "render").returncode != 0:
        return 1
    failures = 0
    rows = {}
    baseline = [sys.executable, os.path.join(HERE, "opencv_baseline.py"), "--dataset", ds, "--out", cv,
                "--threads", str(threads), "--tasks", ",".join(tasks)]
    if "template" in tasks:
        # camsim's run writes the queries OpenCV answers.
        p = run([camsim, "eval", "template", "--dataset", ds, "--out", os.path.join(work, "camsim_template")],
                "eval template (camsim)")
        queries = os.path.join(work, "camsim_template", "queries.json")
        if p.returncode != 0 or not os.path.exists(queries):
            if p.returncode == 0:
                print(f"FAIL eval template (camsim): wrote no {queries}")
            failures += 1
            tasks = [t for t in tasks if t != "template"]
            rows["template"] = "camsim eval template failed"
            baseline[-1] = ",".join(tasks)
        else:
            baseline += ["--queries", queries]
    if tasks:
        p = run(baseline, "opencv_baseline.py")
        for line in p.stdout.splitlines():
            print(f"  {line}")
        if p.returncode != 0:
            return failures + 1
    for t in tasks:
        cam_out, cv_out = os.path.join(work, f"camsim_{t}"), os.path.join(work, f"cv_{t}")
        if t != "template" and run([camsim, "eval", t, "--dataset", ds, "--out", cam_out],
                                   f"eval {t} (camsim)").returncode != 0:
            rows[t] = "camsim eval failed"
            failures += 1
            continue
        if run([camsim, "eval", t, "--dataset", ds, "--predictions", cv, "--out", cv_out],
               f"eval {t} (OpenCV predictions)").returncode != 0:
            rows[t] = "camsim eval --predictions failed"
            failures += 1
            continue
        hc, ho = headline(cam_out), headline(cv_out)
        if isinstance(hc, str) or isinstance(ho, str):
            rows[t] = hc if isinstance(hc, str) else ho
            failures += 1
            continue
        rows[t] = (hc, ho)

    print()
    print("| task | metric | camsim | OpenCV | gap | 2 SE | verdict |")
    print("|---|---|---|---|---|---|---|")
    known = []
    for t in TASKS:
        if t not in rows:
            continue
        r = rows[t]
        if isinstance(r, str):
            print(f"| {t} | - | - | - | - | - | FAIL: {r} |")
            continue
        (name, vc, nc), (name_o, vo, no) = r
        s = slack(vc, nc, vo, no)
        gap = vc - vo
        trails = gap < -(s or 0.0)
        if trails and t in KNOWN_GAPS:
            verdict = "known gap"
            known.append(f"KNOWN GAP: {t} camsim {vc:.4g} vs OpenCV {vo:.4g} ({name}; {KNOWN_GAPS[t]})")
        elif trails:
            verdict = "FAIL"
            failures += 1
        else:
            verdict = "ok"
            if gap < 0:
                verdict = "ok (below, within 2 SE)"
                known.append(f"BELOW OPENCV (within 2 SE, not significant on this data): {t} camsim {vc:.4g} "
                             f"vs OpenCV {vo:.4g} ({name}), gap {gap:+.4g}")
            if t in KNOWN_GAPS:
                known.append(f"KNOWN GAP closed: {t} camsim {vc:.4g} vs OpenCV {vo:.4g}: remove it from KNOWN_GAPS")
        metric = name if name == name_o else f"{name} / {name_o} (names differ)"
        counts = f"n {nc}/{no}" if s is not None else "no slack: " + ("no count" if nc is None or no is None
                                                                        else "not a fraction")
        sl = f"{s:.3g}" if s is not None else "0"
        print(f"| {t} | {metric} | {vc:.4g} | {vo:.4g} | {gap:+.4g} | {sl} ({counts}) | {verdict} |")
    for line in known:
        print(line)
    return failures


# ---------------------------------------------------------------------------------------------
# (c) Tracking and flow


def metrics_json(folder):
    """folder/metrics.json as a dict, or a string saying what is wrong."""
    path = os.path.join(folder, "metrics.json")
    try:
        with open(path) as f:
            doc = json.load(f)
        if not isinstance(doc.get("metrics"), dict) or not isinstance(doc.get("headline"), dict):
            return f'{path}: no "metrics" / "headline" object'
        return doc
    except OSError as e:
        return f"{path}: {e.strerror}"
    except ValueError as e:
        return f"{path}: not JSON ({e})"


def paired_gap(cam, cv):
    """(mean difference camsim - OpenCV of average_jaccard over the sequences both score,
    its standard error sd / sqrt(n), n) from the two metrics.json's "sequences" lists, or None
    when fewer than 3 sequences pair up."""
    def per_seq(doc):
        out = {}
        for row in doc["metrics"].get("sequences") or []:
            v = row.get("average_jaccard")
            if v is not None:
                out[row.get("sequence")] = float(v)
        return out
    a, b = per_seq(cam), per_seq(cv)
    keys = sorted(set(a) & set(b))
    if len(keys) < 3:
        return None
    d = np.array([a[k] - b[k] for k in keys])
    return float(d.mean()), float(d.std(ddof=1) / math.sqrt(len(d))), len(d)


def fmt_opt(v, spec=".4g"):
    return "n/a" if v is None else format(float(v), spec)


def check_tracking(camsim, spec, work, threads):
    ds = os.path.join(work, "track_ds")
    outs = {name: os.path.join(work, name) for name in (
        "track_cv", "track_cv_dis", "track_camsim_tracks", "track_cv_tracks", "track_camsim_flow_lk",
        "track_camsim_flow_hs", "track_cv_flow_farneback", "track_cv_flow_dis")}
    for d in [ds, *outs.values()]:
        shutil.rmtree(d, ignore_errors=True)  # only the folders this check writes
    print(f"== (c) tracking and flow: camsim eval tracks / flow vs OpenCV {cv2.__version__} ({threads} threads) "
          f"on `camsim generate {os.path.relpath(spec, ROOT)}`")
    if run([camsim, "generate", spec, "--out", ds, "--quiet"], "generate").returncode != 0:
        return 1
    seqs = sorted(e.name for e in os.scandir(ds) if e.is_dir() and e.name.startswith("sequence_"))
    truths = [os.path.join(ds, q, "tracks.npz") for q in seqs]
    missing = [t for t in truths if not os.path.isfile(t)]
    if not seqs or missing:
        print(f"FAIL generate: {len(missing)} of {len(seqs)} sequence(s) without track truth tracks.npz "
              f"(e.g. {missing[:1]})")
        return 1
    occ = []
    for t in truths:
        with np.load(t) as z:
            occ.append((z["occluded"].shape, float(np.mean(z["occluded"])),
                        float(np.mean(z["out_of_view"])) if "out_of_view" in z else float("nan")))
    print("  " + "; ".join(f"{q}: {s[0]} points x {s[1]} frames, {100 * o:.1f} % occluded "
                           f"({100 * v:.1f} % out of view)" for q, (s, o, v) in zip(seqs, occ)))
    failures = 0
    base = [sys.executable, os.path.join(HERE, "opencv_baseline.py"), "--dataset", ds, "--threads", str(threads)]
    for cmd in (base + ["--out", outs["track_cv"], "--tasks", "tracks,flow", "--flow-method", "farneback"],
                base + ["--out", outs["track_cv_dis"], "--tasks", "flow", "--flow-method", "dis"]):
        p = run(cmd, "opencv_baseline.py")
        for line in p.stdout.splitlines():
            print(f"  {line}")
        if p.returncode != 0:
            return failures + 1
    evals = [
        ("track_camsim_tracks", ["tracks"], "eval tracks (camsim KLT)"),
        ("track_cv_tracks", ["tracks", "--predictions", outs["track_cv"]], "eval tracks (OpenCV LK)"),
        ("track_camsim_flow_lk", ["flow"], "eval flow (camsim dense LK)"),
        ("track_camsim_flow_hs", ["flow", "--method", "horn-schunck"], "eval flow (camsim Horn-Schunck)"),
        ("track_cv_flow_farneback", ["flow", "--predictions", outs["track_cv"]], "eval flow (OpenCV Farneback)"),
        ("track_cv_flow_dis", ["flow", "--predictions", outs["track_cv_dis"]], "eval flow (OpenCV DIS)"),
    ]
    docs = {}
    for name, args, what in evals:
        if run([camsim, "eval", *args, "--dataset", ds, "--out", outs[name]], what).returncode != 0:
            failures += 1
            continue
        doc = metrics_json(outs[name])
        if isinstance(doc, str):
            print(f"FAIL {what}: {doc}")
            failures += 1
            continue
        docs[name] = doc

    print()
    print("| tracker | average_jaccard | delta_avg | occlusion_accuracy | AJ at 256 x 256 | median track length | points |")
    print("|---|---|---|---|---|---|---|")
    for name, label in (("track_camsim_tracks", "camsim KLT"), ("track_cv_tracks", "OpenCV pyramidal LK")):
        m = docs.get(name, {}).get("metrics")
        if m is None:
            print(f"| {label} | failed | - | - | - | - | - |")
            continue
        at = m.get("at_256") or {}
        print(f"| {label} | {fmt_opt(m.get('average_jaccard'))} | {fmt_opt(m.get('delta_avg'))} | "
              f"{fmt_opt(m.get('occlusion_accuracy'))} | {fmt_opt(at.get('average_jaccard'))} | "
              f"{fmt_opt(m.get('median_track_length'))} | {m.get('evaluated_points')} |")
    cam, cv = docs.get("track_camsim_tracks"), docs.get("track_cv_tracks")
    if cam and cv:
        for doc, label in ((cam, "camsim"), (cv, "OpenCV")):
            rows = doc["metrics"].get("sequences") or []
            print(f"  per sequence AJ {label}: " + ", ".join(
                f"{r.get('sequence')} {fmt_opt(r.get('average_jaccard'), '.3f')}" for r in rows))
        vc, vo = float(cam["headline"]["value"]), float(cv["headline"]["value"])
        paired = paired_gap(cam, cv)
        if paired is not None:
            gap, se, n = paired
            two_se, how = 2 * se, f"paired over {n} sequences: mean difference, SE = sd / sqrt(n) = {se:.3g}"
        else:
            gap = vc - vo
            s = slack(vc, cam["headline"].get("count"), vo, cv["headline"].get("count"))
            two_se = s or 0.0
            how = ("fewer than 3 sequences: binomial (Agresti-Caffo) on the headline counts "
                   f"{cam['headline'].get('count')} / {cv['headline'].get('count')}")
        trails = gap < -two_se
        verdict = "FAIL" if trails else ("ok (below, within 2 SE)" if gap < 0 else "ok")
        print(f"TRACKS: camsim KLT average_jaccard {vc:.4f} vs OpenCV LK {vo:.4f}: gap {gap:+.4f} "
              f"(2 SE {two_se:.4f}, {how}) -> {verdict}")
        failures += trails
    print()
    print("| flow method | EPE px | EPE noc px | EPE occ px | Fl-all | angular error deg | valid pixels |")
    print("|---|---|---|---|---|---|---|")
    epe = {}
    for name, label in (("track_camsim_flow_lk", "camsim dense LK"), ("track_camsim_flow_hs", "camsim Horn-Schunck"),
                        ("track_cv_flow_farneback", "OpenCV Farneback"), ("track_cv_flow_dis", "OpenCV DIS")):
        m = docs.get(name, {}).get("metrics")
        if m is None:
            print(f"| {label} | failed | - | - | - | - | - |")
            continue
        epe[name] = m.get("epe")
        print(f"| {label} | {fmt_opt(m.get('epe'))} | {fmt_opt(m.get('epe_noc'))} | {fmt_opt(m.get('epe_occ'))} | "
              f"{fmt_opt(m.get('fl_all'))} | {fmt_opt(m.get('angular_error_deg'))} | {m.get('valid_pixels')} |")
    print(f"FLOW: camsim dense LK epe {fmt_opt(epe.get('track_camsim_flow_lk'))} (Horn-Schunck "
          f"{fmt_opt(epe.get('track_camsim_flow_hs'))}) vs Farneback {fmt_opt(epe.get('track_cv_flow_farneback'))} "
          f"vs DIS {fmt_opt(epe.get('track_cv_flow_dis'))} (px, all valid pixels; lower is better; no gate)")
    return failures


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Compare camsim's filters value by value with OpenCV, and camsim's detectors' eval "
                    "headlines with OpenCV's (scripts/opencv_baseline.py) on a rendered dataset.",
        epilog="Exit status: 0 agree, 1 a difference or a failed camsim command, 2 bad usage.")
    ap.add_argument("--camsim", required=True, help="the camsim binary (e.g. target/ci/camsim)")
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "eval.toml"),
                    help="scene for the scores (default scenes/eval.toml)")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "opencv-check"),
                    help="work folder (default target/opencv-check)")
    ap.add_argument("--only", choices=("filters", "scores", "tracking"), help="run one part only")
    ap.add_argument("--tracking-spec", default=os.path.join(ROOT, "scenes", "tracking.toml"),
                    help="dataset file of part (c), for camsim generate (default scenes/tracking.toml)")
    ap.add_argument("--tasks", default=",".join(TASKS), help=f"tasks of the scores (default {','.join(TASKS)})")
    ap.add_argument("--filter-image", help="8-bit image for the filters instead of the synthetic pattern")
    ap.add_argument("--threads", type=int, default=2, help="OpenCV threads of the baseline (default 2)")
    a = ap.parse_args(argv)
    tasks = [t.strip() for t in a.tasks.split(",") if t.strip()]
    if not tasks or any(t not in TASKS for t in tasks):
        ap.error(f"--tasks: choose from {','.join(TASKS)}")
    camsim = shutil.which(a.camsim) if os.sep not in a.camsim else a.camsim
    if not camsim or not os.access(camsim, os.X_OK):
        ap.error(f"--camsim {a.camsim}: not an executable (build it: cargo build --profile ci)")
    camsim = os.path.abspath(camsim)
    if a.only in (None, "scores") and not os.path.isfile(a.scene):
        ap.error(f"--scene {a.scene}: no such file")
    if a.only in (None, "tracking") and not os.path.isfile(a.tracking_spec):
        ap.error(f"--tracking-spec {a.tracking_spec}: no such file")
    if a.filter_image and not os.path.isfile(a.filter_image):
        ap.error(f"--filter-image {a.filter_image}: no such file")
    cv2.setNumThreads(a.threads)
    os.makedirs(a.out, exist_ok=True)
    failures = 0
    if a.only in (None, "filters"):
        failures += check_filters(camsim, a.out, a.filter_image)
    if a.only in (None, "scores"):
        failures += check_scores(camsim, os.path.abspath(a.scene), a.out, tasks, a.threads)
    if a.only in (None, "tracking"):
        failures += check_tracking(camsim, os.path.abspath(a.tracking_spec), a.out, a.threads)
    print(f"opencv check: {'OK' if not failures else f'{failures} failure(s)'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
