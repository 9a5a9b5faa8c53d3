//! glTF 2.0 loading (`.gltf` with embedded or external buffers and images, or `.glb`) through
//! the `gltf` crate.
//!
//! glTF already uses camsim's frame (metres, right-handed, +y up) and counter-clockwise front
//! faces. Its texture coordinates have their origin at the top-left of the image, so they are
//! converted at load with `v' = 1 - v` to camsim's convention (origin bottom-left, v up).
//! Textures themselves are returned as stored (row 0 = top of the image).

use crate::math::{Mat3, Mat4, Transform, Vec2, Vec3};
use crate::scene::asset_error::AssetError;
use crate::scene::mesh::TriMesh;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// One glTF mesh primitive placed in the scene: geometry already transformed by the node
/// hierarchy's world matrix (glTF nodes: matrix or TRS, parent * child), its
/// metallic-roughness material.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfShape {
    /// `<node>/<mesh>/<primitive index>`, with `node<i>` / `mesh<i>` for unnamed ones.
    pub name: String,
    /// World-space triangles (metres), uvs converted to v up; `normals` empty when the
    /// primitive has none (flat shading, as glTF specifies); winding reversed under mirroring
    /// node transforms so fronts stay front.
    pub mesh: TriMesh,
    /// The primitive's material (glTF's default material when it names none).
    pub material: GltfMaterial,
}

/// The metallic-roughness subset of a glTF material that camsim uses. Texture transforms,
/// texture coordinate sets other than 0 and the non-colour textures are not supported (a
/// warning names each one used).
#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    /// Material name, `material<i>` when unnamed, `default` for glTF's default material.
    pub name: String,
    /// Linear RGB base colour from `baseColorFactor` (alpha ignored); multiplies the texture.
    pub base_color: Vec3,
    /// The decoded `baseColorTexture` image, if any (sRGB-encoded, sampled with TEXCOORD_0).
    pub base_color_texture: Option<RgbaImage8>,
    /// `metallicFactor` in [0, 1].
    pub metallic: f32,
    /// `roughnessFactor` (perceptual roughness) in [0, 1].
    pub roughness: f32,
    /// Linear RGB `emissiveFactor` as stored (glTF: in [0, 1], no photometric unit).
    pub emissive: Vec3,
}

/// An 8-bit sRGB-encoded RGBA texture decoded from the glTF (row 0 = TOP of the image, as
/// stored).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaImage8 {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` pixels, row-major from the top row; grey images are expanded to RGB,
    /// missing alpha is 255, 16-bit channels keep their high byte.
    pub pixels: Vec<[u8; 4]>,
}

/// Loads .gltf (with embedded or external buffers/images) or .glb via gltf::import; only
/// triangle-mode primitives (others are skipped and counted in the returned warnings). Uses
/// the default scene (or scene 0).
///
/// The import is done with the pieces `gltf::import` is made of (document, then buffers, then
/// each image), so that an image that cannot be read or decoded is a warning (the material
/// keeps its factors) rather than an error. Errors (unreadable file, invalid JSON/GLB,
/// missing buffer, no scene) name the file. Warnings also report primitives without
/// positions, attribute count mismatches, dropped degenerate triangles and nodes with a
/// singular world matrix (skipped); they do not repeat the file path (the caller prefixes it).
/// Malformed data the `gltf` crate would panic on is checked for first, and any remaining
/// panic inside it is caught and turned into an error.
pub fn load_gltf(path: &Path) -> Result<(Vec<GltfShape>, Vec<String>), AssetError> {
    let bytes = crate::input::read_bytes(path, "glTF file", crate::input::BINARY_MAX_BYTES)
        .map_err(|e| AssetError::read("glTF file", e))?;
    catch_unwind(AssertUnwindSafe(|| load_bytes(path, &bytes))).unwrap_or_else(|_| {
        Err(AssetError::Malformed(format!(
            "cannot load glTF file {}: malformed data (the glTF reader panicked)",
            path.display()
        )))
    })
}

