//! Bad scene files get a clear error naming the file, the field and the fix; never a panic:
//! the camera, the image, objects and their shapes and normals, TOML syntax, unknown fields
//! and wrong types, vector lengths and the usable ranges (in jobs files too), and loading from
//! disk. Lights and materials are in `lighting_errors.rs`.
//! No GPU needed: these only parse and validate.

mod common;

use std::path::{Path, PathBuf};

use vkshade::scene;
use vkshade::shading::{ShadingMode, SpecularModel};
use vkshade::Error;

use common::scene_text::{
    assert_error, base, camera, error, light, object, parse, with_camera, CAMERA, SPHERE,
};

// ---- camera -------------------------------------------------------------------------------

#[test]
fn zero_length_camera_up() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nup = [0, 0, 0]"),
        &["camera.up", "zero-length", "non-zero vector"],
    );
}

#[test]
fn camera_up_parallel_to_view() {
    assert_error(
        &camera("eye = [0, 5, 0]\ntarget = [0, 0, 0]\nup = [0, 1, 0]"),
        &["camera.up", "parallel", "pick another up"],
    );
}

#[test]
fn eye_equals_target() {
    assert_error(
        &camera("eye = [1, 2, 3]\ntarget = [1, 2, 3]"),
        &["camera.target", "camera.eye", "move the target"],
    );
}

#[test]
fn fov_zero() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = 0.0"),
        &["camera.fov_y_deg", "0.01 to 179.99 degrees", "use e.g. 45"],
    );
}

#[test]
fn fov_180() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = 180.0"),
        &["camera.fov_y_deg", "180 is outside", "use e.g. 45"],
    );
}

#[test]
fn fov_negative() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = -5.0"),
        &["camera.fov_y_deg", "-5", "use e.g. 45"],
    );
}

#[test]
fn fov_nan() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = nan"),
        &["camera.fov_y_deg", "use e.g. 45"],
    );
}

#[test]
fn near_zero() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 0.0"),
        &["camera.near", "> 0"],
    );
}

#[test]
fn near_negative() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = -1.0"),
        &["camera.near", "> 0"],
    );
}

#[test]
fn far_equal_to_near() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 1.0\nfar = 1.0"),
        &["camera.far", "greater than camera.near"],
    );
}

#[test]
fn far_below_near() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 2.0\nfar = 1.0"),
        &["camera.far", "greater than camera.near"],
    );
}

#[test]
fn far_infinite() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfar = inf"),
        &["camera.far", "finite number > 0"],
    );
}

#[test]
fn nan_in_camera_eye() {
    assert_error(
        &camera("eye = [nan, 0.0, 5.0]\ntarget = [0, 0, 0]"),
        &["camera.eye", "not finite", "ordinary numbers"],
    );
}

#[test]
fn inf_in_camera_eye() {
    assert_error(
        &camera("eye = [0.0, -inf, 5.0]\ntarget = [0, 0, 0]"),
        &["camera.eye", "not finite", "ordinary numbers"],
    );
}

#[test]
fn missing_camera() {
    assert_error("[image]\nwidth = 10\n", &["missing field `camera`"]);
}

#[test]
fn camera_missing_target() {
    assert_error(
        "[camera]\neye = [0, 0, 5]\n",
        &["line 1", "missing field `target`"],
    );
}

// ---- image --------------------------------------------------------------------------------

#[test]
fn negative_background_channel() {
    assert_error(
        &with_camera("[image]\nbackground = [-1.0, 0.0, 0.0]\n"),
        &["image.background", "negative channel", "use values ≥ 0"],
    );
}

#[test]
fn image_width_zero() {
    assert_error(
        &with_camera("[image]\nwidth = 0\n"),
        &["image.width", "use 1 to 16384"],
    );
}

#[test]
fn image_width_100000() {
    assert_error(
        &with_camera("[image]\nwidth = 100000\n"),
        &["image.width", "100000", "use 1 to 16384"],
    );
}

#[test]
fn image_height_negative() {
    assert_error(
        &with_camera("[image]\nheight = -1\n"),
        &["image.height", "use 1 to 16384"],
    );
}

// ---- TOML shape: unknown fields, wrong types, syntax ---------------------------------------

