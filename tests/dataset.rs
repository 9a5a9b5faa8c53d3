//! `camsim generate` and `camsim verify` end to end, on tiny datasets (64 x 48 pixels, 2 spp,
//! 3 sequences of 3 frames): the same seed gives byte-identical trees for any thread count
//! and any sharding; a run killed with SIGKILL resumes to the tree of an uninterrupted run;
//! verify finds corrupted, missing and extra files; bad dataset files exit 2 with a located
//! message; every generated scene loads with the drawn objects.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use common::{camsim, command, s};

mod common;

/// The dataset of most tests: a mesh, an image texture, every trajectory, moving objects.
fn spec_text(frames: u32, width: u32, height: u32, spp: u32) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mesh = root.join("scenes/assets/crate.obj");
    let image = root.join("tests/data/good/assets/checker.png");
    format!(
        r#"[dataset]
seed = 42
sequences = 3
frames_per_sequence = {frames}
width = {width}
height = {height}
spp = {spp}
max_depth = 3

[camera]
trajectory = ["static", "orbit", "dolly", "random"]

[objects]
count = [2, 2]
meshes = [{mesh:?}]
motion_probability = 0.5
classes = ["thing", "other thing"]

[materials]
texture_probability = 0.7
images = [{image:?}]

[lighting]
point_lights = [0, 1]
"#
    )
}

/// Runs `camsim` with `args` and no job-array variables.
fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "camsim failed ({:?}):\n{}{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every file under `dir`: relative path -> contents.
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, rel: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let r = if rel.is_empty() { name } else { format!("{rel}/{name}") };
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &r, out);
            } else {
                out.insert(r, std::fs::read(e.path()).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

fn assert_same_tree(a: &Path, b: &Path) {
    let (ta, tb) = (tree(a), tree(b));
    let ka: Vec<&String> = ta.keys().collect();
    let kb: Vec<&String> = tb.keys().collect();
    assert_eq!(ka, kb, "{} and {} hold different files", a.display(), b.display());
    for (k, v) in &ta {
        assert!(*v == tb[k], "{k} differs between {} and {}", a.display(), b.display());
    }
    assert!(ta.contains_key("manifest.json") && ta.len() > 30, "{} files", ta.len());
}

/// A temporary folder with the dataset file.
struct Setup {
    dir: tempfile::TempDir,
    spec: PathBuf,
}

fn setup(text: &str) -> Setup {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("tiny.toml");
    std::fs::write(&spec, text).unwrap();
    Setup { dir, spec }
}

/// The reference: the tiny dataset generated with one thread, once for the whole file.
fn reference() -> &'static Path {
    static REF: OnceLock<(Setup, PathBuf)> = OnceLock::new();
    let (_, out) = REF.get_or_init(|| {
        let st = setup(&spec_text(3, 64, 48, 2));
        let out = st.dir.path().join("ref");
        ok(&camsim(&[
            "generate",
            s(&st.spec),
            "--out",
            s(&out),
            "--threads",
            "1",
            "--quiet",
        ]));
        (st, out)
    });
    out
}

/// A fresh folder with the reference's dataset file.
fn same_spec() -> Setup {
    setup(&spec_text(3, 64, 48, 2))
}

#[test]
fn one_and_two_threads_give_identical_trees() {
    let st = same_spec();
    let out = st.dir.path().join("t2");
    let o = camsim(&["generate", s(&st.spec), "--out", s(&out), "--threads", "2", "--quiet"]);
    ok(&o);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.trim_end().lines().last().unwrap().contains(s(&out)), "{stdout}");
    assert_same_tree(reference(), &out);
}

#[test]
fn three_shards_merged_equal_one_run() {
    let st = same_spec();
    let merged = st.dir.path().join("merged");
    std::fs::create_dir_all(&merged).unwrap();
    for i in 0..3 {
        let out = st.dir.path().join(format!("shard{i}"));
        let idx = i.to_string();
        let o = camsim(&[
            "generate",
            s(&st.spec),
            "--out",
            s(&out),
            "--shard-index",
            &idx,
            "--num-shards",
            "3",
            "--quiet",
        ]);
        ok(&o);
        assert!(
            !out.join("manifest.json").exists(),
            "shard {i} alone wrote the top-level manifest"
        );
        let seq = format!("sequence_{i:06}");
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with("sequence_"))
            .collect();
        assert_eq!(names, std::slice::from_ref(&seq), "shard {i} holds only its sequence");
        copy_dir(&out.join(&seq), &merged.join(&seq));
        std::fs::copy(out.join("dataset.toml"), merged.join("dataset.toml")).unwrap();
    }
    let o = camsim(&["generate", s(&st.spec), "--out", s(&merged), "--resume", "--quiet"]);
    ok(&o);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("0 frames"),
        "the merge rendered frames again"
    );
    assert_same_tree(reference(), &merged);
}

