#!/usr/bin/env python3
"""Cross-check camsim against Mitsuba 3 (scalar_rgb) on the reference scenes in scenes/mitsuba/.

For every scene, camsim renders it (`camsim render`: radiance.exr with its per-pixel variance
of the mean, and truth.exr) and exports it (`camsim export-mitsuba`), and Mitsuba renders the
export at the same resolution, samples per pixel and path depth. Then:

Radiance (camsim radiance.exr against Mitsuba's `path` integrator):
  * mean: per channel, |mean camsim / mean Mitsuba - 1| < 1 %;
  * mean per material (camsim's material_id, fully covered pixels, R + G + B): within
    1 % + 4 standard errors of the two renders' noise (a per-pixel Z-test at 1024 spp has
    about 3 % noise per pixel and lets a 10 % bias on one small object through);
  * relative MSE, mean over pixels and channels of (c - m)^2 / (m^2 + 0.01 s^2) (s = the
    image's mean value), must stay below 2x what the two renders' noise alone gives
    (the same sum with the variances in place of (c - m)^2) plus 1e-4 (a 1 % bias);
  * per-pixel Z-test, after Mitsuba's own render tests (src/render/tests/test_renders.py):
    z = |c - m| / sqrt(var_c + var_m), two-sided p-value, significance 0.01 with the Sidak
    correction for the pixel count, alpha = 1 - 0.99^(1 / pixels); it passes when at least
    99.5 % of the pixel channels have p > alpha. var_c is camsim's variance of the pixel mean;
    var_m is Mitsuba's, from the `moment` integrator wrapped around an `aov` integrator that
    nests the exported `path` integrator (so the second moments are of the RGB channels, not
    of XYZ), divided by spp. Mitsuba sanitises its per-sample variance with a floor of 1e-4
    for images of unit scale; here the floor is 1e-4 s^2 per sample (s = the image mean),
    since camsim's radiance is in nits.

Ground truth (camsim truth.exr against Mitsuba's `aov` integrator, "dd.y:depth,
nn:sh_normal, si:shape_index"), on interior pixels (camsim coverage 1 and all 8 neighbours
of the same instance). The AOVs are rendered at exactly the pixel centres: a `stratified`
sampler with jitter off and 1 sample per pixel puts the film sample at (0.5, 0.5) of each
pixel and the aperture sample at the lens centre, i.e. camsim's chief rays (also for the
thin lens), so the values are point values, like camsim's, and not footprint means:
  * range: relative difference < 1e-4. Mitsuba's `depth` AOV is the ray's t, measured from
    the ray origin, which Mitsuba's perspective and thin-lens sensors move forward to the
    near clip plane (near_clip / cos(theta) from the centre of projection); that offset is
    added back (without it the error would be 1e-3 m / 3.9 m = 2.6e-4 in the Cornell box).
    Both are float32 ray-triangle distances on the same triangles (a few 1e-7 relative).
  * normals: max component difference < 1e-3 (both are unit shading normals, interpolated
    from the same vertex normals or the face normal).
  * instance masks: Mitsuba's shape_index is 1 + the shape's position in scene.shapes()
    (loaded without mesh merging), mapped to camsim instance ids through the shape ids of
    export.json; per instance (background included) the IoU of the two masks on interior
    pixels must exceed 0.999.

Prints one line per check and 'N passed, N failed', and exits 1 on any failure, writing
side-by-side PNGs and the EXRs (both renders, differences, p-values) of the failing scene
to a folder the message names.
"""
import argparse
import copy
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np
import OpenEXR

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib
import mitsuba as mi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENES = ["cornell", "spheres", "thin_lens", "grazing_checker", "point_spot", "crate_obj", "robot_gltf"]
SIGNIFICANCE = 0.01
MIN_PASS_FRACTION = 0.995
MEAN_REL_LIMIT = 0.01
RANGE_REL_LIMIT = 1e-4
NORMAL_LIMIT = 1e-3
IOU_LIMIT = 0.999
# not_exported lines of export.json that do not change scene radiance.
RADIANCE_ONLY = ("image sensor", "exposure and metering")


def read_exr(path):
    return OpenEXR.File(path, separate_channels=True).channels()


