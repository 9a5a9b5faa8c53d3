//! `camsim generate DATASET.toml --out DIR`: render a procedural dataset, sharded and
//! resumable (see `docs/datasets.md`).

use camsim::dataset::run::{GenerateOptions, generate};
use camsim::dataset::shard::{ShardSource, resolve};
use camsim::error::Result;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `camsim generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// The dataset file (TOML; see docs/datasets.md).
    pub dataset: PathBuf,
    /// Output folder (created if needed).
    #[arg(long)]
    pub out: PathBuf,
    /// Continue an interrupted run into the same --out: done sequences are skipped, finished
    /// frames kept; also writes DIR/manifest.json once every sequence is done.
    #[arg(long)]
    pub resume: bool,
    /// This run's shard, 0-based: it renders the sequences i with i mod N == I (default:
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX, else the whole dataset).
    #[arg(long, value_name = "I")]
    pub shard_index: Option<u32>,
    /// Number of shards N (default: SLURM_ARRAY_TASK_COUNT, else 1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub num_shards: Option<u32>,
    /// Worker threads (default: all cores). Output is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `camsim generate`.
pub fn run(args: &GenerateArgs) -> Result<()> {
    let spec = camsim::dataset::spec::load(&args.dataset)?;
    let (shard, source) = resolve(args.shard_index, args.num_shards, |k| std::env::var(k).ok())?;
    if !args.quiet {
        match source {
            ShardSource::Slurm => eprintln!("{} (from SLURM_ARRAY_TASK_ID)", shard.label()),
            ShardSource::Kubernetes => eprintln!("{} (from JOB_COMPLETION_INDEX)", shard.label()),
            _ => {}
        }
    }
    let opts = GenerateOptions {
        out: args.out.clone(),
        resume: args.resume,
        shard,
    };
    let bar = super::progress::TerminalBar::new(args.quiet, super::progress::FRAMES_TEMPLATE);
    let r = super::thread_pool(args.threads)?.install(|| generate(&spec, &opts, &bar))?;
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    let out = args.out.display();
    let which = if shard.count == 1 {
        String::new()
    } else {
        format!(" of {}", shard.label())
    };
    let rate = r.frames_rendered as f64 / r.seconds.max(1e-9);
    let skipped = if r.already_done > 0 {
        format!(", {} already done", r.already_done)
    } else {
        String::new()
    };
    let end = match &r.manifest {
        Some(m) => format!("all {} sequences done: {}", spec.sequences, m.display()),
        None => format!(
            "{}/{} sequences of the dataset done; the run that finds all done writes {out}/manifest.json \
             (e.g. `camsim generate {} --out {out} --resume` after the other shards)",
            r.dataset_done,
            spec.sequences,
            args.dataset.display()
        ),
    };
    println!(
        "wrote {} sequence(s){which} ({} frames, {:.1} s, {rate:.2} frames/s{skipped}) to {out}/sequence_*/; {end}",
        r.finished, r.frames_rendered, r.seconds
    );
    Ok(())
}
