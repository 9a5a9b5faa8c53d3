//! Tests of [`super`] (KITTI 2015 16-bit PNG flow and disparity), kept in their own file.

use super::*;
use crate::image::io::write_png_gray16;

#[test]
fn quantize_matches_the_devkit_formula() {
    assert_eq!(quantize_kitti(0.0), 32768);
    assert_eq!(quantize_kitti(-0.0), 32768);
    assert_eq!(quantize_kitti(1.0), 32768 + 64);
    assert_eq!(quantize_kitti(-1.0), 32768 - 64);
    assert_eq!(quantize_kitti(0.5 / 64.0), 32769); // halves round up
    assert_eq!(quantize_kitti(-0.5 / 64.0), 32768);
    assert_eq!(quantize_kitti(0.49 / 64.0), 32768);
    assert_eq!(quantize_kitti(-0.51 / 64.0), 32767);
    assert_eq!(quantize_kitti(512.0 - 1.0 / 64.0), 65535);
    assert_eq!(quantize_kitti(512.0), 65535);
    assert_eq!(quantize_kitti(-512.0), 0);
    assert_eq!(quantize_kitti(-1e6), 0);
    assert_eq!(quantize_kitti(f32::INFINITY), 65535);
    assert_eq!(quantize_kitti(f32::NEG_INFINITY), 0);
    assert_eq!(quantize_kitti(f32::NAN), 32768);
    for q in [0u16, 1, 32767, 32768, 32769, 65534, 65535] {
        assert_eq!(quantize_kitti(dequantize_kitti(q)), q);
    }
}

#[test]
fn kitti_round_trip_is_exact_and_stable() {
    let dir = tempfile::tempdir().unwrap();
    let (p1, p2) = (dir.path().join("a.png"), dir.path().join("b.png"));
    let u = vec![0.0, 1.3, -2.71, 600.0, -600.0, 0.01, f32::NAN, 5.0];
    let v = vec![-0.0, 0.5, 100.125, -511.99, 3.0, f32::INFINITY, 1.0, -5.0];
    let valid = vec![true, true, true, true, true, true, true, false];
    write_kitti_flow(&p1, 4, 2, &u, &v, &valid).unwrap();
    let f = read_kitti_flow(&p1).unwrap();
    assert_eq!((f.width, f.height), (4, 2));
    // Non-finite flow (pixels 5 and 6) is written invalid, as is the pixel marked invalid,
    // and flow beyond the format's range (pixels 3 and 4, |u| = 600 px): not clamped.
    let expect_valid = vec![true, true, true, false, false, false, false, false];
    assert_eq!(f.valid, expect_valid);
    for i in 0..8 {
        if expect_valid[i] {
            assert_eq!(f.u[i], dequantize_kitti(quantize_kitti(u[i])), "u[{i}]");
            assert_eq!(f.v[i], dequantize_kitti(quantize_kitti(v[i])), "v[{i}]");
        } else {
            assert_eq!((f.u[i], f.v[i]), (0.0, 0.0));
        }
    }
    assert_eq!(f.v[2], 100.125); // a multiple of 1/64 is stored exactly
    write_kitti_flow(&p2, f.width, f.height, &f.u, &f.v, &f.valid).unwrap();
    assert_eq!(std::fs::read(&p1).unwrap(), std::fs::read(&p2).unwrap());
}

#[test]
fn flow_beyond_the_range_is_invalid_not_clamped() {
    // The case: a 643.57 px flow used to be stored as 511.98 px, marked valid.
    let lo = -512.0 - 1.0 / 128.0; // rounds to code 0 (halves up)
    let hi = 512.0 - 1.0 / 128.0; // rounds up to code 65536: not storable
    assert_eq!(kitti_code(lo), Some(0));
    assert_eq!(kitti_code(lo - 1e-4), None);
    assert_eq!(kitti_code(hi - 1e-4), Some(65535));
    assert_eq!(kitti_code(hi), None);
    assert_eq!(kitti_code(512.0 - 1.0 / 64.0), Some(65535));
    assert_eq!(kitti_code(f32::NAN), None);
    assert_eq!(kitti_code(1.0), Some(quantize_kitti(1.0)));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("far.png");
    let u = [643.57, -643.57, 0.0, 0.0, hi - 1e-4, lo];
    let v = [0.0, 0.0, 643.57, -512.5, 0.0, 0.0];
    write_kitti_flow(&path, 6, 1, &u, &v, &[true; 6]).unwrap();
    let img = image::open(&path).unwrap().to_rgb16();
    let blue: Vec<u16> = img.as_raw().chunks(3).map(|p| p[2]).collect();
    assert_eq!(blue, [0, 0, 0, 0, 1, 1]);
    let f = read_kitti_flow(&path).unwrap();
    assert_eq!((f.u[4], f.u[5]), (512.0 - 1.0 / 64.0, -512.0));
}

