#!/usr/bin/env python3
"""camsim's vision algorithms against OpenCV: time per operation on the same image, one run.

Usage: opencv_speed.py [--camsim-bench CMD] [--image IMG.png | --camsim BIN --scene SCENE]
                       [--runs 10] [--threads 2]

The image: --image, or a 640 x 480 render of scenes/eval.toml (`camsim render --frames 1
--no-truth`). Both sides then time the same operations on it, one after the other in this run
(same machine, same load), each the median of --runs timed calls after one warm-up:

* camsim: `CMD --image IMG --json OUT.json --runs N` (default CMD: `cargo bench --bench
  vision_speed --`, run in the repository root with RAYON_NUM_THREADS = --threads), which
  writes {"ops": {op: median seconds}}. If the harness is missing or fails, OpenCV's
  timings are printed alone, and the reason.
* OpenCV: cv2.setNumThreads(--threads) (default 2, as camsim's), time.perf_counter.
  camsim computes on f32 grey levels, so the filters and the template match are timed on the
  float32 image (g / 255) where OpenCV supports it; the detectors take OpenCV's native uint8.
  The extra rows marked "(uint8)" are OpenCV on 8-bit input, for reference.
  The second image of the matching ops is the first shifted by (7, 3) px, edge rows and
  columns repeated (the harness's).

  gaussian_sigma2    GaussianBlur, sigma 2, ksize 13 (camsim's radius ceil(3 sigma)), reflect-101
  sobel_xy           Sobel dx and dy, ksize 3, CV_32F
  median5            medianBlur ksize 5 (float32)
  median15           medianBlur ksize 15 (uint8: OpenCV's only type above ksize 5)
  canny              GaussianBlur sigma 1 + Canny 50 / 100, L2gradient (scripts/opencv_baseline.py's lines
                     step; cv2.Canny has no smoothing of its own, camsim's Canny does)
  harris             goodFeaturesToTrack (Harris, k 0.04, quality 0.01, minDistance 5, blockSize 3)
                     + cornerHarris (the scores) + cornerSubPix 11 x 11: the baseline's corners
  sift               SIFT_create().detectAndCompute on the first image
  match              BFMatcher(NORM_L2).knnMatch(k = 2) + Lowe ratio 0.8, first image's
                     descriptors against the second's
  ransac_homography  findHomography(RANSAC, 3 px) on those matches
  hough_lines        HoughLines(1 px, 1 deg, 60 votes scaled by the diagonal / 400) on the canny map
  template           matchTemplate(second image, the 31 x 31 patch of the first at
                     (w/2 - 15, h/2 - 15), TM_CCOEFF_NORMED) + minMaxLoc (float32)

Prints a Markdown table: op, camsim ms, OpenCV ms, camsim / OpenCV (below 1: camsim faster).
"""

import argparse
import json
import math
import os
import platform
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
    sys.exit(f"opencv_speed.py: {e}; install scripts/requirements.txt (opencv-python-headless, numpy)")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_BENCH = "cargo bench --bench vision_speed --"
OPS = ("gaussian_sigma2", "sobel_xy", "median5", "median15", "canny", "harris", "sift", "match",
       "ransac_homography", "hough_lines", "template")


def median_time(runs, fn):
    fn()  # warm-up
    times = []
    for _ in range(runs):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def shifted(img, dx=7, dy=3):
    """img moved right by dx and down by dy, the first rows and columns repeated."""
    h, w = img.shape
    ys = np.maximum(np.arange(h) - dy, 0)
    xs = np.maximum(np.arange(w) - dx, 0)
    return img[ys][:, xs].copy()