def scene_settings(path):
    with open(path, "rb") as f:
        desc = tomllib.load(f)
    w, h = desc["camera"]["resolution"]
    r = desc.get("render", {})
    return int(w), int(h), int(r.get("spp", 64)), int(r.get("max_depth", 8)), int(r.get("seed", 0))


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stderr.strip()}")
    return p.stdout


# --------------------------------------------------------------------------- Mitsuba XML edits

def top_level(root, tag):
    found = [e for e in root if e.tag == tag]
    if len(found) != 1:
        raise RuntimeError(f"scene.xml: expected one top-level <{tag}>, found {len(found)}")
    return found[0]


def write_variant(xml_path, out_name, edit):
    """Writes a copy of the exported scene.xml, changed by `edit(root)`, next to it (so
    relative mesh and texture paths still resolve)."""
    tree = ET.parse(xml_path)
    edit(tree.getroot())
    out = os.path.join(os.path.dirname(xml_path), out_name)
    tree.write(out)
    return out


def radiance_variant(root):
    """path -> moment(aov(path)): per-channel RGB first and second moments."""
    integ = top_level(root, "integrator")
    if integ.get("type") != "path":
        raise RuntimeError(f"scene.xml: integrator type {integ.get('type')!r}, expected 'path'")
    inner = copy.deepcopy(integ)
    inner.set("name", "path")
    integ.clear()
    integ.set("type", "moment")
    aov = ET.SubElement(integ, "integrator", {"type": "aov", "name": "nested"})
    ET.SubElement(aov, "string", {"name": "aovs", "value": ""})
    aov.append(inner)


def aov_variant(root):
    """path -> aov(depth, sh_normal, shape_index); sampler -> one unjittered stratified sample
    per pixel (the pixel centre, the lens centre)."""
    integ = top_level(root, "integrator")
    integ.clear()
    integ.set("type", "aov")
    ET.SubElement(integ, "string", {"name": "aovs", "value": "dd.y:depth,nn:sh_normal,si:shape_index"})
    sensor = top_level(root, "sensor")
    for s in [e for e in sensor if e.tag == "sampler"]:
        sensor.remove(s)
    sampler = ET.SubElement(sensor, "sampler", {"type": "stratified"})
    ET.SubElement(sampler, "integer", {"name": "sample_count", "value": "1"})
    ET.SubElement(sampler, "boolean", {"name": "jitter", "value": "false"})


def film_channels(scene):
    bmp = scene.sensors()[0].film().bitmap(raw=False)
    arr = np.array(bmp, copy=True)
    names = [bmp.struct_()[i].name for i in range(bmp.channel_count())]
    return {n: arr[:, :, i] for i, n in enumerate(names)}


def mitsuba_radiance(xml, w, h, spp, max_depth, seed):
    scene = mi.load_file(xml, spp=spp, width=w, height=h, max_depth=max_depth, seed=seed)
    scene.integrator().render(scene, seed=seed, spp=spp)
    ch = film_channels(scene)
    rgb = np.stack([ch[f"nested.path.{c}"] for c in "RGB"], axis=-1).astype(np.float64)
    m2 = np.stack([ch[f"m2_nested.path.{c}"] for c in "RGB"], axis=-1).astype(np.float64)
    per_sample = np.maximum(m2 - rgb * rgb, 0.0) * spp / max(spp - 1, 1)
    return rgb, per_sample / spp


def mitsuba_aovs(xml, w, h):
    scene = mi.load_file(xml, optimize=False, width=w, height=h)
    scene.integrator().render(scene, seed=0, spp=1)
    ch = film_channels(scene)
    sensor = scene.sensors()[0]
    c = np.array(sensor.world_transform() @ mi.Point3f(0.0, 0.0, 0.0))
    # Distance from the centre of projection to where Mitsuba's camera ray starts (the near
    # clip plane), through each pixel centre's chief ray.
    offset = np.zeros((h, w))
    for v in range(h):
        for u in range(w):
            ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f((u + 0.5) / w, (v + 0.5) / h), mi.Point2f(0.5, 0.5))
            offset[v, u] = np.linalg.norm(np.array(ray.o) - c)
    depth = ch["dd.y.T"].astype(np.float64)
    valid = depth > 0.0
    rng = np.where(valid, depth + offset, np.inf)
    normal = np.stack([ch[f"nn.{a}"] for a in "XYZ"], axis=-1).astype(np.float64)
    index = np.rint(ch["si.I"]).astype(np.int64)
    ids = [s.id() for s in scene.shapes()]
    return rng, normal, index, ids, offset


