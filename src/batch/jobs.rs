//! The jobs file of `render --batch`: TOML listing images to render, each a scene file with
//! optional overrides (camera, light positions, image size, mode), or an animation (a camera
//! path over a frame count). Loaded here into one `Image` per output file and validated up
//! front, so a bad file fails, the same way in every shard, before anything is rendered.
//! The format is documented in README.md.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Deserialize;

use super::camera_path::{CameraPath, Orbit};
use crate::error::{Error, Result};
use crate::input;
use crate::output::{Identity, ImageFormat};
use crate::scene::{
    self, exact, point_problem, toml_error, unit_vector, Camera, Light, LightKind, Scene,
    MAX_ANGLE_DEG,
};
use crate::shading::ShadingMode;

/// Most frames one animation job may ask for.
const MAX_FRAMES: i64 = 100_000;
/// Most images one jobs file may expand to (its animations' frames included): a few bytes per
/// job must not ask for more images than a process can list.
pub const MAX_IMAGES: usize = 1_000_000;
/// Largest image side, as in a scene file.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobsFile {
    /// The scene of every job that names none.
    scene: Option<PathBuf>,
    /// The folder relative outputs go in.
    output_dir: Option<PathBuf>,
    #[serde(default)]
    jobs: Vec<toml::Spanned<toml::Table>>,
}

/// One `[[jobs]]` table, read on its own so an error can name its index.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobFile {
    scene: Option<PathBuf>,
    output: PathBuf,
    mode: Option<ShadingMode>,
    width: Option<i64>,
    height: Option<i64>,
    #[serde(default)]
    camera: CameraFields,
    #[serde(default)]
    lights: Vec<LightFields>,
    frames: Option<i64>,
    orbit: Option<OrbitFields>,
    keyframes: Option<Vec<CameraFields>>,
}

/// Camera fields to override; the rest come from the scene. Vectors are checked for length
/// here: serde would take the first three numbers of a longer array.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CameraFields {
    eye: Option<Vec<f64>>,
    target: Option<Vec<f64>>,
    up: Option<Vec<f64>>,
    fov_y_deg: Option<f64>,
    near: Option<f64>,
    far: Option<f64>,
}

/// Moves the scene's light `index`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFields {
    index: i64,
    position: Option<Vec<f64>>,
    direction: Option<Vec<f64>>,
}

/// A turntable; each field defaults to the orbit through the job's camera.
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct OrbitFields {
    target: Option<Vec<f64>>,
    radius: Option<f64>,
    height: Option<f64>,
    start_deg: Option<f64>,
    degrees: Option<f64>,
}

/// A loaded, validated jobs file.
#[derive(Debug)]
pub struct Batch {
    pub file: PathBuf,
    /// Each distinct scene file once, meshes loaded.
    pub scenes: Vec<Scene>,
    pub jobs: Vec<Job>,
    /// Every output of every job, in file order (an animation's frames in order): the unit
    /// of work a shard takes.
    pub images: Vec<Image>,
}

/// What one job changes in its scene, for all of its images.
#[derive(Debug)]
pub struct Job {
    /// Index into `Batch::scenes`.
    pub scene: usize,
    /// The scene's lights, moved as the job says (world space).
    pub lights: Vec<Light>,
    pub width: u32,
    pub height: u32,
    pub mode: ShadingMode,
}

#[derive(Debug)]
pub struct Image {
    /// Index into `Batch::jobs`, and the frame within an animation.
    pub job: usize,
    pub frame: Option<u32>,
    pub camera: Camera,
    pub output: PathBuf,
    /// What the output's name asks for (`ImageFormat::for_path`, as for `render -o`).
    pub format: ImageFormat,
}

/// Read and validate a jobs file, loading every scene it names. Paths in it are relative to
/// its own folder.
pub fn load(path: &Path) -> Result<Batch> {
    let text = input::read_text(
        path,
        "a jobs file",
        input::MAX_JOBS_BYTES,
        "split the jobs over several files, or use orbit or keyframes for long animations",
    )?;
    parse(&text, path)
}

