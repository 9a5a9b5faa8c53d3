//! Geometry that used to abort camsim (issue 12, item 5): huge and tiny objects overflowed the
//! stack in the BVH build, a 4096 x 4096 sphere ran out of memory, and thousands of coincident
//! triangles made the build quadratic and the tree as deep as the triangle count. Now sizes
//! and tessellation outside the documented limits are located errors (exit 2), and the BVH
//! builds any geometry with a bounded depth.

use camsim::accel::{Bvh, MAX_BVH2_DEPTH, build_cwbvh};
use camsim::error::Error;
use camsim::math::{Vec3, Vec3A};
use camsim::scene::load_str;
use camsim::scene::mesh::TriMesh;
use obvhs::triangle::Triangle;
use std::path::Path;

use common::camsim;

mod common;

const MINIMAL: &str = include_str!("data/good/minimal.toml");

/// minimal.toml with its sphere's `radius = 0.5` line replaced by `lines`.
fn minimal_with(lines: &str) -> String {
    assert!(MINIMAL.contains("radius = 0.5\n"));
    MINIMAL.replace("radius = 0.5\n", &format!("{lines}\n"))
}

/// 1-based line of the first line of `text` that starts with `prefix`.
fn line_of(text: &str, prefix: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(prefix))
        .expect("the key is there")
        + 1
}

/// Loads `text`, expecting an input error on `line` whose message contains every `needle`.
fn expect_error(text: &str, line: usize, needles: &[&str]) {
    match load_str(text, Path::new("limits.toml"), Path::new(".")) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(Error::Input { line: l, message, .. }) => {
            assert_eq!(l, line, "{message}");
            for n in needles {
                assert!(message.contains(n), "{message:?} lacks {n:?}");
            }
        }
        Err(e) => panic!("not a located input error: {e}"),
    }
}

#[test]
fn huge_and_tiny_objects_are_located_errors() {
    for (lines, key, needle) in [
        ("radius = 1e30", "radius", "from the origin"),
        ("radius = 1e-30", "radius", "across"),
        ("radius = 1e-40", "radius", "across"),
        ("radius = 0.5\nscale = 1e30", "scale", "from the origin"),
        ("radius = 0.5\nscale = 1e-30", "scale", "across"),
    ] {
        let text = minimal_with(lines);
        expect_error(
            &text,
            line_of(&text, &format!("{key} =")),
            &[needle, "Sizes and limits"],
        );
    }
    // An ordinary sphere 2000 km away is refused at its size key (scale, else radius).
    let far = MINIMAL.replace("translate = [0.0, 0.5, 0.0]", "translate = [2e6, 0.0, 0.0]");
    expect_error(
        &far,
        line_of(&far, "radius ="),
        &["from the origin", "Sizes and limits"],
    );
    // Just inside the limits: a sphere 1.7 um across and one 200 km across load.
    for lines in ["radius = 1e-6\nscale = 0.5", "radius = 1e5"] {
        let text = minimal_with(lines);
        load_str(&text, Path::new("ok.toml"), Path::new(".")).unwrap_or_else(|e| panic!("{lines}: {e}"));
    }
}

#[test]
fn huge_objects_exit_2_from_check_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("huge.toml");
    std::fs::write(&scene, minimal_with("radius = 1e30")).unwrap();
    let scene = scene.to_str().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["check", scene],
        vec![
            "render",
            scene,
            "--out",
            out.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--threads",
            "1",
            "--no-truth",
            "--quiet",
        ],
    ] {
        let o = camsim(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        let line = line_of(&minimal_with("radius = 1e30"), "radius =");
        assert!(stderr.contains(&format!("huge.toml:{line}:")), "{stderr}");
    }
}

