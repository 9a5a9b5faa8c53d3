#!/usr/bin/env python3
"""Check camsim's ground-truth files with second readers (called by scripts/test.sh).

Usage: truth_check.py --camsim PATH/TO/camsim [--out DIR]

Renders scenes/motion.toml (two frames, small) with its ground truth, then for every frame:
  - opens truth.exr with the OpenEXR Python bindings: the expected channel names, u32
    channels as uint32, f32 as float32;
  - flow_fwd.flo / flow_bwd.flo (parsed here with numpy, Middlebury layout) equal the EXR's
    flow channels bit for bit where finite, and Middlebury's unknown (1e10) where not;
  - the KITTI PNGs (read with pypng) hold round(flow * 64) + 2^15 and the valid bit (in view
    at the other time and the code within [0, 65535]);
  - depth_mm.png equals round(depth_z * 1000) where valid, 0 elsewhere;
  - instance.png equals the EXR's instance_id;
and then annotations.json with pycocotools (scripts/coco_check.py), and tracks.npz with numpy
(TAP-Vid layout: keys, shapes, dtypes; visible track points inside the image; each query on
its own track). Exits 1 on any mismatch.
"""

import argparse
import os
import subprocess
import sys

import numpy as np
import OpenEXR
import png

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

F32 = ["depth_z", "range", "coverage"] + [f"{l}.{c}" for l in ("position", "normal", "normal_camera", "scene_flow")
                                           for c in "XYZ"] + [f"albedo.{c}" for c in "RGB"] + [
    f"{f}.{c}" for f in ("flow_fwd", "flow_bwd") for c in "UV"]
U32 = ["instance_id", "class_id", "material_id", "occlusion_fwd", "occlusion_bwd"] + [
    f"boundary.{b}" for b in ("depth", "normal", "instance", "albedo", "any")]


def read_png(path):
    w, h, rows, info = png.Reader(filename=path).read()
    a = np.vstack([np.asarray(r, dtype=np.uint32) for r in rows])
    planes = info["planes"]
    return a.reshape(h, w, planes) if planes > 1 else a.reshape(h, w)


def read_flo(path):
    raw = open(path, "rb").read()
    tag, = np.frombuffer(raw[:4], "<f4")
    w, h = np.frombuffer(raw[4:12], "<i4")
    assert tag == np.float32(202021.25), f"{path}: bad tag {tag}"
    data = np.frombuffer(raw[12:], "<f4").reshape(h, w, 2)
    return data[..., 0], data[..., 1]


def check_frame(d, problems):
    with OpenEXR.File(os.path.join(d, "truth.exr"), separate_channels=True) as f:
        ch = {n: np.asarray(c.pixels) for n, c in f.channels().items()}
    missing = sorted(set(F32 + U32) - set(ch))
    if missing:
        problems.append(f"{d}: truth.exr lacks {missing}")
        return
    for n in F32:
        if ch[n].dtype != np.float32:
            problems.append(f"{d}: {n} is {ch[n].dtype}, expected float32")
    for n in U32:
        if ch[n].dtype != np.uint32:
            problems.append(f"{d}: {n} is {ch[n].dtype}, expected uint32")
    for name in ("flow_fwd", "flow_bwd"):
        u, v = read_flo(os.path.join(d, f"{name}.flo"))
        for got, want, c in ((u, ch[f"{name}.U"], "U"), (v, ch[f"{name}.V"], "V")):
            ok = np.isfinite(want)
            if not np.array_equal(got[ok].view(np.uint32), want[ok].view(np.uint32)):
                problems.append(f"{d}: {name}.flo {c} differs from truth.exr")
            if np.any(got[~ok] != np.float32(1e10)):
                problems.append(f"{d}: {name}.flo: unknown flow not written as 1e10")
        k = read_png(os.path.join(d, f"{name}_kitti.png"))
        occl = ch["occlusion_fwd" if name == "flow_fwd" else "occlusion_bwd"]
        codes = {c: np.floor(ch[f"{name}.{c}"].astype(np.float64) * 64 + 32768 + 0.5) for c in "UV"}
        # Valid: in view at the other time, and both codes storable (|flow| within ~512 px;
        # beyond it camsim writes the pixel invalid instead of clamping).
        valid = (occl & 2) == 0
        for q in codes.values():
            valid &= np.isfinite(q) & (q >= 0) & (q <= 65535)
        if not np.array_equal(k[..., 2] > 0, valid):
            problems.append(f"{d}: {name}_kitti.png valid bit differs from the out-of-view mask and range")
        for plane, c in ((0, "U"), (1, "V")):
            want = codes[c]
            if not np.array_equal(k[..., plane][valid], want[valid].astype(np.uint32)):
                problems.append(f"{d}: {name}_kitti.png {c} is not round(64 flow) + 2^15")
    depth = read_png(os.path.join(d, "depth_mm.png"))
    z = ch["depth_z"].astype(np.float64)
    ok = np.isfinite(z) & (z > 0) & (np.floor(z * 1000 + 0.5) <= 65535)
    if not np.array_equal(depth[ok], np.floor(z[ok] * 1000 + 0.5).astype(np.uint32)) or np.any(depth[~ok] != 0):
        problems.append(f"{d}: depth_mm.png is not round(depth_z * 1000)")
    inst = read_png(os.path.join(d, "instance.png"))
    if not np.array_equal(inst, ch["instance_id"]):
        problems.append(f"{d}: instance.png differs from truth.exr instance_id")
    return len(ch)