/// As `load`, from the text of the file `file`.
pub fn parse(text: &str, file: &Path) -> Result<Batch> {
    let raw: JobsFile = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
    let base = file.parent().unwrap_or(Path::new("."));
    let err = |field: String, message: String| Error::Scene {
        file: file.to_path_buf(),
        field,
        message,
    };
    if raw.jobs.is_empty() {
        return Err(err(
            "top level".into(),
            "no jobs: add a [[jobs]] table for each image, with at least output = \"NAME.png\""
                .into(),
        ));
    }
    let out_dir = base.join(raw.output_dir.unwrap_or_default());
    let mut batch = Batch {
        file: file.to_path_buf(),
        scenes: Vec::new(),
        jobs: Vec::new(),
        images: Vec::new(),
    };
    let mut scene_index: HashMap<PathBuf, usize> = HashMap::new();
    // By identity, not spelling: `sub/../a.png`, `/abs/a.png` and `a.png` are one file.
    let mut writers: HashMap<Identity, (usize, PathBuf)> = HashMap::new();
    for (i, spanned) in raw.jobs.into_iter().enumerate() {
        let line = text[..spanned.span().start.min(text.len())]
            .matches('\n')
            .count()
            + 1;
        let job: JobFile = toml::Value::Table(spanned.into_inner())
            .try_into()
            .map_err(|e: toml::de::Error| {
                err(
                    format!("jobs[{i}] (line {line})"),
                    e.message().trim().replace('\n', "; "),
                )
            })?;
        let at = |field: &str| format!("jobs[{i}].{field}");
        let Some(scene_file) = job.scene.as_ref().or(raw.scene.as_ref()) else {
            return Err(err(
                at("scene"),
                "no scene: give scene = \"FILE.toml\" in this job or at the top of the file".into(),
            ));
        };
        let scene_path = base.join(scene_file);
        let scene = match scene_index.get(&scene_path) {
            Some(&s) => s,
            None => {
                let loaded = scene::load(&scene_path).map_err(|e| {
                    let hint = if matches!(e, Error::Read { .. }) {
                        " (paths in a jobs file are relative to its folder)"
                    } else {
                        ""
                    };
                    err(at("scene"), format!("{e}{hint}"))
                })?;
                batch.scenes.push(loaded);
                scene_index.insert(scene_path, batch.scenes.len() - 1);
                batch.scenes.len() - 1
            }
        };
        let s = &batch.scenes[scene];
        let side = |field: &str, v: Option<i64>, default: u32| match v {
            None => Ok(default),
            Some(v) => crate::values::image_side(v).map_err(|m| err(at(field), m)),
        };
        let width = side("width", job.width, s.width)?;
        let height = side("height", job.height, s.height)?;
        let mut lights = s.lights.clone();
        for (j, l) in job.lights.iter().enumerate() {
            move_light(&mut lights, l)
                .map_err(|(field, m)| err(at(&format!("lights[{j}].{field}")), m))?;
        }
        let camera = with_fields(&s.camera, &job.camera)
            .and_then(|c| checked(&c))
            .map_err(|(f, m)| err(at(&format!("camera.{f}")), m))?;
        let path = path_of(&job).map_err(|(f, m)| err(at(f), m))?;
        let cameras: Vec<(Option<u32>, Camera)> = match (&path, job.frames) {
            (None, None) => vec![(None, camera)],
            (None, Some(_)) => {
                return Err(err(
                    at("frames"),
                    "an animation needs a camera path: add orbit = {} (a turntable) or keyframes = [...]".into(),
                ))
            }
            (Some(_), None) => {
                return Err(err(
                    at("frames"),
                    "missing: an animation needs its frame count, e.g. frames = 36".into(),
                ))
            }
            (Some(p), Some(n)) => {
                if !(1..=MAX_FRAMES).contains(&n) {
                    return Err(err(
                        at("frames"),
                        format!("{n} is out of range: use 1 to {MAX_FRAMES}"),
                    ));
                }
                let total = batch.images.len() + n as usize;
                if total > MAX_IMAGES {
                    return Err(err(
                        at("frames"),
                        format!(
                            "{n} frames bring the jobs file to {total} images, more than \
                             {MAX_IMAGES}: split it into several jobs files"
                        ),
                    ));
                }
                let path = p.build(&camera).map_err(|(f, m)| err(at(&f), m))?;
                let n = n as u32;
                (0..n)
                    .map(|f| {
                        let c = path.camera(&camera, f, n);
                        checked(&c).map(|c| (Some(f), c)).map_err(|(field, m)| {
                            err(at("frames"), format!("frame {f}: camera.{field} {m}"))
                        })
                    })
                    .collect::<Result<_>>()?
            }
        };
        let frames = cameras.len();
        for (frame, camera) in cameras {
            let output = out_dir.join(match frame {
                None => job.output.clone(),
                Some(f) => numbered(&job.output, f, frames),
            });
            if let Some((other, name)) = writers.insert(Identity::of(&output), (i, output.clone()))
            {
                let same = if name == output {
                    String::new()
                } else {
                    format!(" (as {})", input::shown(&name))
                };
                return Err(err(
                    at("output"),
                    format!(
                        "{} is also written by jobs[{other}]{same}: give each image its own output",
                        input::shown(&output)
                    ),
                ));
            }
            let format = ImageFormat::for_path(&output, false)
                .map_err(|e| err(at("output"), e.to_string()))?;
            batch.images.push(Image {
                job: i,
                frame,
                camera,
                output,
                format,
            });
        }
        batch.jobs.push(Job {
            scene,
            lights,
            width,
            height,
            mode: job.mode.unwrap_or(s.mode),
        });
    }
    Ok(batch)
}

