//! Tests of [`super`] (the ground-truth contact sheet), kept in their own file.

use super::*;

const W: u32 = 64;
const H: u32 = 48;

/// Owned synthetic frame: grey image, a 16 x 16 instance 7 at (20..36, 10..26) at 2 m facing
/// the camera and moving (3, 4) px, 5 m background plane with no normals.
struct Frame {
    image: Vec<u8>,
    depth: Vec<f32>,
    normals: Vec<Vec3>,
    ids: Vec<u32>,
    fu: Vec<f32>,
    fv: Vec<f32>,
}

fn frame() -> Frame {
    // `inside` on the square, `outside` elsewhere.
    fn pick<T: Copy>(inside: T, outside: T) -> Vec<T> {
        let sq = |i: u32| (20..36).contains(&(i % W)) && (10..26).contains(&(i / W));
        (0..W * H).map(|i| if sq(i) { inside } else { outside }).collect()
    }
    let mut f = Frame {
        image: vec![200; 3 * (W * H) as usize],
        depth: pick(2.0, 5.0),
        normals: pick(Vec3::NEG_Z, Vec3::ZERO),
        ids: pick(7, 0),
        fu: pick(3.0, 0.0),
        fv: pick(4.0, 0.0),
    };
    f.depth[..W as usize].fill(f32::INFINITY);
    f.fu[0] = f32::NAN;
    f
}

fn inputs<'a>(
    f: &'a Frame,
    boxes: &'a [([f32; 4], u32)],
    keypoints: &'a [([f32; 2], bool)],
    lines: &'a [[[f32; 2]; 2]],
) -> SheetInputs<'a> {
    SheetInputs {
        width: W,
        height: H,
        image_rgb8: &f.image,
        depth_z: &f.depth,
        normal_camera: &f.normals,
        instance_id: &f.ids,
        flow_u: &f.fu,
        flow_v: &f.fv,
        boxes,
        keypoints,
        lines,
    }
}

/// Colour of frame pixel `(x, y)` of tile `index` on the sheet.
fn px(sheet: &(u32, u32, Vec<u8>), index: u32, x: u32, y: u32) -> [u8; 3] {
    let (ox, oy) = tile_origin(W, H, index);
    let i = 3 * ((oy + y) * sheet.0 + ox + x) as usize;
    [sheet.2[i], sheet.2[i + 1], sheet.2[i + 2]]
}

#[test]
fn sheet_size_and_tile_placement() {
    let f = frame();
    let s = contact_sheet(&inputs(&f, &[], &[], &[]), "t");
    assert_eq!((s.0, s.1), (3 * W + 2 * GAP_PX, TITLE_PX + 2 * (CAPTION_PX + H)));
    assert_eq!(s.2.len(), 3 * (s.0 * s.1) as usize);
    assert_eq!(tile_origin(W, H, 0), (0, TITLE_PX + CAPTION_PX));
    assert_eq!(tile_origin(W, H, 5), (2 * (W + GAP_PX), TITLE_PX + 2 * CAPTION_PX + H));
    // The last tile ends on the sheet's last row and column.
    let (x, y) = tile_origin(W, H, 5);
    assert_eq!((x + W, y + H), (s.0, s.1));
    assert_eq!(px(&s, 0, 0, 0), [200; 3], "image tile");
    assert_eq!(px(&s, 1, 25, 15), [255; 3], "nearest depth is white");
    assert_eq!(px(&s, 1, 0, 5), [FAR_GREY as u8; 3], "farthest depth is dark grey");
    assert_eq!(px(&s, 1, 5, 0), [0; 3], "infinite depth is black");
    assert_eq!(px(&s, 2, 25, 15), [128, 128, 255], "a surface facing the camera");
    assert_eq!(px(&s, 2, 0, 0), [0; 3], "no normal");
    assert_eq!(normal_color(Vec3::X), [255, 128, 128], "+x right is red");
    assert_eq!(normal_color(Vec3::NEG_Y), [128, 255, 128], "up (-y in OpenCV) is green");
    assert_eq!(px(&s, 3, 25, 15), instance_color(7));
    assert_eq!(px(&s, 3, 0, 0), [0; 3], "background instance");
    assert_eq!(
        px(&s, 4, 25, 15),
        flow_color(3.0 * 0.2, 4.0 * 0.2),
        "flow normalised by the max magnitude 5"
    );
    assert_eq!(px(&s, 4, 5, 5), [255; 3], "zero flow is white");
    assert_eq!(px(&s, 4, 0, 0), [0; 3], "unknown flow is black");
    assert_eq!(px(&s, 5, 0, 0), [120; 3], "dimmed image under the labels");
    // The strips are drawn in the strip colour with some lighter text on them.
    let title = &s.2[..3 * (s.0 * TITLE_PX) as usize];
    assert!(title.chunks_exact(3).any(|p| p == STRIP));
    assert!(title.chunks_exact(3).any(|p| p[0] > 150), "the title text is drawn");
}

#[test]
fn empty_channels_leave_black_tiles() {
    let f = frame();
    let mut i = inputs(&f, &[], &[], &[]);
    (i.depth_z, i.flow_v) = (&[], &[]);
    let s = contact_sheet(&i, "t");
    assert_eq!(px(&s, 1, 25, 15), [0; 3]);
    assert_eq!(px(&s, 4, 25, 15), [0; 3]);
    assert_eq!(px(&s, 3, 25, 15), instance_color(7));
}

