#!/usr/bin/env python3
"""HOG feature time: camsim against scikit-image and OpenCV on the same 640 x 480 image.

Usage: hog_speed.py [--camsim target/ci/camsim] [--image IMG.png] [--runs 20] [--threads 1]
                    [--cv2-python PYTHON]

The image: --image, or the synthetic colour image of scripts/hog_check.py at 640 x 480.
Each side computes the HOG of the whole image (9 bins, 8 x 8 cells, 2 x 2-cell blocks,
stride one cell, L2-Hys), the mean of --runs calls after one warm-up:

* camsim: `camsim hog IMG --out F.npy --repeat N --threads T` (its printed mean: the
  feature map alone, the image already decoded), interpolated (Dalal-Triggs, the default)
  and hard binning (--no-interpolation).
* skimage: skimage.feature.hog(img, 9, (8, 8), (2, 2), 'L2-Hys', channel_axis=-1,
  feature_vector=False) on the float32 image (values / 255); single-threaded (pure
  NumPy + Cython).
* OpenCV: cv2.HOGDescriptor() (the default 64 x 128 people descriptor: same cells, blocks,
  bins and L2-Hys, trilinear voting and Gaussian block weighting) computed densely over the
  image with winStride = one cell (8, 8): every window position a sliding-window detector
  scores, 73 x 45 windows of 3780 values; cv2.setNumThreads(T). OpenCV has no whole-image
  block map, so this is the closest like-for-like: camsim's one map holds every block of
  every such window (a window is then a copy, HogFeatureMap::window). OpenCV 5 dropped
  HOGDescriptor from its main modules (the project's pinned opencv-python-headless 5.x has
  none), so this row runs in a subprocess of --cv2-python, a Python with OpenCV 4.x
  (e.g. `python3 -m venv V && V/bin/pip install numpy "opencv-python-headless<5"`);
  without one the row is left out and the reason printed.

Prints a Markdown table of ms per image and the ratios (below 1: camsim faster).
"""

import argparse
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
from hog_check import read_png, synthetic_image, write_png  # noqa: E402


def timed(fn, runs):
    """(wall ms, CPU ms) per call, the mean of `runs` calls after one warm-up."""
    fn()
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(runs):
        fn()
    return (time.perf_counter() - t0) * 1e3 / runs, (time.process_time() - c0) * 1e3 / runs


def camsim_ms(camsim, image, runs, threads, interpolate):
    """(wall ms, CPU ms) per image: camsim's printed mean, and the child's CPU time over its
    runs + 1 computations (so slightly high: it also decodes the PNG and writes the .npy)."""
    with tempfile.TemporaryDirectory() as d:
        cmd = [camsim, "hog", image, "--out", os.path.join(d, "f.npy"), "--repeat", str(runs), "--threads", str(threads)]
        if not interpolate:
            cmd.append("--no-interpolation")
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        done = subprocess.run(cmd, capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime) * 1e3 / (runs + 1)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {done.stderr.strip()}")
    m = re.search(r"([0-9.]+) ms per image", done.stdout)
    if not m:
        raise SystemExit(f"no timing in camsim's output: {done.stdout!r}")
    return float(m.group(1)), cpu


CV2_TIMER = r"""
import sys, time, cv2
path, runs, threads = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
if not hasattr(cv2, "HOGDescriptor"):
    raise SystemExit(f"OpenCV {cv2.__version__} has no HOGDescriptor")
cv2.setNumThreads(threads)
img = cv2.imread(path, cv2.IMREAD_COLOR)
desc = cv2.HOGDescriptor()
n = len(desc.compute(img, winStride=(8, 8)).ravel()) // desc.getDescriptorSize()
t0, c0 = time.perf_counter(), time.process_time()
for _ in range(runs):
    desc.compute(img, winStride=(8, 8))
print((time.perf_counter() - t0) * 1e3 / runs, (time.process_time() - c0) * 1e3 / runs, n, cv2.__version__)
"""


def cv2_ms(python, image, runs, threads):
    """OpenCV's dense HOG time (ms) in a subprocess of `python`, or (None, why)."""
    done = subprocess.run([python, "-c", CV2_TIMER, image, str(runs), str(threads)], capture_output=True, text=True)
    if done.returncode != 0:
        return None, (done.stderr.strip().splitlines() or ["failed"])[-1]
    ms, cpu, windows, version = done.stdout.split()
    return (float(ms), float(cpu)), f"OpenCV {version}, {windows} windows"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--camsim", default="target/ci/camsim")
    ap.add_argument("--image")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cv2-python", default=sys.executable, help="a Python whose cv2 has HOGDescriptor (OpenCV 4.x)")
    args = ap.parse_args()
    if not os.path.isfile(args.camsim):
        print(f"error: no camsim binary at {args.camsim}", file=sys.stderr)
        return 2
    tmp = tempfile.TemporaryDirectory(prefix="hog_speed_")
    image = args.image
    if image is None:
        image = os.path.join(tmp.name, "hog_640x480.png")
        write_png(image, synthetic_image(640, 480))
    img = read_png(image)
    h, w = img.shape[:2]

    rows = []
    cam_i = camsim_ms(args.camsim, image, args.runs, args.threads, True)
    cam_h = camsim_ms(args.camsim, image, args.runs, args.threads, False)
    rows.append(("camsim hog (interpolated, Dalal-Triggs)", cam_i))
    rows.append(("camsim hog --no-interpolation (skimage's binning)", cam_h))
    try:
        from skimage.feature import hog

        sk = timed(
            lambda: hog(img, 9, (8, 8), (2, 2), "L2-Hys", channel_axis=-1, feature_vector=False),
            max(1, args.runs // 4),
        )
        rows.append(("skimage.feature.hog", sk))
    except ImportError:
        sk = None
        print("skimage missing: its row is left out")
    cvms, why = cv2_ms(args.cv2_python, image, max(1, args.runs // 4), args.threads)
    if cvms is None:
        print(f"cv2.HOGDescriptor row left out: {why}")
    else:
        rows.append((f"cv2.HOGDescriptor dense, winStride 8 ({why})", cvms))

    print(f"HOG of a {w} x {h} image, {args.threads} thread(s), mean of runs after a warm-up")
    print("CPU ms is the time the process spent computing: on a loaded machine wall ms grows, CPU ms much less.")
    print("| implementation | wall ms | CPU ms | camsim (interpolated) / it, CPU | camsim (hard) / it, CPU |")
    print("|---|---|---|---|---|")
    for name, (ms, cpu) in rows:
        print(f"| {name} | {ms:.2f} | {cpu:.2f} | {cam_i[1] / cpu:.3f} | {cam_h[1] / cpu:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
