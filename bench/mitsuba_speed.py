#!/usr/bin/env python3
"""camsim against Mitsuba 3 on the same scenes: speed at equal settings and at equal quality.

For each scene, `camsim export-mitsuba` writes the Mitsuba scene, and both renderers render it
at the same resolution, samples per pixel and maximum path depth, one after the other in this
one run (same machine, same load):

* camsim: `camsim render SCENE --no-truth` (build it with `cargo build --release`); its own
  printed render time (path tracing only, no loading or BVH build) and Msamples/s, and the
  process's wall time (loading, BVH, rendering, writing the EXR/PNG files).
* Mitsuba: the `llvm_ad_rgb` variant (drjit's LLVM JIT, all cores; falls back to `scalar_rgb`
  if the LLVM library is missing, and says so). The first render of the process compiles the
  kernels (the `first` column, its wall time); the timed renders after it are warm
  (drjit also caches compiled kernels on disk, so even `first` may be warm). Wall = load +
  render.
* equal quality: relative MSE, mean over pixels and channels of (x - ref)^2 / (ref^2 + 0.01 s^2)
  (s = mean of the reference), against a reference that is the average of a high-spp camsim
  and a high-spp Mitsuba render (so neither renderer is favoured by being its own
  reference), minus the reference's own expected error (its variance from camsim's variance
  channel and Mitsuba's `moment` integrator). Each renderer renders at two spp levels; relMSE
  = k / spp is fitted through them and render time = t0 + t1 spp; the time each needs to
  reach the relMSE camsim reaches at the higher level is then t0 + t1 k / target.

Prints a table with the ratios camsim / Mitsuba (time ratios below 1 and Msamples/s ratios
above 1 mean camsim is faster). See bench/README.md.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import OpenEXR

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scripts"))
from mitsuba_check import radiance_variant, scene_settings, write_variant  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
# name: (width, height); max depth from the scene file (Cornell: 8).
DEFAULT_SCENES = {"cornell": (512, 512), "spheres": (384, 288), "robot_gltf": (256, 256)}


def pick_variant(want="llvm_ad_rgb"):
    import mitsuba as mi
    if want == "scalar_rgb":
        mi.set_variant("scalar_rgb")
        return mi, "scalar_rgb", "scalar_rgb (asked for; 2 threads, no SIMD across samples)"
    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM):
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM
    try:
        mi.set_variant("llvm_ad_rgb")
        import drjit as dr
        dr.eval(dr.llvm.Float(1.0))  # fails here when the LLVM library cannot be loaded
        return mi, "llvm_ad_rgb", f"llvm_ad_rgb ({dr.thread_count()} threads)"
    except Exception as e:  # no LLVM: scalar, with the reason
        mi.set_variant("scalar_rgb")
        return mi, "scalar_rgb", f"scalar_rgb (FALLBACK: llvm_ad_rgb unavailable: {e})"


def camsim_render(camsim, toml, out, w, h, spp, depth, seed, truth=False):
    cmd = [camsim, "render", toml, "--out", out, "--quiet", "--width", str(w), "--height", str(h),
           "--spp", str(spp), "--max-depth", str(depth), "--seed", str(seed)]
    if not truth:
        cmd.append("--no-truth")
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    wall = time.perf_counter() - t
    m = re.search(r"([0-9.]+) s, ([0-9.]+) Msamples/s\)", p.stdout)
    if not m:
        raise RuntimeError(f"cannot parse camsim's output: {p.stdout!r}")
    ch = OpenEXR.File(os.path.join(out, "radiance.exr"), separate_channels=True).channels()
    img = np.stack([ch[c].pixels for c in "RGB"], axis=-1).astype(np.float64)
    var = np.stack([ch[f"variance.{c}"].pixels for c in "RGB"], axis=-1).astype(np.float64)
    return {"wall": wall, "render": float(m.group(1)), "msps": float(m.group(2)), "img": img, "var": var}


class Mitsuba:
    def __init__(self, mi, xml, w, h, depth):
        self.mi, self.xml, self.w, self.h, self.depth = mi, xml, w, h, depth
        self.cold = None

    def render(self, spp, seed):
        import drjit as dr
        mi = self.mi
        t = time.perf_counter()
        scene = mi.load_file(self.xml, spp=spp, width=self.w, height=self.h, max_depth=self.depth, seed=seed)
        t_load = time.perf_counter() - t
        t = time.perf_counter()
        img = np.array(scene.integrator().render(scene, seed=seed, spp=spp), dtype=np.float64)
        dr.sync_thread()
        t_render = time.perf_counter() - t
        return {"wall": t_load + t_render, "render": t_render, "msps": self.w * self.h * spp / t_render / 1e6,
                "img": img[:, :, :3]}

    def reference(self, spp, seed, per_pass=32):
        """Mean and variance of the mean from the `moment` integrator, in passes of
        `per_pass` spp (a JIT variant traces all of a pass's samples at once)."""
        mi = self.mi
        xml = write_variant(self.xml, "bench_moment.xml", radiance_variant)
        passes = max(1, spp // per_pass)
        scene = mi.load_file(xml, spp=per_pass, width=self.w, height=self.h, max_depth=self.depth, seed=seed)
        m1 = m2 = 0.0
        for i in range(passes):
            scene.integrator().render(scene, seed=seed * 1000 + i, spp=per_pass)
            bmp = scene.sensors()[0].film().bitmap(raw=False)
            arr = np.array(bmp, copy=True).astype(np.float64)
            names = [bmp.struct_()[j].name for j in range(bmp.channel_count())]
            get = lambda n: arr[:, :, names.index(n)]
            m1 = m1 + np.stack([get(f"nested.path.{c}") for c in "RGB"], axis=-1) / passes
            m2 = m2 + np.stack([get(f"m2_nested.path.{c}") for c in "RGB"], axis=-1) / passes
        n = passes * per_pass
        return m1, np.maximum(m2 - m1 * m1, 0.0) / max(n - 1, 1)


def rel_mse(img, ref, ref_var):
    s = float(ref.mean())
    d = ref * ref + 0.01 * s * s
    return float(np.mean((img - ref) ** 2 / d) - np.mean(ref_var / d))


def fit(levels, errs, times):
    """relMSE = k / spp (least squares through the origin in 1/spp), time = t0 + t1 spp."""
    x = 1.0 / np.asarray(levels, dtype=np.float64)
    k = float(np.dot(x, errs) / np.dot(x, x))
    t1, t0 = np.polyfit(np.asarray(levels, dtype=np.float64), np.asarray(times), 1)
    return k, float(t0), float(t1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--camsim", default="target/release/camsim")
    ap.add_argument("--scenes", nargs="*", default=list(DEFAULT_SCENES),
                    help="scenes/mitsuba/NAME.toml; resolution from the defaults or the scene file")
    ap.add_argument("--levels", type=int, nargs=2, default=[16, 64], help="the two spp levels")
    ap.add_argument("--ref-spp", type=int, default=256, help="spp of each half of the reference")
    ap.add_argument("--variant", choices=["llvm_ad_rgb", "scalar_rgb"], default="llvm_ad_rgb",
                    help="Mitsuba variant (llvm_ad_rgb falls back to scalar_rgb without LLVM, and says so)")
    args = ap.parse_args()
    mi, variant, variant_line = pick_variant(args.variant)
    print(f"Mitsuba {mi.__version__} {variant_line}; camsim {args.camsim}; {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}", flush=True)
    tmp = tempfile.mkdtemp(prefix="camsim-mitsuba-speed-")
    rows = []
    t_all = time.perf_counter()
    for name in args.scenes:
        toml = os.path.join(ROOT, "scenes", "mitsuba", f"{name}.toml")
        sw, sh, _, depth, _ = scene_settings(toml)
        w, h = DEFAULT_SCENES.get(name, (sw, sh))
        exp = os.path.join(tmp, name, "export")
        subprocess.run([args.camsim, "export-mitsuba", toml, "--out", exp], check=True, capture_output=True)
        mit = Mitsuba(mi, os.path.join(exp, "scene.xml"), w, h, depth)
        # Warm-up: the first Mitsuba render of a scene compiles (llvm) its kernels.
        first = mit.render(args.levels[0], seed=99)
        cam, mts = [], []
        for i, spp in enumerate(args.levels):
            cam.append(camsim_render(args.camsim, toml, os.path.join(tmp, name, f"camsim{spp}"), w, h, spp, depth, 10 + i))
            mts.append(mit.render(spp, seed=20 + i))
            print(f"  {name} {w}x{h} depth {depth} {spp:4d} spp: camsim {cam[-1]['render']:.2f} s render "
                  f"({cam[-1]['msps']:.2f} Msamples/s), {cam[-1]['wall']:.2f} s wall | Mitsuba {mts[-1]['render']:.2f} s "
                  f"render ({mts[-1]['msps']:.2f} Msamples/s), {mts[-1]['wall']:.2f} s wall", flush=True)
        ref_c = camsim_render(args.camsim, toml, os.path.join(tmp, name, "camsim_ref"), w, h, args.ref_spp, depth, 7)
        ref_m, var_m = mit.reference(args.ref_spp, seed=8)
        ref = 0.5 * (ref_c["img"] + ref_m)
        ref_var = 0.25 * (ref_c["var"] + var_m)
        e_c = [rel_mse(r["img"], ref, ref_var) for r in cam]
        e_m = [rel_mse(r["img"], ref, ref_var) for r in mts]
        k_c, t0_c, t1_c = fit(args.levels, e_c, [r["render"] for r in cam])
        k_m, t0_m, t1_m = fit(args.levels, e_m, [r["render"] for r in mts])
        target = e_c[-1]
        eq_c = t0_c + t1_c * k_c / target
        eq_m = t0_m + t1_m * k_m / target
        print(f"  {name}: relMSE camsim {e_c[0]:.3e} / {e_c[1]:.3e}, Mitsuba {e_m[0]:.3e} / {e_m[1]:.3e} at "
              f"{args.levels[0]} / {args.levels[1]} spp (k = relMSE x spp: camsim {k_c:.3f}, Mitsuba {k_m:.3f}); "
              f"camsim-vs-Mitsuba reference halves differ by {100 * (ref_c['img'].mean() / ref_m.mean() - 1):+.2f} % in mean",
              flush=True)
        rows.append({"name": name, "res": f"{w}x{h}", "depth": depth, "spp": args.levels[-1],
                     "c_wall": cam[-1]["wall"], "c_render": cam[-1]["render"], "c_msps": cam[-1]["msps"],
                     "m_wall": mts[-1]["wall"], "m_render": mts[-1]["render"], "m_msps": mts[-1]["msps"],
                     "m_first": first["wall"], "target": target, "eq_c": eq_c, "eq_m": eq_m,
                     "spp_m": k_m / target, "spp_c": k_c / target})

    print()
    print(f"Mitsuba variant: {variant_line}")
    print(f"{'scene':<12} {'res':>8} {'depth':>5} {'spp':>4} | {'camsim wall':>11} {'render':>7} {'Ms/s':>6} | "
          f"{'Mitsuba wall':>12} {'render':>7} {'Ms/s':>6} {'first':>6} | {'wall':>5} {'render':>6} {'Ms/s':>5} | "
          f"{'relMSE':>8} {'camsim':>12} {'Mitsuba':>13} {'eq. quality':>11}")
    print(f"{'':<12} {'':>8} {'':>5} {'':>4} | {'s':>11} {'s':>7} {'':>6} | {'s':>12} {'s':>7} {'':>6} {'s':>6} | "
          f"{'ratios camsim / Mitsuba':>20} | {'target':>8} {'spp, s':>12} {'spp, s':>13} {'time ratio':>11}")
    for r in rows:
        print(f"{r['name']:<12} {r['res']:>8} {r['depth']:>5} {r['spp']:>4} | {r['c_wall']:>11.2f} {r['c_render']:>7.2f} "
              f"{r['c_msps']:>6.2f} | {r['m_wall']:>12.2f} {r['m_render']:>7.2f} {r['m_msps']:>6.2f} {r['m_first']:>6.2f} | "
              f"{r['c_wall'] / r['m_wall']:>5.2f} {r['c_render'] / r['m_render']:>6.2f} {r['c_msps'] / r['m_msps']:>5.2f} | "
              f"{r['target']:>8.2e} {r['spp_c']:>5.0f}, {r['eq_c']:>5.2f} {r['spp_m']:>6.0f}, {r['eq_m']:>5.2f} "
              f"{r['eq_c'] / r['eq_m']:>11.2f}")
    print(f"(renders in {tmp}; {time.perf_counter() - t_all:.0f} s in all)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
