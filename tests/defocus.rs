//! Depth of field: the rendered blur of a thin lens matches the circle of confusion of
//! PHYSICS.md, `c = A |s - S| / s * f / (S - f)`; a defocused step edge seen through a round
//! aperture has a 10-90 % width of 0.687 c (the edge spread function of a uniform disk).

use common::scenes::{BLACK, film, load};

mod common;

/// Renders a vertical step edge (an emitting half-plane x < 0 at distance `s_m`) through a
/// 50 mm thin lens at f/`n` focused at `focus_m`; returns the mean row profile and the pitch.
fn edge_profile(n: f32, focus_m: f32, s_m: f32, blades: Option<u32>) -> (Vec<f32>, f32) {
    let (w, h) = (640u32, 8u32);
    let blades = blades.map_or(String::new(), |b| format!("aperture_blades = {b}\n"));
    let text = format!(
        "[render]\nspp = 512\nmax_depth = 1\nseed = 4\n\n[camera]\nmodel = \"thin_lens\"\nf_number = {n}\nfocus_distance_m = {focus_m}\n{blades}\
         position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [{w}, {h}]\nfocal_length_mm = 50.0\nsensor_width_mm = 36.0\n\n\
         {BLACK}\n\
         [[object]]\ntype = \"quad\"\nsize = [20.0, 20.0]\ntranslate = [-10.0, 0.0, -{s_m}]\nmaterial = \"black\"\nemission_nits = 1.0\n"
    );
    let film = film(&load(&text), 1);
    let profile = (0..w)
        .map(|x| (0..h).map(|y| film.at(x, y).y).sum::<f32>() / h as f32)
        .collect();
    (profile, 36.0 / w as f32)
}

/// Position (pixels, linear interpolation) where the falling profile crosses `level`.
fn crossing(profile: &[f32], level: f32) -> f32 {
    let i = profile
        .windows(2)
        .position(|p| p[0] >= level && p[1] < level)
        .expect("profile crosses the level");
    i as f32 + (profile[i] - level) / (profile[i] - profile[i + 1])
}

fn coc_mm(f_mm: f32, n: f32, focus_m: f32, s_m: f32) -> f32 {
    let a = f_mm / n;
    a * (s_m - focus_m).abs() / s_m * f_mm / (focus_m * 1000.0 - f_mm)
}

#[test]
fn defocused_edge_width_is_0687_coc_for_three_f_numbers() {
    for n in [1.4f32, 2.0, 2.8] {
        let (focus, s) = (2.0, 6.0);
        let (profile, pitch_mm) = edge_profile(n, focus, s, None);
        // The plateau is the emitter's luminance (1 nit) on the left, 0 on the right.
        assert!(
            (profile[5] - 1.0).abs() < 0.01 && profile[634] < 0.01,
            "plateaus {} {}",
            profile[5],
            profile[634]
        );
        let width = crossing(&profile, 0.1) - crossing(&profile, 0.9);
        let c_px = coc_mm(50.0, n, focus, s) / pitch_mm;
        let want = 0.687 * c_px;
        assert!(
            (width - want).abs() <= 0.05 * want + 1.0,
            "f/{n}: edge width {width} px, want 0.687 c = {want} px (c = {c_px} px)"
        );
        // The edge is where the chief ray of x = 0 lands: the image centre.
        let mid = crossing(&profile, 0.5);
        assert!((mid - 319.5).abs() < 0.5, "edge centre {mid}");
    }
}

#[test]
fn in_focus_edge_is_sharp() {
    let (profile, _) = edge_profile(2.0, 6.0, 6.0, None);
    let width = crossing(&profile, 0.1) - crossing(&profile, 0.9);
    // Focused: only the box pixel filter remains (10-90 % of a 1 px box = 0.8 px).
    assert!(width < 1.0, "in-focus edge width {width}");
}

#[test]
fn bladed_aperture_changes_the_blur_but_not_its_scale() {
    // A hexagon inscribed in the same circle: its edge spread is narrower than the disk's
    // (less area far from the centre) but of the same order.
    let (round, pitch_mm) = edge_profile(2.0, 2.0, 6.0, None);
    let (hex, _) = edge_profile(2.0, 2.0, 6.0, Some(6));
    let w_round = crossing(&round, 0.1) - crossing(&round, 0.9);
    let w_hex = crossing(&hex, 0.1) - crossing(&hex, 0.9);
    let c_px = coc_mm(50.0, 2.0, 2.0, 6.0) / pitch_mm;
    assert!(
        w_hex < w_round && w_hex > 0.5 * w_round,
        "hexagon {w_hex} vs round {w_round} (c = {c_px} px)"
    );
}

/// Light in the wedges of half-width 18 degrees around the aperture polygon's vertex
/// directions, over that around its edge-midpoint directions, for the defocused image of a
/// small emitter on the axis.
fn vertex_to_edge_ratio(blades: Option<u32>) -> f64 {
    let (w, h) = (160u32, 160u32);
    let blades_key = blades.map_or(String::new(), |b| format!("aperture_blades = {b}\n"));
    // f = 50 mm, f/2, focus 1 m, emitter at 5 m: c = 25 * 4/5 * 50/950 = 1.053 mm = 105 px of 10 um.
    let text = format!(
        "[render]\nspp = 256\nmax_depth = 1\nseed = 8\n\n[camera]\nmodel = \"thin_lens\"\nf_number = 2.0\nfocus_distance_m = 1.0\n{blades_key}\
         position = [0.0, 0.0, 0.0]\nlook_at = [0.0, 0.0, -1.0]\nresolution = [{w}, {h}]\nfocal_length_mm = 50.0\nsensor_width_mm = 1.6\n\n\
         {BLACK}\n\
         [[object]]\ntype = \"disk\"\nradius = 0.005\ntranslate = [0.0, 0.0, -5.0]\nmaterial = \"black\"\nemission_nits = 1.0\n"
    );
    let film = film(&load(&text), 1);
    let n = blades.unwrap_or(5) as f64;
    let sector = std::f64::consts::TAU / n;
    let (mut at_vertices, mut at_edges) = (0.0, 0.0);
    for y in 0..h {
        for x in 0..w {
            let (du, dv) = (x as f64 - 79.5, y as f64 - 79.5);
            // Angle from +u towards +v (camera x right, y down): vertex k at k * sector.
            let a = dv.atan2(du).rem_euclid(sector);
            let l = film.at(x, y).y as f64;
            if a < sector / 4.0 || a > 3.0 * sector / 4.0 {
                at_vertices += l;
            } else {
                at_edges += l;
            }
        }
    }
    at_vertices / at_edges
}

#[test]
fn bladed_aperture_blurs_a_point_into_its_polygon() {
    // A regular n-gon of apothem a: the wedge of +-90/n degrees about an edge's midpoint holds
    // a^2 tan(pi/2n); the same about a vertex, a^2 (tan(pi/n) - tan(pi/2n)). For n = 5:
    // 0.4016 a^2 vs 0.3249 a^2, a ratio of 1.236; a round aperture gives 1.
    let pentagon = vertex_to_edge_ratio(Some(5));
    let round = vertex_to_edge_ratio(None);
    let want = ((36f64).to_radians().tan() - (18f64).to_radians().tan()) / (18f64).to_radians().tan();
    assert!((want - 1.236).abs() < 1e-3);
    assert!(
        (pentagon / want - 1.0).abs() < 0.05,
        "pentagon: {pentagon}, want {want}"
    );
    assert!((round - 1.0).abs() < 0.05, "round: {round}");
}