/// Shards from the job-array environment: SLURM's variables and a Kubernetes index.
#[test]
fn shard_from_slurm_and_kubernetes_variables() {
    let st = same_spec();
    let out = st.dir.path().join("slurm");
    let o = command(&["generate", s(&st.spec), "--out", s(&out), "--quiet"])
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .output()
        .unwrap();
    ok(&o);
    assert!(out.join("sequence_000002/DONE").exists() && !out.join("sequence_000000").exists());
    let o = command(&[
        "generate",
        s(&st.spec),
        "--out",
        s(&out),
        "--num-shards",
        "3",
        "--quiet",
    ])
    .env("JOB_COMPLETION_INDEX", "1")
    .output()
    .unwrap();
    ok(&o);
    assert!(out.join("sequence_000001/DONE").exists() && !out.join("sequence_000000").exists());
    let o = command(&["generate", s(&st.spec), "--out", s(&out), "--quiet"])
        .env("JOB_COMPLETION_INDEX", "1")
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "an index without --num-shards is a usage error"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--num-shards"));
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn a_killed_run_resumes_to_the_uninterrupted_tree() {
    // Larger frames so that the run is still going when the first frame folder appears.
    let st = setup(&spec_text(5, 96, 72, 8));
    let full = st.dir.path().join("full");
    ok(&camsim(&["generate", s(&st.spec), "--out", s(&full), "--quiet"]));
    let out = st.dir.path().join("killed");
    let mut child = command(&["generate", s(&st.spec), "--out", s(&out), "--threads", "1", "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let first = out.join("sequence_000000/frame_000000");
    let start = Instant::now();
    while !first.exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "no frame folder after 60 s");
        if let Some(status) = child.try_wait().unwrap() {
            panic!("camsim finished ({status}) before it could be interrupted");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL on unix
    child.wait().unwrap();
    assert!(!out.join("manifest.json").exists(), "the run finished before the kill");
    // Leftovers of a kill in the middle of a frame of a sequence not yet started.
    std::fs::create_dir_all(out.join("sequence_000002/.frame_000001.partial")).unwrap();
    std::fs::write(out.join("sequence_000002/.frame_000001.partial/image.png"), b"half").unwrap();

    let o = camsim(&["generate", s(&st.spec), "--out", s(&out), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "without --resume an existing run is refused");
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));

    ok(&camsim(&[
        "generate",
        s(&st.spec),
        "--out",
        s(&out),
        "--resume",
        "--quiet",
    ]));
    ok(&camsim(&["verify", s(&out)]));
    assert_same_tree(&full, &out);
}

#[test]
fn verify_detects_corrupted_missing_and_extra_files() {
    let st = same_spec();
    let out = st.dir.path().join("v");
    copy_dir(reference(), &out);
    let o = camsim(&["verify", s(&out)]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("3 sequences, 9 frames"));

    let image = out.join("sequence_000001/frame_000002/image.png");
    let good = std::fs::read(&image).unwrap();
    let mut bad = good.clone();
    let mid = bad.len() / 2;
    bad[mid] ^= 0x40;
    std::fs::write(&image, &bad).unwrap();
    let o = camsim(&["verify", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("sequence_000001/frame_000002/image.png") && text.contains("SHA-256"),
        "{text}"
    );

    std::fs::write(&image, &good).unwrap();
    std::fs::remove_file(out.join("sequence_000000/annotations.json")).unwrap();
    std::fs::write(out.join("sequence_000002/frame_000000/notes.txt"), b"x").unwrap();
    let o = camsim(&["verify", s(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("sequence_000000/annotations.json: missing"), "{text}");
    assert!(
        text.contains("sequence_000002/frame_000000/notes.txt: extra file"),
        "{text}"
    );
    assert!(!text.contains("image.png"), "the restored file is reported: {text}");

    std::fs::remove_file(out.join("sequence_000002/DONE")).unwrap();
    let o = camsim(&["verify", s(&out)]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("sequence_000002: not done"));
}

#[test]
fn a_different_dataset_file_is_refused_on_resume() {
    let st = same_spec();
    let out = st.dir.path().join("other");
    copy_dir(reference(), &out);
    std::fs::write(&st.spec, spec_text(3, 64, 48, 2).replace("seed = 42", "seed = 43")).unwrap();
    let o = camsim(&["generate", s(&st.spec), "--out", s(&out), "--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("dataset.toml differs"));
}

#[test]
fn every_generated_scene_loads_with_the_drawn_objects() {
    let out = reference();
    for i in 0..3 {
        let path = out.join(format!("sequence_{i:06}/scene.toml"));
        let scene = camsim::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        // The ground and the two objects of `count = [2, 2]`.
        assert_eq!(scene.instances.len(), 3, "{}", path.display());
        assert_eq!(scene.render.frames, 3);
        assert_eq!((scene.camera.width, scene.camera.height), (64, 48));
        for inst in &scene.instances[1..] {
            assert!(
                ["thing", "other thing"].contains(&inst.class.as_str()),
                "{}",
                inst.class
            );
        }
        let seq = out.join(format!("sequence_{i:06}"));
        for k in 0..3 {
            assert!(seq.join(format!("frame_{k:06}/image.png")).is_file());
        }
        assert!(seq.join("annotations.json").is_file() && seq.join("DONE").is_file());
    }
    // `camsim check` accepts the written scene as is (paths resolve from anywhere).
    ok(&camsim(&["check", s(&out.join("sequence_000000/scene.toml"))]));
}

/// Each written `scene.toml` is the description the sequence was rendered from: it parses to
/// the generated [`camsim::scene::desc::SceneDesc`] (every number and string equal) and loads
/// to the same scene, so re-rendering a sequence from its file gives the same images.
#[test]
fn every_written_scene_file_is_the_scene_that_was_rendered() {
    let out = reference();
    let spec = camsim::dataset::spec::load(&out.join("dataset.toml")).unwrap_or_else(|e| panic!("{e}"));
    for i in 0..3 {
        let path = out.join(format!("sequence_{i:06}/scene.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let generated = camsim::dataset::generate::sequence_scene(&spec, i);
        let desc: camsim::scene::desc::SceneDesc = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(desc, generated.desc, "{}", path.display());
        let dir = path.parent().unwrap();
        let from_file = camsim::scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let rendered = camsim::scene::load_desc(&generated.desc, &path, dir).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(from_file.geometry, rendered.geometry);
        assert_eq!(from_file.instances, rendered.instances);
        assert_eq!(from_file.materials, rendered.materials);
        assert_eq!(from_file.lights, rendered.lights);
        assert_eq!(from_file.render, rendered.render);
    }
}

/// Malformed dataset files: exit code 2 and `FILE:LINE:` with the key.
#[test]
fn bad_dataset_files_are_rejected_with_a_located_message() {
    #[rustfmt::skip]
    let cases: &[(&str, usize, &[&str])] = &[
        ("unknown_key.toml", 6, &["`cuont`", "`count`"]),
        ("unknown_table.toml", 5, &["`render`", "`dataset`"]),
        ("range_lo_above_hi.toml", 6, &["`distance_m`", "lo <= hi", "[6, 3]"]),
        ("negative_count.toml", 6, &["`count`", "[0, 1000]", "-1"]),
        ("missing_mesh.toml", 7, &["`meshes`", "does_not_exist.obj", "not found"]),
        ("unknown_trajectory.toml", 3, &["`trajectory`", "\"crane\"", "\"orbit\""]),
        ("zero_sequences.toml", 3, &["`sequences`", "got 0"]),
        ("probability_above_one.toml", 3, &["`motion_probability`", "[0, 1]", "1.5"]),
        ("range_one_number.toml", 3, &["`sun_illuminance_lux`", "[lo, hi]"]),
        ("unknown_primitive.toml", 3, &["`types`", "\"torus\"", "\"sphere\""]),
        ("unknown_material_type.toml", 3, &["`velvet`", "`lambertian`"]),
        ("image_without_images.toml", 3, &["`textures`", "`images`"]),
    ];
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (file, line, expect) in cases {
        let rel = format!("tests/data/bad_datasets/{file}");
        let out = dir.path().join(file);
        let o = camsim(&["generate", &rel, "--out", s(&out), "--quiet"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let mut problems = Vec::new();
        if o.status.code() != Some(2) {
            problems.push(format!("exit code {:?}", o.status.code()));
        }
        if !stderr.contains(&format!("{rel}:{line}:")) {
            problems.push(format!("no `{rel}:{line}:`"));
        }
        problems.extend(
            expect
                .iter()
                .filter(|e| !stderr.contains(*e))
                .map(|e| format!("lacks {e:?}")),
        );
        if stderr.contains("panicked") {
            problems.push("panicked".into());
        }
        if out.exists() {
            problems.push("created the output folder".into());
        }
        if !problems.is_empty() {
            failures.push(format!("{file}: {}\n    {}", problems.join("; "), stderr.trim_end()));
        }
    }
    let fixtures = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad_datasets"))
        .unwrap()
        .count();
    assert_eq!(fixtures, cases.len(), "every fixture is in the table");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_example_dataset_file_is_valid() {
    // Rendering it takes about a minute: the file is validated and each sequence's scene loaded.
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/dataset.toml");
    let s = camsim::dataset::spec::load(&spec).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (s.sequences, s.frames_per_sequence, s.width, s.height, s.spp),
        (4, 8, 320, 240, 16)
    );
    for i in 0..s.sequences {
        let g = camsim::dataset::generate::sequence_scene(&s, i);
        assert!(g.warnings.is_empty(), "{:?}", g.warnings);
        camsim::scene::load_desc(&g.desc, Path::new("scene.toml"), Path::new(".")).unwrap_or_else(|e| panic!("{e}"));
    }
}
