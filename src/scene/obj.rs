//! Wavefront OBJ loading (with its MTL materials) through the `tobj` crate.
//!
//! Geometry is returned in the file's own frame and units (camsim assumes metres, +y up);
//! texture coordinates are used as written, which already is the project convention (origin at
//! the bottom-left of the image, v up). Faces are triangulated as fans and keep the file's
//! winding (OBJ faces are counter-clockwise seen from the front).

use crate::math::{Vec2, Vec3};
use crate::scene::asset_error::AssetError;
use crate::scene::mesh::TriMesh;
use std::cell::RefCell;
use std::fs;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// Diffuse colour used when a material has no `Kd` (the common exporter default).
const DEFAULT_KD: Vec3 = Vec3::splat(0.8);

/// One OBJ object/group (after triangulation), with the MTL material it uses if any.
///
/// An object that switches material part-way (`usemtl`) yields one shape per material, all
/// with the object's name (`unnamed_object` when the file names none).
#[derive(Clone, Debug, PartialEq)]
pub struct ObjShape {
    /// The `o`/`g` name from the file.
    pub name: String,
    /// Triangles in the file's frame (metres); `normals`/`uvs` are empty where the file has
    /// none for this object (or only for some of its vertices).
    pub mesh: TriMesh,
    /// The material named by `usemtl`, if it was found in a loaded `.mtl` file.
    pub material: Option<ObjMaterial>,
}

/// The subset of an MTL material camsim maps onto its own: Kd (linear RGB as written), map_Kd
/// texture path (resolved relative to the .mtl file's folder), Ke emission if present.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMaterial {
    /// The `newmtl` name.
    pub name: String,
    /// `Kd`, linear RGB reflectance as written; (0.8, 0.8, 0.8) when absent.
    pub diffuse: Vec3,
    /// `map_Kd` resolved against the folder of the `.mtl` file that defines the material
    /// (absolute paths are kept; `\` separators are read as `/`; options such as `-s 1 1 1`
    /// before the file name are skipped). The file is not opened here.
    pub diffuse_texture: Option<PathBuf>,
    /// `Ke`, linear RGB emission as written (MTL has no photometric unit); `None` when
    /// absent or all zero.
    pub emission: Option<Vec3>,
}

/// Loads and triangulates an OBJ with tobj (single index, triangulate). Error strings name the
/// file and what went wrong (missing file, parse error, missing .mtl is only a warning-free
/// fallback: material None).
///
/// A `.mtl` that exists but does not parse is an error naming that file. Points and lines are
/// ignored; triangles with out-of-range indices, non-finite vertices or zero area are dropped,
/// and objects left without triangles are omitted. Normals are renormalised.
pub fn load_obj(path: &Path) -> Result<Vec<ObjShape>, AssetError> {
    let text = crate::input::read_text(path, "OBJ file", crate::input::BINARY_MAX_BYTES)
        .map_err(|e| AssetError::read("OBJ file", e))?;
    let malformed =
        |e: &dyn std::fmt::Display| AssetError::Malformed(format!("cannot parse OBJ file {}: {e}", path.display()));
    check_relative_indices(&text).map_err(|e| malformed(&e))?;
    let base = path.parent().unwrap_or(Path::new("."));
    // (folder, material count) of each successfully loaded .mtl, in load order.
    let libs: RefCell<Vec<(PathBuf, usize)>> = RefCell::new(Vec::new());
    let mtl_error: RefCell<Option<String>> = RefCell::new(None);
    // single_index, triangulate, ignore points and lines.
    let options = tobj::GPU_LOAD_OPTIONS;
    let loaded = tobj::load_obj_buf(&mut text.as_bytes(), &options, |mtl: &Path| {
        let full = base.join(mtl);
        if fs::metadata(&full).is_err_and(|e| e.kind() == ErrorKind::NotFound) {
            return Err(tobj::LoadError::OpenFileFailed);
        }
        let parsed = match crate::input::read_text(&full, "MTL file", crate::input::TEXT_MAX_BYTES) {
            Err(e) => Err(e.to_string()),
            Ok(t) => expand_colours(&t)
                .map_err(|e| e.to_string())
                .and_then(|t| tobj::load_mtl_buf(&mut t.as_bytes()).map_err(|e| e.to_string())),
        };
        match parsed {
            Ok(lib) => {
                let folder = full.parent().map(Path::to_path_buf).unwrap_or_default();
                libs.borrow_mut().push((folder, lib.0.len()));
                Ok(lib)
            }
            Err(e) => {
                let (mtl, obj) = (full.display(), path.display());
                let msg = format!("cannot parse MTL file {mtl} (used by {obj}): {e}");
                mtl_error.borrow_mut().get_or_insert(msg);
                Err(tobj::LoadError::MaterialParseError)
            }
        }
    });
    let (models, materials) = loaded.map_err(|e| malformed(&e))?;
    if let Some(msg) = mtl_error.into_inner() {
        return Err(AssetError::Malformed(msg));
    }
    let materials = materials.unwrap_or_default();
    let libs = libs.into_inner();
    let mut shapes = Vec::new();
    for model in models {
        let mut mesh = convert_mesh(&model.mesh);
        mesh.sanitize_attributes();
        mesh.drop_degenerate();
        if mesh.triangle_count() == 0 {
            continue;
        }
        let material = model.mesh.material_id.and_then(|id| {
            let m = materials.get(id)?;
            Some(convert_material(m, folder_of(&libs, id)))
        });
        shapes.push(ObjShape {
            name: model.name,
            mesh,
            material,
        });
    }
    Ok(shapes)
}

