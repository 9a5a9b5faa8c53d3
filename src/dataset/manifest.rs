//! Manifests: every file of a sequence with its SHA-256 and size (`sequence_NNNNNN/manifest.json`),
//! the `DONE` marker that is written last, and the top-level `manifest.json` listing each
//! sequence with the SHA-256 of its manifest. All are deterministic (sorted keys, no times).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Name of a sequence's manifest and of the dataset's top-level manifest.
pub const MANIFEST: &str = "manifest.json";
/// Name of a sequence's done marker, written (atomically) after everything else.
pub const DONE: &str = "DONE";
/// Name of the copy of the dataset file at the top of the output folder.
pub const DATASET_COPY: &str = "dataset.toml";
/// Files of a sequence folder that its manifest does not list (they describe it).
pub const SEQUENCE_META: &[&str] = &[MANIFEST, DONE];

/// One file: its SHA-256 (lower-case hex) and size in bytes.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// SHA-256 of the contents, lower-case hex.
    pub sha256: String,
    /// Size, bytes.
    pub size: u64,
}

/// `sequence_NNNNNN/manifest.json`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SequenceManifest {
    /// The sequence index.
    pub sequence: u32,
    /// Frames in the sequence.
    pub frames: u32,
    /// Every file of the sequence folder but the manifest and `DONE`: relative path (with
    /// `/`) -> hash and size.
    pub files: BTreeMap<String, FileEntry>,
}

/// The top-level `manifest.json`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct DatasetManifest {
    /// The copy of the dataset file, `dataset.toml`.
    pub dataset_toml: FileEntry,
    /// Number of sequences.
    pub sequences: u32,
    /// Frames per sequence.
    pub frames_per_sequence: u32,
    /// Sequence folder name -> SHA-256 of its `manifest.json`.
    pub sequence_manifests: BTreeMap<String, String>,
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 and size of the file at `path`, read in blocks (constant memory). Only a regular
/// file is read ([`crate::input::open_regular_file`]): a pipe, a device or a folder is a
/// usage error, so hashing never blocks.
pub fn hash_file(path: &Path) -> Result<FileEntry> {
    let mut f = crate::input::open_regular_file(path, "dataset file")?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut size = 0u64;
    loop {
        let n = f.read(&mut buf).map_err(|e| Error::io(path, e))?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
        size += n as u64;
    }
    Ok(FileEntry {
        sha256: hex(&h.finalize()),
        size,
    })
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn hash_bytes(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

/// Every file under `dir`, recursively, as sorted paths relative to it with `/` separators.
/// With `skip_hidden`, entries whose name starts with `.` (temporary files and folders) are
/// left out.
pub fn list_files(dir: &Path, skip_hidden: bool) -> Result<Vec<String>> {
    let mut out = Vec::new();
    walk(dir, "", skip_hidden, &mut out)?;
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, prefix: &str, skip_hidden: bool, out: &mut Vec<String>) -> Result<()> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if skip_hidden && name.starts_with('.') {
            continue;
        }
        let rel = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}/{name}")
        };
        let kind = entry.file_type().map_err(|e| Error::io(entry.path(), e))?;
        if kind.is_dir() {
            walk(&entry.path(), &rel, skip_hidden, out)?;
        } else {
            out.push(rel);
        }
    }
    Ok(())
}

/// Builds the manifest of the finished sequence folder `dir` (every file but the manifest
/// and `DONE`, temporary entries skipped).
pub fn sequence_manifest(dir: &Path, sequence: u32, frames: u32) -> Result<SequenceManifest> {
    let mut files = BTreeMap::new();
    for rel in list_files(dir, true)? {
        if SEQUENCE_META.contains(&rel.as_str()) {
            continue;
        }
        files.insert(rel.clone(), hash_file(&dir.join(&rel))?);
    }
    Ok(SequenceManifest {
        sequence,
        frames,
        files,
    })
}

/// Pretty JSON with a final newline.
pub fn to_json<T: Serialize>(value: &T, what: &Path) -> Result<Vec<u8>> {
    let mut s = serde_json::to_string_pretty(value).map_err(|e| Error::Encode {
        path: what.to_path_buf(),
        message: format!("cannot encode: {e}"),
    })?;
    s.push('\n');
    Ok(s.into_bytes())
}

