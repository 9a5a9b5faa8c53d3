//! Line and point plots as PNG files, drawn with plotters' pure-Rust bitmap backend and the
//! DejaVu Sans font shipped in `assets/fonts/` (so no system font is needed). Written
//! atomically like every other output.

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// One data series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// (x, y) points, in data units.
    pub points: Vec<(f64, f64)>,
    /// RGB colour.
    pub color: (u8, u8, u8),
    /// Draw as a line (else as dots).
    pub line: bool,
}

/// Axis scale: linear, or base-10 logarithmic (non-positive values are left out).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Linear.
    Linear,
    /// log10.
    Log,
}

/// The embedded plot font could not be registered with plotters (a broken build: the font is
/// compiled in).
#[derive(Clone, Copy, Debug, thiserror::Error)]
#[error("cannot load the plot font")]
pub(crate) struct FontError;

/// Registers the embedded DejaVu Sans as plotters' `sans-serif` (once per process).
pub(crate) fn font() -> std::result::Result<(), FontError> {
    static REGISTERED: OnceLock<std::result::Result<(), FontError>> = OnceLock::new();
    *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            include_bytes!("../../assets/fonts/DejaVuSans.ttf"),
        )
        .map_err(|_| FontError)
    })
}

/// Plots `series` into a `width` x `height` PNG at `path`. With a log scale the axis shows
/// log10 of the value (the label says so).
#[allow(clippy::too_many_arguments)]
pub fn plot_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    x_scale: Scale,
    y_scale: Scale,
    (width, height): (u32, u32),
) -> Result<()> {
    let encode = |message: String| Error::Encode {
        path: path.to_path_buf(),
        message,
    };
    font().map_err(|e| encode(e.to_string()))?;
    let tx = |v: f64| {
        if x_scale == Scale::Log {
            (v > 0.0).then(|| v.log10())
        } else {
            Some(v)
        }
    };
    let ty = |v: f64| {
        if y_scale == Scale::Log {
            (v > 0.0).then(|| v.log10())
        } else {
            Some(v)
        }
    };
    let data: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter_map(|&(x, y)| Some((tx(x)?, ty(y)?)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect()
        })
        .collect();
    let all: Vec<&(f64, f64)> = data.iter().flatten().collect();
    if all.is_empty() {
        return Err(encode("nothing to plot".to_string()));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(*x), x1.max(*x), y0.min(*y), y1.max(*y));
    }
    let pad = |a: f64, b: f64| if b > a { 0.04 * (b - a) } else { 0.5 };
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let label = |l: &str, s: Scale| {
        if s == Scale::Log {
            format!("log10 {l}")
        } else {
            l.to_string()
        }
    };
    let mut buf = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| encode(format!("plotting failed: {e}"));
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(64)
            .build_cartesian_2d(x0 - px..x1 + px, y0 - py..y1 + py)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(label(x_label, x_scale))
            .y_desc(label(y_label, y_scale))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        for (s, pts) in series.iter().zip(&data) {
            let color = RGBColor(s.color.0, s.color.1, s.color.2);
            if s.line {
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
            } else {
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))
                    .map_err(|e| err(&e))?
                    .label(s.name.clone())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 3, color.filled()));
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    crate::image::io::write_png_rgb8(path, width, height, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plot_is_a_png_of_the_asked_size() {
        let dir = std::env::temp_dir().join(format!("camsim-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.png");
        let s = Series {
            name: "y = x^2".into(),
            points: (1..50).map(|i| (i as f64, (i * i) as f64)).collect(),
            color: (200, 30, 30),
            line: true,
        };
        plot_png(&path, "test", "x", "y", &[s], Scale::Log, Scale::Log, (320, 240)).unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!((img.width(), img.height()), (320, 240));
        // Not blank: some pixels are the series colour or dark text.
        let rgb = img.to_rgb8();
        assert!(rgb.pixels().any(|p| p[0] > 150 && p[1] < 80), "the red series is drawn");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