def time_opencv(img8, runs):
    """{op: seconds} for OPS, plus reference rows {label: seconds}."""
    img32 = img8.astype(np.float32) / np.float32(255)
    b8 = shifted(img8)
    b32 = b8.astype(np.float32) / np.float32(255)
    h, w = img8.shape
    r101 = cv2.BORDER_REFLECT_101
    t, extra = {}, {}

    t["gaussian_sigma2"] = median_time(runs, lambda: cv2.GaussianBlur(img32, (13, 13), 2.0, sigmaY=2.0, borderType=r101))
    extra["gaussian_sigma2 (uint8)"] = median_time(
        runs, lambda: cv2.GaussianBlur(img8, (13, 13), 2.0, sigmaY=2.0, borderType=r101))

    def sobel(im):
        cv2.Sobel(im, cv2.CV_32F, 1, 0, ksize=3, borderType=r101)
        cv2.Sobel(im, cv2.CV_32F, 0, 1, ksize=3, borderType=r101)

    t["sobel_xy"] = median_time(runs, lambda: sobel(img32))
    extra["sobel_xy (uint8)"] = median_time(runs, lambda: sobel(img8))
    t["median5"] = median_time(runs, lambda: cv2.medianBlur(img32, 5))
    extra["median5 (uint8)"] = median_time(runs, lambda: cv2.medianBlur(img8, 5))
    t["median15"] = median_time(runs, lambda: cv2.medianBlur(img8, 15))

    def canny(im):
        return cv2.Canny(cv2.GaussianBlur(im, (7, 7), 1.0, sigmaY=1.0, borderType=r101), 50, 100, L2gradient=True)

    t["canny"] = median_time(runs, lambda: canny(img8))
    extra["canny without the blur"] = median_time(runs, lambda: cv2.Canny(img8, 50, 100, L2gradient=True))

    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 0.001)

    def harris():
        pts = cv2.goodFeaturesToTrack(img8, 0, 0.01, 5, blockSize=3, useHarrisDetector=True, k=0.04)
        cv2.cornerHarris(img8, 3, 3, 0.04)
        if pts is not None:
            cv2.cornerSubPix(img8, pts, (5, 5), (-1, -1), criteria)

    t["harris"] = median_time(runs, harris)

    sift = cv2.SIFT_create()
    t["sift"] = median_time(runs, lambda: sift.detectAndCompute(img8, None))
    ka, da = sift.detectAndCompute(img8, None)
    kb, db = sift.detectAndCompute(b8, None)
    matcher = cv2.BFMatcher(cv2.NORM_L2)

    def match():
        return [p[0] for p in matcher.knnMatch(da, db, k=2) if len(p) == 2 and p[0].distance < 0.8 * p[1].distance]

    t["match"] = median_time(runs, match)
    good = match()
    src = np.float32([ka[m.queryIdx].pt for m in good])
    dst = np.float32([kb[m.trainIdx].pt for m in good])
    if len(good) >= 4:
        t["ransac_homography"] = median_time(runs, lambda: cv2.findHomography(src, dst, cv2.RANSAC, 3.0))
    edges = canny(img8)
    votes = max(1, round(60 * math.hypot(w, h) / 400))
    t["hough_lines"] = median_time(runs, lambda: cv2.HoughLines(edges, 1, np.pi / 180, votes))
    tx, ty = w // 2 - 15, h // 2 - 15
    p32, p8 = img32[ty:ty + 31, tx:tx + 31].copy(), img8[ty:ty + 31, tx:tx + 31].copy()
    t["template"] = median_time(runs, lambda: cv2.minMaxLoc(cv2.matchTemplate(b32, p32, cv2.TM_CCOEFF_NORMED)))
    extra["template (uint8)"] = median_time(runs, lambda: cv2.minMaxLoc(cv2.matchTemplate(b8, p8, cv2.TM_CCOEFF_NORMED)))
    info = (f"SIFT {len(ka)} / {len(kb)} keypoints, {len(good)} ratio-test matches, "
            f"Canny map {np.count_nonzero(edges)} edge pixels, HoughLines {votes} votes")
    return t, extra, info


def camsim_timings(cmd, image, runs, threads):
    """({op: seconds}, threads, None) or (None, None, the reason)."""
    if cmd.strip().lower() == "none":
        return None, None, "--camsim-bench none"
    if cmd == DEFAULT_BENCH and not os.path.exists(os.path.join(ROOT, "bench", "vision_speed.rs")):
        return None, None, "bench/vision_speed.rs is missing (the camsim harness)"
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "camsim.json")
        full = shlex.split(cmd) + ["--image", image, "--json", out, "--runs", str(runs)]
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


