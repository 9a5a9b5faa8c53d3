#!/usr/bin/env python3
"""camsim's HOG against scikit-image's (a scripts/test.sh step).

Usage: hog_check.py [--camsim target/ci/camsim] [--out DIR] [IMAGE.png ...]

For a deterministic synthetic 8-bit colour image that this script writes (203 x 157 px, so
the right and bottom remainders that are not whole cells are exercised: smooth colour ramps,
a disc, a rotated bar, a checkerboard, seeded noise), and for every PNG given, it compares

    skimage.feature.hog(img, orientations=9, pixels_per_cell=(8, 8), cells_per_block=(2, 2),
                        block_norm='L2-Hys', channel_axis=-1, feature_vector=False)

on img = the file's values as float32 / 255 (/ 65535 for 16-bit; the values camsim reads,
no sRGB decoding on either side), with `camsim hog IMAGE --out F.npy --no-interpolation`
(the same shape, (n_blocks_row, n_blocks_col, 2, 2, 9)).

Tolerance: max |diff| <= 1e-4. Both sides bin each pixel in double precision with the same
edges, and skimage sums each cell in float32 (its `cell_hog` accumulator is a float32),
which camsim reproduces in the same order, so most values agree to the last bit; what may
remain is float32 against float64 accumulation order in the block norms (~1e-7 on values
<= 1) and a libm atan2 ulp flipping a pixel that sits on a bin edge. The descriptor values
are at most 1, so 1e-4 is some 1000 float32 roundings, yet one pixel sent to the wrong bin
moves a value by ~1/64 of a cell's mass: about 1e-3 or more after normalisation, so such a
mistake fails the check.

The interpolated (Dalal-Triggs trilinear, camsim's default) descriptor is printed against
skimage too: it is a different histogram, so its difference is large and is not gated.

Exit status: 0 agree, 1 a difference over the tolerance (or camsim failed), 2 bad usage.
"""

import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np

TOLERANCE = 1e-4


def synthetic_image(width=203, height=157, seed=15):
    """A colour test image with every gradient direction, uint8 RGB."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    r = 0.5 + 0.4 * np.sin(x / 17.0) * np.cos(y / 11.0)
    g = 0.3 + 0.5 * (x / width)
    b = 0.2 + 0.6 * (y / height)
    disc = (x - 70) ** 2 + (y - 60) ** 2 < 30**2
    r[disc] = 0.9
    g[disc] = 0.1
    # A bar at 35 degrees, and a checkerboard in the lower right.
    c, s = np.cos(np.radians(35)), np.sin(np.radians(35))
    bar = np.abs((x - 140) * s - (y - 50) * c) < 5
    b[bar] = 0.95
    checker = ((x // 9 + y // 7) % 2 == 0) & (x > 120) & (y > 100)
    g[checker] = 0.85
    img = np.stack([r, g, b], axis=-1) + rng.normal(0.0, 0.03, (height, width, 3))
    return np.clip(np.round(img * 255), 0, 255).astype(np.uint8)


def write_png(path, rgb):
    import cv2

    if not cv2.imwrite(path, np.ascontiguousarray(rgb[..., ::-1])):
        raise SystemExit(f"cannot write {path}")


def read_png(path):
    """The file's values in [0, 1] as float32, RGB (grey as three equal channels)."""
    import cv2

    raw = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if raw is None:
        raise SystemExit(f"error: cannot read {path}")
    scale = 65535.0 if raw.dtype == np.uint16 else 255.0
    if raw.ndim == 2:
        raw = np.stack([raw] * 3, axis=-1)
    else:
        raw = raw[..., :3][..., ::-1]  # BGR(A) -> RGB
    return raw.astype(np.float32) / np.float32(scale)


def camsim_hog(camsim, image, out, interpolate):
    cmd = [camsim, "hog", image, "--out", out]
    if not interpolate:
        cmd.append("--no-interpolation")
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        print(f"FAIL: {' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}")
        return None
    return np.load(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--camsim", default="target/ci/camsim")
    ap.add_argument("--out", help="folder for the synthetic image and the .npy files (default: a temporary one)")
    ap.add_argument("images", nargs="*", help="PNG images to check besides the synthetic one")
    args = ap.parse_args()
    if not os.path.isfile(args.camsim):
        print(f"error: no camsim binary at {args.camsim}", file=sys.stderr)
        return 2
    for p in args.images:
        if not os.path.isfile(p):
            print(f"error: no image {p}", file=sys.stderr)
            return 2
    try:
        from skimage.feature import hog
    except ImportError:
        print("error: scikit-image is missing (pip install -r scripts/requirements.txt)", file=sys.stderr)
        return 2

    tmp = tempfile.TemporaryDirectory(prefix="hog_check_")
    out = args.out or tmp.name
    os.makedirs(out, exist_ok=True)
    synthetic = os.path.join(out, "hog_synthetic.png")
    write_png(synthetic, synthetic_image())

    failed = False
    print(f"camsim hog against skimage.feature.hog {__import__('skimage').__version__} (L2-Hys, 8x8 cells, 2x2 blocks, 9 bins)")
    print("| image | size | blocks | hard binning max diff | interpolated max diff | interpolated mean diff |")
    print("|---|---|---|---|---|---|")
    for path in [synthetic, *args.images]:
        img = read_png(path)
        ref = hog(
            img,
            orientations=9,
            pixels_per_cell=(8, 8),
            cells_per_block=(2, 2),
            block_norm="L2-Hys",
            channel_axis=-1,
            feature_vector=False,
        )
        stem = os.path.splitext(os.path.basename(path))[0]
        hard = camsim_hog(args.camsim, path, os.path.join(out, stem + "_hard.npy"), False)
        interp = camsim_hog(args.camsim, path, os.path.join(out, stem + "_interp.npy"), True)
        if hard is None or interp is None:
            failed = True
            continue
        if hard.shape != ref.shape or interp.shape != ref.shape:
            print(f"FAIL {path}: camsim shape {hard.shape} / {interp.shape}, skimage {ref.shape}")
            failed = True
            continue
        if hard.dtype != np.float32:
            print(f"FAIL {path}: camsim dtype {hard.dtype}, expected float32")
            failed = True
        d_hard = float(np.max(np.abs(hard.astype(np.float64) - ref)))
        d_int = np.abs(interp.astype(np.float64) - ref)
        h, w = img.shape[:2]
        print(
            f"| {os.path.basename(path)} | {w} x {h} | {ref.shape[1]} x {ref.shape[0]} | {d_hard:.3g} "
            f"| {float(d_int.max()):.3g} | {float(d_int.mean()):.3g} |"
        )
        if not d_hard <= TOLERANCE:
            worst = np.unravel_index(np.argmax(np.abs(hard - ref)), ref.shape)
            print(f"FAIL {path}: hard-binning max |diff| {d_hard:.3g} > {TOLERANCE} at {worst}")
            failed = True
    print("HOG: " + ("FAIL" if failed else f"camsim --no-interpolation matches skimage within {TOLERANCE}"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
