use super::*;
use crate::dataset::generate::{sequence_scene, sequence_scene_toml};
use crate::dataset::spec::load_str;
use crate::scene::Scene;
use std::path::Path;

fn spec(text: &str) -> DatasetSpec {
    load_str(text, Path::new("d.toml"), Path::new(".")).unwrap_or_else(|e| panic!("{e}"))
}

fn scene(text: &str) -> crate::error::Result<Scene> {
    crate::scene::load_str(text, Path::new("g.toml"), Path::new("."))
}

/// The world-space bounds of instance `k`'s vertices.
fn instance_bounds(s: &Scene, k: usize) -> (DVec3, DVec3) {
    let r = &s.instances[k].triangles;
    s.geometry.triangles[r.start as usize..r.end as usize]
        .iter()
        .flat_map(|t| t.vertices)
        .map(|v| s.geometry.positions[v as usize].as_dvec3())
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), p| (l.min(p), h.max(p)))
}

const CAMERA: &str = "[camera]\nposition = [0.0, 1.0, 6.0]\nlook_at = [0.0, 0.5, 0.0]\n\
                      resolution = [32, 24]\nfocal_length_mm = 35.0\n";

#[test]
fn rotation_onto_turns_y_onto_the_direction() {
    // Through the loader's own Euler convention (X, then Y, then Z): f32 rotation, so the
    // image of +y agrees to a few f32 ulps (1e-6).
    for dir in [
        DVec3::Y,
        -DVec3::Y,
        DVec3::X,
        DVec3::new(0.3, -0.9, 0.2),
        DVec3::new(-0.5, 0.1, -0.8),
        DVec3::new(1e-4, -1.0, 0.0),
    ] {
        let r = rotation_from_euler_deg(rotation_onto(dir).as_vec3());
        let got = (r * Vec3::Y).as_dvec3();
        assert!(got.distance(dir.normalize()) < 1e-6, "{dir} -> {got}");
    }
}

#[test]
fn a_group_is_one_instance_made_of_all_its_parts() {
    let text = format!(
        "{CAMERA}[materials.a]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n\
         [materials.b]\ntype = \"lambertian\"\nalbedo = [0.1, 0.2, 0.3]\n\
         [[object]]\ntype = \"group\"\nname = \"g\"\nclass = \"thing\"\nmaterial = \"a\"\n\
         translate = [1.0, 0.0, 0.0]\nrotate_deg = [0.0, 90.0, 0.0]\n\
         [[object.parts]]\ntype = \"box\"\nsize = [0.2, 0.4, 0.6]\ntranslate = [0.0, 0.2, 0.0]\n\
         [[object.parts]]\ntype = \"cylinder\"\nradius = 0.1\nheight = 1.0\nsegments = 16\n\
         translate = [0.0, 0.5, 1.0]\nrotate_deg = [90.0, 0.0, 0.0]\nmaterial = \"b\"\n\
         [[object.parts]]\ntype = \"sphere\"\nradius = 0.1\nsegments = 16\nrings = 8\n\
         translate = [0.0, 1.0, 0.0]\nscale = 2.0\n"
    );
    let s = scene(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.instances.len(), 1);
    let inst = &s.instances[0];
    assert_eq!((inst.class.as_str(), inst.instance_id), ("thing", 1));
    // A box's 12 triangles, a capped 16-sided cylinder's 4 x 16, a 16 x 8 sphere's
    // 2 x 16 x 7 (mesh.rs).
    assert_eq!(inst.triangles.len(), 12 + 64 + 224);
    let mats: std::collections::BTreeSet<u32> = s.geometry.triangles.iter().map(|t| t.material).collect();
    assert_eq!(mats.len(), 2, "the cylinder has its own material");
    // The parts' poses, then the group's: yaw 90 maps local +z to world +x. The cylinder
    // (turned along z, 1 m long at z = 1) reaches x = 1 + 1.5; the scaled sphere (radius
    // 0.2 at y = 1) tops at 1.2; the box bottom is at y = 0. f32 positions: 1e-5.
    let (lo, hi) = instance_bounds(&s, 0);
    assert!(
        (hi.x - 2.5).abs() < 1e-5 && (hi.y - 1.2).abs() < 1e-5 && lo.y.abs() < 1e-5,
        "{lo} {hi}"
    );
}