#[test]
fn unknown_top_level_field() {
    assert_error(
        &format!("{CAMERA}colour = 1\n"),
        // `colour` after [camera] belongs to the camera table; put it before any table instead.
        &["colour"],
    );
    assert_error(
        &format!("colour = 1\n{CAMERA}"),
        &[
            "line 1",
            "unknown field `colour`",
            "expected one of",
            "`camera`",
        ],
    );
}

#[test]
fn unknown_camera_field() {
    assert_error(
        &format!("{CAMERA}zoom = 2.0\n"),
        &["line 4", "unknown field `zoom`", "`fov_y_deg`"],
    );
}

#[test]
fn unknown_light_field() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\nintensity = 3.0"),
        &["line 7", "unknown field `intensity`", "`diffuse`"],
    );
}

#[test]
fn unknown_object_field() {
    assert_error(
        &object(&format!("{SPHERE}\ncolor = [1, 0, 0]")),
        &["line 6", "unknown field `color`", "`material`"],
    );
}

#[test]
fn unknown_material_field() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ gloss = 3 }}")),
        &["line 6", "unknown field `gloss`", "`kd`", "`preset`"],
    );
}

#[test]
fn material_factor_given_as_a_color() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ diffuse = [1, 0, 0] }}")),
        &["line 6", "a factor must be one number", "use ka, kd or ks"],
    );
}

#[test]
fn unknown_shape_field() {
    assert_error(
        &object("shape = { kind = \"sphere\", segmnts = 8 }"),
        &["line 5", "unknown field `segmnts`", "`segments`"],
    );
}

#[test]
fn wrong_type_width() {
    // toml's message does not name the key, so the offending line is quoted.
    assert_error(
        &with_camera("[image]\nwidth = \"big\"\n"),
        &[
            "line 5, column 9",
            "invalid type",
            "expected i64",
            "width = \"big\"",
        ],
    );
}

#[test]
fn wrong_type_scale() {
    assert_error(
        &object(&format!("{SPHERE}\nscale = \"big\"")),
        &["line 6", "scale must be a number or [x, y, z]"],
    );
}

#[test]
fn unknown_shading_mode() {
    assert_error(
        &with_camera("[shading]\nmode = \"toon\"\n"),
        &[
            "line 5",
            "toon",
            "flat",
            "gouraud",
            "phong",
            "quadratic",
            "adaptive",
        ],
    );
}

#[test]
fn unknown_interpolation() {
    assert_error(
        &with_camera("[shading]\ninterpolation = \"affine\"\n"),
        &["line 5", "affine", "perspective", "screen-linear"],
    );
}

#[test]
fn malformed_toml_unclosed_bracket() {
    let message = error("[camera\neye = [0, 0, 5]\n");
    assert!(
        message.starts_with("bad.toml: line 1, column "),
        "{message}"
    );
    assert!(message.contains("invalid table header"), "{message}");
    assert!(message.contains("expected"), "{message}");
    assert!(
        !message.contains('\n'),
        "one line, not toml's multi-line report: {message}"
    );
}

#[test]
fn malformed_toml_unclosed_array() {
    assert_error(
        "[camera]\neye = [0, 0, 5\ntarget = [0, 0, 0]\n",
        &["line ", "expected"],
    );
}

#[test]
fn toml_error_line_counts_lines_not_bytes() {
    let text = format!("# a comment\n\n{CAMERA}[image]\nwidth = 1.5\n");
    assert_error(&text, &["line 7, column 9", "width = 1.5"]);
}

// ---- objects ------------------------------------------------------------------------------

#[test]
fn object_with_mesh_and_shape() {
    assert_error(
        &object(&format!("mesh = \"a.obj\"\n{SPHERE}")),
        &["objects[0]", "exactly one of `mesh`", "`shape`"],
    );
}

#[test]
fn object_with_neither_mesh_nor_shape() {
    assert_error(
        &object("name = \"nothing\""),
        &["objects[0]", "exactly one of `mesh`", "`shape`"],
    );
}

#[test]
fn missing_mesh_names_resolved_path() {
    let resolved = base().join("no/such/model.obj");
    assert_error(
        &object("mesh = \"no/such/model.obj\""),
        &[
            "objects[0].mesh",
            &format!("cannot read {}", resolved.display()),
            "relative to the scene file",
        ],
    );
}

#[test]
fn sphere_segments_2() {
    assert_error(
        &object("shape = { kind = \"sphere\", segments = 2 }"),
        &["objects[0].shape.segments", "use 3 to"],
    );
}

