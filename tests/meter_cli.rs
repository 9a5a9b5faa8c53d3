//! `camsim meter`: the metered luminance of a uniform emitting wall and the exposures of
//! PHYSICS.md that the modes choose for it; a bad scene path exits with code 2.

use std::path::Path;
use std::process::{Command, Output};

use common::scenes::emitting_wall;

mod common;

/// A camera facing an emitting wall of `nits` that fills its view, with the `[camera]`
/// exposure keys `exposure_keys`.
fn wall_scene(exposure_keys: &str, nits: f64) -> String {
    format!(
        "[render]\nspp = 4\nmax_depth = 1\n\n[camera]\n{exposure_keys}\n\
         position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [64, 48]\nfocal_length_mm = 50.0\n\n\
         {}",
        emitting_wall(&format!("{nits:?}"))
    )
}

fn camsim(args: &[&Path]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_camsim"));
    cmd.arg("meter").args(args);
    cmd.output().expect("run camsim")
}

/// Writes `text` as a scene into `dir`, runs `camsim meter` on it and returns stdout.
fn meter(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let out = camsim(&[&path]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The whitespace-separated fields of the line whose first field (after the `*` mark of the
/// scene's setting) is `first` and second (if given) is `second`.
fn row<'a>(stdout: &'a str, first: &str, second: Option<&str>) -> Vec<&'a str> {
    stdout
        .lines()
        .map(|l| l.trim_start_matches('*').split_whitespace().collect::<Vec<_>>())
        .find(|f| f.first() == Some(&first) && second.is_none_or(|s| f.get(1) == Some(&s)))
        .unwrap_or_else(|| panic!("no row `{first} {second:?}` in\n{stdout}"))
}

#[test]
fn a_100_nit_wall_meters_100_and_aperture_priority_gives_1_100_s() {
    let dir = tempfile::tempdir().unwrap();
    let keys = "exposure_mode = \"aperture_priority\"\nf_number = 2.8\niso = 100";
    let stdout = meter(dir.path(), "wall100.toml", &wall_scene(keys, 100.0));
    for pattern in ["average", "center_weighted", "spot"] {
        let f = row(&stdout, pattern, None);
        // Four significant digits: exactly "100.0".
        assert_eq!(f[1], "100.0", "{pattern}: {f:?}\n{stdout}");
    }
    // PHYSICS.md: L = 100 nits, f/2.8, ISO 100 -> t = 12.5 * 2.8^2 / (100 * 100) = 0.0098 s -> 1/100 s.
    let f = row(&stdout, "aperture_priority", Some("off"));
    assert_eq!(&f[2..6], ["f/2.8", "1/100", "s", "100"], "{f:?}\n{stdout}");
    // The scene's own mode is marked.
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("* aperture_priority") && l.contains(" off ")),
        "{stdout}"
    );
    // Manual keeps the given values: f/2.8, the default 1/125 s, ISO 100.
    let f = row(&stdout, "manual", Some("off"));
    assert_eq!(&f[2..6], ["f/2.8", "1/125", "s", "100"], "{f:?}\n{stdout}");
}

#[test]
fn shutter_priority_at_1_60_s_on_a_1000_nit_wall_gives_f_11() {
    let dir = tempfile::tempdir().unwrap();
    let keys = "exposure_mode = \"shutter_priority\"\nshutter_s = 0.016666667\niso = 100";
    let stdout = meter(dir.path(), "wall1000.toml", &wall_scene(keys, 1000.0));
    for pattern in ["average", "center_weighted", "spot"] {
        assert_eq!(row(&stdout, pattern, None)[1], "1000", "{pattern}\n{stdout}");
    }
    // PHYSICS.md: N = sqrt(1000 * 100 / 60 / 12.5) = 11.55 -> f/11.
    let f = row(&stdout, "shutter_priority", Some("off"));
    assert_eq!(&f[2..6], ["f/11", "1/60", "s", "100"], "{f:?}\n{stdout}");
    assert!(stdout.lines().any(|l| l.starts_with("* shutter_priority")), "{stdout}");
}

#[test]
fn a_bad_scene_path_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.toml");
    let out = camsim(&[&missing]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.toml"));

    // A scene with an error: the loader's located message (file:line:column).
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, wall_scene("exposure_mode = \"sometimes\"", 100.0)).unwrap();
    let out = camsim(&[&bad]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.toml:6:"), "{stderr}");
}