def get_image(a, tmp):
    if a.image:
        return a.image
    out = os.path.join(tmp, "render")
    cmd = [a.camsim, "render", a.scene, "--width", "640", "--height", "480", "--frames", "1", "--no-truth",
           "--quiet", "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    path = os.path.join(out, "image.png")
    if p.returncode != 0 or not os.path.exists(path):
        sys.exit(f"opencv_speed.py: `{' '.join(cmd)}` failed ({p.returncode}): {(p.stderr or p.stdout).strip()[-400:]}")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(
        description="Time OpenCV and camsim's vision_speed harness on the same image and print a Markdown "
                    "table (see the module docstring for each operation).")
    ap.add_argument("--camsim-bench", default=DEFAULT_BENCH,
                    help=f"the camsim harness command, run in the repository root, given --image --json --runs "
                         f"(default `{DEFAULT_BENCH}`; `none`: OpenCV only)")
    ap.add_argument("--image", help="the image (default: a 640 x 480 render of --scene)")
    ap.add_argument("--camsim", default=os.path.join(ROOT, "target", "release", "camsim"),
                    help="camsim binary for the render (default target/release/camsim)")
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "eval.toml"),
                    help="scene of the render (default scenes/eval.toml)")
    ap.add_argument("--runs", type=int, default=10, help="timed runs per op, median (default 10, at least 10)")
    ap.add_argument("--threads", type=int, default=2, help="threads on both sides (default 2)")
    a = ap.parse_args(argv)
    if a.runs < 10 or a.threads < 1:
        ap.error("--runs must be at least 10 and --threads at least 1")
    if a.image and not os.path.isfile(a.image):
        ap.error(f"--image {a.image}: no such file")
    if not a.image:
        if not os.access(a.camsim, os.X_OK):
            ap.error(f"--camsim {a.camsim}: not an executable (cargo build --release, or pass --image)")
        if not os.path.isfile(a.scene):
            ap.error(f"--scene {a.scene}: no such file")
    cv2.setNumThreads(a.threads)
    with tempfile.TemporaryDirectory() as tmp:
        image = os.path.abspath(get_image(a, tmp))
        img8 = cv2.imread(image, cv2.IMREAD_GRAYSCALE)
        if img8 is None:
            sys.exit(f"opencv_speed.py: {image}: cannot read the image")
        cam, cam_threads, why = camsim_timings(a.camsim_bench, image, a.runs, a.threads)
        cv, extra, info = time_opencv(img8, a.runs)
    print()
    print(f"Image {os.path.basename(image)} {img8.shape[1]}x{img8.shape[0]}; {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores; OpenCV {cv2.__version__} with {cv2.getNumThreads()} threads"
          + (f", camsim with {cam_threads} threads" if cam else "") + f"; median of {a.runs} runs; {info}.")
    if cam is None:
        print(f"camsim timings not available: {why.rstrip()}\nOpenCV alone:")
    print()
    print("| op | camsim ms | OpenCV ms | camsim / OpenCV |")
    print("|---|---:|---:|---:|")
    for op in OPS:
        c = cam.get(op) if cam else None
        o = cv.get(op)
        cs = f"{c * 1e3:.3f}" if c is not None else "-"
        os_ = f"{o * 1e3:.3f}" if o is not None else "-"
        ratio = f"{c / o:.2f}" if c is not None and o else "-"
        print(f"| {op} | {cs} | {os_} | {ratio} |")
    for label, o in extra.items():
        print(f"| {label} | - | {o * 1e3:.3f} | - |")
    if cam:
        unknown = sorted(set(cam) - set(OPS))
        missing = [op for op in OPS if op not in cam]
        if unknown or missing:
            print(f"\nharness ops not in the table: {unknown}; table ops the harness lacks: {missing}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
