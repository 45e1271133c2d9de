//! The TOML scene file: its serde shape, and validation into a [`Scene`].
//!
//! Every field is documented in README.md. Unknown fields are rejected, and every bad value is
//! reported with the file, the field and what to do about it.

use std::cell::{Cell, OnceCell};
use std::path::Path;

use glam::{DMat4, DQuat, DVec3, EulerRot};

use super::{Camera, DepthCue, Material, Object, Part, Projection, Scene};
use crate::antialias::{self, Antialias, Filter};
use crate::budget::{self, Budget};
use crate::error::{Error, Result};
use crate::input::{self, shown};
use crate::material::MAX_COEFFICIENT;
use crate::mesh::{self, MeshCache, NormalSource, Shape};
use crate::shading::{ModelChoices, Viewer};
use crate::values::{
    self, exact, exponent_problem, num, point_problem, MAX_ANGLE_DEG, MAX_COORDINATE, MAX_DEPTH,
    MIN_SIZE,
};

mod gltf;
mod lights;
mod meshes;
mod schema;

use meshes::SceneParts;

use schema::{
    CameraFile, DepthCueFile, Factor, ImageFile, MaterialFile, ObjectFile, ProjectionFile, Scale,
    SceneFile, ShapeFile,
};

/// `d` scaled to unit length, or None for the zero vector. Dividing by the largest component
/// first keeps huge (1e300) and tiny (1e-300) vectors from overflowing or underflowing `length`.
pub(crate) fn unit_vector(d: DVec3) -> Option<DVec3> {
    let largest = d.abs().max_element();
    (largest > 0.0).then(|| (d / largest).normalize())
}

/// Read, parse and validate a scene file, loading its meshes, within the machine's memory
/// budget (`Budget::from_machine`, asked only if the scene has geometry to count).
pub fn load(path: &Path) -> Result<Scene> {
    load_with(path, None, MeshCache::Off)
}

/// As `load`, refusing before it is built geometry that would not fit `budget`.
pub fn load_within(path: &Path, budget: Budget) -> Result<Scene> {
    load_with(path, Some(budget), MeshCache::Off)
}

/// As `load_within`, reading and writing large OBJ meshes through `cache`.
pub fn load_cached(path: &Path, budget: Budget, cache: MeshCache) -> Result<Scene> {
    load_with(path, Some(budget), cache)
}

fn load_with(path: &Path, budget: Option<Budget>, cache: MeshCache) -> Result<Scene> {
    let base = path.parent().unwrap_or(Path::new("."));
    if crate::gltf::is_gltf(path) {
        // A glTF file alone is the scene `[gltf] file = "<it>"` with a headlight, every other
        // setting the scene file's default.
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let text = format!(
            "[gltf]\nfile = {}\nheadlight = true\n",
            toml::Value::String(name.unwrap_or_default())
        );
        return parse_with(&text, path, base, budget, cache);
    }
    let text = input::read_text(
        path,
        "a scene file",
        input::MAX_SCENE_BYTES,
        "keep meshes in OBJ files named by `mesh`, or check the path names a scene",
    )?;
    parse_with(&text, path, base, budget, cache)
}

/// Parse and validate scene text. `file` names it in errors; mesh paths resolve against `base`.
pub fn parse(text: &str, file: &Path, base: &Path) -> Result<Scene> {
    parse_with(text, file, base, None, MeshCache::Off)
}

/// As `parse`, within `budget` for the geometry.
pub fn parse_within(text: &str, file: &Path, base: &Path, budget: Budget) -> Result<Scene> {
    parse_with(text, file, base, Some(budget), MeshCache::Off)
}

fn parse_with(
    text: &str,
    file: &Path,
    base: &Path,
    budget: Option<Budget>,
    cache: MeshCache,
) -> Result<Scene> {
    let raw: SceneFile = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    let v = Validator {
        file,
        budget: budget.map(OnceCell::from).unwrap_or_default(),
        geometry: Cell::new(0),
        cache,
    };
    v.scene(raw, base)
}