/// The shapes and warnings of the glTF file `path` whose bytes are `bytes`.
fn load_bytes(path: &Path, bytes: &[u8]) -> Result<(Vec<GltfShape>, Vec<String>), AssetError> {
    let err =
        |e: &dyn std::fmt::Display| AssetError::Malformed(format!("cannot load glTF file {}: {e}", path.display()));
    let base = path.parent().unwrap_or(Path::new("."));
    let (document, buffers) = read_document(bytes, base, &err)?;
    let mut warnings = Vec::new();
    let images = read_images(&document, base, &buffers, &mut warnings);
    let materials: Vec<GltfMaterial> = document
        .materials()
        .map(|m| convert_material(&m, &images, &mut warnings))
        .collect();
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| err(&"the file contains no scene"))?;
    let shapes = scene_shapes(&document, &scene, &buffers, &materials, &mut warnings);
    Ok((shapes, warnings))
}

/// The checked document and its buffers: malformed data the `gltf` crate would panic on and
/// every external file it names are checked before it reads them.
fn read_document(
    bytes: &[u8],
    base: &Path,
    err: &dyn Fn(&dyn std::fmt::Display) -> AssetError,
) -> Result<(gltf::Document, Vec<gltf::buffer::Data>), AssetError> {
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| err(&e))?;
    // gltf-json's validation indexes the accessors with attribute indices unchecked: check
    // first, so that malformed files give an error instead of a panic...
    let json = document.into_json();
    let accessors = json.accessors.len();
    let attributes = json
        .meshes
        .iter()
        .flat_map(|m| &m.primitives)
        .flat_map(|p| p.attributes.values());
    if let Some(bad) = attributes.map(|a| a.value()).find(|&a| a >= accessors) {
        return Err(err(&format!(
            "a mesh attribute refers to accessor {bad}, but there are {accessors}"
        )));
    }
    // ... and the image accessors unwrap these.
    let incomplete = |i: &gltf::json::Image| i.uri.is_none() && (i.buffer_view.is_none() || i.mime_type.is_none());
    if let Some(bad) = json.images.iter().position(incomplete) {
        return Err(err(&format!(
            "image {bad} has neither a uri nor a bufferView with a mimeType"
        )));
    }
    let document = gltf::Document::from_json(json).map_err(|e| err(&e))?;
    let uris = document.buffers().filter_map(|b| match b.source() {
        gltf::buffer::Source::Uri(u) => Some(u),
        gltf::buffer::Source::Bin => None,
    });
    let image_uris = document.images().filter_map(|i| match i.source() {
        gltf::image::Source::Uri { uri, .. } => Some(uri),
        gltf::image::Source::View { .. } => None,
    });
    if let Some(bad) = uris
        .chain(image_uris)
        .find(|u| !u.contains(':') && !percent_decodes_to_utf8(u))
    {
        return Err(err(&format!("URI {bad:?} does not percent-decode to UTF-8")));
    }
    // Every external file the document names is checked before gltf reads it: a missing one
    // is named (gltf's error only says "No such file or directory"), and a pipe, device or
    // folder, or a file over the size limit, is refused unread.
    for buf in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buf.source() {
            check_external(base, uri, &format!("buffer {}", buf.index()), true).map_err(|e| err(&e))?;
        }
    }
    for img in document.images() {
        if let gltf::image::Source::Uri { uri, .. } = img.source() {
            check_external(base, uri, &format!("image {}", img.index()), false).map_err(|e| err(&e))?;
        }
    }
    let buffers = gltf::import_buffers(&document, Some(base), blob).map_err(|e| err(&e))?;
    Ok((document, buffers))
}

/// Each image decoded to 8-bit RGBA; one that cannot be read or decoded is `None` and a
/// warning (its material keeps its factors).
fn read_images(
    document: &gltf::Document,
    base: &Path,
    buffers: &[gltf::buffer::Data],
    warnings: &mut Vec<String>,
) -> Vec<Option<RgbaImage8>> {
    document
        .images()
        .map(|img| {
            let what = img
                .name()
                .map_or_else(|| format!("image {}", img.index()), |n| format!("image {n:?}"));
            match gltf::image::Data::from_source(img.source(), Some(base), buffers) {
                Ok(data) => to_rgba8(data)
                    .map_err(|e| warnings.push(format!("{what}: {e}; ignored")))
                    .ok(),
                Err(e) => {
                    warnings.push(format!("{what}: cannot read or decode ({e}); ignored"));
                    None
                }
            }
        })
        .collect()
}