/// Reads a JSON manifest (a regular file of at most [`crate::input::TEXT_MAX_BYTES`]).
pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T> {
    let bytes = crate::input::read_bytes(path, "camsim manifest", crate::input::TEXT_MAX_BYTES)?;
    serde_json::from_slice(&bytes).map_err(|e| Error::Format {
        path: path.to_path_buf(),
        message: format!("not a camsim manifest: {e}"),
    })
}

/// Writes `manifest.json` and then `DONE` (holding the manifest's SHA-256) into the sequence
/// folder `dir`, each atomically. Returns the manifest's SHA-256.
pub fn finish_sequence(dir: &Path, sequence: u32, frames: u32) -> Result<String> {
    let m = sequence_manifest(dir, sequence, frames)?;
    let path = dir.join(MANIFEST);
    let bytes = to_json(&m, &path)?;
    crate::image::io::write_atomic(&path, &bytes)?;
    let sha = hash_bytes(&bytes);
    crate::image::io::write_atomic(&dir.join(DONE), format!("{sha}\n").as_bytes())?;
    Ok(sha)
}

/// The SHA-256 a sequence's `DONE` marker records, if the marker exists (as a regular file
/// of at most 4 KiB: the marker holds one line).
pub fn done_sha(dir: &Path) -> Option<String> {
    crate::input::read_text(&dir.join(DONE), "DONE marker", 4096)
        .ok()
        .map(|s| s.trim().to_string())
}

/// True when the relative path `rel` (from a manifest, `/`-separated) stays inside the
/// folder it is relative to: not empty, not absolute, only plain names (no `..`, `.`, root
/// or drive prefix). A path that fails is never joined to a folder and read.
pub fn is_inside(rel: &str) -> bool {
    use std::path::Component;
    !rel.is_empty()
        && !rel.contains('\\')
        && Path::new(rel).components().all(|c| matches!(c, Component::Normal(_)))
        && rel
            .split('/')
            .all(|part| !part.is_empty() && part != "." && part != "..")
}

/// The top-level manifest of `out` for `sequences` done sequences (each `DONE`).
pub fn dataset_manifest(out: &Path, sequences: u32, frames_per_sequence: u32) -> Result<DatasetManifest> {
    let mut sequence_manifests = BTreeMap::new();
    for i in 0..sequences {
        let name = crate::dataset::generate::sequence_dir_name(i);
        let entry = hash_file(&out.join(&name).join(MANIFEST))?;
        sequence_manifests.insert(name, entry.sha256);
    }
    Ok(DatasetManifest {
        dataset_toml: hash_file(&out.join(DATASET_COPY))?,
        sequences,
        frames_per_sequence,
        sequence_manifests,
    })
}

/// Writes the top-level manifest of `out` atomically; returns its path.
pub fn write_dataset_manifest(out: &Path, sequences: u32, frames_per_sequence: u32) -> Result<PathBuf> {
    let m = dataset_manifest(out, sequences, frames_per_sequence)?;
    let path = out.join(MANIFEST);
    crate::image::io::write_atomic(&path, &to_json(&m, &path)?)?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sha256_of_known_inputs() {
        assert_eq!(
            hash_bytes(b""),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            hash_bytes(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn manifests_list_files_sorted_without_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir_all(d.join("frame_000001")).unwrap();
        std::fs::create_dir_all(d.join(".frame_000002.partial")).unwrap();
        std::fs::write(d.join("frame_000001/b.txt"), b"abc").unwrap();
        std::fs::write(d.join("a.txt"), b"").unwrap();
        std::fs::write(d.join(".x.tmp-1-0"), b"zzz").unwrap();
        std::fs::write(d.join(".frame_000002.partial/c"), b"zzz").unwrap();
        let sha = finish_sequence(d, 4, 2).unwrap();
        let m: SequenceManifest = read_json(&d.join(MANIFEST)).unwrap();
        let names: Vec<&String> = m.files.keys().collect();
        assert_eq!(names, ["a.txt", "frame_000001/b.txt"]);
        assert_eq!(m.files["frame_000001/b.txt"].size, 3);
        assert_eq!(done_sha(d).unwrap(), sha);
        assert_eq!(hash_file(&d.join(MANIFEST)).unwrap().sha256, sha);
    }
}