/// A problem on one line (1-based) of an OBJ or MTL file.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {message}")]
struct LineError {
    line: usize,
    message: String,
}

/// Rejects relative (negative) face indices that reach before the first element, with the
/// line number (tobj's own arithmetic would overflow on them).
fn check_relative_indices(text: &str) -> Result<(), LineError> {
    let mut counts = [0usize; 3]; // v, vt, vn seen so far
    for (line_no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => counts[0] += 1,
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
            Some("f" | "l" | "p") => {
                for (k, index) in words.flat_map(|w| w.split('/').enumerate()) {
                    let Ok(i) = index.parse::<isize>() else {
                        continue;
                    };
                    if i < 0 && counts.get(k).is_none_or(|&n| i.unsigned_abs() > n) {
                        return Err(LineError {
                            line: line_no + 1,
                            message: format!("relative index {i} is out of range"),
                        });
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// MTL colour statements (`Ka`, `Kd`, `Ks`, `Ke`) with a single value mean grey
/// (`Kd r` = `Kd r r r`, as the MTL spec allows); two values are an error (tobj would panic).
fn expand_colours(text: &str) -> Result<String, LineError> {
    let mut out = String::with_capacity(text.len() + 64);
    for (line_no, line) in text.lines().enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            [k @ ("Ka" | "Kd" | "Ks" | "Ke"), v] => out.push_str(&format!("{k} {v} {v} {v}")),
            [k @ ("Ka" | "Kd" | "Ks" | "Ke"), ..] if words.len() < 4 => {
                return Err(LineError {
                    line: line_no + 1,
                    message: format!("{k} needs 1 or 3 values"),
                });
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out)
}

/// tobj's flat arrays to a [`TriMesh`]; attributes not given for every vertex are dropped.
fn convert_mesh(m: &tobj::Mesh) -> TriMesh {
    let n = m.positions.len() / 3;
    let positions: Vec<Vec3> = m
        .positions
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect();
    let normals = if m.normals.len() == 3 * n {
        m.normals.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect()
    } else {
        Vec::new()
    };
    let uvs = if m.texcoords.len() == 2 * n {
        m.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect()
    } else {
        Vec::new()
    };
    let indices = m.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    TriMesh {
        positions,
        normals,
        uvs,
        indices,
    }
}

/// Folder of the `.mtl` file that defined material number `id` (tobj concatenates libraries in
/// load order).
fn folder_of(libs: &[(PathBuf, usize)], id: usize) -> &Path {
    let mut start = 0;
    for (folder, count) in libs {
        if id < start + count {
            return folder;
        }
        start += count;
    }
    Path::new("")
}

fn convert_material(m: &tobj::Material, folder: &Path) -> ObjMaterial {
    let diffuse = m.diffuse.map_or(DEFAULT_KD, Vec3::from_array);
    let emission = m.emissive.map(Vec3::from_array).filter(|e| *e != Vec3::ZERO);
    let diffuse_texture = m
        .diffuse_texture
        .as_deref()
        .and_then(texture_file)
        .map(|f| folder.join(f));
    ObjMaterial {
        name: m.name.clone(),
        diffuse,
        diffuse_texture,
        emission,
    }
}

/// The file name of a `map_*` statement's argument: options (`-bm 1`, `-s 1 1 1`, ...) come
/// first, so when the argument starts with `-` its last word is taken.
fn texture_file(arg: &str) -> Option<PathBuf> {
    let arg = arg.trim();
    let name = if arg.starts_with('-') {
        arg.split_whitespace().last()?
    } else {
        arg
    };
    let name = name.replace('\\', "/");
    (!name.is_empty()).then(|| PathBuf::from(name))
}
