//! A window's HOG descriptor as the detector's dense pyramid sees it (training crops, hard
//! negatives and box-regression pairs all use this one layout, [`HogFeatureMap::window`]).

use super::window_model::WindowShape;
use crate::vision::hog::{HogFeatureMap, HogOptions};
use crate::vision::rgb::RgbImage32;

/// The HOG descriptor of a window-sized crop in the detector's layout: the map's window of
/// `shape`'s blocks at block (0, 0). `None` when the crop is smaller than the window.
pub fn crop_descriptor(crop: &RgbImage32, shape: WindowShape, hog: &HogOptions) -> Option<Vec<f32>> {
    let map = HogFeatureMap::compute(crop, hog);
    let [wb, hb] = shape.blocks(hog.block_cells);
    if !map.contains_window(0, 0, wb, hb) {
        return None;
    }
    let mut out = Vec::new();
    map.window(0, 0, wb, hb, &mut out);
    Some(out)
}

/// The HOG descriptor of the window `window_box` (COCO, in `image`) as the detector's dense
/// map sees it: the window is resampled with one extra cell on every side, so its border
/// blocks see the gradients across the window's edge as they do in the pyramid (a crop of
/// the window alone has no gradient on its outermost pixels, which would make training and
/// detection disagree on the border blocks: half of a small window's blocks). Mirrored when
/// `flip`. `None` when the window is degenerate.
pub fn window_descriptor(
    image: &RgbImage32,
    window_box: [f64; 4],
    flip: bool,
    shape: WindowShape,
    hog: &HogOptions,
) -> Option<Vec<f32>> {
    let [wpx, hpx] = shape.window_px(hog.cell_px);
    if !(window_box[2] > 0.0 && window_box[3] > 0.0) {
        return None;
    }
    let (mx, my) = (
        window_box[2] * hog.cell_px as f64 / wpx as f64,
        window_box[3] * hog.cell_px as f64 / hpx as f64,
    );
    let crop = image.crop_resized(
        window_box[0] - mx,
        window_box[1] - my,
        window_box[2] + 2.0 * mx,
        window_box[3] + 2.0 * my,
        wpx + 2 * hog.cell_px,
        hpx + 2 * hog.cell_px,
        flip,
    );
    let map = HogFeatureMap::compute(&crop, hog);
    let [wb, hb] = shape.blocks(hog.block_cells);
    if !map.contains_window(1, 1, wb, hb) {
        return None;
    }
    let mut out = Vec::new();
    map.window(1, 1, wb, hb, &mut out);
    Some(out)
}