/// The triangle primitives of the nodes of `scene`, in world space (node matrices multiplied
/// down the hierarchy), with their materials; everything skipped is a warning.
fn scene_shapes(
    document: &gltf::Document,
    scene: &gltf::Scene,
    buffers: &[gltf::buffer::Data],
    materials: &[GltfMaterial],
    warnings: &mut Vec<String>,
) -> Vec<GltfShape> {
    // glTF's default material (section 3.9.6): white, fully metallic, fully rough.
    let default_material = GltfMaterial {
        name: "default".to_owned(),
        base_color: Vec3::ONE,
        base_color_texture: None,
        metallic: 1.0,
        roughness: 1.0,
        emissive: Vec3::ZERO,
    };
    let mut shapes = Vec::new();
    let mut skipped: Vec<String> = Vec::new();
    let mut visited = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let node_name = node
            .name()
            .map_or_else(|| format!("node{}", node.index()), str::to_owned);
        if std::mem::replace(&mut visited[node.index()], true) {
            warnings.push(format!(
                "node {node_name} is reached twice (cycle or shared child); ignored"
            ));
            continue;
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        let mut children: Vec<_> = node.children().map(|c| (c, world)).collect();
        children.reverse();
        stack.extend(children);
        let Some(mesh) = node.mesh() else { continue };
        let det = Mat3::from_mat4(world).determinant();
        if !world.is_finite() || !det.is_finite() || det.abs() < 1e-30 {
            warnings.push(format!(
                "node {node_name}: singular world transform; its mesh is skipped"
            ));
            continue;
        }
        let to_world = Transform::new(world);
        let mesh_name = mesh
            .name()
            .map_or_else(|| format!("mesh{}", mesh.index()), str::to_owned);
        for prim in mesh.primitives() {
            let name = format!("{node_name}/{mesh_name}/{}", prim.index());
            if prim.mode() != gltf::mesh::Mode::Triangles {
                skipped.push(format!("{name} ({:?})", prim.mode()));
                continue;
            }
            let Some(local) = read_primitive(&prim, buffers, &name, warnings) else {
                continue;
            };
            let mut mesh = local.transformed(&to_world);
            let dropped = mesh.drop_degenerate();
            if dropped > 0 {
                warnings.push(format!("{name}: dropped {dropped} degenerate or invalid triangle(s)"));
            }
            if mesh.triangle_count() == 0 {
                warnings.push(format!("{name}: no triangles left; skipped"));
                continue;
            }
            let material = match prim.material().index() {
                Some(i) => materials.get(i).cloned().unwrap_or_else(|| default_material.clone()),
                None => default_material.clone(),
            };
            shapes.push(GltfShape { name, mesh, material });
        }
    }
    if !skipped.is_empty() {
        warnings.push(format!(
            "skipped {} non-triangle primitive(s) (only mode TRIANGLES is supported): {}",
            skipped.len(),
            skipped.join(", ")
        ));
    }
    shapes
}

/// Whether a relative URI percent-decodes to valid UTF-8 (the `gltf` importer panics otherwise).
fn percent_decodes_to_utf8(uri: &str) -> bool {
    String::from_utf8(percent_decode_bytes(uri)).is_ok()
}