#[test]
fn group_mistakes_are_located_errors() {
    let head = format!("{CAMERA}[materials.a]\ntype = \"lambertian\"\nalbedo = [0.5, 0.5, 0.5]\n");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[[object]]\ntype = \"group\"\nmaterial = \"a\"\n",
            "g.toml:10:",
            &["needs key `parts`"],
        ),
        (
            "[[object]]\ntype = \"group\"\nmaterial = \"a\"\n[[object.parts]]\ntype = \"box\"\n\
             size = [1.0, 1.0, 1.0]\nclass = \"x\"\n",
            "g.toml:15:",
            &["`class`", "part 1"],
        ),
        (
            "[[object]]\ntype = \"group\"\n[[object.parts]]\ntype = \"box\"\nsize = [1.0, 1.0, 1.0]\n",
            "g.toml:12:",
            &["missing key `material`"],
        ),
        (
            "[[object]]\ntype = \"group\"\nmaterial = \"a\"\n[[object.parts]]\ntype = \"obj\"\n",
            "g.toml:13:",
            &["\"obj\"", "\"cylinder\""],
        ),
        (
            "[[object]]\ntype = \"box\"\nsize = [1.0, 1.0, 1.0]\nmaterial = \"a\"\n\
             [[object.parts]]\ntype = \"box\"\nsize = [1.0, 1.0, 1.0]\n",
            "g.toml:",
            &["`parts` needs type = \"group\""],
        ),
    ];
    for (body, at, expect) in cases {
        let e = scene(&format!("{head}{body}")).unwrap_err().to_string();
        assert!(e.starts_with(at), "{e}\n{body}");
        for x in *expect {
            assert!(e.contains(x), "{e} lacks {x}");
        }
    }
}

#[test]
fn assemblies_have_the_drawn_size_and_stand_on_their_lowest_point() {
    for a in [Assembly::Figure, Assembly::Vehicle] {
        for k in 0..50 {
            let mut d = RandomStream::dataset(3, k, 9);
            let s = 0.5 + k as f64 * 0.03;
            let mut d2 = d;
            let g = geometry(a, s, &mut d);
            let (lo, hi) = bounds(&parts(a, &mut d2));
            let scale = g.scale.unwrap();
            // The scale is rounded to 6 decimals (appearance::q): the extent to 1e-6 relative.
            assert!(((hi - lo).max_element() * scale - s).abs() < 1e-6 * s, "{a:?} {k}");
            // The group's origin puts its lowest point on the ground, its bounds centred.
            let bottom = lo * scale + g.origin;
            assert!(bottom.y.abs() < 1e-6 * s, "{a:?} {k}: {bottom}");
            assert!((0.5 * (lo.x + hi.x) * scale + g.origin.x).abs() < 1e-6 * s);
            assert!((g.centre_height - 0.5 * (hi.y - lo.y) * scale).abs() < 1e-6 * s);
        }
    }
}

#[test]
fn figures_vary_in_pose_and_proportion() {
    // Width over height of the figure's bounds across 200 draws: the drawn arm spread
    // (5..80 degrees) and flexion (-45..150) alone move the hands from beside the hips to above
    // the head, so the ratio must spread over a wide interval, not sit at one value.
    let ratios: Vec<f64> = (0..200)
        .map(|k| {
            let (lo, hi) = bounds(&figure_parts(&mut RandomStream::dataset(1, k, 9)));
            (hi.x - lo.x) / (hi.y - lo.y)
        })
        .collect();
    let (min, max) = ratios
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &r| (a.min(r), b.max(r)));
    assert!(min < 0.45 && max > 0.9, "{min} {max}");
    // 10 parts: torso, head, 2 x (thigh, shin, upper arm, forearm).
    assert_eq!(figure_parts(&mut RandomStream::dataset(1, 0, 9)).len(), 10);
    let vehicles: Vec<usize> = (0..100)
        .map(|k| vehicle_parts(&mut RandomStream::dataset(1, k, 9)).len())
        .collect();
    // Body, cabin, 4 wheels, and a cargo box in about 30 % of them.
    assert!(vehicles.iter().all(|&n| n == 6 || n == 7));
    let trucks = vehicles.iter().filter(|&&n| n == 7).count();
    assert!((15..=45).contains(&trucks), "{trucks}");
}