#[test]
fn middlebury_wheel_hues() {
    // Right is red, down yellow, left cyan-blue, up blue-violet (Baker et al. 2011 Fig. 3).
    let right = flow_color(1.0, 0.0);
    assert!(right[0] == 255 && right[1] == 0 && right[2] < 60, "{right:?}");
    let down = flow_color(0.0, 1.0);
    assert!(
        down[0] == 255 && (200..=240).contains(&down[1]) && down[2] == 0,
        "{down:?}"
    );
    let left = flow_color(-1.0, 0.0);
    assert!(left[0] == 0 && left[1] > 150 && left[2] == 255, "{left:?}");
    let up = flow_color(0.0, -1.0);
    assert!(up[0] < 100 && up[1] == 0 && up[2] == 255, "{up:?}");
    assert_eq!(flow_color(0.0, 0.0), [255; 3], "zero flow is white");
    assert_eq!(
        flow_color(1.000_000_1, 0.0),
        right,
        "rounding does not darken the largest flow"
    );
    assert!(flow_color(2.0, 0.0)[0] < 200, "beyond the wheel: darkened");
    assert_eq!(flow_color(f32::NAN, 0.0), [0; 3]);
    let half = flow_color(0.5, 0.0);
    assert!(
        half[0] == 255 && half[1] > 120 && half[1] < 135,
        "half magnitude is pale: {half:?}"
    );
    // The wheel's segments: 55 hues, pure red, yellow, green, cyan, blue, magenta at the starts.
    let starts = [0, 15, 21, 25, 36, 49].map(|k| WHEEL[k]);
    let rygcbm = [
        [255, 0, 0],
        [255, 255, 0],
        [0, 255, 0],
        [0, 255, 255],
        [0, 0, 255],
        [255, 0, 255],
    ];
    assert_eq!(starts, rygcbm);
}

#[test]
fn box_outline_lands_on_the_edge_pixels() {
    let f = frame();
    // Covers pixel columns 2..=5 and rows 3..=6 exactly.
    let boxes = [([1.5, 2.5, 5.5, 6.5], 7), ([-10.0, 40.0, 100.0, 60.0], 3)];
    let s = contact_sheet(&inputs(&f, &boxes, &[], &[]), "t");
    let c = instance_color(7);
    for (x, y) in [(2, 3), (5, 3), (2, 6), (5, 6), (3, 3), (2, 5), (4, 6), (5, 4)] {
        assert_eq!(px(&s, 5, x, y), c, "({x}, {y}) is on the outline");
    }
    for (x, y) in [(1, 3), (6, 3), (3, 2), (3, 7), (3, 4), (4, 5)] {
        assert_eq!(px(&s, 5, x, y), [120; 3], "({x}, {y}) is off the outline");
    }
    // The box sticking out of the frame is clipped: its top row is drawn, the tile to the left
    // and the sheet below are untouched.
    assert_eq!(px(&s, 5, 0, 40), instance_color(3));
    assert_eq!(px(&s, 5, W - 1, 40), instance_color(3));
    assert_eq!(px(&s, 5, 10, 41), [120; 3]);
    assert_eq!(px(&s, 4, W - 1, 40), [255; 3]);
}

#[test]
fn lines_and_keypoints() {
    let f = frame();
    let lines = [
        [[1.0, 1.0], [4.0, 1.0]],
        [[-100.0, 45.0], [100.0, 45.0]],
        [[10.0, 30.0], [13.0, 33.0]],
    ];
    let keypoints = [([40.2, 30.4], true), ([50.0, 20.0], false), ([0.0, 0.0], true)];
    let s = contact_sheet(&inputs(&f, &[], &keypoints, &lines), "t");
    for x in 1..=4 {
        assert_eq!(px(&s, 5, x, 1), LINE_COLOR);
    }
    assert_eq!(px(&s, 5, 5, 1), [120; 3]);
    assert!(
        (0..W).all(|x| px(&s, 5, x, 45) == LINE_COLOR),
        "a clipped line crosses the tile"
    );
    assert_eq!(px(&s, 4, W - 1, 45), [255; 3], "not drawn on the flow tile");
    for d in 0..=3 {
        assert_eq!(px(&s, 5, 10 + d, 30 + d), LINE_COLOR, "diagonal");
    }
    for (x, y) in [(40, 30), (38, 30), (42, 30), (40, 28), (40, 32)] {
        assert_eq!(px(&s, 5, x, y), VISIBLE_COLOR);
    }
    assert_eq!(px(&s, 5, 41, 31), [120; 3], "a cross, not a square");
    assert_eq!(px(&s, 5, 43, 30), [120; 3], "5 px wide");
    assert_eq!(px(&s, 5, 50, 20), OCCLUDED_COLOR);
    assert_eq!(px(&s, 5, 0, 2), VISIBLE_COLOR, "clipped at the corner");
    assert_eq!(px(&s, 4, W - 1, 0), [255; 3], "and not spilt onto the flow tile");
}

#[test]
fn instance_colours_are_deterministic_distinct_and_bright() {
    assert_eq!(instance_color(0), [0; 3]);
    assert_eq!(instance_color(42), instance_color(42));
    let cols: Vec<[u8; 3]> = (1..=64).map(instance_color).collect();
    for (i, a) in cols.iter().enumerate() {
        assert!(*a.iter().max().unwrap() >= 190, "id {} is bright: {a:?}", i + 1);
        for b in &cols[i + 1..] {
            assert_ne!(a, b);
        }
    }
}
