//! Morphological thinning of a binary mask to one-pixel-wide curves: the two-subiteration
//! parallel algorithm of Guo & Hall ("Parallel thinning with two-subiteration algorithms",
//! CACM 1989) in the form given by Lam, Lee & Suen ("Thinning methodologies — a comprehensive
//! survey", PAMI 1992, p. 879), which is what MATLAB's `bwmorph(bw, 'thin', Inf)` applies and
//! hence what the Berkeley boundary benchmark does to a thresholded soft boundary map before
//! matching (`thinpb = 1`).
//!
//! Neighbours `x1..x8` of a pixel start at the east neighbour `(x + 1, y)` and go
//! counter-clockwise as seen on screen (y down): `x2 = (x+1, y-1)` (north-east), `x3` north,
//! `x4` north-west, `x5` west, `x6` south-west, `x7` south, `x8` south-east. Pixels outside the
//! image count as background (MATLAB pads with 0).

/// Thins `mask` (row-major, `width * height`, true = foreground) in place to one-pixel-wide,
/// 8-connected curves, iterating the two subiterations until nothing changes (`Inf`).
///
/// A foreground pixel is removed in subiteration 1 (2) when G1, G2 and G3 (G3') hold:
/// G1: exactly one of the four pairs `(x_{2i-1}, x_{2i} | x_{2i+1})` has `x_{2i-1} = 0` and the
/// other side set (crossing number 1); G2: `2 <= min(n1, n2) <= 3` with
/// `n1 = sum (x_{2k-1} | x_{2k})`, `n2 = sum (x_{2k} | x_{2k+1})`; G3: `(x2 | x3 | !x8) & x1 = 0`;
/// G3': `(x6 | x7 | !x4) & x5 = 0`. Decisions within a subiteration use the mask as it was at
/// its start. Does nothing when `mask.len() != width * height`.
pub fn thin_mask(mask: &mut [bool], width: usize, height: usize) {
    if width.checked_mul(height) != Some(mask.len()) || mask.is_empty() {
        return;
    }
    let (lut1, lut2) = luts();
    // Only pixels with a background 8-neighbour can be deleted (an interior pixel has code
    // 0xFF, which fails G1), so the work list starts with the border of the foreground and
    // gains the foreground neighbours of each deleted pixel: O(area + iterations x frontier).
    let n = mask.len();
    let mut queued = vec![false; n];
    let mut active: Vec<u32> = Vec::new();
    for i in 0..n {
        if mask[i] && neighbour_code(mask, width, height, i) != 0xFF {
            queued[i] = true;
            active.push(i as u32);
        }
    }
    let mut delete: Vec<u32> = Vec::new();
    loop {
        let mut changed = false;
        for lut in [&lut1, &lut2] {
            delete.clear();
            for &i in &active {
                let i = i as usize;
                if lut[neighbour_code(mask, width, height, i) as usize] {
                    delete.push(i as u32);
                }
            }
            for &i in &delete {
                mask[i as usize] = false;
                queued[i as usize] = false;
            }
            changed |= !delete.is_empty();
            active.retain(|&i| mask[i as usize]);
            for &i in &delete {
                let (x, y) = (i as usize % width, i as usize / width);
                for ny in y.saturating_sub(1)..(y + 2).min(height) {
                    for nx in x.saturating_sub(1)..(x + 2).min(width) {
                        let j = ny * width + nx;
                        if mask[j] && !queued[j] {
                            queued[j] = true;
                            active.push(j as u32);
                        }
                    }
                }
            }
        }
        if !changed {
            return;
        }
    }
}

/// 8-bit code of the neighbours of pixel `i`: bit `k - 1` is `x_k` (see the module docs).
#[inline]
fn neighbour_code(mask: &[bool], width: usize, height: usize, i: usize) -> u8 {
    let (x, y) = (i % width, i / width);
    let at = |dx: isize, dy: isize| -> u8 {
        let (nx, ny) = (x as isize + dx, y as isize + dy);
        if nx < 0 || ny < 0 || nx >= width as isize || ny >= height as isize {
            0
        } else {
            mask[ny as usize * width + nx as usize] as u8
        }
    };
    if x > 0 && y > 0 && x + 1 < width && y + 1 < height {
        let (up, row, down) = (i - width, i, i + width);
        let b = |j: usize| mask[j] as u8;
        b(row + 1)
            | b(up + 1) << 1
            | b(up) << 2
            | b(up - 1) << 3
            | b(row - 1) << 4
            | b(down - 1) << 5
            | b(down) << 6
            | b(down + 1) << 7
    } else {
        at(1, 0)
            | at(1, -1) << 1
            | at(0, -1) << 2
            | at(-1, -1) << 3
            | at(-1, 0) << 4
            | at(-1, 1) << 5
            | at(0, 1) << 6
            | at(1, 1) << 7
    }
}

/// Deletion tables of the two subiterations, indexed by [`neighbour_code`].
fn luts() -> ([bool; 256], [bool; 256]) {
    let mut l1 = [false; 256];
    let mut l2 = [false; 256];
    for code in 0..256usize {
        // x[k] is x_{k+1}; x[8] wraps to x_1.
        let x: [bool; 9] = std::array::from_fn(|k| code >> (k % 8) & 1 == 1);
        let crossings = (0..4).filter(|&i| !x[2 * i] && (x[2 * i + 1] || x[2 * i + 2])).count();
        let n1 = (0..4).filter(|&k| x[2 * k] || x[2 * k + 1]).count();
        let n2 = (0..4).filter(|&k| x[2 * k + 1] || x[2 * k + 2]).count();
        let m = n1.min(n2);
        let g12 = crossings == 1 && (2..=3).contains(&m);
        let g3 = !((x[1] || x[2] || !x[7]) && x[0]);
        let g3p = !((x[5] || x[6] || !x[3]) && x[4]);
        l1[code] = g12 && g3;
        l2[code] = g12 && g3p;
    }
    (l1, l2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(m: &[bool]) -> usize {
        m.iter().filter(|&&v| v).count()
    }

    #[test]
    fn thick_bar_becomes_one_pixel_line() {
        // A 3-pixel-thick horizontal bar (columns 2..=21) thins to a single row: every column
        // keeps exactly one pixel, except that thinning erodes each end by about
        // (3 - 1) / 2 = 1 px, so only columns 3..=20 are checked.
        let (w, h) = (24, 9);
        let mut m = vec![false; w * h];
        for y in 3..6 {
            for x in 2..22 {
                m[y * w + x] = true;
            }
        }
        thin_mask(&mut m, w, h);
        for x in 3..21 {
            let col: usize = (0..h).filter(|&y| m[y * w + x]).count();
            assert_eq!(col, 1, "column {x}");
        }
        // Already thin curves and isolated pixels are left alone.
        let mut line = vec![false; w * h];
        for x in 1..23 {
            line[4 * w + x] = true;
        }
        line[w + 5] = true;
        let before = line.clone();
        thin_mask(&mut line, w, h);
        assert_eq!(line, before);
        assert_eq!(count(&line), 23);
    }
}