# --------------------------------------------------------------------------- statistics

def normal_sf2(z):
    """Two-sided p-value of a standard normal statistic."""
    return np.vectorize(math.erfc)(np.asarray(z) / math.sqrt(2.0))


def interior_mask(inst, coverage):
    h, w = inst.shape
    m = coverage >= 1.0
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = False
    c = inst[1:-1, 1:-1]
    same = np.ones_like(c, dtype=bool)
    for dv in (-1, 0, 1):
        for du in (-1, 0, 1):
            same &= inst[1 + dv:h - 1 + dv, 1 + du:w - 1 + du] == c
    m[1:-1, 1:-1] &= same
    return m


# --------------------------------------------------------------------------- output on failure

def tonemap(img, scale):
    return np.clip(img / max(scale, 1e-12), 0.0, None)


def write_failure(folder, name, cam, mit, z, p, alpha, truth_maps):
    os.makedirs(folder, exist_ok=True)
    s = 2.0 * float(np.mean(mit))
    diff = np.abs(cam - mit)
    fail = (p <= alpha).any(axis=-1)
    zmap = np.clip(z.max(axis=-1) / 5.0, 0.0, 1.0)
    zrgb = np.stack([zmap, zmap * 0.0, 1.0 - zmap], axis=-1)
    zrgb[fail] = [1.0, 1.0, 0.0]
    strip = np.concatenate([tonemap(cam, s), tonemap(mit, s), tonemap(diff, 0.1 * s), zrgb], axis=1)
    strip = np.repeat(np.repeat(strip, 4, axis=0), 4, axis=1)
    mi.util.write_bitmap(os.path.join(folder, f"{name}_camsim_mitsuba_absdiff_z.png"), strip.astype(np.float32), write_async=False)
    for tag, img in (("camsim", cam), ("mitsuba", mit), ("absdiff", diff), ("z", z), ("pvalue", p)):
        mi.Bitmap(img.astype(np.float32)).write(os.path.join(folder, f"{name}_{tag}.exr"))
    for tag, img in truth_maps.items():
        mi.Bitmap(np.ascontiguousarray(img.astype(np.float32))).write(os.path.join(folder, f"{name}_{tag}.exr"))


def per_material(name, tr, cam, var_c, mit, var_m, checks):
    """camsim / Mitsuba - 1 of the mean radiance (RGB summed) over each material's fully
    covered pixels (camsim's material_id and coverage), with its Monte Carlo standard error;
    every material with 16 pixels or more must agree within 1 % + 4 standard errors."""
    mat = tr["material_id"].pixels.astype(np.int64)
    full = tr["coverage"].pixels >= 1.0
    parts, worst, ok = [], None, True
    for m in np.unique(mat[full & (mat > 0)]):
        sel = full & (mat == m)
        n = int(sel.sum())
        if n < 16:
            continue
        c, mm = cam[sel].sum(), mit[sel].sum()
        rel = c / mm - 1.0
        se = math.sqrt((var_c[sel] + var_m[sel]).sum()) / mm
        limit = MEAN_REL_LIMIT + 4.0 * se
        ok &= abs(rel) < limit
        if worst is None or abs(rel) / limit > worst[0]:
            worst = (abs(rel) / limit, m, rel, limit)
        parts.append(f"{m}: {100 * rel:+.2f} +- {100 * se:.2f} %")
    if worst is None:
        return
    checks.report(ok, f"{name} mean per material_id (RGB sum, covered px): worst material {worst[1]} "
                      f"{100 * worst[2]:+.2f} % (limit 1 % + 4 s.e. = {100 * worst[3]:.2f} %); all: " + ", ".join(parts))


# --------------------------------------------------------------------------- one scene