/// The bytes of `uri` with `%XX` escapes decoded.
fn percent_decode_bytes(uri: &str) -> Vec<u8> {
    let (b, mut out, mut i) = (uri.as_bytes(), Vec::with_capacity(uri.len()), 0);
    while i < b.len() {
        let hex = b
            .get(i + 1..i + 3)
            .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
            .and_then(|h| u8::from_str_radix(std::str::from_utf8(h).ok()?, 16).ok());
        match (b[i], hex) {
            (b'%', Some(v)) => {
                out.push(v);
                i += 3;
            }
            (c, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    out
}

/// A relative URI as a path (percent escapes decoded; checked to be UTF-8 before use).
fn percent_decode(uri: &str) -> String {
    String::from_utf8_lossy(&percent_decode_bytes(uri)).into_owned()
}

/// Reads one triangle primitive in its mesh's local frame, uvs converted to v up.
fn read_primitive(
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    name: &str,
    warnings: &mut Vec<String>,
) -> Option<TriMesh> {
    // The gltf reader hits `unreachable!` on accessor types the spec forbids: check them first.
    use gltf::accessor::{DataType as D, Dimensions as Dim};
    use gltf::mesh::Semantic as S;
    let allowed = |a: &gltf::Accessor, dim: Dim, types: &[D]| a.dimensions() == dim && types.contains(&a.data_type());
    for (semantic, accessor) in prim.attributes() {
        let ok = match &semantic {
            S::Positions | S::Normals => allowed(&accessor, Dim::Vec3, &[D::F32]),
            S::TexCoords(0) => allowed(&accessor, Dim::Vec2, &[D::F32, D::U8, D::U16]),
            _ => true,
        };
        if !ok {
            let (d, t) = (accessor.dimensions(), accessor.data_type());
            warnings.push(format!(
                "{name}: attribute {semantic:?} has invalid accessor type {d:?} of {t:?}; skipped"
            ));
            return None;
        }
    }
    if let Some(a) = prim
        .indices()
        .filter(|a| !allowed(a, Dim::Scalar, &[D::U8, D::U16, D::U32]))
    {
        let (d, t) = (a.dimensions(), a.data_type());
        warnings.push(format!(
            "{name}: indices have invalid accessor type {d:?} of {t:?}; skipped"
        ));
        return None;
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| d.0.as_slice()));
    let Some(pos) = reader.read_positions() else {
        warnings.push(format!("{name}: no readable POSITION attribute; skipped"));
        return None;
    };
    let positions: Vec<Vec3> = pos.map(Vec3::from_array).collect();
    let n = positions.len();
    let mut normals: Vec<Vec3> = reader
        .read_normals()
        .map(|it| it.map(Vec3::from_array).collect())
        .unwrap_or_default();
    if !normals.is_empty() && normals.len() != n {
        warnings.push(format!(
            "{name}: NORMAL count {} != POSITION count {n}; normals ignored",
            normals.len()
        ));
        normals.clear();
    }
    let mut uvs: Vec<Vec2> = reader
        .read_tex_coords(0)
        .map(|it| it.into_f32().map(|[u, v]| Vec2::new(u, 1.0 - v)).collect())
        .unwrap_or_default();
    if !uvs.is_empty() && uvs.len() != n {
        warnings.push(format!(
            "{name}: TEXCOORD_0 count {} != POSITION count {n}; uvs ignored",
            uvs.len()
        ));
        uvs.clear();
    }
    let flat: Vec<u32> = match reader.read_indices() {
        Some(it) => it.into_u32().collect(),
        None if prim.indices().is_some() => {
            warnings.push(format!("{name}: unreadable indices; skipped"));
            return None;
        }
        None => (0..u32::try_from(n).unwrap_or(u32::MAX)).collect(),
    };
    if !flat.len().is_multiple_of(3) {
        warnings.push(format!(
            "{name}: index count {} is not a multiple of 3; the rest is ignored",
            flat.len()
        ));
    }
    let indices = flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let mut mesh = TriMesh {
        positions,
        normals,
        uvs,
        indices,
    };
    mesh.sanitize_attributes();
    Some(mesh)
}

/// A factor in [0, 1], `default` when not finite.
fn unit(x: f32, default: f32) -> f32 {
    if x.is_finite() { x.clamp(0.0, 1.0) } else { default }
}

fn convert_material(m: &gltf::Material, images: &[Option<RgbaImage8>], warnings: &mut Vec<String>) -> GltfMaterial {
    let name = match (m.name(), m.index()) {
        (Some(n), _) => n.to_owned(),
        (None, Some(i)) => format!("material{i}"),
        (None, None) => "default".to_owned(),
    };
    let pbr = m.pbr_metallic_roughness();
    let [r, g, b, _] = pbr
        .base_color_factor()
        .map(|c| if c.is_finite() { c.max(0.0) } else { 1.0 });
    let base_color_texture = pbr.base_color_texture().and_then(|info| {
        if info.tex_coord() != 0 {
            warnings.push(format!(
                "material {name}: baseColorTexture uses TEXCOORD_{}; TEXCOORD_0 is used",
                info.tex_coord()
            ));
        }
        let image = images.get(info.texture().source().index()).cloned().flatten();
        if image.is_none() {
            warnings.push(format!("material {name}: base colour texture unavailable; factor only"));
        }
        image
    });
    let unsupported = [
        ("metallicRoughnessTexture", pbr.metallic_roughness_texture().is_some()),
        ("normalTexture", m.normal_texture().is_some()),
        ("occlusionTexture", m.occlusion_texture().is_some()),
        ("emissiveTexture", m.emissive_texture().is_some()),
    ];
    for (what, _) in unsupported.iter().filter(|(_, used)| *used) {
        warnings.push(format!("material {name}: {what} is not supported; ignored"));
    }
    let emissive = Vec3::from_array(
        m.emissive_factor()
            .map(|c| if c.is_finite() { c.max(0.0) } else { 0.0 }),
    );
    GltfMaterial {
        name,
        base_color: Vec3::new(r, g, b),
        base_color_texture,
        metallic: unit(pbr.metallic_factor(), 1.0),
        roughness: unit(pbr.roughness_factor(), 1.0),
        emissive,
    }
}

/// Converts gltf's decoded image (any of its channel layouts) to 8-bit RGBA.
fn to_rgba8(d: gltf::image::Data) -> Result<RgbaImage8, AssetError> {
    use gltf::image::Format as F;
    let (channels, bytes): (usize, usize) = match d.format {
        F::R8 => (1, 1),
        F::R8G8 => (2, 1),
        F::R8G8B8 => (3, 1),
        F::R8G8B8A8 => (4, 1),
        F::R16 => (1, 2),
        F::R16G16 => (2, 2),
        F::R16G16B16 => (3, 2),
        F::R16G16B16A16 => (4, 2),
        F::R32G32B32FLOAT => (3, 4),
        F::R32G32B32A32FLOAT => (4, 4),
    };
    let count = d.width as usize * d.height as usize;
    if d.pixels.len() != count * channels * bytes {
        return Err(AssetError::Malformed(format!(
            "pixel data size does not match {}x{} ({:?})",
            d.width, d.height, d.format
        )));
    }
    let channel = |c: &[u8]| -> u8 {
        match c.len() {
            1 => c[0],
            2 => (u16::from_ne_bytes([c[0], c[1]]) >> 8) as u8,
            _ => {
                let f = f32::from_ne_bytes([c[0], c[1], c[2], c[3]]);
                if f.is_finite() {
                    (f.clamp(0.0, 1.0) * 255.0).round() as u8
                } else {
                    0
                }
            }
        }
    };
    let pixels = d
        .pixels
        .chunks_exact(channels * bytes)
        .map(|px| {
            let v: Vec<u8> = px.chunks_exact(bytes).map(channel).collect();
            match channels {
                1 => [v[0], v[0], v[0], 255],
                2 => [v[0], v[0], v[0], v[1]],
                3 => [v[0], v[1], v[2], 255],
                _ => [v[0], v[1], v[2], v[3]],
            }
        })
        .collect();
    Ok(RgbaImage8 {
        width: d.width,
        height: d.height,
        pixels,
    })
}

/// Checks the file an external glTF URI names (relative to `base`, or a `file://` URI)
/// before gltf reads it: it must be a regular file within the size limit for meshes and
/// images ([`crate::input::BINARY_MAX_BYTES`]). `data:` URIs are embedded and pass; other
/// schemes are refused (camsim reads local files only). A missing file is an error when
/// `missing_is_error` (buffers); a missing image is left to the loader, which warns and
/// ignores it.
fn check_external(base: &Path, uri: &str, what: &str, missing_is_error: bool) -> Result<(), AssetError> {
    if uri.starts_with("data:") {
        return Ok(());
    }
    let file = if let Some(rest) = uri.strip_prefix("file://") {
        PathBuf::from(percent_decode(rest))
    } else if uri.contains(':') {
        return Err(AssetError::Malformed(format!(
            "{what}: URI {uri:?} has a scheme camsim does not read (relative paths, file:// and data: only)"
        )));
    } else {
        base.join(percent_decode(uri))
    };
    if std::fs::metadata(&file).is_err_and(|e| e.kind() == std::io::ErrorKind::NotFound) {
        return if missing_is_error {
            Err(AssetError::Malformed(format!("{what} not found: {}", file.display())))
        } else {
            Ok(())
        };
    }
    let meta = crate::input::check_regular_file(&file, &format!("glTF {what}"))
        .map_err(|e| AssetError::Malformed(e.to_string()))?;
    if meta.len() > crate::input::BINARY_MAX_BYTES {
        return Err(AssetError::Malformed(format!(
            "{what}: {} is {} bytes, over the {} MiB limit (see docs/scene-format.md, \"Input limits\")",
            file.display(),
            meta.len(),
            crate::input::BINARY_MAX_BYTES >> 20
        )));
    }
    Ok(())
}
