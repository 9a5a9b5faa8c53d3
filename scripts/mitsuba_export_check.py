#!/usr/bin/env python3
"""Render a scene with camsim and its `camsim export-mitsuba` export with Mitsuba 3 (scalar_rgb)
and compare the radiance: the image mean per channel and the means of a 4x4 grid of blocks.

Usage: scripts/mitsuba_export_check.py SCENE.toml [--size 64] [--spp 256] [--camsim target/ci/camsim]
Also checks that Mitsuba's camera rays (aperture centre) are camsim's chief rays at a few
pixels, from camsim's camera.json (K, R). Prints the relative difference of the means and writes both renders to the folder it names.
The image-mean limit (--tol, default 2 %) is a Monte Carlo tolerance at 64x64, 256 spp.
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np
import mitsuba as mi

mi.set_variant("scalar_rgb")


def read_rgb(path):
    bmp = mi.Bitmap(path)
    img = np.array(bmp)
    names = [bmp.struct_()[i].name for i in range(bmp.channel_count())]
    return np.stack([img[:, :, names.index(c)] for c in "RGB"], axis=-1)


def ray_error_px(camera_json, sensor):
    """Largest angle, in pixels of fx, between camsim's and Mitsuba's ray at a few pixels."""
    import json
    cam = json.load(open(camera_json))
    K, R = np.array(cam["K"]), np.array(cam["R"])
    W, H = cam["image_size"]
    worst = 0.0
    for u, v in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1), (W / 2, H / 3), (0.3 * W, 0.8 * H)]:
        d = R.T @ np.linalg.solve(K, [u, v, 1.0])
        d /= np.linalg.norm(d)
        ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((u + 0.5) / W, (v + 0.5) / H), mi.Point2f(0.5, 0.5))
        m = np.array(ray.d, dtype=np.float64)
        worst = max(worst, np.arctan2(np.linalg.norm(np.cross(d, m)), d @ m) * K[0][0])
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--camsim", default="target/ci/camsim")
    ap.add_argument("--size", type=int, nargs="+", default=[64])
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--max-depth", type=int, default=None)
    ap.add_argument("--tol", type=float, default=0.02)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    w = args.size[0]
    h = args.size[1] if len(args.size) > 1 else w
    out = args.out or tempfile.mkdtemp(prefix="camsim-mitsuba-export-")
    os.makedirs(out, exist_ok=True)
    size = ["--width", str(w), "--height", str(h)]
    if args.max_depth:
        size += ["--max-depth", str(args.max_depth)]
    subprocess.run([args.camsim, "render", args.scene, "--out", os.path.join(out, "camsim"), "--quiet",
                    "--spp", str(args.spp), "--no-truth"] + size, check=True, stdout=subprocess.DEVNULL)
    subprocess.run([args.camsim, "export-mitsuba", args.scene, "--out", os.path.join(out, "mitsuba"),
                    "--spp", str(args.spp)] + size, check=True, stdout=subprocess.DEVNULL)
    ours = read_rgb(os.path.join(out, "camsim", "radiance.exr"))
    scene = mi.load_file(os.path.join(out, "mitsuba", "scene.xml"))
    ref = np.array(mi.render(scene))[:, :, :3]
    mi.Bitmap(ref).write(os.path.join(out, "mitsuba.exr"))
    got, want = ours.reshape(-1, 3).mean(0), ref.reshape(-1, 3).mean(0)
    rel = got / want - 1.0
    lum = lambda c: 0.2126 * c[..., 0] + 0.7152 * c[..., 1] + 0.0722 * c[..., 2]
    rel_y = lum(got) / lum(want) - 1.0
    blocks = []
    for by in range(4):
        for bx in range(4):
            ys, xs = slice(by * h // 4, (by + 1) * h // 4), slice(bx * w // 4, (bx + 1) * w // 4)
            a, b = lum(ours[ys, xs]).mean(), lum(ref[ys, xs]).mean()
            blocks.append(a / b - 1.0 if b > 0 else 0.0)
    ray_px = ray_error_px(os.path.join(out, "camsim", "camera.json"), scene.sensors()[0])
    ok = bool(np.abs(rel_y) < args.tol) and ray_px < 0.05
    print(f"{'ok  ' if ok else 'FAIL'} {os.path.basename(args.scene)} {w}x{h} {args.spp} spp: "
          f"camsim mean {np.round(got, 4)} mitsuba {np.round(want, 4)} rel RGB {np.round(100 * rel, 2)} % "
          f"luminance {100 * rel_y:+.2f} %; 4x4 block luminance rel (row-major) "
          f"{' '.join(f'{100 * b:+.1f}' for b in blocks)} %; camera rays within {ray_px:.4f} px")
    print(f"renders in {out}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