#[test]
fn torus_minor_radius_zero() {
    assert_error(
        &object("shape = { kind = \"torus\", minor_radius = 0.0 }"),
        &["objects[0].shape.minor_radius", "> 0"],
    );
}

#[test]
fn scale_zero() {
    assert_error(
        &object(&format!("{SPHERE}\nscale = 0.0")),
        &["objects[0].scale", "non-zero on every axis"],
    );
}

#[test]
fn scale_zero_on_one_axis() {
    assert_error(
        &object(&format!("{SPHERE}\nscale = [1.0, 0.0, 1.0]")),
        &["objects[0].scale", "non-zero on every axis"],
    );
}

#[test]
fn scale_nan() {
    assert_error(
        &object(&format!("{SPHERE}\nscale = nan")),
        &["objects[0].scale", "finite"],
    );
}

#[test]
fn nan_translate() {
    assert_error(
        &object(&format!("{SPHERE}\ntranslate = [0, nan, 0]")),
        &["objects[0].translate", "not finite"],
    );
}

#[test]
fn normals_crease_out_of_range() {
    for crease in ["0.0", "-5.0", "180.5", "nan", "inf"] {
        assert_error(
            &object(&format!("{SPHERE}\nnormals = {{ crease_deg = {crease} }}")),
            &[
                "objects[0].normals.crease_deg",
                "outside (0, 180]",
                "e.g. 30",
                "leave it out",
            ],
        );
    }
}

#[test]
fn normals_crease_180_is_accepted() {
    let text = object(&format!(
        "{SPHERE}\nnormals = {{ source = \"generate\", crease_deg = 180.0 }}"
    ));
    assert!(parse(&text).is_ok());
}

#[test]
fn normals_crease_error_names_the_object() {
    let text = with_camera(&format!(
        "[[objects]]\n{SPHERE}\n[[objects]]\n{SPHERE}\nnormals = {{ crease_deg = 200 }}\n"
    ));
    assert_error(&text, &["objects[1].normals.crease_deg", "200"]);
}

#[test]
fn unknown_normals_field() {
    assert_error(
        &object(&format!("{SPHERE}\nnormals = {{ crease = 30.0 }}")),
        &["line 6", "unknown field `crease`", "`crease_deg`"],
    );
}

#[test]
fn unknown_normals_weighting() {
    assert_error(
        &object(&format!("{SPHERE}\nnormals = {{ weighting = \"cosine\" }}")),
        &["line 6", "cosine", "uniform", "area", "angle"],
    );
}

#[test]
fn unknown_normals_source() {
    assert_error(
        &object(&format!("{SPHERE}\nnormals = {{ source = \"mesh\" }}")),
        &["line 6", "mesh", "file", "generate"],
    );
}

#[test]
fn wrong_type_normals_weld() {
    for weld in ["\"yes\"", "1", "[true]"] {
        assert_error(
            &object(&format!("{SPHERE}\nnormals = {{ weld = {weld} }}")),
            &["line 6", "weld must be true", "or false"],
        );
    }
}

#[test]
fn wrong_type_normals() {
    assert_error(
        &object(&format!("{SPHERE}\nnormals = \"smooth\"")),
        &["line 6", "normals must be a table", "crease_deg = 30.0"],
    );
}

#[test]
fn second_object_is_indexed() {
    let text = with_camera(&format!(
        "[[objects]]\n{SPHERE}\n[[objects]]\nshape = {{ kind = \"sphere\", segments = 2 }}\n"
    ));
    assert_error(&text, &["objects[1].shape.segments"]);
}

// ---- load ---------------------------------------------------------------------------------

/// A fresh, empty folder under the system temp dir for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "vkshade-scene-errors-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

#[test]
fn load_missing_file_is_read_error() {
    let path = temp_dir("missing").join("nowhere.toml");
    match scene::load(&path) {
        Err(e @ Error::Read { .. }) => {
            let message = e.to_string();
            assert!(
                message.contains(&path.display().to_string()),
                "message does not name {}: {message}",
                path.display()
            );
            assert!(message.contains("cannot read"), "{message}");
            let Error::Read { path: p, .. } = e else {
                unreachable!()
            };
            assert_eq!(p, path);
        }
        Err(e) => panic!("expected Error::Read, got {e:?}"),
        Ok(_) => panic!("a missing file loaded"),
    }
}

