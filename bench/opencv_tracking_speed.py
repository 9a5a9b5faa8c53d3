#!/usr/bin/env python3
"""camsim's KLT tracker and dense flow against OpenCV's: time per operation on the same image pair.

Usage: opencv_tracking_speed.py [--camsim-bench CMD] [--image A.png --image2 B.png |
                                 --camsim BIN --spec scenes/tracking.toml] [--runs 10] [--threads 2]

The pair: --image and --image2, or frames 0 and 1 of sequence 0 of --spec (default
scenes/tracking.toml: a moving camera and moving, textured objects) rendered at 640 x 480:
`camsim generate` on a copy of the spec (in a temporary folder) cut to 1 sequence of 2
frames at 64 x 48 and 1 spp (only to get its scene.toml quickly; same aspect ratio, same
seed), then `camsim render SCENE --width 640 --height 480 --frames 2
--no-truth` at the spec's spp. Both sides then time the same operations on it, one after the
other in this run (same machine, same load), each the median of --runs timed calls after one
warm-up, as bench/opencv_speed.py does:

* camsim: `CMD --tracking --image A --image2 B --json OUT.json --runs N` (default CMD: `cargo
  bench --bench vision_speed --`, run in the repository root with RAYON_NUM_THREADS =
  --threads; bench/vision_speed.rs documents each op). If the harness is missing or fails,
  OpenCV's timings are printed alone, and the reason.
* OpenCV: cv2.setNumThreads(--threads) (default 2, as camsim's), time.perf_counter, on the
  uint8 grey images (cv2.IMREAD_GRAYSCALE, OpenCV's native type for all three):

  good_features      goodFeaturesToTrack(maxCorners 400, qualityLevel 0.01, minDistance 7,
                     blockSize 3, Shi-Tomasi): camsim's defaults
  klt                good_features + calcOpticalFlowPyrLK forward (winSize 15 x 15, maxLevel 3,
                     30 iterations / 0.01 px) and back (the forward-backward check):
                     scripts/opencv_baseline.py's tracker
  farneback          calcOpticalFlowFarneback(0.5, 3, 15, 3, 5, 1.2, 0) (the baseline's)
  dis                DISOpticalFlow_create(PRESET_MEDIUM).calc (created once, outside the timing)

Prints a Markdown table, camsim s / OpenCV s (below 1: camsim faster), pairing
  camsim good_features with goodFeaturesToTrack, camsim klt (with its affine appearance check,
  which OpenCV's recipe lacks) and klt_no_appearance (the like-for-like recipe) with OpenCV's
  klt, and camsim dense_lk and horn_schunck each with Farneback and with DIS.
"""

import argparse
import json
import os
import platform
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time

try:
    import cv2
    import numpy as np
except ImportError as e:
    sys.exit(f"opencv_tracking_speed.py: {e}; install scripts/requirements.txt (opencv-python-headless, numpy)")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_BENCH = "cargo bench --bench vision_speed --"
# (camsim op, OpenCV op) rows of the ratio table.
ROWS = (("good_features", "good_features"), ("klt", "klt"), ("klt_no_appearance", "klt"),
        ("dense_lk", "farneback"), ("dense_lk", "dis"), ("horn_schunck", "farneback"), ("horn_schunck", "dis"))


def median_time(runs, fn):
    fn()  # warm-up
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def time_opencv(a, b, runs):
    """{op: seconds}, and a line about the work done."""
    t = {}
    gftt = dict(maxCorners=400, qualityLevel=0.01, minDistance=7, blockSize=3)
    lk = dict(winSize=(15, 15), maxLevel=3, criteria=(cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 0.01))
    t["good_features"] = median_time(runs, lambda: cv2.goodFeaturesToTrack(a, **gftt))

    def klt():
        p0 = cv2.goodFeaturesToTrack(a, **gftt)
        p1, st, _ = cv2.calcOpticalFlowPyrLK(a, b, p0, None, **lk)
        back, st2, _ = cv2.calcOpticalFlowPyrLK(b, a, p1, None, **lk)
        ok = (st.ravel() == 1) & (st2.ravel() == 1) & (np.linalg.norm((back - p0).reshape(-1, 2), axis=1) <= 1.0)
        return p0, ok

    t["klt"] = median_time(runs, klt)
    p0, ok = klt()
    t["farneback"] = median_time(runs, lambda: cv2.calcOpticalFlowFarneback(a, b, None, 0.5, 3, 15, 3, 5, 1.2, 0))
    dis = cv2.DISOpticalFlow_create(cv2.DISOPTICAL_FLOW_PRESET_MEDIUM)
    t["dis"] = median_time(runs, lambda: dis.calc(a, b, None))
    return t, f"OpenCV: {len(p0)} Shi-Tomasi points, {int(ok.sum())} tracked through the forward-backward check"


