//! `camsim verify DIR`: check a generated dataset against its manifests.

use camsim::error::{Error, Result};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim verify`.
#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// The dataset folder (the --out of `camsim generate`).
    pub dir: PathBuf,
}

/// Runs `camsim verify`: exit 0 when intact, 1 listing every mismatch.
pub fn run(args: &VerifyArgs) -> Result<()> {
    let r = camsim::dataset::verify::verify(&args.dir)?;
    let dir = args.dir.display();
    if !r.notes.is_empty() {
        println!("note: not part of the dataset (not checked): {}", r.notes.join(", "));
    }
    let summary = format!(
        "{} sequences, {} frames, {} files, {:.1} MB",
        r.sequences,
        r.frames,
        r.files,
        r.bytes as f64 / 1e6
    );
    if r.ok() {
        println!("verified {dir}: {summary}: ok");
        return Ok(());
    }
    for p in &r.problems {
        println!("mismatch: {p}");
    }
    Err(Error::Dataset {
        path: args.dir.clone(),
        message: format!("{} problem(s) ({summary})", r.problems.len()),
    })
}
