//! `import vkshade`: the renderer for notebooks. A scene is a TOML file's path or a dict with
//! the scene file's fields; images come back as NumPy arrays. The library does all the work:
//! this module converts arguments and results, keeps one Vulkan device for the process, and
//! releases the GIL while the device or the f64 reference works. Errors are `vkshade.Error`
//! with the library's messages, the ones the CLI prints.

mod held;

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray3, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use renderer::encoding::Encoding;
use renderer::eye::EyeScene;
use renderer::frame::Frame;
use renderer::gpu::{Context, ContextOptions, RenderOptions};
use renderer::prepare::Prepared;
use renderer::reference::{render_truth, Truth, TruthOptions};
use renderer::scene::{self, Scene};
use renderer::shading::ShadingMode;

create_exception!(
    vkshade,
    Error,
    PyException,
    "A vkshade error: the message names the file, the field and the fix, as the CLI's do."
);

pub(crate) fn error(e: impl std::fmt::Display) -> PyErr {
    Error::new_err(e.to_string())
}

/// The process's one Vulkan device, made at the first render and kept (no device per image).
/// Every use holds the lock: renders from several Python threads take turns on the queue.
pub(crate) static DEVICE: Mutex<Option<&'static Context>> = Mutex::new(None);
static CONTEXTS_MADE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

pub(crate) fn with_device<T>(work: impl FnOnce(&'static Context) -> PyResult<T>) -> PyResult<T> {
    let mut device = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
    let ctx = match *device {
        Some(ctx) => ctx,
        None => {
            let options = ContextOptions::default().validate_from_env();
            let ctx: &'static Context = Box::leak(Box::new(Context::new(&options).map_err(error)?));
            CONTEXTS_MADE.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            *device = Some(ctx);
            ctx
        }
    };
    let result = work(ctx);
    // Under VKSHADE_VALIDATE=1 (as in the test suite) a validation message fails the call.
    ctx.validation_report()
        .ensure_clean("this call's images")
        .map_err(error)?;
    result
}

/// A scene from a path (str or os.PathLike), loaded as `render` loads it, or from a dict of
/// the scene file's fields; then the overrides, applied and checked as the CLI's flags are.
pub(crate) fn load_scene(
    scene: &Bound<'_, PyAny>,
    width: Option<i64>,
    height: Option<i64>,
    mode: Option<&str>,
) -> PyResult<Scene> {
    let mut loaded = if let Ok(dict) = scene.cast::<PyDict>() {
        scene_from_dict(dict)?
    } else {
        let path: PathBuf = scene.extract().map_err(|_| {
            error("scene: give a scene file's path or a dict with the scene file's fields")
        })?;
        scene::load(&path).map_err(error)?
    };
    for (name, value, side) in [
        ("width", width, &mut loaded.width),
        ("height", height, &mut loaded.height),
    ] {
        if let Some(v) = value {
            *side = renderer::values::image_side(v).map_err(|_| {
                error(format!(
                    "{name}={v}: use 1 to {} pixels (the scene's image.{name} otherwise)",
                    renderer::values::MAX_IMAGE_SIDE
                ))
            })?;
        }
    }
    if let Some(m) = mode {
        loaded.mode = ShadingMode::from_name(m).ok_or_else(|| {
            error(format!(
                "mode={m:?}: use one of {} (the scene's shading.mode otherwise)",
                ShadingMode::names()
            ))
        })?;
    }
    Ok(loaded)
}

/// A scene from a dict of the scene file's fields, parsed as a scene file is; its mesh paths
/// resolve against the working folder.
pub(crate) fn scene_from_dict(dict: &Bound<'_, PyDict>) -> PyResult<Scene> {
    let json: String = dict
        .py()
        .import("json")?
        .call_method1("dumps", (dict,))?
        .extract()?;
    let value: toml::Value = serde_json::from_str(&json)
        .map_err(|e| error(format!("<dict>: not a scene table: {e}")))?;
    let text =
        toml::to_string(&value).map_err(|e| error(format!("<dict>: not a scene table: {e}")))?;
    let cwd = std::env::current_dir().map_err(error)?;
    scene::parse(&text, Path::new("<dict>"), &cwd).map_err(|e| error(without_lines(&e.to_string())))
}

/// A dict's error without the line and column of the TOML text it was turned into (they
/// would point into text the user never saw); the field and the fix stay.
fn without_lines(message: &str) -> String {
    let Some(rest) = message.strip_prefix("<dict>: line ") else {
        return message.to_string();
    };
    match rest.split_once(": ") {
        Some((position, tail)) if position.contains("column") => format!("<dict>: {tail}"),
        _ => message.to_string(),
    }
}

/// The frame as a (height, width, 4) float32 array: linear RGB and coverage in alpha.
fn frame_array<'py>(py: Python<'py>, frame: &Frame) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f32> = frame.pixels.iter().flatten().copied().collect();
    let shape = [frame.height as usize, frame.width as usize, 4];
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

