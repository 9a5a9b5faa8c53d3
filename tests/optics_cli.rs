//! `camsim optics`: the printed thin-lens figures and the usage errors (exit code 2).

use common::camsim;
use common::compare::close;
use std::process::Output;

mod common;

/// The first number after `label:` on the line that starts with `label`.
fn value(stdout: &str, label: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(&format!("{label}:")))
        .unwrap_or_else(|| panic!("no line `{label}:` in\n{stdout}"));
    let rest = &line[label.len() + 1..];
    rest.split_whitespace()
        .next()
        .and_then(|w| w.trim_end_matches(',').parse().ok())
        .unwrap_or_else(|| panic!("no number in `{line}`"))
}

#[test]
fn prints_the_physics_md_depth_of_field() {
    let out = camsim(&[
        "optics",
        "--focal-length",
        "50",
        "--f-number",
        "8",
        "--focus",
        "3",
        "--distance",
        "5",
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    close(value(&stdout, "hyperfocal distance"), 10.467, 5e-4);
    close(value(&stdout, "near limit"), 2.338, 5e-4);
    close(value(&stdout, "far limit"), 4.185, 5e-4);
    close(value(&stdout, "circle of confusion limit"), 0.03, 5e-5);
    close(value(&stdout, "field of view horizontal"), 39.598, 5e-4);
    close(value(&stdout, "field of view diagonal"), 46.793, 5e-4);
    close(value(&stdout, "35 mm-equivalent focal length"), 50.0, 5e-4);
    close(value(&stdout, "aperture diameter"), 6.25, 5e-4);
    close(value(&stdout, "magnification"), 50.0 / 2950.0, 5e-7);
    // CoC at 5 m: 6.25 * 2/5 * 50/2950 mm = 0.042373 mm; 36 mm / 6000 px = 6 um -> 7.06 px.
    close(value(&stdout, "circle of confusion at 5 m"), 0.042373, 5e-6);
    close(value(&stdout, "circle of confusion at 5 m in pixels"), 7.06, 5e-3);
    close(value(&stdout, "pixel pitch"), 6.0, 5e-5);
    close(value(&stdout, "airy disk diameter at 550 nm"), 10.736, 5e-4);
    close(value(&stdout, "airy disk diameter at 550 nm in pixels"), 1.79, 5e-3);
}

#[test]
fn sensor_names_pitch_and_infinity() {
    let out = camsim(&[
        "optics",
        "--focal-length",
        "25",
        "--f-number",
        "2",
        "--focus",
        "inf",
        "--sensor",
        "micro-four-thirds",
        "--distance",
        "10",
        "--pixel-pitch-um",
        "3.3",
    ]);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.starts_with("sensor: micro_four_thirds, 17.300 x 13.000 mm"),
        "{stdout}"
    );
    assert!(stdout.contains("far limit: infinity"), "{stdout}");
    close(value(&stdout, "circle of confusion limit"), 0.015, 5e-5);
    // Focused at infinity a point at 10 m blurs to A f / s = 12.5 * 25 / 10000 mm.
    close(value(&stdout, "circle of confusion at 10 m"), 0.03125, 5e-6);
    close(
        value(&stdout, "circle of confusion at 10 m in pixels"),
        31.25 / 3.3,
        5e-3,
    );
    // Underscores and hyphens name the same format; --width-px sets the pitch.
    let a = camsim(&[
        "optics",
        "--focal-length",
        "50",
        "--f-number",
        "8",
        "--focus",
        "3",
        "--sensor",
        "aps_c",
    ]);
    let b = camsim(&[
        "optics",
        "--focal-length",
        "50",
        "--f-number",
        "8",
        "--focus",
        "3",
        "--sensor",
        "APS-C",
        "--width-px",
        "6000",
    ]);
    assert!(a.status.success() && b.status.success());
    // The same figures; only the pitch line's note (default or given width) differs.
    let figures = |o: &Output| -> Vec<String> {
        let s = String::from_utf8_lossy(&o.stdout).into_owned();
        s.lines()
            .filter(|l| !l.starts_with("pixel pitch"))
            .map(String::from)
            .collect()
    };
    assert_eq!(figures(&a), figures(&b));
    close(
        value(&String::from_utf8_lossy(&b.stdout), "pixel pitch"),
        23.5 / 6.0,
        5e-5,
    );
}

#[test]
fn bad_flags_exit_2_and_name_the_flag() {
    let base = ["optics", "--focal-length", "50", "--f-number", "8", "--focus", "3"];
    let cases: &[(&[&str], &str)] = &[
        (
            &["optics", "--focal-length", "50", "--f-number", "0", "--focus", "3"],
            "--f-number",
        ),
        (
            &["optics", "--focal-length", "50", "--f-number", "-2", "--focus", "3"],
            "--f-number",
        ),
        (
            &["optics", "--focal-length", "-50", "--f-number", "8", "--focus", "3"],
            "--focal-length",
        ),
        (
            &["optics", "--focal-length", "50", "--f-number", "8", "--focus", "0.04"],
            "--focus",
        ),
        (
            &["optics", "--focal-length", "50", "--f-number", "8", "--focus", "-3"],
            "--focus",
        ),
        (
            &["optics", "--focal-length", "50", "--f-number", "nan", "--focus", "3"],
            "--f-number",
        ),
        (&[&base[..], &["--coc", "0"]].concat(), "--coc"),
        (&[&base[..], &["--distance", "-1"]].concat(), "--distance"),
        (&[&base[..], &["--sensor", "medium-format"]].concat(), "--sensor"),
        (&[&base[..], &["--pixel-pitch-um", "0"]].concat(), "--pixel-pitch-um"),
        (&[&base[..], &["--width-px", "0"]].concat(), "--width-px"),
        (
            &[&base[..], &["--width-px", "100", "--pixel-pitch-um", "5"]].concat(),
            "--pixel-pitch-um",
        ),
        (&["optics", "--focal-length", "50", "--f-number", "8"], "--focus"),
        (
            &["optics", "--focal-length", "fifty", "--f-number", "8", "--focus", "3"],
            "--focal-length",
        ),
    ];
    for (args, flag) in cases {
        let out = camsim(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(flag), "{args:?}: stderr does not name {flag}: {stderr}");
    }
}
