//! `vkshade.Renderer`: one renderer held across calls, for animation and timing in notebooks.
//! Its scene is uploaded and its pipelines built once; `render()` then only draws and reads
//! back, and `update()` moves the camera or lights as `render --batch` does, in place.

use std::sync::Mutex;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use renderer::eye::EyeScene;
use renderer::gpu::{RenderOptions, Renderer};
use renderer::prepare::Prepared;
use renderer::scene::Scene;
use renderer::shading::ShadingMode;

use crate::{error, frame_output, load_scene, scene_from_dict, with_device, DEVICE};

/// A renderer for one scene and the modes asked for, built once and drawn many times.
///
/// `Renderer(scene, modes=None, width=None, height=None)`: `scene` as for `render()`; `modes`
/// a list of mode names or `"all"` (default: the scene's mode). Every call uses the process's
/// one device, and calls from several threads take turns on it.
#[pyclass(name = "Renderer", module = "vkshade")]
pub struct HeldRenderer {
    /// The scene as last updated, and the renderer built for it (None once dropped).
    held: Mutex<(Scene, Option<Renderer<'static>>)>,
    modes: Vec<ShadingMode>,
}

fn mode_list(modes: Option<&Bound<'_, PyAny>>, scene: &Scene) -> PyResult<Vec<ShadingMode>> {
    let Some(modes) = modes else {
        return Ok(vec![scene.mode]);
    };
    let names: Vec<String> = match modes.extract::<String>() {
        Ok(all) if all == "all" => return Ok(ShadingMode::LIT.to_vec()),
        Ok(one) => vec![one],
        Err(_) => modes.extract().map_err(|_| {
            error("modes: give a list of mode names, e.g. [\"gouraud\", \"phong\"], or \"all\"")
        })?,
    };
    let mut out = Vec::new();
    for name in names {
        let mode = ShadingMode::from_name(&name).ok_or_else(|| {
            error(format!(
                "modes: {name:?} is not a mode: use {}",
                ShadingMode::names()
            ))
        })?;
        if !out.contains(&mode) {
            out.push(mode);
        }
    }
    if out.is_empty() {
        return Err(error("modes: an empty list: name at least one mode"));
    }
    Ok(out)
}

#[pymethods]
impl HeldRenderer {
    #[new]
    #[pyo3(signature = (scene, modes=None, width=None, height=None))]
    fn new(
        py: Python<'_>,
        scene: &Bound<'_, PyAny>,
        modes: Option<&Bound<'_, PyAny>>,
        width: Option<i64>,
        height: Option<i64>,
    ) -> PyResult<Self> {
        let scene = load_scene(scene, width, height, None)?;
        let modes = mode_list(modes, &scene)?;
        let renderer = py.detach(|| {
            with_device(|ctx| {
                Prepared::of_modes(&scene, &modes, &RenderOptions::default())
                    .renderer(ctx)
                    .map_err(error)
            })
        })?;
        Ok(HeldRenderer {
            held: Mutex::new((scene, Some(renderer))),
            modes,
        })
    }

    /// Renders one of the modes built (default: the first), as `vkshade.render()` returns it.
    #[pyo3(signature = (mode=None, dtype="float32"))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        mode: Option<&str>,
        dtype: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mode = match mode {
            None => self.modes[0],
            Some(name) => ShadingMode::from_name(name)
                .filter(|m| self.modes.contains(m))
                .ok_or_else(|| {
                    error(format!(
                        "mode={name:?}: this renderer was built for {}: make one with \
                         modes=[...] naming it",
                        self.mode_names().join(", ")
                    ))
                })?,
        };
        crate::check_dtype(dtype)?;
        let (frame, encoding) = py.detach(|| {
            let mut held = self.held.lock().unwrap_or_else(|e| e.into_inner());
            let encoding = held.0.encoding;
            let renderer = held
                .1
                .as_mut()
                .ok_or_else(|| error("this renderer was closed"))?;
            with_device(|_| renderer.render(mode).map_err(error)).map(|f| (f, encoding))
        })?;
        frame_output(py, &frame, encoding, dtype)
    }

    /// Moves the camera and/or replaces the lights, given as the scene file's fields:
    /// `camera={"eye": [...], "target": [...]}`, `lights=[{"kind": "point", ...}, ...]`. The
    /// lights must keep the scene's light kinds and counts and its image size stays (the
    /// pipelines were specialised for them); nothing is rebuilt or reallocated.
    #[pyo3(signature = (camera=None, lights=None))]
    fn update(
        &self,
        py: Python<'_>,
        camera: Option<&Bound<'_, PyDict>>,
        lights: Option<&Bound<'_, PyList>>,
    ) -> PyResult<()> {
        let fields = PyDict::new(py);
        match camera {
            Some(c) => fields.set_item("camera", c)?,
            None => {
                // Any valid camera, so that the lights parse alone; it is not used.
                let any = PyDict::new(py);
                any.set_item("eye", vec![0.0, 0.0, 1.0])?;
                any.set_item("target", vec![0.0, 0.0, 0.0])?;
                fields.set_item("camera", any)?;
            }
        }
        if let Some(l) = lights {
            fields.set_item("lights", l)?;
        }
        let given = scene_from_dict(&fields)?;
        let (moved, relit) = (camera.is_some(), lights.is_some());
        py.detach(|| {
            let mut held = self.held.lock().unwrap_or_else(|e| e.into_inner());
            let (scene, renderer) = &mut *held;
            // The next scene is the held one with the new camera or lights; its meshes are
            // moved over rather than copied, and moved back if the update is refused.
            let objects = std::mem::take(&mut scene.objects);
            let mut next = scene.clone();
            next.objects = objects;
            if moved {
                next.camera = given.camera;
            }
            if relit {
                next.lights = given.lights;
            }
            let result = match renderer.as_mut() {
                Some(r) => with_device(|_| r.update(&EyeScene::new(&next)).map_err(error)),
                None => Err(error("this renderer was closed")),
            };
            if result.is_ok() {
                *scene = next;
            } else {
                scene.objects = next.objects;
            }
            result
        })
    }

    /// The modes this renderer was built for, in the order given.
    #[getter]
    fn modes(&self) -> Vec<&'static str> {
        self.mode_names()
    }

    fn __repr__(&self) -> String {
        let held = self.held.lock().unwrap_or_else(|e| e.into_inner());
        format!(
            "vkshade.Renderer({}×{}, modes={:?}, {} triangles)",
            held.0.width,
            held.0.height,
            self.mode_names(),
            held.0.triangle_count()
        )
    }
}

impl HeldRenderer {
    fn mode_names(&self) -> Vec<&'static str> {
        self.modes.iter().map(|m| m.name()).collect()
    }
}

impl Drop for HeldRenderer {
    /// The renderer waits for the device and frees its objects: while no other call uses it.
    fn drop(&mut self) {
        let _device = DEVICE.lock().unwrap_or_else(|e| e.into_inner());
        let held = self.held.get_mut().unwrap_or_else(|e| e.into_inner());
        held.1 = None;
    }
}
