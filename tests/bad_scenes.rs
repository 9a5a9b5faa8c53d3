//! Malformed scene files and command lines: `camsim` must reject each with exit code 2, a
//! located message (`FILE:LINE:COLUMN: ...`) on the line of the offending value that names
//! the key, and no panic.
//!
//! Every fixture is one small file in `tests/data/bad_scenes/` with one fault (its first
//! line says which). [`CASES`] lists each with the line the error must point at and the
//! words the message must contain. Some cases are regressions of bugs fixed in `src/`
//! (duplicate keys unnamed, unclosed arrays reported on the next line, non-UTF-8 files
//! exiting 1, overflowing light intensities accepted, empty meshes not naming the file).

use common::camsim;
use std::collections::BTreeSet;
use std::path::Path;

mod common;

/// One malformed scene file.
struct Case {
    /// File name in `tests/data/bad_scenes/`.
    file: &'static str,
    /// 1-based line the error must point at.
    line: usize,
    /// Substrings the error message must contain (the key, the table, the file, ...).
    expect: &'static [&'static str],
}

const fn case(file: &'static str, line: usize, expect: &'static [&'static str]) -> Case {
    Case { file, line, expect }
}

const DIR: &str = "tests/data/bad_scenes";

#[rustfmt::skip]
const CASES: &[Case] = &[
    // Unknown keys and tables.
    case("unknown_top_level_key.toml", 2, &["`renderer`", "`render`"]),
    case("unknown_camera_key.toml", 6, &["`focal_mm`", "`focal_length_mm`"]),
    case("unknown_object_key.toml", 14, &["`radus`", "`radius`"]),
    case("distortion_folds.toml", 7, &["`distortion`", "not invertible"]),
    case("focus_without_thin_lens.toml", 7, &["`focus_distance_m`", "thin_lens"]),
    case("shutter_in_aperture_priority.toml", 5, &["`shutter_s`", "aperture_priority"]),
    case("focus_inside_focal_length.toml", 5, &["`focus_distance_m`", "focal length"]),
    case("texture_unknown_key.toml", 10, &["`colour_a`", "`color_a`"]),
    case("unknown_object_type.toml", 13, &["`type`", "\"sphear\"", "\"sphere\""]),
    case("unknown_texture_type.toml", 10, &["`type`", "\"marble\""]),
    case("unknown_sensor_preset.toml", 7, &["`sensor`", "\"medium_format\"", "\"full_frame\""]),
    case("sensor_table_preset.toml", 9, &["`preset`", "\"noisy\"", "\"ideal\""]),
    case("bad_fov_axis.toml", 7, &["`fov_axis`", "\"horizontal\""]),
    // Wrong types and shapes.
    case("string_for_number.toml", 14, &["`radius`", "string"]),
    case("bool_wrong_type.toml", 16, &["`capped`", "boolean"]),
    case("scale_wrong_type.toml", 15, &["`scale`"]),
    case("resolution_fractional.toml", 5, &["`resolution`", "64.5"]),
    case("array_wrong_length.toml", 15, &["`translate`", "3", "got 2"]),
    case("resolution_one_number.toml", 5, &["`resolution`", "[width, height]"]),
    // Non-finite and out-of-range numbers.
    case("nan_value.toml", 14, &["`radius`", "finite", "NaN"]),
    case("inf_value.toml", 20, &["`intensity_cd`", "finite", "inf"]),
    case("float_too_large.toml", 14, &["`radius`", "finite"]),
    case("negative_radius.toml", 14, &["`radius`", "positive", "-0.5"]),
    case("zero_size.toml", 14, &["`size`", "positive", "\"box\""]),
    case("zero_scale.toml", 15, &["`scale`", "non-zero"]),
    case("negative_focal_length.toml", 6, &["`focal_length_mm`", "positive", "-35"]),
    case("fov_zero.toml", 6, &["`fov_deg`", "(0, 180)", "got 0"]),
    case("fov_200.toml", 6, &["`fov_deg`", "(0, 180)", "got 200"]),
    case("resolution_zero.toml", 5, &["`resolution`", "[1, 65536]"]),
    case("resolution_too_many_pixels.toml", 5, &["`resolution`", "67108864"]),
    case("render_spp_zero.toml", 3, &["`spp`", "got 0"]),
    case("segments_too_few.toml", 15, &["`segments`", "[3, 4096]", "got 2"]),
    case("reflectance_above_one.toml", 10, &["`albedo`", "[0, 1]", "1.2"]),
    case("roughness_above_one.toml", 11, &["`roughness`", "[0, 1]", "1.5"]),
    case("ior_out_of_range.toml", 12, &["`ior`", "0.9"]),
    case("light_color_zero.toml", 21, &["`color`", "positive luminance"]),
    case("spot_inner_above_outer.toml", 22, &["`inner_angle_deg`", "[0, 20]", "got 30"]),
    case("area_negative_size.toml", 19, &["`size`", "positive"]),
    case("sun_zero_direction.toml", 19, &["`direction`", "non-zero"]),
    case("light_intensity_overflow.toml", 20, &["`intensity_cd`"]),
    // Conflicting or missing keys.
    case("fov_without_axis.toml", 6, &["`fov_deg`", "`fov_axis`"]),
    case("focal_and_fov.toml", 6, &["`focal_length_mm`", "`fov_deg`", "not both"]),
    case("fov_axis_with_focal_length.toml", 7, &["`fov_axis`", "`fov_deg`"]),
    case("sensor_preset_and_width.toml", 8, &["`sensor`", "`sensor_width_mm`", "not both"]),
    case("rotate_with_look_at.toml", 5, &["`rotate_deg`", "`translate`"]),
    case("position_and_translate.toml", 3, &["`position`", "`translate`", "not both"]),
    case("position_without_look_at.toml", 3, &["`position`", "`look_at`"]),
    case("look_at_equals_position.toml", 4, &["`look_at`", "`position`"]),
    case("up_parallel_to_view.toml", 4, &["`look_at`", "`up`"]),
    case("spot_look_at_position.toml", 20, &["`look_at`", "`position`"]),
    case("missing_camera.toml", 1, &["missing table [camera]"]),
    case("empty_file.toml", 1, &["missing table [camera]"]),
    case("missing_resolution.toml", 2, &["[camera]", "missing key `resolution`"]),
    case("nothing_to_render.toml", 1, &["[[object]]", "[[light]]"]),
    case("object_missing_material.toml", 14, &["\"ball\"", "missing key `material`"]),
    case("conductor_missing_roughness.toml", 9, &["[materials.gold]", "missing key `roughness`"]),
    case("point_missing_intensity.toml", 19, &["\"bulb\"", "`intensity_cd`"]),
    case("emission_color_without_nits.toml", 16, &["`emission_color`", "`emission_nits`"]),
    case("two_environment_lights.toml", 22, &["\"light_2\"", "only one environment light"]),
    // Keys that do not apply to the table's type.
    case("material_key_not_applicable.toml", 11, &["[materials.grey]", "`ior`", "\"lambertian\""]),
    case("object_key_not_applicable.toml", 15, &["`radius`", "\"box\"", "\"size\""]),
    case("texture_key_not_applicable.toml", 10, &["`line_width`", "\"checker\""]),
    case("light_key_not_applicable.toml", 20, &["`luminance_nits`", "\"point\""]),
    // References to materials and files.
    case("unknown_material.toml", 15, &["`material`", "\"gray\"", "\"grey\""]),
    case("missing_mesh_file.toml", 10, &["`path`", "does_not_exist.obj", "not found"]),
    case("missing_texture_file.toml", 10, &["`path`", "does_not_exist.png", "not found"]),
    case("texture_not_an_image.toml", 10, &["`path`", "not_an_image.png"]),
    case("obj_missing_texture.toml", 10, &["`path`", "\"wood\"", "does_not_exist.png"]),
    case("malformed_obj.toml", 10, &["`path`", "malformed.obj"]),
    case("malformed_gltf.toml", 10, &["`path`", "malformed.gltf"]),
    case("gltf_missing_buffer.toml", 10, &["`path`", "missing_buffer.gltf"]),
    case("empty_obj.toml", 11, &["\"empty\"", "`path`", "empty.obj"]),
    case("degenerate_obj.toml", 15, &["\"flat\"", "`path`", "degenerate.obj"]),
    // TOML syntax.
    case("unclosed_table_header.toml", 8, &["unclosed table"]),
    case("unclosed_array.toml", 15, &["`translate`"]),
    case("duplicate_key.toml", 15, &["`radius`", "duplicate key"]),
    case("duplicate_table.toml", 8, &["`camera`", "duplicate key"]),
    case("not_utf8.toml", 7, &["UTF-8"]),
];

/// Runs the `camsim` binary from the crate root.
/// Checks one case; returns what is wrong with camsim's answer, if anything.
fn check(c: &Case) -> Result<(), String> {
    let rel = format!("{DIR}/{}", c.file);
    let text = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(&rel)).map_err(|e| format!("{rel}: {e}"))?;
    let lines = text.split(|&b| b == b'\n').count();
    if c.line == 0 || c.line > lines.max(1) {
        return Err(format!(
            "{rel}: the table expects line {}, the file has {lines}",
            c.line
        ));
    }
    let out = camsim(&["check", &rel]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let mut problems = Vec::new();
    if stderr.contains("panicked") {
        problems.push("camsim panicked".to_string());
    }
    if out.status.code() != Some(2) {
        problems.push(format!("exit code {:?}, expected 2", out.status.code()));
    }
    let location = format!("{rel}:{}:", c.line);
    if !stderr.contains(&location) {
        problems.push(format!("no `{location}` in stderr"));
    }
    for s in c.expect {
        if !stderr.contains(s) {
            problems.push(format!("message lacks {s:?}"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{rel}: {}\n    stderr: {}",
            problems.join("; "),
            stderr.trim_end()
        ))
    }
}

#[test]
fn every_bad_scene_is_rejected_with_a_located_message() {
    let failures: Vec<String> = CASES.iter().filter_map(|c| check(c).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

#[test]
fn every_fixture_is_in_the_table_once() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join(DIR);
    let files: BTreeSet<String> = std::fs::read_dir(&dir)
        .expect("tests/data/bad_scenes exists")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    let listed: Vec<&str> = CASES.iter().map(|c| c.file).collect();
    let unique: BTreeSet<String> = listed.iter().map(|s| s.to_string()).collect();
    assert_eq!(unique.len(), listed.len(), "a file is listed twice in CASES");
    let unlisted: Vec<&String> = files.difference(&unique).collect();
    let missing: Vec<&String> = unique.difference(&files).collect();
    assert!(unlisted.is_empty(), "fixtures not in CASES: {unlisted:?}");
    assert!(missing.is_empty(), "CASES entries without a fixture: {missing:?}");
    assert!(CASES.len() >= 20);
}

#[test]
fn the_errors_quoted_in_the_docs_are_current() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"))
        .expect("docs/scene-format.md");
    for file in [
        "unknown_object_key.toml",
        "string_for_number.toml",
        "spot_inner_above_outer.toml",
        "missing_resolution.toml",
    ] {
        let out = camsim(&["check", &format!("{DIR}/{file}")]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let message = stderr.trim_end();
        assert!(
            doc.contains(message),
            "docs/scene-format.md does not quote the current error of {file}:\n{message}"
        );
    }
}

/// A command line that `camsim` must reject with exit code 2 and a helpful message.
struct Usage {
    args: &'static [&'static str],
    expect: &'static [&'static str],
}

const GOOD: &str = "tests/data/good/minimal.toml";
const MISSING: &str = "tests/data/bad_scenes/no_such_scene.toml";

#[rustfmt::skip]
const USAGE: &[Usage] = &[
    Usage { args: &["check", GOOD, "--bogus"], expect: &["unexpected argument", "--bogus", "Usage:"] },
    Usage { args: &["render", GOOD, "--bogus"], expect: &["unexpected argument", "--bogus", "Usage:"] },
    Usage { args: &["render", GOOD, "--spp", "0"], expect: &["--spp", "'0'", "1..=1048576"] },
    Usage { args: &["render", GOOD, "--spp", "many"], expect: &["--spp", "'many'"] },
    Usage { args: &["render", GOOD, "--max-depth", "0"], expect: &["--max-depth", "'0'"] },
    Usage { args: &["render", GOOD, "--threads", "0"], expect: &["--threads", "'0'"] },
    Usage { args: &["render", GOOD, "--width", "64"], expect: &["--height", "required"] },
    Usage { args: &["render", GOOD, "--height", "64"], expect: &["--width", "required"] },
    Usage { args: &["render", GOOD, "--width", "0", "--height", "64"], expect: &["--width", "'0'"] },
    Usage { args: &["render", GOOD, "--width", "65536", "--height", "65536"], expect: &["--width 65536", "exceeds"] },
    Usage { args: &["check", MISSING], expect: &["no_such_scene.toml", "not found"] },
    Usage { args: &["render", MISSING], expect: &["no_such_scene.toml", "not found"] },
    Usage { args: &["check"], expect: &["<SCENE>", "required"] },
    Usage { args: &["frobnicate"], expect: &["frobnicate", "Usage:"] },
];

fn check_usage(u: &Usage, out_dir: &Path) -> Result<(), String> {
    // Renders that wrongly start write into a temporary folder, not the crate.
    let mut args: Vec<&str> = u.args.to_vec();
    let out = out_dir.to_str().expect("utf-8 temp path");
    if args.first() == Some(&"render") {
        args.extend(["--out", out, "--quiet"]);
    }
    let o = camsim(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    let mut problems = Vec::new();
    if stderr.contains("panicked") {
        problems.push("camsim panicked".to_string());
    }
    if o.status.code() != Some(2) {
        problems.push(format!("exit code {:?}, expected 2", o.status.code()));
    }
    for s in u.expect {
        if !stderr.contains(s) {
            problems.push(format!("message lacks {s:?}"));
        }
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "camsim {}: {}\n    stderr: {}",
            u.args.join(" "),
            problems.join("; "),
            stderr.trim_end()
        ))
    }
}

#[test]
fn usage_errors_exit_with_2_and_say_what_is_wrong() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let failures: Vec<String> = USAGE.iter().filter_map(|u| check_usage(u, tmp.path()).err()).collect();
    assert!(
        failures.is_empty(),
        "{} of {} command lines failed:\n{}",
        failures.len(),
        USAGE.len(),
        failures.join("\n")
    );
    assert!(
        std::fs::read_dir(tmp.path()).expect("temp dir").next().is_none(),
        "a rejected command line rendered"
    );
}

#[test]
fn a_folder_as_scene_file_is_a_usage_error() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let u = Usage {
        args: &["check", "tests/data/bad_scenes"],
        expect: &["tests/data/bad_scenes"],
    };
    if let Err(e) = check_usage(&u, tmp.path()) {
        panic!("{e}");
    }
}

#[test]
fn a_good_scene_checks_with_exit_code_0() {
    let o = camsim(&["check", GOOD]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("triangles  9024"), "{stdout}");
}