#[test]
fn kitti_png_holds_the_documented_samples() {
    // Decoded independently of our reader: the image crate's generic path.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.png");
    write_kitti_flow(&path, 2, 1, &[1.0, 9.0], &[-2.0, 9.0], &[true, false]).unwrap();
    let img = image::open(&path).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb16);
    assert_eq!(img.to_rgb16().as_raw(), &[32768 + 64, 32768 - 128, 1, 0, 0, 0]);
}

#[test]
fn depth_png_round_trip_in_millimetres() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.png");
    let z = vec![
        1.0,
        0.0015,
        2.3456,
        65.5349,
        65.5356,
        100.0,
        -1.0,
        0.0,
        f32::INFINITY,
        f32::NAN,
        0.0004,
        0.001,
    ];
    write_depth_mm_png(&path, 6, 2, &z).unwrap();
    let (w, h, mm) = read_depth_mm_png(&path).unwrap();
    assert_eq!((w, h), (6, 2));
    assert_eq!(mm, vec![1000, 2, 2346, 65535, 0, 0, 0, 0, 0, 0, 0, 1]);
    assert_eq!(depth_mm_to_m(1000), 1.0);
    assert_eq!(depth_mm_to_m(2346), 2.346);
    assert!(depth_mm_to_m(0).is_nan());
    assert_eq!(image::open(&path).unwrap().color(), image::ColorType::L16);
}

#[test]
fn gray16_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ids.png");
    let values: Vec<u16> = vec![0, 1, 255, 256, 4095, 65535, 0x1234, 0xfedc];
    write_png_gray16(&path, 2, 4, &values).unwrap();
    assert_eq!(read_png_gray16(&path).unwrap(), (2, 4, values));
}

#[test]
fn wrong_or_broken_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let grey = dir.path().join("grey.png");
    write_png_gray16(&grey, 2, 2, &[1, 2, 3, 4]).unwrap();
    let msg = read_kitti_flow(&grey).unwrap_err().to_string();
    assert!(msg.contains("grey.png") && msg.contains("16-bit RGB"), "{msg}");
    let flow = dir.path().join("flow.png");
    write_kitti_flow(&flow, 2, 2, &[0.0; 4], &[0.0; 4], &[true; 4]).unwrap();
    assert!(read_png_gray16(&flow).unwrap_err().to_string().contains("16-bit grey"));
    let rgb8 = dir.path().join("rgb8.png");
    crate::image::io::write_png_rgb8(&rgb8, 1, 1, &[1, 2, 3]).unwrap();
    assert!(read_kitti_flow(&rgb8).is_err());

    let bytes = std::fs::read(&flow).unwrap();
    let cut = dir.path().join("cut.png");
    let good = read_kitti_flow(&flow).unwrap();
    for len in 0..bytes.len() {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        match read_kitti_flow(&cut) {
            Err(Error::Format { .. }) => {}
            // The decoder does not insist on the final 12-byte IEND chunk; the pixels it
            // returns then are complete (checked against the full file).
            Ok(f) if len >= bytes.len() - 12 => assert_eq!(f, good),
            other => panic!("{len} of {} bytes: {other:?}", bytes.len()),
        }
    }
    std::fs::write(&cut, b"not a png at all").unwrap();
    assert!(read_png_gray16(&cut).unwrap_err().to_string().contains("cut.png"));
    assert!(matches!(
        read_png_gray16(&dir.path().join("none.png")),
        Err(Error::Usage(_))
    ));
}

#[test]
fn writers_reject_bad_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.png");
    assert!(write_kitti_flow(&path, 2, 2, &[0.0; 4], &[0.0; 4], &[true; 3]).is_err());
    assert!(write_kitti_flow(&path, 0, 0, &[], &[], &[]).is_err());
    assert!(write_depth_mm_png(&path, 3, 1, &[1.0; 2]).is_err());
    assert!(!path.exists());
}