#[test]
fn load_names_the_file_in_validation_errors() {
    let dir = temp_dir("load-bad");
    let path = dir.join("lamp.toml");
    std::fs::write(
        &path,
        light("kind = \"point\"\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]"),
    )
    .unwrap();
    let message = scene::load(&path).unwrap_err().to_string();
    assert!(
        message.starts_with(&format!("{}: lights[0].attenuation: ", path.display())),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn load_resolves_mesh_against_scene_folder() {
    let dir = temp_dir("load-mesh");
    let path = dir.join("scene.toml");
    std::fs::write(&path, object("mesh = \"models/gone.obj\"")).unwrap();
    let message = scene::load(&path).unwrap_err().to_string();
    let resolved = dir.join("models/gone.obj");
    assert!(
        message.contains(&format!("cannot read {}", resolved.display())),
        "{message}"
    );
    assert!(message.contains("objects[0].mesh"), "{message}");

    // And with the mesh in place, it loads.
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::write(
        dir.join("models/gone.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let scene = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.triangle_count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn load_default_scene() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/default.toml");
    let scene = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.width, scene.height), (800, 600));
    assert_eq!(scene.objects.len(), 3);
    assert_eq!(scene.lights.len(), 3);
}

// ---- valid scenes -------------------------------------------------------------------------

#[test]
fn minimal_scene_has_documented_defaults() {
    let scene = parse(CAMERA).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((scene.width, scene.height), (640, 480));
    assert_eq!(scene.camera.fov_y_deg, 45.0);
    assert_eq!(scene.camera.near, 0.1);
    assert_eq!(scene.camera.far, 100.0);
    assert_eq!(scene.camera.up, glam::DVec3::Y);
    assert_eq!(scene.mode, ShadingMode::Phong);
    assert_eq!(scene.model.specular, SpecularModel::Phong);
    assert_eq!(scene.global_ambient, glam::DVec3::splat(0.1));
    assert_eq!(scene.background, glam::DVec3::ZERO);
    assert!(scene.objects.is_empty());
    assert!(scene.lights.is_empty());
}

#[test]
fn integers_are_accepted_where_floats_are_expected() {
    let scene = parse(&with_camera(&format!(
        "[[objects]]\n{SPHERE}\nscale = 2\nmaterial = {{ kd = [1, 0, 0], shininess = 10 }}\n"
    )))
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.objects[0].parts[0].material.shininess, 10.0);
}

#[test]
fn eye_and_target_too_far_apart_is_rejected() {
    assert_error(
        &camera("eye = [-1e308, 0.0, 0.0]\ntarget = [1e308, 0.0, 0.0]"),
        &[
            "camera.eye",
            "beyond ±1e18",
            "move the scene towards the origin",
        ],
    );
}

// ---- strict values: lengths and ranges ----------------------------------------------------

#[test]
fn vector_longer_than_three_is_refused() {
    // serde alone would read [0, 0, 5] and drop the fourth number.
    assert_error(
        &camera("eye = [0, 0, 5, 1]\ntarget = [0, 0, 0]"),
        &["camera.eye", "has 4 number(s)", "give exactly 3"],
    );
    assert_error(
        &object(&format!("{SPHERE}\ntranslate = [1, 2, 3, 4]")),
        &["objects[0].translate", "has 4 number(s)", "exactly 3"],
    );
    assert_error(
        &object(&format!("{SPHERE}\nscale = [1, 1, 1, 1]")),
        &["objects[0].scale", "has 4 number(s)"],
    );
    assert_error(
        &with_camera("[image]\nbackground = [0, 0, 0, 1]"),
        &["image.background", "has 4 number(s)"],
    );
}

#[test]
fn vector_shorter_than_three_is_refused() {
    assert_error(
        &with_camera("[shading]\nglobal_ambient = [0.1, 0.1]"),
        &[
            "shading.global_ambient",
            "has 2 number(s)",
            "give exactly 3",
        ],
    );
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nup = []"),
        &["camera.up", "has 0 number(s)"],
    );
}

#[test]
fn camera_beyond_f32_range_is_refused() {
    assert_error(
        &camera("eye = [0, 0, 1e38]\ntarget = [0, 0, 0]"),
        &["camera.eye", "beyond ±1e18", "use larger units"],
    );
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 1e20, 0]"),
        &["camera.target", "beyond ±1e18"],
    );
}

