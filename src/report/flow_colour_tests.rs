//! Tests of [`super`] (flow colour code, error maps, legend).

use super::*;

/// The Middlebury wheel rebuilt from `colorcode.cpp`'s `makecolorwheel` (integer division,
/// as `flow_vis`'s `np.floor`), independently of the contact sheet's table.
fn reference_wheel() -> Vec<[u8; 3]> {
    let (ry, yg, gc, cb, bm, mr) = (15u32, 6u32, 4u32, 11u32, 13u32, 6u32);
    let mut w = Vec::new();
    let up = |i: u32, n: u32| (255 * i / n) as u8;
    (0..ry).for_each(|i| w.push([255, up(i, ry), 0]));
    (0..yg).for_each(|i| w.push([255 - up(i, yg), 255, 0]));
    (0..gc).for_each(|i| w.push([0, 255, up(i, gc)]));
    (0..cb).for_each(|i| w.push([0, 255 - up(i, cb), 255]));
    (0..bm).for_each(|i| w.push([up(i, bm), 0, 255]));
    (0..mr).for_each(|i| w.push([255, 0, 255 - up(i, mr)]));
    w
}

fn close(a: &[u8], b: &[u8], tol: i32) -> bool {
    a.iter().zip(b).all(|(&x, &y)| (x as i32 - y as i32).abs() <= tol)
}

#[test]
fn reference_points_of_the_middlebury_code() {
    // Zero flow is white, (+1, 0) at full saturation the wheel's first colour (pure red),
    // half the magnitude is halfway to white (floor(255 * 0.5) = 127), unknown is black.
    let rgb = flow_to_rgb(
        &[0.0, 1.0, 0.5, f32::NAN, 2e9, 0.0],
        &[0.0, 0.0, 0.0, 0.0, 0.0, f32::INFINITY],
        Some(1.0),
    );
    assert_eq!(&rgb[0..3], &[255, 255, 255]);
    assert_eq!(&rgb[3..6], &[255, 0, 0]);
    assert_eq!(&rgb[6..9], &[255, 127, 127]);
    assert!(rgb[9..18].iter().all(|&c| c == 0));
    assert_eq!(reference_wheel().len(), 55);
}

#[test]
fn directions_walk_around_the_55_colour_wheel() {
    // computeColor's hue index is (atan2(-v, -u) / pi + 1) / 2 * 54, which for the direction
    // theta (image coordinates, y down) is theta / (2 pi) * 54: theta_k = 2 pi k / 54 lands
    // on wheel colour k (within 1 level for the float rounding of the interpolation weight).
    let wheel = reference_wheel();
    for (k, want) in wheel.iter().enumerate().take(54) {
        let theta = std::f32::consts::TAU * k as f32 / 54.0;
        let rgb = flow_to_rgb(&[theta.cos()], &[theta.sin()], Some(1.0));
        assert!(close(&rgb, want, 1), "k = {k}: {rgb:?} vs {want:?}");
    }
    // The named directions: down is orange-yellow (end of red-yellow), left cyan-blue, up
    // blue-violet.
    let rgb = flow_to_rgb(&[0.0, -1.0, 0.0], &[1.0, 0.0, -1.0], Some(1.0));
    assert!(rgb[0] == 255 && rgb[1] > 200 && rgb[2] == 0, "down {:?}", &rgb[0..3]);
    assert!(rgb[3] == 0 && rgb[5] == 255 && rgb[4] > 150, "left {:?}", &rgb[3..6]);
    assert!(
        rgb[6] > 50 && rgb[6] < 128 && rgb[7] == 0 && rgb[8] == 255,
        "up {:?}",
        &rgb[6..9]
    );
}

#[test]
fn automatic_normalisation_saturates_the_largest_vector() {
    // Without a maximum the largest valid vector (2 px; the unknown one is ignored) is fully
    // saturated, so (1, 0) is halfway to white.
    let rgb = flow_to_rgb(&[2.0, 1.0, 1e10], &[0.0, 0.0, 0.0], None);
    assert_eq!(&rgb[0..6], &[255, 0, 0, 255, 127, 127]);
    // All-zero flow is white, not NaN.
    assert_eq!(flow_to_rgb(&[0.0], &[0.0], None), vec![255, 255, 255]);
}

#[test]
fn error_map_is_viridis_with_grey_for_unscored_pixels() {
    let rgb = epe_map_rgb(&[0.0, 5.0, 50.0, 1.0, f32::NAN], &[true, true, true, false, true], 5.0);
    assert_eq!(&rgb[0..3], &[0x44, 0x01, 0x54], "0 px: viridis start");
    assert_eq!(&rgb[3..6], &[0xfd, 0xe7, 0x25], "max: viridis end");
    assert_eq!(&rgb[6..9], &rgb[3..6], "beyond max clamps");
    assert_eq!(&rgb[9..12], &NOT_SCORED_GREY);
    assert_eq!(&rgb[12..15], &NOT_SCORED_GREY);
    // Perceptual ramp: luma (Rec. 709) rises strictly with the error.
    let luma = |c: [u8; 3]| 0.2126 * c[0] as f32 + 0.7152 * c[1] as f32 + 0.0722 * c[2] as f32;
    let lumas: Vec<f32> = (0..=20).map(|i| luma(viridis(i as f32 / 20.0))).collect();
    assert!(lumas.windows(2).all(|p| p[1] > p[0]), "{lumas:?}");
}

#[test]
fn legend_wheel_reads_like_the_flow_images() {
    let side = 65;
    let rgb = colour_wheel_rgb(side);
    let px = |x: usize, y: usize| &rgb[3 * (y * side + x)..3 * (y * side + x) + 3];
    assert_eq!(px(32, 32), &[255, 255, 255], "centre: zero flow");
    assert_eq!(px(64, 32), &[255, 0, 0], "right rim: (+1, 0)");
    assert_eq!(px(0, 0), &[255, 255, 255], "corner: outside the disk");
    assert_eq!(
        px(32, 64),
        flow_to_rgb(&[0.0], &[1.0], Some(1.0)).as_slice(),
        "bottom: down"
    );
}

#[test]
fn pngs_are_written_and_sizes_checked() {
    let dir = tempfile::tempdir().unwrap();
    let flow = FlowField::from_fn(6, 4, |x, y| (x as f32 - 2.5, y as f32 - 1.5));
    let p = dir.path().join("flow.png");
    save_flow_png(&p, &flow, None).unwrap();
    let img = image::open(&p).unwrap().to_rgb8();
    assert_eq!((img.width(), img.height()), (6, 4));
    assert_eq!(img.as_raw(), &flow_to_rgb(&flow.du, &flow.dv, None));
    assert!(save_flow_planes_png(&p, 6, 5, &flow.du, &flow.dv, None).is_err());
    let e = dir.path().join("epe.png");
    save_epe_png(&e, 2, 1, &[0.5, 1.0], &[true, false], 1.0).unwrap();
    assert!(save_epe_png(&e, 2, 2, &[0.5, 1.0], &[true, false], 1.0).is_err());
    save_colour_wheel_png(&dir.path().join("wheel.png"), 33).unwrap();
}
