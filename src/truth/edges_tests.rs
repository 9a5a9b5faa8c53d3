//! Tests of [`super`] (thin boundary maps), kept in their own file.

use super::*;

/// A synthetic frame: `width x height` pixels, all on instance 1 at depth 2, facing the camera,
/// grey albedo.
struct Frame {
    w: u32,
    h: u32,
    z: Vec<f32>,
    n: Vec<Vec3>,
    id: Vec<u32>,
    a: Vec<Vec3>,
}

impl Frame {
    fn new(w: u32, h: u32) -> Self {
        let len = (w * h) as usize;
        Self {
            w,
            h,
            z: vec![2.0; len],
            n: vec![Vec3::NEG_Z; len],
            id: vec![1; len],
            a: vec![Vec3::splat(0.5); len],
        }
    }

    fn set(&mut self, f: impl Fn(usize, usize) -> Option<(f32, Vec3, u32, Vec3)>) {
        for y in 0..self.h as usize {
            for x in 0..self.w as usize {
                if let Some((z, n, id, a)) = f(x, y) {
                    let i = y * self.w as usize + x;
                    (self.z[i], self.n[i], self.id[i], self.a[i]) = (z, n, id, a);
                }
            }
        }
    }

    fn maps(&self, opts: &BoundaryOptions) -> BoundaryMaps {
        boundary_maps(&self.z, &self.n, &self.id, &self.a, self.w, self.h, opts)
    }

    fn mask(&self, f: impl Fn(usize, usize) -> bool) -> Vec<u8> {
        (0..(self.w * self.h) as usize)
            .map(|i| f(i % self.w as usize, i / self.w as usize) as u8)
            .collect()
    }
}

fn square_ring(x: usize, y: usize) -> bool {
    (3..=6).contains(&x) && (3..=6).contains(&y) && (x == 3 || x == 6 || y == 3 || y == 6)
}

#[test]
fn near_square_in_front_of_far_plane() {
    let mut f = Frame::new(10, 10);
    f.set(|_, _| Some((5.0, Vec3::NEG_Z, 2, Vec3::splat(0.5))));
    f.set(|x, y| square_ring_or_inside(x, y).then_some((1.0, Vec3::NEG_Z, 7, Vec3::splat(0.5))));
    let m = f.maps(&BoundaryOptions::default());
    let ring = f.mask(square_ring);
    assert_eq!(m.depth, ring);
    assert_eq!(m.instance, ring);
    assert_eq!(m.any, ring);
    assert!(m.normal.iter().chain(&m.albedo).all(|&v| v == 0));
    assert_eq!(ring.iter().filter(|&&v| v == 1).count(), 12);
}

fn square_ring_or_inside(x: usize, y: usize) -> bool {
    (3..=6).contains(&x) && (3..=6).contains(&y)
}

#[test]
fn square_against_background() {
    let mut f = Frame::new(10, 10);
    f.set(|x, y| (!square_ring_or_inside(x, y)).then_some((f32::INFINITY, Vec3::ZERO, 0, Vec3::ZERO)));
    let m = f.maps(&BoundaryOptions::default());
    let ring = f.mask(square_ring);
    assert_eq!(
        (m.depth.clone(), m.instance.clone(), m.any.clone()),
        (ring.clone(), ring.clone(), ring)
    );
    assert!(m.normal.iter().chain(&m.albedo).all(|&v| v == 0));
}

#[test]
fn crease_in_one_instance() {
    // Columns 0..=4 face one way, 5..=9 another, 60° apart, at equal depth: the tie marks column 4.
    let s = 30f32.to_radians().sin_cos();
    let (n1, n2) = (Vec3::new(-s.0, 0.0, -s.1), Vec3::new(s.0, 0.0, -s.1));
    let mut f = Frame::new(10, 6);
    f.set(|x, _| Some((2.0, if x <= 4 { n1 } else { n2 }, 1, Vec3::splat(0.5))));
    let m = f.maps(&BoundaryOptions::default());
    assert_eq!(m.normal, f.mask(|x, _| x == 4));
    assert_eq!(m.any, m.normal);
    assert!(m.depth.iter().chain(&m.instance).chain(&m.albedo).all(|&v| v == 0));
    // Nearer right half: the crease moves to column 5 (depth step of 1 %, no occlusion).
    f.set(|x, _| (x >= 5).then_some((1.98, n2, 1, Vec3::splat(0.5))));
    assert_eq!(f.maps(&BoundaryOptions::default()).normal, f.mask(|x, _| x == 5));
    // Threshold above the 60° fold: no crease.
    let opts = BoundaryOptions {
        normal_deg: 70.0,
        ..Default::default()
    };
    assert!(f.maps(&opts).any.iter().all(|&v| v == 0));
}

