//! `camsim emva`: the EMVA 1288 measurement of a sensor preset on simulated flat fields,
//! printed next to the configured values and written to `emva.json` and `emva.md`. The
//! measurement lives in [`camsim::sensor::emva`].

use camsim::error::{Error, Result};
use camsim::image::io::write_atomic;
use camsim::sensor::emva;
use camsim::sensor::presets::{PRESET_NAMES, preset};
use clap::Args;
use std::path::PathBuf;

/// Exposure time of every flat field, seconds.
pub const EXPOSURE_TIME_S: f64 = 0.01;
/// Flat-field width and height, pixels (40 000 pixels per frame).
pub const FRAME_SIZE: usize = 200;
/// Coarse photon levels (evenly spaced to 1.2 x saturation).
pub const LEVELS: usize = 60;
/// Seed of the temporal noise.
pub const SEED: u64 = 1288;

/// Arguments of `camsim emva`.
#[derive(Debug, Args)]
pub struct EmvaArgs {
    /// Sensor preset: ideal, imx174, imx455, phone, emva_example.
    #[arg(long, default_value = "emva_example")]
    pub sensor: String,
    /// ISO speed (default: the preset's base ISO, unity analog gain).
    #[arg(long, allow_negative_numbers = true)]
    pub iso: Option<f64>,
    /// Output folder (default ./emva-<preset>).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `camsim emva`: measures, prints the table, writes the JSON and Markdown reports.
pub fn run(args: &EmvaArgs) -> Result<()> {
    let params = preset(&args.sensor).ok_or_else(|| {
        Error::Usage(format!(
            "--sensor {}: unknown sensor preset; expected one of {}",
            args.sensor,
            PRESET_NAMES.join(", ")
        ))
    })?;
    let iso = args.iso.unwrap_or(params.base_iso);
    if !(iso.is_finite() && iso > 0.0) {
        return Err(Error::Usage(format!(
            "--iso {iso}: expected a positive, finite ISO speed"
        )));
    }
    let result = emva::measure(&params, iso, EXPOSURE_TIME_S, FRAME_SIZE, FRAME_SIZE, LEVELS, SEED);
    println!(
        "EMVA 1288 (Release 4.0 Linear) of {} at ISO {iso} (base ISO {}: K = {} DN/e- x ISO / base ISO, as in a render), {EXPOSURE_TIME_S} s, {} pixels",
        args.sensor, params.base_iso, params.conversion_gain_dn_per_e, result.pixels
    );
    print!("{}", emva::to_text(&result, &params));
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("emva-{}", args.sensor)));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let json_path = dir.join("emva.json");
    let text = serde_json::to_string_pretty(&emva::to_json(&result, &params)).map_err(|e| Error::Encode {
        path: json_path.clone(),
        message: format!("cannot encode: {e}"),
    })?;
    write_atomic(&json_path, text.as_bytes())?;
    let md_path = dir.join("emva.md");
    write_atomic(&md_path, emva::to_markdown(&result, &params).as_bytes())?;
    let (ptc_path, snr_path) = (dir.join("photon_transfer.png"), dir.join("snr.png"));
    plots(&result, &params, &ptc_path, &snr_path)?;
    for p in [&json_path, &md_path, &ptc_path, &snr_path] {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// The photon transfer curve (temporal variance against mean, dark subtracted, with the
/// fitted K) and the SNR against photons on log axes with the ideal (shot-noise-only) and
/// the model curves, as EMVA 1288 reports show them.
fn plots(
    result: &emva::EmvaResult,
    params: &camsim::sensor::model::SensorParams,
    ptc_path: &std::path::Path,
    snr_path: &std::path::Path,
) -> Result<()> {
    use camsim::report::plot::{Scale, Series, plot_png};
    let k = result.system_gain_dn_per_e;
    let fit_end = 0.7 * (result.saturation_mean_dn - result.dark_mean_dn);
    let ptc = [
        Series {
            name: "measured".into(),
            points: result.ptc.clone(),
            color: (30, 90, 200),
            line: false,
        },
        Series {
            name: format!("fit: K = {k:.4} DN/e-"),
            points: vec![(0.0, 0.0), (fit_end, k * fit_end)],
            color: (220, 40, 40),
            line: true,
        },
    ];
    plot_png(
        ptc_path,
        "Photon transfer",
        "mean - dark (DN)",
        "variance - dark (DN^2)",
        &ptc,
        Scale::Linear,
        Scale::Linear,
        (800, 560),
    )?;
    let eta = result.quantum_efficiency;
    let ideal: Vec<(f64, f64)> = result.snr_curve.iter().map(|&(p, _)| (p, (eta * p).sqrt())).collect();
    let model: Vec<(f64, f64)> = result
        .snr_curve
        .iter()
        .map(|&(p, _)| (p, params.snr(p, 1, result.iso, result.exposure_time_s)))
        .collect();
    let snr = [
        Series {
            name: "measured".into(),
            points: result.snr_curve.clone(),
            color: (30, 90, 200),
            line: false,
        },
        Series {
            name: "ideal (shot noise only)".into(),
            points: ideal,
            color: (40, 160, 60),
            line: true,
        },
        Series {
            name: "EMVA model".into(),
            points: model,
            color: (220, 40, 40),
            line: true,
        },
    ];
    plot_png(
        snr_path,
        "Signal-to-noise ratio",
        "photons per pixel",
        "SNR",
        &snr,
        Scale::Log,
        Scale::Log,
        (800, 560),
    )
}