/// `name.png` as `name-0042.png`: frame numbers zero-padded to 4 digits (more where the
/// frame count needs them), so a listing sorts in frame order.
fn numbered(output: &Path, frame: u32, frames: usize) -> PathBuf {
    let digits = (frames.saturating_sub(1)).to_string().len().max(4);
    // Built from the name's own bytes, so a name that is not UTF-8 keeps them.
    let mut name = output.file_stem().unwrap_or_default().to_os_string();
    name.push(format!("-{frame:0digits$}."));
    name.push(output.extension().unwrap_or("png".as_ref()));
    output.with_file_name(name)
}

/// A field and a message naming the fix.
type Problem = (String, String);

/// `base` with the fields `f` gives, or the field whose array is not three numbers.
fn with_fields(base: &Camera, f: &CameraFields) -> std::result::Result<Camera, Problem> {
    let v = |field: &str, o: &Option<Vec<f64>>, d: DVec3| match o {
        None => Ok(d),
        Some(o) => three(field, o),
    };
    Ok(Camera {
        eye: v("eye", &f.eye, base.eye)?,
        target: v("target", &f.target, base.target)?,
        up: v("up", &f.up, base.up)?,
        fov_y_deg: f.fov_y_deg.unwrap_or(base.fov_y_deg),
        near: f.near.unwrap_or(base.near),
        far: f.far.unwrap_or(base.far),
        projection: base.projection,
    })
}

/// Exactly three numbers, or the field and how many it has.
fn three(field: &str, v: &[f64]) -> std::result::Result<DVec3, Problem> {
    exact(v, "[x, y, z]")
        .map(DVec3::from_array)
        .map_err(|m| (field.to_string(), m))
}

/// The camera with `up` made unit length, or what is wrong with it.
fn checked(c: &Camera) -> std::result::Result<Camera, Problem> {
    match c.problem() {
        Some((field, message)) => Err((field.into(), message)),
        // problem() refused a zero up.
        None => Ok(Camera {
            up: unit_vector(c.up).unwrap_or(DVec3::Y),
            ..*c
        }),
    }
}

/// The job's camera path, still relative to its camera (orbit defaults come from it).
enum PathFields<'a> {
    Orbit(&'a OrbitFields),
    Keyframes(&'a [CameraFields]),
}

fn path_of(job: &JobFile) -> std::result::Result<Option<PathFields<'_>>, (&'static str, String)> {
    match (&job.orbit, &job.keyframes) {
        (Some(_), Some(_)) => Err((
            "orbit",
            "a job has one camera path: give orbit or keyframes, not both".into(),
        )),
        (Some(o), None) => Ok(Some(PathFields::Orbit(o))),
        (None, Some(k)) => Ok(Some(PathFields::Keyframes(k))),
        (None, None) => Ok(None),
    }
}