class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0
        self.scene_failed = False

    def report(self, ok, text):
        print(f"{'ok  ' if ok else 'FAIL'} {text}", flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1
            self.scene_failed = True


def check_scene(args, name, out_root, checks):
    t0 = time.time()
    checks.scene_failed = False
    toml = os.path.join(ROOT, "scenes", "mitsuba", f"{name}.toml")
    w, h, spp, max_depth, seed = scene_settings(toml)
    if args.spp:
        spp = args.spp
    out = os.path.join(out_root, name)
    cam_dir, exp_dir = os.path.join(out, "camsim"), os.path.join(out, "export")
    run([args.camsim, "render", toml, "--out", cam_dir, "--quiet", "--width", str(w), "--height", str(h),
         "--spp", str(spp), "--max-depth", str(max_depth), "--seed", str(seed)])
    t_camsim = time.time() - t0
    run([args.camsim, "export-mitsuba", toml, "--out", exp_dir])
    with open(os.path.join(exp_dir, "export.json")) as f:
        export = json.load(f)
    xml = os.path.join(exp_dir, "scene.xml")
    # The exporter always lists the sensor and the exposure (radiance is compared, so they do
    # not matter); anything else it could not express makes the comparison meaningless.
    missing = [n for n in export.get("not_exported", []) if not n.startswith(RADIANCE_ONLY)]
    checks.report(not missing, f"{name} export: not exported {missing or 'nothing that changes radiance'}"
                  + (f"; baked {export['baked']}" if export.get("baked") else ""))

    # Radiance.
    ch = read_exr(os.path.join(cam_dir, "radiance.exr"))
    cam = np.stack([ch[c].pixels for c in "RGB"], axis=-1).astype(np.float64)
    var_c = np.stack([ch[f"variance.{c}"].pixels for c in "RGB"], axis=-1).astype(np.float64)
    t1 = time.time()
    mit, var_m = mitsuba_radiance(write_variant(xml, "check_radiance.xml", radiance_variant), w, h, spp, max_depth, seed + 1)
    t_mitsuba = time.time() - t1

    pixels = w * h
    mean_c, mean_m = cam.reshape(-1, 3).mean(0), mit.reshape(-1, 3).mean(0)
    rel = mean_c / mean_m - 1.0
    se = np.sqrt((var_c + var_m).reshape(-1, 3).sum(0)) / pixels / mean_m
    checks.report(bool(np.all(np.abs(rel) < MEAN_REL_LIMIT)),
                  f"{name} mean per channel: camsim {np.round(mean_c, 5)} mitsuba {np.round(mean_m, 5)} "
                  f"rel diff {np.round(rel * 100, 3)} % (noise s.e. {np.round(se * 100, 3)} %; limit 1 %)")

    s = float(mean_m.mean())
    denom = mit * mit + 0.01 * s * s
    relmse = float(np.mean((cam - mit) ** 2 / denom))
    relmse_noise = float(np.mean((var_c + var_m) / denom))
    limit = 2.0 * relmse_noise + 1e-4
    checks.report(relmse < limit, f"{name} relative MSE {relmse:.3e} (noise alone {relmse_noise:.3e}; limit {limit:.3e})")

    floor = 1e-4 * s * s / spp
    z = np.abs(cam - mit) / np.sqrt(np.maximum(var_c, floor) + np.maximum(var_m, floor))
    p = normal_sf2(z)
    alpha = 1.0 - (1.0 - SIGNIFICANCE) ** (1.0 / pixels)
    frac = float(np.count_nonzero(p > alpha)) / (3 * pixels)
    checks.report(frac >= MIN_PASS_FRACTION,
                  f"{name} Z-test: {100 * frac:.2f} % of pixel channels pass (limit {100 * MIN_PASS_FRACTION:.1f} %), "
                  f"alpha {alpha:.2e} (Sidak, {pixels} px), min p {p.min():.1e}, max z {z.max():.2f}")

    mi.Bitmap(mit.astype(np.float32)).write(os.path.join(out, "mitsuba_radiance.exr"))

    # Ground truth.
    tr = read_exr(os.path.join(cam_dir, "truth.exr"))
    per_material(name, tr, cam, var_c, mit, var_m, checks)
    inst = tr["instance_id"].pixels.astype(np.int64)
    cov = tr["coverage"].pixels.astype(np.float64)
    rng_c = tr["range"].pixels.astype(np.float64)
    nrm_c = np.stack([tr[f"normal.{a}"].pixels for a in "XYZ"], axis=-1).astype(np.float64)
    rng_m, nrm_m, index, ids, offset = mitsuba_aovs(write_variant(xml, "check_aov.xml", aov_variant), w, h)
    interior = interior_mask(inst, cov)
    covered = interior & (inst > 0)

    with np.errstate(invalid="ignore", divide="ignore"):
        r = np.abs(rng_m - rng_c) / rng_c
    r_in = np.where(covered, r, 0.0)
    worst = float(r_in.max()) if covered.any() else 0.0
    checks.report(bool(covered.any()) and worst < RANGE_REL_LIMIT,
                  f"{name} range: max rel diff {worst:.2e} on {int(covered.sum())} interior px (limit {RANGE_REL_LIMIT:.0e}; "
                  f"near-clip offset added {offset.min():.2e}..{offset.max():.2e} m)")

    nd = np.abs(nrm_m - nrm_c).max(axis=-1)
    nd_in = np.where(covered, nd, 0.0)
    checks.report(bool(covered.any()) and float(nd_in.max()) < NORMAL_LIMIT,
                  f"{name} normals: max component diff {float(nd_in.max()):.2e} on {int(covered.sum())} interior px "
                  f"(limit {NORMAL_LIMIT:.0e})")

    to_inst = {s["id"]: int(s["instance_id"]) for s in export["shapes"]}
    lut = np.zeros(len(ids) + 1, dtype=np.int64)
    unknown = [i for i in ids if i not in to_inst]
    for k, sid in enumerate(ids):
        lut[k + 1] = to_inst.get(sid, -1)
    inst_m = np.where((index >= 0) & (index <= len(ids)), lut[np.clip(index, 0, len(ids))], -2)
    ious = {}
    for k in sorted(set(np.unique(inst[interior])) | set(np.unique(inst_m[interior]))):
        a, b = interior & (inst == k), interior & (inst_m == k)
        ious[int(k)] = np.count_nonzero(a & b) / max(np.count_nonzero(a | b), 1)
    worst_iou = min(ious.values()) if ious else 0.0
    worst_k = min(ious, key=ious.get) if ious else None
    checks.report(not unknown and worst_iou > IOU_LIMIT,
                  f"{name} instance masks: min IoU {worst_iou:.4f} (instance {worst_k}) over {len(ious)} ids "
                  f"on {int(interior.sum())} interior px (limit {IOU_LIMIT})"
                  + (f"; Mitsuba shapes missing from export.json: {unknown}" if unknown else ""))

    if checks.scene_failed:
        folder = os.path.join(out, "failure")
        rerr = np.where(covered, r, 0.0)
        write_failure(folder, name, cam, mit, z, p, alpha,
                      {"range_camsim": np.where(np.isfinite(rng_c), rng_c, 0.0),
                       "range_mitsuba": np.where(np.isfinite(rng_m), rng_m, 0.0),
                       "range_reldiff_interior": rerr, "normal_camsim": nrm_c, "normal_mitsuba": nrm_m,
                       "normal_absdiff": np.abs(nrm_m - nrm_c),
                       "instance_camsim": inst.astype(np.float32), "instance_mitsuba": inst_m.astype(np.float32),
                       "interior": interior.astype(np.float32)})
        print(f"     {name}: renders, differences and truth maps written to {folder}", flush=True)
    print(f"     {name}: {w}x{h}, {spp} spp, depth {max_depth}: camsim {t_camsim:.1f} s, "
          f"Mitsuba radiance {t_mitsuba:.1f} s, total {time.time() - t0:.1f} s", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--camsim", default="target/release/camsim")
    ap.add_argument("--scenes", nargs="*", default=SCENES, help="subset of " + " ".join(SCENES))
    ap.add_argument("--spp", type=int, default=0, help="samples per pixel for every scene (default: each scene's)")
    ap.add_argument("--out", default=None, help="output folder (default: a new temporary folder)")
    args = ap.parse_args()
    t0 = time.time()
    mi.set_variant("scalar_rgb")
    out_root = args.out or tempfile.mkdtemp(prefix="camsim-mitsuba-check-")
    os.makedirs(out_root, exist_ok=True)
    print(f"Mitsuba {mi.__version__} scalar_rgb; renders in {out_root}", flush=True)
    checks = Checks()
    for name in args.scenes:
        try:
            check_scene(args, name, out_root, checks)
        except Exception as e:  # one broken scene must not hide the others
            checks.report(False, f"{name}: {type(e).__name__}: {e}")
    print(f"{checks.passed} passed, {checks.failed} failed ({time.time() - t0:.1f} s wall)")
    return 1 if checks.failed else 0


if __name__ == "__main__":
    sys.exit(main())