/// The detection example's four classes, distractors, backdrops and a thin lens: each
/// assembly one instance with only its boxes' corners as keypoints, standing on the ground.
#[test]
fn a_detection_sequence_has_every_part_of_the_layout() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let s = crate::dataset::spec::load_str(
        "[dataset]\nseed = 4\nframes_per_sequence = 1\n\
         [camera]\ndistance_m = [6.0, 6.0]\ndefocus_probability = 1.0\nfocus = \"object\"\n\
         [objects]\ncount = [4, 4]\ntypes = []\nmeshes = [\"scenes/assets/crate.obj\"]\n\
         assemblies = [\"figure\", \"vehicle\"]\nmotion_probability = 0\n\
         [distractors]\ncount = [3, 3]\n[background]\nbackdrops = [2, 2]\n",
        Path::new("d.toml"),
        root,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut seen = std::collections::BTreeSet::new();
    for i in 0..6 {
        let g = sequence_scene(&s, i);
        assert!(g.warnings.is_empty(), "{:?}", g.warnings);
        assert_eq!((g.objects, g.distractors), (4, 3));
        let sc = crate::scene::load_desc(&g.desc, Path::new("scene.toml"), root).unwrap_or_else(|e| panic!("{e}"));
        // Ground, 4 objects, 3 distractors, 2 backdrops: one instance each.
        assert_eq!(sc.instances.len(), 10);
        let classes: Vec<&str> = sc.instances.iter().map(|x| x.class.as_str()).collect();
        assert_eq!(&classes[5..8], ["distractor"; 3]);
        assert_eq!(&classes[8..], ["ground"; 2]);
        assert!(sc.camera.thin_lens.is_some(), "a thin lens");
        let features = crate::truth::labels::SceneFeatures::new(&sc);
        for (k, inst) in sc.instances.iter().enumerate().take(5).skip(1) {
            seen.insert(inst.class.clone());
            let (lo, _) = instance_bounds(&sc, k);
            // Resting on the ground: f32 world positions a few metres out, 6-decimal poses.
            assert!(lo.y.abs() < 1e-4, "{} {}: {lo}", inst.class, inst.name);
            let n = features.keypoints[k].len();
            match inst.class.as_str() {
                "figure" => assert_eq!(n, 8, "the torso's corners"),
                "vehicle" => assert!(n == 16 || n == 24, "{n}: the boxes' corners"),
                _ => {}
            }
        }
    }
    assert!(
        seen.contains("figure") && seen.contains("vehicle") && seen.contains("crate"),
        "{seen:?}"
    );
}

/// The new keys at their defaults draw nothing: the scene text is the same as without them.
#[test]
fn the_new_keys_off_leave_every_scene_unchanged() {
    let base = "[dataset]\nseed = 9\n[camera]\ntrajectory = [\"static\", \"orbit\"]\n\
                [objects]\ncount = [3, 5]\nmotion_probability = 0.5\n";
    let off = "[dataset]\nseed = 9\n[camera]\ntrajectory = [\"static\", \"orbit\"]\n\
               defocus_probability = 0\nf_number = [2, 3]\nfocus = \"centre\"\n\
               [objects]\ncount = [3, 5]\nmotion_probability = 0.5\nassemblies = []\n\
               depth_factor = [0.3, 1.5]\n[distractors]\ncount = [0, 0]\n[background]\nbackdrops = [0, 0]\n";
    let (a, b) = (spec(base), spec(off));
    for i in 0..6 {
        assert_eq!(sequence_scene_toml(&a, i), sequence_scene_toml(&b, i), "sequence {i}");
    }
}

#[test]
fn new_keys_are_checked_and_located() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[objects]\nassemblies = [\"figure\", \"horse\"]\n",
            "d.toml:2:25:",
            &["`assemblies`", "\"horse\"", "\"vehicle\""],
        ),
        (
            "[distractors]\ncount = [4, 1]\n",
            "d.toml:2:9:",
            &["`count`", "lo <= hi"],
        ),
        (
            "[distractors]\ncuont = [1, 2]\n",
            "d.toml:2:1:",
            &["`cuont`", "`count`"],
        ),
        (
            "[background]\nbackdrops = [0, 100]\n",
            "d.toml:2:13:",
            &["`backdrops`", "[0, 64]"],
        ),
        (
            "[camera]\ndefocus_probability = 2\n",
            "d.toml:2:23:",
            &["`defocus_probability`", "[0, 1]"],
        ),
        (
            "[camera]\nf_number = [0.1, 2]\n",
            "d.toml:2:12:",
            &["`f_number`", "0.5"],
        ),
        ("[camera]\nfocus = \"sky\"\n", "d.toml:2:9:", &["`focus`", "\"centre\""]),
        (
            "[objects]\ndepth_factor = [1.5, 0.5]\n",
            "d.toml:2:16:",
            &["`depth_factor`", "lo <= hi"],
        ),
        (
            "[distractors]\ncount = [1, 2]\ntypes = []\n",
            "d.toml:3:9:",
            &["`types`", "at least one"],
        ),
    ];
    for (text, at, expect) in cases {
        let e = load_str(text, Path::new("d.toml"), Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(at), "{e}\n{text}");
        for x in *expect {
            assert!(e.contains(x), "{e} lacks {x}");
        }
    }
}

#[test]
fn the_detection_example_file_is_valid() {
    // Rendering it takes minutes: the file is validated and each sequence's scene loaded.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/detection.toml");
    let s = crate::dataset::spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((s.frames_per_sequence, s.width, s.height, s.spp), (1, 320, 240, 8));
    for i in 0..8 {
        let g = sequence_scene(&s, i);
        assert!(g.objects >= 2 && g.distractors >= 2, "{i}: {:?}", g.warnings);
        crate::scene::load_desc(&g.desc, Path::new("scene.toml"), Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    }
}