/// Renders `scene` in one mode.
///
/// Returns a (height, width, 4) float32 array of linear RGB with coverage in alpha (0 on the
/// background), or with dtype="uint8" (height, width, 3) 8-bit RGB: the float image through
/// the scene's encoding, rounded (within one step of `render -o OUT.png`, whose 8-bit target
/// rounds in the device). `mode`, `width` and `height` override the scene's.
#[pyfunction]
#[pyo3(signature = (scene, mode=None, width=None, height=None, dtype="float32"))]
fn render<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    mode: Option<&str>,
    width: Option<i64>,
    height: Option<i64>,
    dtype: &str,
) -> PyResult<Bound<'py, PyAny>> {
    check_dtype(dtype)?;
    let scene = load_scene(scene, width, height, mode)?;
    let frame = py.detach(|| {
        with_device(|ctx| {
            let prepared = Prepared::of_modes(&scene, &[scene.mode], &RenderOptions::default());
            let mut r = prepared.renderer(ctx).map_err(error)?;
            r.render(scene.mode).map_err(error)
        })
    })?;
    frame_output(py, &frame, scene.encoding, dtype)
}

pub(crate) fn check_dtype(dtype: &str) -> PyResult<()> {
    if dtype == "float32" || dtype == "uint8" {
        return Ok(());
    }
    Err(error(format!(
        "dtype {dtype:?}: use \"float32\" (linear, with coverage) or \"uint8\" (the PNG's bytes)"
    )))
}

/// A frame as `render()` returns it: the float32 array, or for "uint8" the RGB bytes through
/// the scene's encoding.
pub(crate) fn frame_output<'py>(
    py: Python<'py>,
    frame: &Frame,
    encoding: Encoding,
    dtype: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if dtype == "float32" {
        return frame_array(py, frame);
    }
    let rgb = renderer::output::to_rgb8_encoded(frame, encoding);
    let shape = [frame.height as usize, frame.width as usize, 3];
    Ok(PyArray1::from_vec(py, rgb.into_raw())
        .reshape(shape)?
        .into_any())
}

/// The f64 truth of `scene`: a (height, width, 4) float64 array of the exact surface's linear
/// RGB, supersampled `samples`×`samples` per pixel, with the covered share of each pixel in
/// alpha. The benchmark's truth.
#[pyfunction]
#[pyo3(signature = (scene, width=None, height=None, samples=4))]
fn truth<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    width: Option<i64>,
    height: Option<i64>,
    samples: u32,
) -> PyResult<Bound<'py, PyAny>> {
    if !(1..=16).contains(&samples) {
        return Err(error(format!(
            "samples {samples}: use 1 to 16 subsamples per axis"
        )));
    }
    let scene = load_scene(scene, width, height, None)?;
    let t = py.detach(|| {
        render_truth(
            &EyeScene::new(&scene),
            &TruthOptions {
                samples_per_axis: samples,
            },
        )
    });
    let flat: Vec<f64> = t
        .color
        .iter()
        .zip(&t.coverage)
        .flat_map(|(c, &a)| [c[0], c[1], c[2], a as f64])
        .collect();
    let shape = [t.height as usize, t.width as usize, 4];
    Ok(PyArray1::from_vec(py, flat).reshape(shape)?.into_any())
}

/// A (height, width, 4) float array as RGBA rows.
fn rgba(array: &Bound<'_, PyAny>, what: &str) -> PyResult<(u32, u32, Vec<[f64; 4]>)> {
    let array: PyReadonlyArray3<'_, f64> = array
        .call_method1("astype", ("float64",))
        .and_then(|a| a.extract())
        .map_err(|_| {
            error(format!(
                "{what}: give a (height, width, 4) float array, as render() and truth() return"
            ))
        })?;
    let shape = array.shape();
    if shape[2] != 4 {
        return Err(error(format!(
            "{what}: {} channels: give a (height, width, 4) float array with coverage in alpha \
             (render()'s float32 output or truth())",
            shape[2]
        )));
    }
    let values = array.as_array();
    let pixels = values
        .as_standard_layout()
        .as_slice()
        .expect("standard layout")
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    Ok((shape[1] as u32, shape[0] as u32, pixels))
}