#[test]
fn tiny_fov_is_refused() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = 1e-30"),
        &["camera.fov_y_deg", "0.01 to 179.99", "use e.g. 45"],
    );
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nfov_y_deg = 179.999"),
        &["camera.fov_y_deg", "0.01 to 179.99"],
    );
}

#[test]
fn near_plane_out_of_depth_range_is_refused() {
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 1e-30"),
        &["camera.near", "1e-12 to 1e18", "f32 depth"],
    );
    assert_error(
        &camera("eye = [0, 0, 5]\ntarget = [0, 0, 0]\nnear = 1e19\nfar = 1e20"),
        &["camera.near", "clips everything"],
    );
}

#[test]
fn translate_beyond_f32_range_is_refused() {
    assert_error(
        &object(&format!("{SPHERE}\ntranslate = [1e38, 0, 0]")),
        &["objects[0].translate", "beyond ±1e18", "towards the origin"],
    );
}

#[test]
fn object_reaching_beyond_the_range_is_refused() {
    // Each value is in range; the placed vertices are not.
    assert_error(
        &object(&format!("{SPHERE}\nscale = 1e18\ntranslate = [1e17, 0, 0]")),
        &["objects[0]: reaches", "±1e18", "lower scale"],
    );
}

#[test]
fn scale_out_of_range_is_refused() {
    assert_error(
        &object(&format!("{SPHERE}\nscale = 1e-20")),
        &["objects[0].scale", "too small", "1e-15"],
    );
    assert_error(
        &object(&format!("{SPHERE}\nscale = [1, 1e30, 1]")),
        &["objects[0].scale", "too large", "1e18"],
    );
}

#[test]
fn huge_rotation_is_refused() {
    assert_error(
        &object(&format!("{SPHERE}\nrotate_deg = [0, 1e300, 0]")),
        &["objects[0].rotate_deg", "±1e6", "modulo 360"],
    );
}

#[test]
fn tiny_shape_size_is_refused() {
    assert_error(
        &object("shape = { kind = \"torus\", minor_radius = 1e-30 }"),
        &["objects[0].shape.minor_radius", "too small", "1e-15"],
    );
}

#[test]
fn values_at_the_range_limits_are_accepted() {
    let text = format!(
        "[camera]\neye = [0, 0, 1e17]\ntarget = [0, 0, -1e18]\nfov_y_deg = 0.01\n\
         near = 1e-12\nfar = 1e30\n[[objects]]\n{SPHERE}\nscale = 1e-15\n\
         rotate_deg = [1e6, -1e6, 0]\ntranslate = [1e18, -1e18, 0]\n"
    );
    parse(&text).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn huge_shape_size_is_rejected() {
    assert_error(
        &object("shape = { kind = \"torus\", major_radius = 1e300 }"),
        &["objects[0].shape.major_radius", "too large"],
    );
    assert_error(
        &object("shape = { kind = \"cube\", size = 1e39 }"),
        &["objects[0].shape.size", "too large"],
    );
}

#[test]
fn jobs_file_vectors_and_ranges_are_strict() {
    let dir = temp_dir("jobs");
    std::fs::write(
        dir.join("s.toml"),
        light("kind = \"point\"\nposition = [0, 1, 0]"),
    )
    .unwrap();
    let file = dir.join("jobs.toml");
    for (job, needles) in [
        (
            "camera = { eye = [0, 0, 5, 1] }",
            &["jobs[0].camera.eye", "has 4 number(s)", "give exactly 3"][..],
        ),
        (
            "lights = [{ index = 0, position = [0, 1e20, 0] }]",
            &["jobs[0].lights[0].position", "beyond ±1e18"],
        ),
        (
            "camera = { fov_y_deg = 1e-30 }",
            &["jobs[0].camera.fov_y_deg", "0.01 to 179.99"],
        ),
        (
            "frames = 4\norbit = { degrees = 1e300 }",
            &["jobs[0].orbit.degrees", "modulo 360"],
        ),
        (
            "frames = 4\norbit = { target = [0, 0] }",
            &["jobs[0].orbit.target", "has 2 number(s)"],
        ),
    ] {
        let text = format!("scene = \"s.toml\"\n[[jobs]]\noutput = \"a.png\"\n{job}\n");
        let message = vkshade::batch::parse(&text, &file).unwrap_err().to_string();
        assert!(
            message.starts_with(&format!("{}: ", file.display())),
            "{message}"
        );
        for needle in needles {
            assert!(message.contains(needle), "lacks {needle:?}: {message}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