impl PathFields<'_> {
    fn build(&self, camera: &Camera) -> std::result::Result<CameraPath, Problem> {
        match self {
            PathFields::Orbit(o) => {
                let d = Orbit::through(camera);
                let target = match &o.target {
                    None => d.target,
                    Some(t) => three("orbit.target", t)?,
                };
                if let Some(message) = point_problem(target) {
                    return Err(("orbit.target".into(), message));
                }
                let radius = o.radius.unwrap_or(d.radius);
                if !(radius.is_finite() && radius > 0.0) {
                    return Err((
                        "orbit.radius".into(),
                        format!("{radius} must be a finite number > 0 (by default, the camera's distance from the vertical line through its target)"),
                    ));
                }
                let number = |field: &str, v: Option<f64>, default: f64| match v.unwrap_or(default)
                {
                    x if x.is_finite() => Ok(x),
                    x => Err((
                        format!("orbit.{field}"),
                        format!("{x} is not finite: give an ordinary number"),
                    )),
                };
                // Past ±MAX_ANGLE_DEG an f64 angle no longer turns precisely.
                let angle = |field: &str, v: Option<f64>, default: f64| {
                    let x = number(field, v, default)?;
                    if x.abs() > MAX_ANGLE_DEG {
                        return Err((
                            format!("orbit.{field}"),
                            format!(
                                "{x} is beyond ±{MAX_ANGLE_DEG:e} degrees: reduce it modulo 360"
                            ),
                        ));
                    }
                    Ok(x)
                };
                Ok(CameraPath::Orbit(Orbit {
                    target,
                    radius,
                    height: number("height", o.height, d.height)?,
                    start_deg: angle("start_deg", o.start_deg, d.start_deg)?,
                    degrees: angle("degrees", o.degrees, d.degrees)?,
                }))
            }
            PathFields::Keyframes(keys) => {
                if keys.len() < 2 {
                    return Err((
                        "keyframes".into(),
                        format!(
                            "{} keyframe(s): give at least two cameras to move between",
                            keys.len()
                        ),
                    ));
                }
                keys.iter()
                    .enumerate()
                    .map(|(k, f)| {
                        with_fields(camera, f)
                            .and_then(|c| checked(&c))
                            .map_err(|(field, m)| (format!("keyframes[{k}].{field}"), m))
                    })
                    .collect::<std::result::Result<_, _>>()
                    .map(CameraPath::Keyframes)
            }
        }
    }
}

/// Apply one light override, or say which of its fields is wrong.
fn move_light(lights: &mut [Light], l: &LightFields) -> std::result::Result<(), (String, String)> {
    let count = lights.len();
    let Some(light) = usize::try_from(l.index)
        .ok()
        .and_then(|i| lights.get_mut(i))
    else {
        return Err((
            "index".into(),
            match count {
                0 => format!("{}: the scene has no lights to move", l.index),
                n => format!(
                    "{} is out of range: the scene has {n} light(s), use 0 to {}",
                    l.index,
                    n - 1
                ),
            },
        ));
    };
    let finite = |field: &str, v: &[f64]| {
        let d = three(field, v)?;
        if d.is_finite() {
            Ok(d)
        } else {
            Err((
                field.to_string(),
                format!(
                    "{:?} is not finite: give three ordinary numbers",
                    d.to_array()
                ),
            ))
        }
    };
    let (position, direction) = match &mut light.kind {
        LightKind::Point { position } => (Some(position), None),
        LightKind::Directional { direction } => (None, Some(direction)),
        LightKind::Spot {
            position,
            direction,
            ..
        }
        | LightKind::Warn {
            position,
            direction,
            ..
        } => (Some(position), Some(direction)),
    };
    if let Some(p) = &l.position {
        let Some(position) = position else {
            return Err((
                "position".into(),
                format!(
                    "light {} is directional and has no position: give direction instead",
                    l.index
                ),
            ));
        };
        let p = finite("position", p)?;
        if let Some(message) = point_problem(p) {
            return Err(("position".into(), message));
        }
        *position = p;
    }
    if let Some(d) = &l.direction {
        let Some(direction) = direction else {
            return Err((
                "direction".into(),
                format!(
                    "light {} is a point light and has no direction: give position instead",
                    l.index
                ),
            ));
        };
        *direction = unit_vector(finite("direction", d)?).ok_or((
            "direction".to_string(),
            "is zero-length: give the direction as a non-zero vector".to_string(),
        ))?;
    }
    Ok(())
}