#[test]
fn a_4096_by_4096_sphere_is_a_located_error_from_check_and_render() {
    let text = minimal_with("radius = 0.5\nsegments = 4096\nrings = 4096");
    expect_error(&text, line_of(&text, "rings ="), &["4096 x 4096", "1048576"]);
    // Each alone is fine, and so is 1024 x 1024.
    for lines in ["segments = 4096\nrings = 256", "segments = 1024\nrings = 1024"] {
        let t = minimal_with(&format!("radius = 0.5\n{lines}"));
        load_str(&t, Path::new("ok.toml"), Path::new(".")).unwrap_or_else(|e| panic!("{lines}: {e}"));
    }
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("dense.toml");
    std::fs::write(&scene, &text).unwrap();
    let scene = scene.to_str().unwrap();
    let out = dir.path().join("out");
    for args in [
        vec!["check", scene],
        vec![
            "render",
            scene,
            "--out",
            out.to_str().unwrap(),
            "--spp",
            "1",
            "--no-truth",
            "--quiet",
        ],
    ] {
        let o = camsim(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("dense.toml:{}:", line_of(&text, "rings ="))),
            "{stderr}"
        );
    }
}

fn obvhs_triangles(mesh: &TriMesh) -> Vec<Triangle> {
    mesh.indices
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vec3A::from(mesh.positions[i as usize]));
            Triangle { v0: a, v1: b, v2: c }
        })
        .collect()
}

/// 20,000 copies of one quad: obvhs's PLOC merged one pair per pass (all costs equal), which
/// took 92 s and then overflowed the stack converting a 20,000-deep tree.
#[test]
fn coincident_triangles_build_a_shallow_bvh_that_finds_every_one() {
    let quad = obvhs_triangles(&TriMesh::quad(camsim::math::Vec2::splat(0.15)));
    let tris: Vec<Triangle> = (0..10_000).flat_map(|_| quad.iter().copied()).collect();
    let (_, report) = build_cwbvh(&tris);
    assert!(report.bvh2_depth <= MAX_BVH2_DEPTH, "{report:?}");
    let bvh = Bvh::from_triangles(&tris);
    let mut seen = vec![false; tris.len()];
    bvh.for_each_hit(Vec3::new(0.01, 0.02, 1.0), -Vec3::Z, f32::INFINITY, |i, t| {
        assert!((t - 1.0).abs() < 1e-6);
        seen[i as usize] = true;
    });
    // The ray meets one of each quad's two triangles.
    assert_eq!(seen.iter().filter(|s| **s).count(), 10_000);
    assert!(
        bvh.intersect(Vec3::new(0.01, 0.02, 1.0), -Vec3::Z, f32::INFINITY)
            .is_some()
    );
}

/// The BVH itself stays shallow at any scale (library users can bypass the loader), and finds
/// hits wherever f32 ray-triangle tests can (1e-5 m to 1e5 m spheres here).
#[test]
fn spheres_of_any_scale_build_a_bounded_bvh() {
    for radius in [1e-40f32, 1e-30, 1e-5, 1.0, 1e5, 1e30] {
        let tris = obvhs_triangles(&TriMesh::sphere(radius, 96, 48));
        let (_, report) = build_cwbvh(&tris);
        assert!(report.bvh2_depth <= MAX_BVH2_DEPTH, "radius {radius}: {report:?}");
        assert!(!report.median_fallback, "radius {radius}: {report:?}");
        if (1e-5..=1e5).contains(&radius) {
            // At least 1 cm away: the traversal skips surfaces within 0.1 mm of the origin.
            let oz = (3.0 * radius).max(0.01);
            let bvh = Bvh::from_triangles(&tris);
            let hit = bvh
                .intersect(Vec3::new(0.1 * radius, 0.2 * radius, oz), -Vec3::Z, f32::INFINITY)
                .unwrap_or_else(|| panic!("radius {radius}: missed"));
            let want = oz / radius - (1.0f32 - 0.05).sqrt();
            assert!((hit.t / radius - want).abs() < 2e-3, "radius {radius}: t = {}", hit.t);
        }
    }
}