def camsim_timings(cmd, a, b, runs, threads):
    """({op: seconds}, threads, None) or (None, None, the reason)."""
    if cmd.strip().lower() == "none":
        return None, None, "--camsim-bench none"
    if cmd == DEFAULT_BENCH and not os.path.exists(os.path.join(ROOT, "bench", "vision_speed.rs")):
        return None, None, "bench/vision_speed.rs is missing (the camsim harness)"
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "camsim.json")
        full = shlex.split(cmd) + ["--tracking", "--image", a, "--image2", b, "--json", out, "--runs", str(runs)]
        env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
        print(f"camsim harness: RAYON_NUM_THREADS={threads} {' '.join(full)}", flush=True)
        try:
            p = subprocess.run(full, cwd=ROOT, env=env, capture_output=True, text=True)
        except OSError as e:
            return None, None, f"cannot run `{cmd}`: {e}"
        if p.returncode != 0:
            err = (p.stderr or p.stdout).strip().splitlines()[-8:] or ["(no output)"]
            return None, None, f"`{cmd}` exited {p.returncode}, its last lines:\n    " + "\n    ".join(err) + "\n"
        try:
            with open(out) as f:
                doc = json.load(f)
            ops = {k: float(v) for k, v in doc["ops"].items()}
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
            return None, None, f"`{cmd}` wrote no readable {{\"ops\": ...}} JSON ({type(e).__name__}: {e})"
        return ops, doc.get("threads"), None


def set_keys(spec_text, values):
    """spec_text with the [dataset] keys of `values` set: replaced where the table has them,
    the others added under its header (a [dataset] table is prepended when there is none)."""
    out, table, seen = [], None, set()
    for line in spec_text.splitlines():
        header = re.match(r"\s*\[([^\]]+)\]", line)
        if header:
            table = header.group(1).strip()
        key = re.match(r"\s*([A-Za-z_]+)\s*=", line)
        if table == "dataset" and not header and key and key.group(1) in values:
            line = f"{key.group(1)} = {values[key.group(1)]}"
            seen.add(key.group(1))
        out.append(line)
    extra = [f"{k} = {v}" for k, v in values.items() if k not in seen]
    heads = [i for i, line in enumerate(out) if re.match(r"\s*\[dataset\]", line)]
    if heads:
        out[heads[0] + 1:heads[0] + 1] = extra
    else:
        out = ["[dataset]", *extra, ""] + out
    return "\n".join(out) + "\n"