TRACK_KEYS = {"query_points": (np.float32, 2), "tracks": (np.float32, 3), "occluded": (np.bool_, 2),
              "out_of_view": (np.bool_, 2), "depth_m": (np.float32, 2), "blur_px": (np.float32, 2),
              "instance_id": (np.uint32, 1), "on_keypoint": (np.bool_, 1)}


def check_tracks(out, frames, problems):
    """tracks.npz of the sequence in `out` (`frames` frame folders): returns the track count."""
    path = os.path.join(out, "tracks.npz")
    if not os.path.isfile(path):
        problems.append(f"{path}: missing")
        return 0
    z = np.load(path)
    for key, (dtype, ndim) in TRACK_KEYS.items():
        if key not in z.files:
            problems.append(f"{path}: key {key} missing")
            return 0
        if z[key].dtype != dtype or z[key].ndim != ndim:
            problems.append(f"{path}: {key} is {z[key].dtype} with {z[key].ndim} dims, expected {np.dtype(dtype)} "
                            f"with {ndim}")
    q, tr, occ = z["query_points"], z["tracks"], z["occluded"]
    n, t = occ.shape
    w, h = png.Reader(filename=os.path.join(out, "frame_000000", "image.png")).read()[:2]
    shapes = {"query_points": (n, 3), "tracks": (n, t, 2), "out_of_view": (n, t), "depth_m": (n, t),
              "blur_px": (n, t), "instance_id": (n,), "on_keypoint": (n,)}
    for key, shape in shapes.items():
        if z[key].shape != shape:
            problems.append(f"{path}: {key} has shape {z[key].shape}, expected {shape}")
            return n
    if t != frames or n == 0:
        problems.append(f"{path}: {n} tracks of {t} frames, expected some tracks of {frames}")
    vis = ~occ
    x, y = tr[..., 0][vis], tr[..., 1][vis]
    if not (np.all(x >= -0.5) and np.all(x <= w - 0.5) and np.all(y >= -0.5) and np.all(y <= h - 0.5)):
        problems.append(f"{path}: a visible track point lies outside the {w} x {h} image")
    if np.any(z["out_of_view"] & ~occ):
        problems.append(f"{path}: out_of_view without occluded")
    if np.any(z["instance_id"] == 0):
        problems.append(f"{path}: a track on the background")
    k = q[:, 0].astype(int)
    at_query = tr[np.arange(n), k]
    if np.any(occ[np.arange(n), k]) or not np.allclose(at_query[:, 0], q[:, 2], atol=1e-3) or not np.allclose(
            at_query[:, 1], q[:, 1], atol=1e-3):
        problems.append(f"{path}: a track does not pass visibly through its query point (frame, y, x)")
    return n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--camsim", required=True)
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "truth-check"))
    a = ap.parse_args()
    out = a.out
    subprocess.run([a.camsim, "render", os.path.join(ROOT, "scenes", "motion.toml"), "--out", out, "--width", "96",
                    "--height", "64", "--spp", "4", "--frames", "2", "--quiet"], check=True, stdout=subprocess.DEVNULL)
    frames = sorted(os.path.join(out, n) for n in os.listdir(out) if n.startswith("frame_"))
    frames = frames or [out]
    problems = []
    channels = 0
    for d in frames:
        channels = check_frame(d, problems) or channels
    tracks = check_tracks(out, len(frames), problems) if len(frames) > 1 else 0
    coco = subprocess.run([sys.executable, os.path.join(HERE, "coco_check.py"), out])
    if coco.returncode != 0:
        problems.append(f"coco_check.py failed on {out}")
    for p in problems:
        print("FAIL", p)
    print(f"truth check: {len(frames)} frame(s), {channels} EXR channels read by OpenEXR, {tracks} tracks, "
          f"{'OK' if not problems else f'{len(problems)} problem(s)'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
