//! The command-line interface: one file per subcommand; no algorithm lives here. Part of the
//! `camsim` binary (declared in `main.rs`), not of the library.

pub mod check;
pub mod crops;
pub mod demo;
pub mod emva;
pub mod eval;
pub mod export_mitsuba;
pub mod filter;
pub mod generate;
pub mod hog;
pub mod meter;
pub mod optics;
pub mod progress;
pub mod render;
pub mod train;
pub mod train_window;
pub mod verify;

use clap::{Parser, Subcommand};

/// camsim: physically based camera and ground-truth simulation for computer vision.
#[derive(Debug, Parser)]
#[command(name = "camsim", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene file: radiance.exr (linear, nits) and image.png.
    Render(render::RenderArgs),
    /// Validate a scene file and print a summary.
    Check(check::CheckArgs),
    /// Render the built-in demo scenes into ./camsim-demo/.
    Demo(demo::DemoArgs),
    /// Thin-lens calculator: field of view, depth of field, circle of confusion, diffraction.
    Optics(optics::OpticsArgs),
    /// Meter a scene on a quick pre-render: luminance per pattern, what each exposure mode chooses.
    Meter(meter::MeterArgs),
    /// EMVA 1288 measurement of a sensor preset on simulated flat fields: emva.json and emva.md.
    Emva(emva::EmvaArgs),
    /// Generate a procedural dataset (sharded, resumable) from a dataset file.
    Generate(generate::GenerateArgs),
    /// Verify a generated dataset against its manifests.
    Verify(verify::VerifyArgs),
    /// Write a scene as a Mitsuba 3 scene (scene.xml, PLY meshes, textures) that renders radiance.exr.
    ExportMitsuba(export_mitsuba::ExportMitsubaArgs),
    /// Score a detector over a dataset against its ground truth: edges, corners, blobs, matches, homography, lines, template, tracks, flow.
    Eval(eval::EvalArgs),
    /// Apply a vision filter (Gaussian, box, median, Sobel) to an image; writes a float EXR.
    Filter(filter::FilterArgs),
    /// HOG descriptor of an image (Dalal-Triggs, or skimage's hard binning) as a float32 .npy.
    Hog(hog::HogArgs),
    /// Export training crops for window classifiers: positives (with mirrors), random and hard negatives, crops.csv.
    Crops(crops::CropsArgs),
    /// Train a detector (hog-svm: Dalal-Triggs root filters; dpm: part-based) or a window classifier (window-svm).
    Train(train::TrainArgs),
}

/// The worker pool of a command's `--threads` (`None`: all cores). The output of every
/// command is identical for any count.
pub(crate) fn thread_pool(threads: Option<u32>) -> camsim::error::Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| camsim::error::Error::Threads(e.to_string()))
}

/// The process exit code for `error`: 2 for bad input or usage (a file's content, a flag, a
/// path that does not exist), 1 for runtime failures.
pub fn exit_code(error: &camsim::error::Error) -> i32 {
    use camsim::error::Error;
    match error {
        Error::Input { .. } | Error::Usage(_) => 2,
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => 2,
        Error::Io { .. } | Error::Format { .. } | Error::Encode { .. } | Error::Dataset { .. } | Error::Threads(_) => 1,
    }
}

/// Runs the CLI on the process arguments; returns the exit code (0 ok, 1 runtime failure,
/// 2 bad input or usage).
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Render(a) => render::run(&a),
        Command::Check(a) => check::run(&a),
        Command::Demo(a) => demo::run(&a),
        Command::Optics(a) => optics::run(&a),
        Command::Meter(a) => meter::run(&a),
        Command::Emva(a) => emva::run(&a),
        Command::Generate(a) => generate::run(&a),
        Command::Verify(a) => verify::run(&a),
        Command::ExportMitsuba(a) => export_mitsuba::run(&a),
        Command::Eval(a) => eval::run(&a),
        Command::Filter(a) => filter::run(&a),
        Command::Hog(a) => hog::run(&a),
        Command::Crops(a) => crops::run(&a),
        Command::Train(a) => train::run(&a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            exit_code(&e)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::exit_code;
    use camsim::error::Error;

    #[test]
    fn bad_input_exits_2_and_runtime_failures_1() {
        let missing = std::io::Error::from(std::io::ErrorKind::NotFound);
        let denied = std::io::Error::from(std::io::ErrorKind::PermissionDenied);
        assert_eq!(exit_code(&Error::Usage("x".into())), 2);
        assert_eq!(exit_code(&Error::at_offset("a.toml".as_ref(), "k = 1", 0, "bad")), 2);
        assert_eq!(exit_code(&Error::io("a.toml", missing)), 2);
        assert_eq!(exit_code(&Error::io("a.toml", denied)), 1);
        let path = std::path::PathBuf::from("f");
        let message = String::from("m");
        for e in [
            Error::Format {
                path: path.clone(),
                message: message.clone(),
            },
            Error::Encode {
                path: path.clone(),
                message: message.clone(),
            },
            Error::Dataset { path, message },
            Error::Threads("no threads".into()),
        ] {
            assert_eq!(exit_code(&e), 1, "{e}");
        }
    }
}