/// The benchmark's error measures of `image` against `truth` (both (height, width, 4) float
/// arrays, as render() and truth() return): RMSE, max, p99, PSNR and the shares of pixels off
/// by more than 1/255 and 8/255, for interior and silhouette pixels apart, and SSIM. An image
/// with NaN or infinite values is refused (vkshade.Error, naming how many pixels).
#[pyfunction]
fn compare<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    truth: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (w, h, frame_pixels) = rgba(image, "image")?;
    let (tw, th, truth_pixels) = rgba(truth, "truth")?;
    if (w, h) != (tw, th) {
        return Err(error(format!(
            "image is {w}×{h} but truth {tw}×{th}: compare images of one size"
        )));
    }
    let frame = Frame {
        width: w,
        height: h,
        pixels: frame_pixels.iter().map(|p| p.map(|v| v as f32)).collect(),
        timings: Default::default(),
    };
    let truth = Truth {
        width: w,
        height: h,
        color: truth_pixels.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        coverage: truth_pixels.iter().map(|p| p[3] as f32).collect(),
    };
    // The library makes every measure NaN here, which JSON would turn into None: say why.
    let bad = renderer::metrics::non_finite_pixels(&frame);
    if bad > 0 {
        return Err(error(format!(
            "image: {bad} of its {} pixels hold NaN or infinity, so its error measures are \
             undefined: render it again, or compare a finite image",
            frame.pixels.len()
        )));
    }
    let errors = py.detach(|| renderer::metrics::compare(&frame, &truth));
    let json = serde_json::to_string(&errors).map_err(error)?;
    py.import("json")?.call_method1("loads", (json,))
}

/// What `render --explain` prints, as data: the scene's features (the light counts by kind,
/// the model's switches), the text, and the triangle count.
#[pyfunction]
#[pyo3(signature = (scene, mode=None))]
fn explain<'py>(
    py: Python<'py>,
    scene: &Bound<'py, PyAny>,
    mode: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let scene = load_scene(scene, None, None, mode)?;
    let prepared = Prepared::of_modes(&scene, &[scene.mode], &RenderOptions::default());
    let f = &prepared.plan.features;
    let d = PyDict::new(py);
    d.set_item("mode", scene.mode.name())?;
    d.set_item("triangles", scene.triangle_count())?;
    d.set_item("point_lights", f.point_lights)?;
    d.set_item("directional_lights", f.directional_lights)?;
    d.set_item("spot_lights", f.spot_lights)?;
    d.set_item("warn_lights", f.warn_lights)?;
    for (name, on) in [
        ("warn_flaps", f.warn_flaps),
        ("warn_cones", f.warn_cones),
        ("depth_cue", f.depth_cue),
        ("attenuation", f.attenuation),
        ("specular", f.specular),
        ("spot_falloff", f.spot_falloff),
        ("emission", f.emission),
        ("ambient", f.ambient),
        ("soft_spot", f.soft_spot),
        ("two_sided", f.two_sided),
    ] {
        d.set_item(name, on)?;
    }
    for (name, value) in [
        ("overflow", format!("{:?}", f.overflow)),
        ("light_ambient", format!("{:?}", f.light_ambient)),
        ("cull", format!("{:?}", f.cull)),
        ("viewer", format!("{:?}", f.viewer)),
        ("specular_model", format!("{:?}", f.specular_model)),
        ("interpolation", format!("{:?}", f.interpolation)),
    ] {
        d.set_item(name, value.to_lowercase())?;
    }
    d.set_item("text", PyString::new(py, f.explain().trim_end()))?;
    Ok(d)
}

/// The Vulkan device this process renders on, made at the first call that needs it:
/// `{"name": ..., "driver": ..., "contexts": 1}` (`contexts` counts the devices made, which
/// stays 1).
#[pyfunction]
fn device<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
    let (name, driver) = py.detach(|| {
        with_device(|ctx| {
            let (driver, info) = ctx.driver_info();
            Ok((ctx.device_name().to_string(), format!("{driver}, {info}")))
        })
    })?;
    let d = PyDict::new(py);
    d.set_item("name", name)?;
    d.set_item("driver", driver)?;
    d.set_item(
        "contexts",
        CONTEXTS_MADE.load(std::sync::atomic::Ordering::Relaxed),
    )?;
    Ok(d)
}

/// The shading modes, in the order `render --mode all` renders them.
#[pyfunction]
fn modes() -> Vec<&'static str> {
    ShadingMode::ALL.iter().map(|m| m.name()).collect()
}

#[pymodule]
fn vkshade(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_function(wrap_pyfunction!(truth, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(explain, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(device, m)?)?;
    m.add_class::<held::HeldRenderer>()?;
    Ok(())
}
