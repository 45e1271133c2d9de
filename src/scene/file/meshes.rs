//! An object's mesh file, OBJ or glTF, loaded into parts within the memory budget, its
//! errors named by the scene's field.

use std::path::Path;

use super::schema::{NormalsFile, Weld};
use super::{one_line, Validator};
use crate::budget;
use crate::error::{Error, Result};
use crate::gltf::{self, GltfCamera, GltfLight};
use crate::input::shown;
use crate::mesh::{self, MeshPart, NormalOptions};
use crate::scene::Part;

/// What a glTF file holds beside its parts: the scene's `[gltf]` uses them.
pub(super) struct SceneParts {
    pub(super) cameras: Vec<GltfCamera>,
    pub(super) lights: Vec<GltfLight>,
}

impl Validator<'_> {
    /// Refuse before parsing a file that would not fit: parsing holds a few times its size.
    fn reserve_parsing(&self, field: &str, path: &Path) -> Result<u64> {
        let parsing = std::fs::metadata(path)
            .map_or(0, |m| m.len())
            .saturating_mul(budget::OBJ_PARSE_BYTES_PER_BYTE);
        self.fits(field, parsing)?;
        Ok(parsing)
    }

    /// A mesh file's load error as the scene's `field`'s.
    fn mesh_error(&self, field: &str, path: &Path, e: Error) -> Error {
        // The path comes from the scene: escaped and cut, so the message stays one line.
        let name = one_line(&shown(path), 1000);
        match e {
            Error::Read { source, .. } => self.err(
                field,
                format!(
                    "cannot read {name}: {source}: the path is relative to the scene file's folder"
                ),
            ),
            Error::Mesh { message, .. } | Error::Input { message, .. } => {
                self.err(field, format!("{name}: {message}"))
            }
            other => self.err(field, other.to_string()),
        }
    }

    /// Count the loaded parts' geometry (or what parsing held, if more) against the budget,
    /// and make them scene parts (vkshade's default material where the file gives none).
    fn placed_parts(&self, field: &str, parts: Vec<MeshPart>, parsing: u64) -> Result<Vec<Part>> {
        let (vertices, triangles) = parts.iter().fold((0, 0), |(v, t), p| {
            (
                v + p.mesh.positions.len() as u64,
                t + p.mesh.triangle_count() as u64,
            )
        });
        self.reserve_bytes(
            field,
            budget::geometry_bytes(vertices, triangles).max(parsing),
        )?;
        Ok(parts
            .into_iter()
            .map(|p| Part {
                name: p.name,
                mesh: p.mesh,
                material: p.material.unwrap_or_default(),
                shape: None,
            })
            .collect())
    }

    pub(super) fn obj_parts(
        &self,
        field: &str,
        path: &Path,
        normals: &NormalOptions,
        base: &Path,
    ) -> Result<Vec<Part>> {
        let parsing = self.reserve_parsing(field, path)?;
        let (loaded, cached) = mesh::load_obj_cached(path, normals, base, &self.cache)
            .map_err(|e| self.mesh_error(field, path, e))?;
        log::debug!("{}: mesh cache: {cached:?}", shown(path));
        for w in &loaded.warnings {
            log::warn!("{w}");
        }
        self.placed_parts(field, loaded.parts, parsing)
    }

    pub(super) fn gltf_parts(
        &self,
        field: &str,
        path: &Path,
        normals: &NormalOptions,
    ) -> Result<(Vec<Part>, SceneParts)> {
        let parsing = self.reserve_parsing(field, path)?;
        let fits = |buffers: u64| {
            self.fits(field, parsing.saturating_add(buffers))
                .map(|_| ())
        };
        let loaded = gltf::load_gltf_within(path, normals, &fits).map_err(|e| match e {
            budget @ Error::Budget { .. } => budget,
            other => self.mesh_error(field, path, other),
        })?;
        for w in &loaded.warnings {
            log::warn!("{w}");
        }
        if loaded.parts.is_empty() {
            return Err(self.err(
                field,
                format!(
                    "{}: its scene has no triangles to draw: check the file holds meshes under \
                     the scene's nodes",
                    one_line(&shown(path), 1000)
                ),
            ));
        }
        let parts = self.placed_parts(field, loaded.parts, parsing)?;
        Ok((
            parts,
            SceneParts {
                cameras: loaded.cameras,
                lights: loaded.lights,
            },
        ))
    }

    /// An object's `normals` table as options (the defaults where it has none).
    pub(super) fn normals(&self, field: &str, n: Option<&NormalsFile>) -> Result<NormalOptions> {
        let Some(n) = n else {
            return Ok(NormalOptions::default());
        };
        if let Some(deg) = n.crease_deg {
            if !(deg > 0.0 && deg <= 180.0) {
                return Err(self.err(
                    format!("{field}.crease_deg"),
                    format!(
                        "{deg} is outside (0, 180]: give the angle between face normals, in \
                         degrees, at which an edge turns sharp (e.g. 30), or leave it out to \
                         smooth everywhere"
                    ),
                ));
            }
        }
        Ok(NormalOptions {
            source: n.source,
            weighting: n.weighting,
            crease_deg: n.crease_deg,
            weld: n.weld.map(|Weld::Value(w)| w),
        })
    }
}