/// A TOML or serde error as `line L, column C`, with the offending line quoted when the error
/// lies within one line (e.g. a wrong type: toml's message does not name the key).
pub(crate) fn toml_error(text: &str, file: &Path, e: &toml::de::Error) -> Error {
    let message = one_line(&e.message().trim().replace('\n', "; "), 300);
    let span = match e.span() {
        // A top-level field is missing: there is no line to point at.
        Some(s) if !(s.start == 0 && s.end == 0 && message.starts_with("missing field")) => s,
        _ => {
            return Error::Scene {
                file: file.to_path_buf(),
                field: "top level".into(),
                message,
            }
        }
    };
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = text[..start].matches('\n').count() + 1;
    let column = text[line_start..start].chars().count() + 1;
    let source = one_line(text[line_start..line_end].trim(), 100);
    let message = if span.start < span.end && span.end <= line_end && !source.is_empty() {
        format!("{message} (in `{source}`)")
    } else {
        message
    };
    Error::Scene {
        file: file.to_path_buf(),
        field: format!("line {line}, column {column}"),
        message,
    }
}

/// `s` cut to `max` characters (marked `…`) with control characters but tab escaped, so a
/// message quoting the file stays one short line (serde quotes a whole wrong-typed string).
fn one_line(s: &str, max: usize) -> String {
    let mut out: String = s
        .chars()
        .take(max)
        .map(|c| {
            if c.is_control() && c != '\t' {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect();
    if s.chars().nth(max).is_some() {
        out.push('…');
    }
    out
}

struct Validator<'a> {
    file: &'a Path,
    /// The budget given, or the machine's, read from the system at the first object.
    budget: OnceCell<Budget>,
    /// Geometry bytes taken so far by the objects built.
    geometry: Cell<u64>,
    /// Where large OBJ meshes are cached.
    cache: MeshCache,
}

impl Validator<'_> {
    /// Count `vertices` and `triangles` of `field` against the budget, refusing before the
    /// total would not fit.
    fn reserve(&self, field: &str, vertices: u64, triangles: u64) -> Result<()> {
        self.reserve_bytes(field, budget::geometry_bytes(vertices, triangles))
    }

    /// Count `bytes` of `field`'s geometry against the budget, refusing before the total
    /// would not fit.
    fn reserve_bytes(&self, field: &str, bytes: u64) -> Result<()> {
        let total = self.fits(field, bytes)?;
        self.geometry.set(total);
        Ok(())
    }

    /// The geometry total with `bytes` more, if it fits the budget.
    fn fits(&self, field: &str, bytes: u64) -> Result<u64> {
        let total = self.geometry.get().saturating_add(bytes);
        let need = budget::Need {
            geometry: total,
            ..Default::default()
        };
        let what = format!("{}: {field}: the geometry so far", input::shown(self.file));
        self.budget.get_or_init(Budget::from_machine).check(
            &what,
            &need,
            "lower the tessellation or the number of objects",
        )?;
        Ok(total)
    }

    fn err(&self, field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Scene {
            file: self.file.to_path_buf(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// Exactly three numbers (serde would drop a fourth), all finite.
    fn finite3(&self, field: &str, v: &[f64]) -> Result<DVec3> {
        let v: [f64; 3] = exact(v, "[x, y, z]").map_err(|m| self.err(field, m))?;
        if v.iter().all(|x| x.is_finite()) {
            Ok(DVec3::from_array(v))
        } else {
            Err(self.err(
                field,
                format!("{v:?} is not finite: give three ordinary numbers"),
            ))
        }
    }

    /// A color or reflectance: finite, not negative, at most MAX_COEFFICIENT (it may exceed 1: see
    /// `shading.overflow`).
    fn color(&self, field: &str, v: &[f64]) -> Result<DVec3> {
        let c = self.finite3(field, v)?;
        if c.min_element() < 0.0 {
            return Err(self.err(
                field,
                format!("{v:?} has a negative channel: use values ≥ 0"),
            ));
        }
        if c.max_element() > MAX_COEFFICIENT {
            return Err(self.err(field, format!("{v:?} has a channel above {MAX_COEFFICIENT:e}: use at most {MAX_COEFFICIENT:e} (sums of such terms must stay finite in f32)")));
        }
        Ok(c)
    }

    fn unit(&self, field: &str, v: &[f64]) -> Result<DVec3> {
        let d = self.finite3(field, v)?;
        unit_vector(d).ok_or_else(|| {
            self.err(
                field,
                "is zero-length: give the direction as a non-zero vector",
            )
        })
    }

    /// A point: three finite numbers within ±MAX_COORDINATE.
    fn point(&self, field: &str, v: &[f64]) -> Result<DVec3> {
        let p = self.finite3(field, v)?;
        match point_problem(p) {
            Some(message) => Err(self.err(field, message)),
            None => Ok(p),
        }
    }

    fn tolerance(&self, steps: f64) -> Result<f64> {
        match crate::shading::tolerance_problem(steps) {
            Some(m) => Err(self.err("shading.adaptive_tolerance", m)),
            None => Ok(steps),
        }
    }

    fn positive(&self, field: &str, x: f64) -> Result<f64> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{} must be a finite number > 0", num(x))))
        }
    }

    /// A shape dimension or scale factor: from MIN_SIZE (its products stay normal in f32) to
    /// MAX_COORDINATE (it must fit where points may lie).
    fn extent(&self, field: &str, x: f64) -> Result<f64> {
        let x = self.positive(field, x)?;
        if x > MAX_COORDINATE {
            return Err(self.err(
                field,
                format!("{} is too large: use at most {MAX_COORDINATE:e} (vertices are f32), or scale the object", num(x)),
            ));
        }
        if x < MIN_SIZE {
            return Err(self.err(
                field,
                format!("{} is too small: use at least {MIN_SIZE:e} (f32 would round the shape to a point), or use smaller units", num(x)),
            ));
        }
        Ok(x)
    }

    fn count(&self, field: &str, x: i64, min: i64, max: i64) -> Result<u32> {
        if (min..=max).contains(&x) {
            Ok(x as u32)
        } else {
            Err(self.err(field, format!("{x} is out of range: use {min} to {max}")))
        }
    }

    fn scene(&self, raw: SceneFile, base: &Path) -> Result<Scene> {
        let width = values::image_side(raw.image.width).map_err(|m| self.err("image.width", m))?;
        let height =
            values::image_side(raw.image.height).map_err(|m| self.err("image.height", m))?;
        let background = self.color("image.background", &raw.image.background)?;
        let antialias = self.antialias(&raw.image)?;
        let global_ambient = self.color("shading.global_ambient", &raw.shading.global_ambient)?;
        let depth_cue = raw
            .depth_cue
            .as_ref()
            .map(|d| self.depth_cue(d))
            .transpose()?;
        let mut objects = Vec::with_capacity(raw.objects.len() + 1);
        for (i, o) in raw.objects.into_iter().enumerate() {
            let (object, extra) = self.object(&format!("objects[{i}]"), "mesh", o, base)?;
            if extra.is_some_and(|e| !(e.cameras.is_empty() && e.lights.is_empty())) {
                log::info!(
                    "{}: objects[{i}].mesh: the glTF file's cameras and lights are not used by an \
                     object: name it in [gltf] file = ... to take them",
                    shown(self.file)
                );
            }
            objects.push(object);
        }
        let mut lights = raw
            .lights
            .iter()
            .enumerate()
            .map(|(i, l)| self.light(i, l))
            .collect::<Result<Vec<_>>>()?;
        let aspect = width as f64 / height as f64;
        let camera = match raw.gltf {
            Some(g) => {
                let (object, camera, file_lights) =
                    self.gltf_scene(g, raw.camera.as_ref(), aspect, base)?;
                objects.insert(0, object);
                lights.extend(file_lights);
                camera
            }
            None => self.camera(raw.camera.as_ref().ok_or_else(|| {
                self.err(
                    "camera",
                    "missing field `camera`: add a [camera] table with eye and target, or name \
                     a glTF file as the whole scene in [gltf] file = ...",
                )
            })?)?,
        };
        let viewer = raw.shading.viewer.unwrap_or(if camera.is_orthographic() {
            Viewer::Infinite
        } else {
            Viewer::Local
        });
        Ok(Scene {
            width,
            height,
            background,
            antialias,
            encoding: raw.image.encoding,
            camera,
            mode: raw.shading.mode,
            model: ModelChoices {
                specular: raw.shading.specular,
                flat_method: raw.shading.flat_method,
                interpolation: raw.shading.interpolation,
                overflow: raw.shading.overflow,
                attenuation_form: raw.shading.attenuation,
                light_ambient: raw.shading.light_ambient,
                two_sided: raw.shading.two_sided,
                cull: raw.shading.cull,
                viewer,
            },
            global_ambient,
            depth_cue,
            adaptive_tolerance: self.tolerance(raw.shading.adaptive_tolerance)?,
            objects,
            lights,
            loading_bytes: self.geometry.get(),
        })
    }

    fn antialias(&self, image: &ImageFile) -> Result<Antialias> {
        let msaa = antialias::check_msaa(image.msaa).map_err(|m| self.err("image.msaa", m))?;
        let supersample = antialias::check_supersample(image.supersample)
            .map_err(|m| self.err("image.supersample", m))?;
        if supersample == 1 && image.filter != Filter::Box {
            log::warn!(
                "{}: image.filter: applies only to supersampling: set image.supersample = 2 or more",
                shown(self.file)
            );
        }
        Ok(Antialias {
            msaa,
            supersample,
            filter: image.filter,
        })
    }

    fn depth_cue(&self, d: &DepthCueFile) -> Result<DepthCue> {
        let color = self.color("depth_cue.color", &d.color)?;
        let front = self.finite_nonnegative("depth_cue.front", d.front)?;
        let back = self.finite_nonnegative("depth_cue.back", d.back)?;
        if back > MAX_DEPTH {
            return Err(self.err(
                "depth_cue.back",
                format!(
                    "{} is beyond any eye-space depth: use at most {MAX_DEPTH:e}",
                    num(back)
                ),
            ));
        }
        // The shaders divide by back − front in f32: it must not round to zero there.
        if back <= front || (back as f32 - front as f32) <= 1e-6 * back as f32 {
            return Err(self.err(
                "depth_cue.back",
                format!("{} must be greater than depth_cue.front ({}), by more than a millionth of it: both are eye-space depths, front the nearer", num(back), num(front)),
            ));
        }
        let unit = |field: &str, x: f64| {
            if (0.0..=1.0).contains(&x) {
                Ok(x)
            } else {
                Err(self.err(field, format!("{x} is outside [0, 1]: 1 keeps the computed color, 0 gives depth_cue.color")))
            }
        };
        Ok(DepthCue {
            color,
            front,
            back,
            front_scale: unit("depth_cue.front_scale", d.front_scale)?,
            back_scale: unit("depth_cue.back_scale", d.back_scale)?,
        })
    }

    fn finite_nonnegative(&self, field: &str, x: f64) -> Result<f64> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(self.err(field, format!("{} must be a finite number ≥ 0", num(x))))
        }
    }

    /// A factor of the base-color form: finite and ≥ 0.
    fn factor(&self, field: &str, x: Option<Factor>, default: f64) -> Result<f64> {
        match x {
            None => Ok(default),
            Some(Factor::Value(x)) if x > MAX_COEFFICIENT => Err(self.err(
                field,
                format!(
                    "{} is above {MAX_COEFFICIENT:e}: use at most {MAX_COEFFICIENT:e}",
                    num(x)
                ),
            )),
            Some(Factor::Value(x)) => self.finite_nonnegative(field, x),
        }
    }

    fn camera(&self, c: &CameraFile) -> Result<Camera> {
        let three = |field: &str, v: &[f64]| {
            exact(v, "[x, y, z]")
                .map(DVec3::from_array)
                .map_err(|m| self.err(format!("camera.{field}"), m))
        };
        let eye = three("eye", &c.eye)?;
        let target = three("target", &c.target)?;
        let projection = match c.projection {
            ProjectionFile::Perspective => {
                if c.height.is_some() {
                    return Err(self.err(
                        "camera.height",
                        "applies to an orthographic camera only: add projection = \"orthographic\", or remove it (fov_y_deg sets a perspective's view)",
                    ));
                }
                Projection::Perspective
            }
            // By default, what the perspective would see at the target's distance, so switching
            // the projection keeps the framing there.
            ProjectionFile::Orthographic => Projection::Orthographic {
                height: c.height.unwrap_or_else(|| {
                    2.0 * (target - eye).length() * (c.fov_y_deg.to_radians() / 2.0).tan()
                }),
            },
        };
        let camera = Camera {
            eye,
            target,
            up: three("up", &c.up)?,
            fov_y_deg: c.fov_y_deg,
            near: c.near,
            far: c.far,
            projection,
        };
        match camera.problem() {
            Some((field, message)) => Err(self.err(format!("camera.{field}"), message)),
            None => Ok(Camera {
                up: unit_vector(camera.up).unwrap_or(DVec3::Y), // problem() refused a zero up
                ..camera
            }),
        }
    }

    /// An object of `[[objects]]` (`at` = "objects[3]", its file in `mesh`) or the `[gltf]`
    /// table's (`at` = "gltf", its file in `file`), with a glTF file's cameras and lights.
    fn object(
        &self,
        at: &str,
        path_key: &str,
        o: ObjectFile,
        base: &Path,
    ) -> Result<(Object, Option<SceneParts>)> {
        let f = |name: &str| format!("{at}.{name}");
        let normals = self.normals(&f("normals"), o.normals.as_ref())?;
        let mut scene_parts = None;
        let mut parts = match (&o.mesh, &o.shape) {
            (Some(p), None) if crate::gltf::is_gltf(p) => {
                let (parts, rest) = self.gltf_parts(&f(path_key), &base.join(p), &normals)?;
                scene_parts = Some(rest);
                parts
            }
            (Some(p), None) => self.obj_parts(&f(path_key), &base.join(p), &normals, base)?,
            (None, Some(s)) => {
                let shape = self.shape(&f("shape"), s)?;
                if normals.source == NormalSource::File && normals.is_custom_generation() {
                    log::warn!(
                        "{}: {}: a shape's normals are exact, so weighting, crease_deg and weld do \
                         not apply: add source = \"generate\" to generate them from its triangles",
                        shown(self.file),
                        f("normals")
                    );
                }
                let (vertices, triangles) = shape.counts();
                // Generated normals may split every vertex at a crease: up to three per triangle.
                let vertices = if normals.source == NormalSource::Generate {
                    vertices.max(3 * triangles)
                } else {
                    vertices
                };
                self.reserve(&f("shape"), vertices, triangles)?;
                vec![Part {
                    name: "shape".into(),
                    mesh: normals.apply(shape.mesh()),
                    material: Material::default(),
                    shape: Some(shape),
                }]
            }
            _ => {
                return Err(self.err(
                    at,
                    "give exactly one of `mesh` (an OBJ or glTF path) or `shape`",
                ))
            }
        };
        if let Some(m) = &o.material {
            for part in &mut parts {
                part.material = self.material(&f("material"), m, part.material)?;
            }
        }
        for (name, m) in &o.part_materials {
            let field = f(&format!("part_materials.{}", input::escaped(name)));
            let mut found = false;
            for part in parts.iter_mut().filter(|p| &p.name == name) {
                part.material = self.material(&field, m, part.material)?;
                found = true;
            }
            if !found {
                let names: Vec<_> = parts.iter().map(|p| p.name.as_str()).collect();
                return Err(self.err(
                    field,
                    one_line(
                        &format!(
                            "names no part of this object: its parts are {}",
                            names.join(", ")
                        ),
                        300,
                    ),
                ));
            }
        }
        let translate = self.point(&f("translate"), &o.translate)?;
        let rotate = self.finite3(&f("rotate_deg"), &o.rotate_deg)?;
        if rotate.abs().max_element() > MAX_ANGLE_DEG {
            return Err(self.err(
                f("rotate_deg"),
                format!("{:?} has an angle beyond ±{MAX_ANGLE_DEG:e}°, too large to turn precisely: reduce it modulo 360", rotate.to_array()),
            ));
        }
        let scale = match &o.scale {
            Scale::Uniform(s) => DVec3::splat(*s),
            Scale::PerAxis(s) => self.finite3(&f("scale"), s)?,
        };
        if !(scale.is_finite() && scale.abs().min_element() > 0.0) {
            return Err(self.err(
                f("scale"),
                format!("{scale} must be finite and non-zero on every axis"),
            ));
        }
        for s in scale.to_array() {
            self.extent(&f("scale"), s.abs())?;
        }
        // Every placed vertex must lie where points may: |translate| + |scale|·|v|.
        let radius = parts
            .iter()
            .flat_map(|p| &p.mesh.positions)
            .map(|v| DVec3::from_array(v.map(f64::from)).length())
            .fold(0.0, f64::max);
        let reach = translate.abs().max_element() + scale.abs().max_element() * radius;
        if reach > MAX_COORDINATE {
            return Err(self.err(
                at,
                format!("reaches {reach:.3e} from the origin (translate, scale and the mesh's extent {radius:.3e}): keep every vertex within ±{MAX_COORDINATE:e}: lower scale or move it nearer the origin"),
            ));
        }
        let rotation = DQuat::from_euler(
            EulerRot::XYZ,
            rotate.x.to_radians(),
            rotate.y.to_radians(),
            rotate.z.to_radians(),
        );
        let transform = DMat4::from_scale_rotation_translation(scale, rotation, translate);
        let name = o.name.unwrap_or_else(|| match &o.mesh {
            Some(p) => shown(p),
            None => format!("object {}", at.trim_start_matches("objects")),
        });
        let object = Object {
            name,
            parts,
            transform,
        };
        Ok((object, scene_parts))
    }

    fn shape(&self, field: &str, s: &ShapeFile) -> Result<Shape> {
        Ok(match *s {
            ShapeFile::Sphere { segments, rings } => {
                let segments = self.count(
                    &format!("{field}.segments"),
                    segments,
                    3,
                    mesh::MAX_TESSELLATION as i64,
                )?;
                let rings = rings.map_or(Ok((segments / 2).max(2)), |r| {
                    self.count(
                        &format!("{field}.rings"),
                        r,
                        2,
                        mesh::MAX_TESSELLATION as i64,
                    )
                })?;
                Shape::Sphere { segments, rings }
            }
            ShapeFile::Torus {
                major_radius,
                minor_radius,
                segments,
                sides,
            } => {
                let major_radius = self.extent(&format!("{field}.major_radius"), major_radius)?;
                let minor_radius = self.extent(&format!("{field}.minor_radius"), minor_radius)?;
                let segments = self.count(
                    &format!("{field}.segments"),
                    segments,
                    3,
                    mesh::MAX_TESSELLATION as i64,
                )?;
                let sides = sides.map_or(Ok((segments / 2).max(3)), |s| {
                    self.count(
                        &format!("{field}.sides"),
                        s,
                        3,
                        mesh::MAX_TESSELLATION as i64,
                    )
                })?;
                Shape::Torus {
                    major_radius,
                    minor_radius,
                    segments,
                    sides,
                }
            }
            ShapeFile::Plane { size, divisions } => Shape::Plane {
                size: self.extent(&format!("{field}.size"), size)?,
                divisions: self.count(&format!("{field}.divisions"), divisions, 1, 4096)?,
            },
            ShapeFile::Cube { size } => Shape::Cube {
                size: self.extent(&format!("{field}.size"), size)?,
            },
        })
    }

    fn material(&self, field: &str, m: &MaterialFile, base: Material) -> Result<Material> {
        let name = |n: &str| format!("{field}.{n}");
        let base = self.base_color_material(field, m, base)?;
        let pick = |n: &str, v: &Option<Vec<f64>>, old: DVec3| match v {
            Some(v) => self.color(&name(n), v),
            None => Ok(old),
        };
        let shininess = match m.shininess {
            Some(e) => match exponent_problem(e) {
                Some(message) => return Err(self.err(name("shininess"), message)),
                None => e,
            },
            None => base.shininess,
        };
        Ok(Material {
            ka: pick("ka", &m.ka, base.ka)?,
            kd: pick("kd", &m.kd, base.kd)?,
            ks: pick("ks", &m.ks, base.ks)?,
            ke: pick("ke", &m.ke, base.ke)?,
            shininess,
        })
    }

    /// The base-color form (seed 000): ka = ambient·Od, kd = diffuse·Od, ks = specular·Os, with
    /// the factors and e from `preset` (or the default material's) unless given. `base` as it
    /// is when the form is not used. A coefficient given both ways is an error.
    fn base_color_material(
        &self,
        field: &str,
        m: &MaterialFile,
        base: Material,
    ) -> Result<Material> {
        let name = |n: &str| format!("{field}.{n}");
        let used = m.preset.is_some()
            || m.color.is_some()
            || m.ambient.is_some()
            || m.diffuse.is_some()
            || m.specular.is_some()
            || m.specular_color.is_some();
        if !used {
            return Ok(base);
        }
        for (direct, factor, given) in [
            ("ka", "ambient", m.ka.is_some() && m.ambient.is_some()),
            ("kd", "diffuse", m.kd.is_some() && m.diffuse.is_some()),
            ("ks", "specular", m.ks.is_some() && m.specular.is_some()),
            (
                "ks",
                "specular_color",
                m.ks.is_some() && m.specular_color.is_some(),
            ),
        ] {
            if given {
                return Err(self.err(
                    name(direct),
                    format!("is given with {factor}, which also sets it: keep one of the two"),
                ));
            }
        }
        if m.color.is_some() && m.ka.is_some() && m.kd.is_some() {
            return Err(self.err(
                name("color"),
                "is unused: ka and kd are both given; remove color or one of them",
            ));
        }
        let defaults = Material::default();
        let ([fa, fd, fs], e) = match m.preset {
            Some(p) => p.factors(),
            None => (
                [defaults.ka.x, defaults.kd.x, defaults.ks.x],
                defaults.shininess,
            ),
        };
        let od = match &m.color {
            Some(c) => self.color(&name("color"), c)?,
            None => DVec3::ONE,
        };
        let os = match &m.specular_color {
            Some(c) => self.color(&name("specular_color"), c)?,
            None => DVec3::ONE,
        };
        Ok(Material {
            ka: self.factor(&name("ambient"), m.ambient, fa)? * od,
            kd: self.factor(&name("diffuse"), m.diffuse, fd)? * od,
            ks: self.factor(&name("specular"), m.specular, fs)? * os,
            ke: base.ke,
            shininess: e,
        })
    }
}