#[test]
fn albedo_checker() {
    // 2x2-pixel checks of albedo 0.2 / 0.8 on one flat instance: the tie rule marks the left/upper
    // pixel of every check edge, i.e. odd columns and odd rows (except the last).
    let mut f = Frame::new(8, 8);
    f.set(|x, y| {
        Some((
            2.0,
            Vec3::NEG_Z,
            1,
            Vec3::splat(if (x / 2 + y / 2) % 2 == 0 { 0.2 } else { 0.8 }),
        ))
    });
    let m = f.maps(&BoundaryOptions::default());
    assert_eq!(m.albedo, f.mask(|x, y| (x % 2 == 1 && x < 7) || (y % 2 == 1 && y < 7)));
    assert_eq!(m.any, m.albedo);
    assert!(m.depth.iter().chain(&m.instance).chain(&m.normal).all(|&v| v == 0));
    // A difference of 0.05 is below the default threshold.
    f.set(|x, y| {
        Some((
            2.0,
            Vec3::NEG_Z,
            1,
            Vec3::splat(if (x / 2 + y / 2) % 2 == 0 { 0.5 } else { 0.55 }),
        ))
    });
    assert!(f.maps(&BoundaryOptions::default()).any.iter().all(|&v| v == 0));
}

#[test]
fn self_occlusion_marks_depth_only_and_on_the_near_side() {
    // One instance; the right part (x >= 5) is nearer and has another normal and albedo: only depth,
    // on column 5.
    let mut f = Frame::new(10, 4);
    f.set(|x, _| (x >= 5).then_some((1.0, Vec3::NEG_X, 1, Vec3::ONE)));
    let m = f.maps(&BoundaryOptions::default());
    assert_eq!(m.depth, f.mask(|x, _| x == 5));
    assert!(m.instance.iter().chain(&m.normal).chain(&m.albedo).all(|&v| v == 0));
}

#[test]
fn touching_objects_give_instance_but_no_depth_boundary() {
    // Upper rows instance 1, lower rows instance 2, same depth: the tie marks row 1 (upper).
    let mut f = Frame::new(6, 4);
    f.set(|_, y| (y >= 2).then_some((2.0, Vec3::Y, 2, Vec3::ONE)));
    let m = f.maps(&BoundaryOptions::default());
    assert_eq!(m.instance, f.mask(|_, y| y == 1));
    assert!(m.depth.iter().chain(&m.normal).chain(&m.albedo).all(|&v| v == 0));
}

#[test]
fn depth_threshold_is_relative_to_the_nearer_depth() {
    let mut f = Frame::new(4, 1);
    f.set(|x, _| (x >= 2).then_some((2.08, Vec3::NEG_Z, 1, Vec3::splat(0.5)))); // 4 % of 2.0
    assert!(f.maps(&BoundaryOptions::default()).depth.iter().all(|&v| v == 0));
    f.set(|x, _| (x >= 2).then_some((2.12, Vec3::NEG_Z, 1, Vec3::splat(0.5)))); // 6 %
    assert_eq!(f.maps(&BoundaryOptions::default()).depth, vec![0, 1, 0, 0]);
}

#[test]
#[should_panic(expected = "normal length")]
fn mismatched_lengths_panic() {
    boundary_maps(
        &[1.0; 4],
        &[Vec3::Z; 3],
        &[0; 4],
        &[Vec3::ZERO; 4],
        2,
        2,
        &BoundaryOptions::default(),
    );
}
