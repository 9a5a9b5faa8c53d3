//! `camsim verify DIR`: every sequence is done, every file of each sequence manifest exists
//! with the recorded SHA-256 and size, nothing else lies under the sequence folders, and the
//! top-level manifest matches the sequence manifests and `dataset.toml`.

use crate::dataset::generate::sequence_dir_name;
use crate::dataset::manifest::{self, DATASET_COPY, DONE, DatasetManifest, MANIFEST, SEQUENCE_META, SequenceManifest};
use crate::error::{Error, Result};
use crate::frame::names::frame_dir_name;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// What verification found.
#[derive(Clone, Debug, Default)]
pub struct VerifyReport {
    /// Sequence folders checked.
    pub sequences: u32,
    /// Frames listed by the sequence manifests.
    pub frames: u64,
    /// Files checked.
    pub files: u64,
    /// Their total size, bytes.
    pub bytes: u64,
    /// Every mismatch, one line each (empty: the dataset is intact).
    pub problems: Vec<String>,
    /// Entries at the top of the folder that are not part of the dataset (not a failure).
    pub notes: Vec<String>,
}

impl VerifyReport {
    /// True when nothing is wrong.
    pub fn ok(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Verifies the dataset folder `dir`.
pub fn verify(dir: &Path) -> Result<VerifyReport> {
    if !dir.is_dir() {
        return Err(Error::Usage(format!("{}: not a folder", dir.display())));
    }
    let mut r = VerifyReport::default();
    let top_path = dir.join(MANIFEST);
    let top: Option<DatasetManifest> = if top_path.is_file() {
        match manifest::read_json(&top_path) {
            Ok(m) => Some(m),
            Err(e) => {
                r.problems.push(e.to_string());
                None
            }
        }
    } else {
        r.problems.push(format!(
            "{MANIFEST}: missing (not every sequence is done, or the final `camsim generate ... --resume` \
             after the shards has not run)"
        ));
        None
    };
    match (&top, manifest::hash_file(&dir.join(DATASET_COPY))) {
        (_, Err(e)) => r.problems.push(unreadable(DATASET_COPY, &e)),
        (Some(t), Ok(e)) if e != t.dataset_toml => r
            .problems
            .push(format!("{DATASET_COPY}: SHA-256 or size differs from {MANIFEST}")),
        _ => {}
    }

    // The sequences: those the manifest names (0..N) and those on disk.
    let mut names: BTreeSet<String> = BTreeSet::new();
    if let Some(t) = &top {
        // A manifest that claims more sequences than it lists is reported once beyond a
        // margin, not once per claimed sequence (a corrupt count could be 4 billion).
        let shown = t.sequences.min(t.sequence_manifests.len() as u32 + 100);
        if shown < t.sequences {
            r.problems.push(format!(
                "{MANIFEST}: claims {} sequences but lists {} (sequences from {shown} on not checked)",
                t.sequences,
                t.sequence_manifests.len()
            ));
        }
        for i in 0..shown {
            let n = sequence_dir_name(i);
            if !t.sequence_manifests.contains_key(&n) {
                r.problems.push(format!("{MANIFEST}: does not list {n}"));
            }
            names.insert(n);
        }
        for n in t.sequence_manifests.keys() {
            if !is_sequence_name(n) {
                r.problems.push(format!(
                    "{MANIFEST}: lists {n:?}, not a sequence folder name (sequence_NNNNNN): not read"
                ));
            } else if !names.contains(n) {
                r.problems
                    .push(format!("{MANIFEST}: lists {n}, beyond its {} sequences", t.sequences));
                names.insert(n.clone());
            }
        }
    }
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("sequence_") && entry.path().is_dir() {
            names.insert(name);
        } else if name != MANIFEST && name != DATASET_COPY {
            r.notes.push(name);
        }
    }
    r.notes.sort();

    for name in &names {
        let recorded = top.as_ref().and_then(|t| t.sequence_manifests.get(name));
        sequence(
            dir,
            &dir.join(name),
            name,
            recorded.map(String::as_str),
            top.is_some(),
            &mut r,
        );
    }
    Ok(r)
}

/// True for a plain `sequence_...` folder name (no separator, no `..`).
fn is_sequence_name(name: &str) -> bool {
    name.starts_with("sequence_") && manifest::is_inside(name) && !name.contains('/')
}

/// The problem line for a file that could not be hashed: `missing` when it does not exist,
/// else why it was not read (a pipe, a device, a folder, permissions).
fn unreadable(rel: &str, e: &Error) -> String {
    match e {
        Error::Usage(m) if m.ends_with("not found") => format!("{rel}: missing"),
        Error::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => format!("{rel}: missing"),
        other => other.to_string(),
    }
}

/// Why a path a manifest names is not read.
#[derive(Debug, thiserror::Error)]
enum NotRead {
    /// `..` or an absolute path.
    #[error("the manifest names a path outside the sequence folder: not read")]
    Outside,
    /// A symbolic link that resolves to this path, outside the dataset.
    #[error("a symbolic link to {}, outside the dataset: not read", .0.display())]
    Link(PathBuf),
}

/// Where the manifest's relative path `rel` lies in the sequence folder `dir` of the dataset
/// `root`, or why it is not read: a path that leaves the folder (`..`, absolute), or a
/// symbolic link that resolves outside the dataset.
fn dataset_path(root: &Path, dir: &Path, rel: &str) -> std::result::Result<PathBuf, NotRead> {
    if !manifest::is_inside(rel) {
        return Err(NotRead::Outside);
    }
    let path = dir.join(rel);
    if let (Ok(real), Ok(base)) = (path.canonicalize(), root.canonicalize())
        && !real.starts_with(&base)
    {
        return Err(NotRead::Link(real));
    }
    Ok(path)
}

/// Checks one sequence folder `dir` of the dataset `root`, adding its problems to `r`.
fn sequence(root: &Path, dir: &Path, name: &str, recorded: Option<&str>, has_top: bool, r: &mut VerifyReport) {
    if !dir.is_dir() {
        r.problems.push(format!("{name}: missing"));
        return;
    }
    r.sequences += 1;
    let done = manifest::done_sha(dir);
    if done.is_none() {
        r.problems.push(format!("{name}: not done (no {DONE})"));
    }
    let path = dir.join(MANIFEST);
    let sha = match manifest::hash_file(&path) {
        Ok(e) => e.sha256,
        Err(e) => {
            r.problems.push(unreadable(&format!("{name}/{MANIFEST}"), &e));
            return;
        }
    };
    if done.as_ref().is_some_and(|d| *d != sha) {
        r.problems
            .push(format!("{name}/{DONE}: records another SHA-256 than {MANIFEST}'s"));
    }
    match recorded {
        Some(rec) if rec != sha => r.problems.push(format!(
            "{name}/{MANIFEST}: SHA-256 {sha} differs from the top-level {MANIFEST}'s {rec}"
        )),
        None if has_top => r.problems.push(format!("{name}: not in the top-level {MANIFEST}")),
        _ => {}
    }
    let m: SequenceManifest = match manifest::read_json(&path) {
        Ok(m) => m,
        Err(e) => {
            r.problems.push(e.to_string());
            return;
        }
    };
    r.frames += m.frames as u64;
    let listed: BTreeSet<&str> = m.files.keys().filter_map(|f| f.split_once('/').map(|p| p.0)).collect();
    // As for the sequences: a corrupt frame count is reported once beyond a margin.
    let shown = m.frames.min(listed.len() as u32 + 100);
    if shown < m.frames {
        r.problems.push(format!(
            "{name}: {MANIFEST} claims {} frames but lists files of {} folders (frames from {shown} on not checked)",
            m.frames,
            listed.len()
        ));
    }
    for k in 0..shown {
        if !listed.contains(frame_dir_name(k).as_str()) {
            r.problems
                .push(format!("{name}: {MANIFEST} lists no file of {}", frame_dir_name(k)));
        }
    }
    for (rel, want) in &m.files {
        r.files += 1;
        r.bytes += want.size;
        let path = match dataset_path(root, dir, rel) {
            Ok(p) => p,
            Err(why) => {
                r.problems.push(format!("{name}/{rel}: {why}"));
                continue;
            }
        };
        match manifest::hash_file(&path) {
            Err(e) => r.problems.push(unreadable(&format!("{name}/{rel}"), &e)),
            Ok(got) if got.size != want.size => r.problems.push(format!(
                "{name}/{rel}: size {} bytes, the manifest says {}",
                got.size, want.size
            )),
            Ok(got) if got.sha256 != want.sha256 => r.problems.push(format!(
                "{name}/{rel}: SHA-256 differs from the manifest (corrupted or changed)"
            )),
            Ok(_) => {}
        }
    }
    match manifest::list_files(dir, false) {
        Ok(files) => {
            for rel in files {
                if !m.files.contains_key(&rel) && !SEQUENCE_META.contains(&rel.as_str()) {
                    r.problems
                        .push(format!("{name}/{rel}: extra file, not in the manifest"));
                }
            }
        }
        Err(e) => r.problems.push(e.to_string()),
    }
}
