//! Shards: sequence `i` belongs to shard `i mod num_shards`. The shard a run renders comes
//! from `--shard-index I --num-shards N`, or when the flags are absent from the job array's
//! environment: SLURM (`SLURM_ARRAY_TASK_ID`, with `SLURM_ARRAY_TASK_MIN` / `_STEP`, and
//! `SLURM_ARRAY_TASK_COUNT` for the count) or a Kubernetes indexed job
//! (`JOB_COMPLETION_INDEX`, with `--num-shards`). Flags win over the environment.

use crate::error::{Error, Result};

/// One shard of a dataset: the sequences `i` with `i % count == index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index.
    pub index: u32,
    /// Number of shards (>= 1).
    pub count: u32,
}

impl Shard {
    /// The whole dataset.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Whether sequence `i` belongs to this shard.
    pub fn contains(&self, i: u32) -> bool {
        i % self.count == self.index
    }

    /// This shard's sequences among `0..sequences`, ascending.
    pub fn sequences(&self, sequences: u32) -> impl Iterator<Item = u32> + '_ {
        (self.index..sequences).step_by(self.count as usize)
    }

    /// `shard 1/4`: the 0-based index and the count, as the flags take them.
    pub fn label(&self) -> String {
        format!("shard {}/{}", self.index, self.count)
    }
}

/// Where the shard came from (for messages).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardSource {
    /// No flags, no job-array variables: the whole dataset.
    Whole,
    /// `--shard-index` and `--num-shards`.
    Flags,
    /// `SLURM_ARRAY_TASK_ID`.
    Slurm,
    /// `JOB_COMPLETION_INDEX`.
    Kubernetes,
}

/// Resolves the shard from the flags and the environment (`env(name)` reads a variable).
pub fn resolve(
    shard_index: Option<u32>,
    num_shards: Option<u32>,
    env: impl Fn(&str) -> Option<String>,
) -> Result<(Shard, ShardSource)> {
    let var = |name: &str| -> Result<Option<u64>> {
        match env(name) {
            None => Ok(None),
            Some(s) if s.trim().is_empty() => Ok(None),
            Some(s) => s.trim().parse::<u64>().map(Some).map_err(|_| {
                Error::Usage(format!(
                    "environment variable {name}={s:?} is not a non-negative integer"
                ))
            }),
        }
    };
    let (index, count, source) = match (shard_index, num_shards) {
        (Some(i), Some(n)) => (i as u64, n as u64, ShardSource::Flags),
        (Some(_), None) => {
            return Err(Error::Usage("--shard-index needs --num-shards".into()));
        }
        (None, n) => {
            if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
                let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
                let step = var("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
                let Some(count) = n.map(u64::from).or(var("SLURM_ARRAY_TASK_COUNT")?) else {
                    return Err(Error::Usage(
                        "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --num-shards".into(),
                    ));
                };
                if id < min || (id - min) % step != 0 {
                    return Err(Error::Usage(format!(
                        "SLURM_ARRAY_TASK_ID={id} is not in the array from SLURM_ARRAY_TASK_MIN={min} with step {step}"
                    )));
                }
                ((id - min) / step, count, ShardSource::Slurm)
            } else if let Some(id) = var("JOB_COMPLETION_INDEX")? {
                let Some(count) = n else {
                    return Err(Error::Usage(
                        "JOB_COMPLETION_INDEX is set (a Kubernetes indexed job): give --num-shards (the job's completions)"
                            .into(),
                    ));
                };
                (id, count as u64, ShardSource::Kubernetes)
            } else if let Some(n) = n {
                if n == 1 {
                    (0, 1, ShardSource::Flags)
                } else {
                    return Err(Error::Usage(format!(
                        "--num-shards {n} needs --shard-index (or SLURM_ARRAY_TASK_ID / JOB_COMPLETION_INDEX)"
                    )));
                }
            } else {
                (0, 1, ShardSource::Whole)
            }
        }
    };
    if count == 0 || count > u32::MAX as u64 {
        return Err(Error::Usage(format!(
            "the number of shards must be in [1, {}], got {count}",
            u32::MAX
        )));
    }
    if index >= count {
        return Err(Error::Usage(format!(
            "shard index {index} is not below the number of shards {count} (indices are 0-based)"
        )));
    }
    Ok((
        Shard {
            index: index as u32,
            count: count as u32,
        },
        source,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn run(i: Option<u32>, n: Option<u32>, vars: &[(&str, &str)]) -> Result<(Shard, ShardSource)> {
        let map: HashMap<String, String> = vars.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        resolve(i, n, |k| map.get(k).cloned())
    }

    #[test]
    fn flags_win_over_the_environment() {
        let (s, src) = run(
            Some(1),
            Some(3),
            &[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_COUNT", "4")],
        )
        .unwrap();
        assert_eq!((s, src), (Shard { index: 1, count: 3 }, ShardSource::Flags));
    }

    #[test]
    fn slurm_and_kubernetes_variables() {
        let (s, _) = run(
            None,
            None,
            &[
                ("SLURM_ARRAY_TASK_ID", "5"),
                ("SLURM_ARRAY_TASK_MIN", "4"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ],
        )
        .unwrap();
        assert_eq!(s, Shard { index: 1, count: 3 });
        let (s, _) = run(None, Some(8), &[("SLURM_ARRAY_TASK_ID", "7")]).unwrap();
        assert_eq!(s, Shard { index: 7, count: 8 });
        assert!(run(None, None, &[("SLURM_ARRAY_TASK_ID", "1")]).is_err());
        let (s, src) = run(None, Some(4), &[("JOB_COMPLETION_INDEX", "3")]).unwrap();
        assert_eq!((s, src), (Shard { index: 3, count: 4 }, ShardSource::Kubernetes));
        assert!(run(None, None, &[("JOB_COMPLETION_INDEX", "3")]).is_err());
        assert!(run(None, Some(2), &[("JOB_COMPLETION_INDEX", "2")]).is_err());
        assert_eq!(run(None, None, &[]).unwrap(), (Shard::ALL, ShardSource::Whole));
        assert!(run(Some(0), None, &[]).is_err());
        assert!(run(None, Some(0), &[("JOB_COMPLETION_INDEX", "0")]).is_err());
    }

    #[test]
    fn shards_partition_the_sequences() {
        let shards: Vec<Vec<u32>> = (0..3)
            .map(|i| Shard { index: i, count: 3 }.sequences(8).collect())
            .collect();
        assert_eq!(shards, vec![vec![0, 3, 6], vec![1, 4, 7], vec![2, 5]]);
        assert!(Shard { index: 2, count: 3 }.contains(5));
    }
}