def render_pair(a, tmp):
    """Frames 0 and 1 of sequence 0 of --spec at 640 x 480 (module docstring): two paths."""
    with open(a.spec) as f:
        text = f.read()
    spp = re.search(r"(?m)^\s*spp\s*=\s*(\d+)", text)
    # The cut copy lies in the temporary folder: a spec's relative mesh and image paths would
    # resolve there, so such a spec needs absolute paths (scenes/tracking.toml has none).
    small = os.path.join(tmp, "tracking_speed.toml")
    with open(small, "w") as f:
        f.write(set_keys(text, {"sequences": 1, "frames_per_sequence": 2, "width": 64, "height": 48, "spp": 1}))
    gen = os.path.join(tmp, "gen")
    cmd = [a.camsim, "generate", small, "--out", gen, "--quiet"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    scene = os.path.join(gen, "sequence_000000", "scene.toml")
    if p.returncode != 0 or not os.path.exists(scene):
        sys.exit(f"opencv_tracking_speed.py: `{' '.join(cmd)}` failed ({p.returncode}): "
                 f"{(p.stderr or p.stdout).strip()[-400:]}")
    out = os.path.join(tmp, "render")
    cmd = [a.camsim, "render", scene, "--width", "640", "--height", "480", "--frames", "2", "--no-truth", "--quiet",
           "--out", out] + (["--spp", spp.group(1)] if spp else [])
    p = subprocess.run(cmd, capture_output=True, text=True)
    paths = [os.path.join(out, f"frame_{k:06d}", "image.png") for k in (0, 1)]
    if p.returncode != 0 or not all(os.path.exists(x) for x in paths):
        sys.exit(f"opencv_tracking_speed.py: `{' '.join(cmd)}` failed ({p.returncode}): "
                 f"{(p.stderr or p.stdout).strip()[-400:]}")
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Time OpenCV's KLT, Farneback and DIS and camsim's KLT, dense LK and Horn-Schunck "
                    "(bench/vision_speed.rs --tracking) on the same image pair; print a Markdown ratio table.",
        epilog="The module docstring lists each operation and its parameters.")
    ap.add_argument("--camsim-bench", default=DEFAULT_BENCH,
                    help=f"the camsim harness command, run in the repository root, given --tracking --image "
                         f"--image2 --json --runs (default `{DEFAULT_BENCH}`; `none`: OpenCV only)")
    ap.add_argument("--image", help="first image (with --image2; default: a 640 x 480 render of --spec)")
    ap.add_argument("--image2", help="second image, the same size")
    ap.add_argument("--camsim", default=os.path.join(ROOT, "target", "release", "camsim"),
                    help="camsim binary for the render (default target/release/camsim)")
    ap.add_argument("--spec", default=os.path.join(ROOT, "scenes", "tracking.toml"),
                    help="dataset file of the render (default scenes/tracking.toml)")
    ap.add_argument("--runs", type=int, default=10, help="timed runs per op, median (default 10, at least 10)")
    ap.add_argument("--threads", type=int, default=2, help="threads on both sides (default 2)")
    a = ap.parse_args(argv)
    if a.runs < 10 or a.threads < 1:
        ap.error("--runs must be at least 10 and --threads at least 1")
    if bool(a.image) != bool(a.image2):
        ap.error("--image and --image2 go together")
    for p in (a.image, a.image2):
        if p and not os.path.isfile(p):
            ap.error(f"{p}: no such file")
    if not a.image:
        if not os.access(a.camsim, os.X_OK):
            ap.error(f"--camsim {a.camsim}: not an executable (cargo build --release, or pass --image/--image2)")
        if not os.path.isfile(a.spec):
            ap.error(f"--spec {a.spec}: no such file")
    cv2.setNumThreads(a.threads)
    with tempfile.TemporaryDirectory() as tmp:
        pa, pb = (a.image, a.image2) if a.image else render_pair(a, tmp)
        pa, pb = os.path.abspath(pa), os.path.abspath(pb)
        ia, ib = cv2.imread(pa, cv2.IMREAD_GRAYSCALE), cv2.imread(pb, cv2.IMREAD_GRAYSCALE)
        if ia is None or ib is None or ia.shape != ib.shape:
            sys.exit(f"opencv_tracking_speed.py: {pa}, {pb}: unreadable or of different sizes")
        cam, cam_threads, why = camsim_timings(a.camsim_bench, pa, pb, a.runs, a.threads)
        cv, info = time_opencv(ia, ib, a.runs)
    print()
    print(f"Pair {ia.shape[1]}x{ia.shape[0]}; {platform.processor() or platform.machine()}, {os.cpu_count()} cores; "
          f"OpenCV {cv2.__version__} with {cv2.getNumThreads()} threads"
          + (f", camsim with {cam_threads} threads" if cam else "") + f"; median of {a.runs} runs; {info}.")
    if cam is None:
        print(f"camsim timings not available: {why.rstrip()}\nOpenCV alone:")
    print()
    print("| camsim op | camsim ms | OpenCV op | OpenCV ms | camsim / OpenCV |")
    print("|---|---:|---|---:|---:|")
    for c_op, o_op in ROWS:
        c = cam.get(c_op) if cam else None
        o = cv.get(o_op)
        cs = f"{c * 1e3:.2f}" if c is not None else "-"
        os_ = f"{o * 1e3:.2f}" if o is not None else "-"
        ratio = f"{c / o:.2f}" if c is not None and o else "-"
        print(f"| {c_op} | {cs} | {o_op} | {os_} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
