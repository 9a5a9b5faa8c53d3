//! The same seed gives bit-identical files whatever the thread count, and another seed
//! gives a different image.

use common::compare::assert_same_bytes;
use std::path::Path;

mod common;

fn render(out: &Path, threads: u32, seed: u64) -> Vec<u8> {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/spheres.toml");
    let status = common::command(&[])
        .args([
            "render",
            scene.to_str().unwrap(),
            "--quiet",
            "--spp",
            "4",
            "--width",
            "96",
            "--height",
            "54",
        ])
        .args(["--threads", &threads.to_string(), "--seed", &seed.to_string(), "--out"])
        .arg(out)
        .status()
        .expect("run camsim");
    assert!(status.success());
    std::fs::read(out.join("radiance.exr")).expect("radiance.exr written")
}

#[test]
fn one_and_two_threads_give_identical_exr_files() {
    let dir = tempfile::tempdir().unwrap();
    let one = render(&dir.path().join("t1"), 1, 5);
    let two = render(&dir.path().join("t2"), 2, 5);
    assert_same_bytes(&one, &two, "EXR files between 1 and 2 threads");
    let png1 = std::fs::read(dir.path().join("t1/image.png")).unwrap();
    let png2 = std::fs::read(dir.path().join("t2/image.png")).unwrap();
    assert_same_bytes(&png1, &png2, "PNG files between 1 and 2 threads");
    let other = render(&dir.path().join("s6"), 2, 6);
    assert!(one != other, "a different seed must change the noise");
}
