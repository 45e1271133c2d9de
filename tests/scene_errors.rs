//! Bad scene files get a clear error naming the file, the field and the fix; never a panic.
//! No GPU needed: these only parse and validate.

use std::path::{Path, PathBuf};

use vkshade::scene::{self, Scene};
use vkshade::shading::{ShadingMode, SpecularModel};
use vkshade::Error;

/// A camera that passes validation, for scenes whose fault lies elsewhere.
const CAMERA: &str = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n";

/// Mesh paths resolve against this (it need not exist: only the missing-mesh test reaches it).
fn base() -> &'static Path {
    Path::new("scenes")
}

fn parse(text: &str) -> vkshade::Result<Scene> {
    scene::parse(text, Path::new("bad.toml"), base())
}

/// The error's Display for a scene that must be rejected.
fn error(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("scene was accepted but must be rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts the scene is rejected with a message naming bad.toml and every one of `needles`.
#[track_caller]
fn assert_error(text: &str, needles: &[&str]) {
    let message = error(text);
    assert!(
        message.starts_with("bad.toml: "),
        "message does not start with the file name: {message}"
    );
    for needle in needles {
        assert!(
            message.contains(needle),
            "message lacks {needle:?}: {message}"
        );
    }
}

/// The valid camera plus `rest` (lights, objects, ...).
fn with_camera(rest: &str) -> String {
    format!("{CAMERA}{rest}")
}

/// A camera block with these fields (eye and target must be among them).
fn camera(fields: &str) -> String {
    format!("[camera]\n{fields}\n")
}

fn light(fields: &str) -> String {
    with_camera(&format!("[[lights]]\n{fields}\n"))
}

fn object(fields: &str) -> String {
    with_camera(&format!("[[objects]]\n{fields}\n"))
}

const SPHERE: &str = "shape = { kind = \"sphere\" }";

// ---- lights -------------------------------------------------------------------------------

#[test]
fn negative_attenuation() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\nattenuation = [1.0, -0.5, 0.0]"),
        &["lights[0].attenuation", "from 0 to 1e30"],
    );
}

#[test]
fn zero_attenuation() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]"),
        &["lights[0].attenuation", "use [1, 0, 0]"],
    );
}

#[test]
fn zero_length_directional_direction() {
    assert_error(
        &light("kind = \"directional\"\ndirection = [0, 0, 0]"),
        &["lights[0].direction", "zero-length", "non-zero vector"],
    );
}

#[test]
fn zero_length_spot_direction() {
    assert_error(
        &light("kind = \"spot\"\nposition = [0, 2, 0]\ndirection = [0.0, 0.0, 0.0]"),
        &["lights[0].direction", "zero-length", "non-zero vector"],
    );
}

#[test]
fn nan_in_light_position() {
    assert_error(
        &light("kind = \"point\"\nposition = [0.0, nan, 0.0]"),
        &["lights[0].position", "not finite", "ordinary numbers"],
    );
}

#[test]
fn inf_in_light_position() {
    assert_error(
        &light("kind = \"point\"\nposition = [inf, 0.0, 0.0]"),
        &["lights[0].position", "not finite", "ordinary numbers"],
    );
}

#[test]
fn negative_light_color_channel() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\ndiffuse = [1.0, -0.2, 1.0]"),
        &["lights[0].diffuse", "negative", "≥ 0"],
    );
}

#[test]
fn light_missing_position() {
    assert_error(
        &light("kind = \"point\""),
        &["lights[0].position", "required", "add position"],
    );
}

#[test]
fn spot_missing_direction() {
    assert_error(
        &light("kind = \"spot\"\nposition = [0, 2, 0]"),
        &["lights[0].direction", "required", "add direction"],
    );
}

#[test]
fn directional_light_with_position() {
    assert_error(
        &light("kind = \"directional\"\ndirection = [0, -1, 0]\nposition = [0, 5, 0]"),
        &["lights[0].position", "directional", "remove it"],
    );
}

#[test]
fn point_light_with_direction() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 5, 0]\ndirection = [0, -1, 0]"),
        &["lights[0].direction", "point", "remove it"],
    );
}

#[test]
fn spot_cutoff_200() {
    assert_error(
        &light("kind = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ncutoff_deg = 200.0"),
        &["lights[0].cutoff_deg", "200", "[0, 180]", "use e.g. 30"],
    );
}

#[test]
fn unknown_light_kind() {
    assert_error(
        &light("kind = \"area\"\nposition = [0, 2, 0]"),
        &["line 5", "area", "point", "directional", "spot"],
    );
}

#[test]
fn second_light_is_indexed() {
    let text = with_camera(
        "[[lights]]\nkind = \"point\"\nposition = [0, 1, 0]\n\
         [[lights]]\nkind = \"point\"\nposition = [0, 1, 0]\nattenuation = [0, 0, 0]\n",
    );
    assert_error(&text, &["lights[1].attenuation"]);
}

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
        &["camera.fov_y_deg", "(0, 180)", "use e.g. 45"],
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

// ---- materials ----------------------------------------------------------------------------

#[test]
fn nan_in_material() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ kd = [0.5, nan, 0.5] }}")),
        &["objects[0].material.kd", "not finite", "ordinary numbers"],
    );
}

#[test]
fn inf_in_material() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ ks = [inf, 0, 0] }}")),
        &["objects[0].material.ks", "not finite", "ordinary numbers"],
    );
}

#[test]
fn negative_material_color_channel() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ ka = [0.1, 0.1, -0.1] }}")),
        &[
            "objects[0].material.ka",
            "negative channel",
            "use values ≥ 0",
        ],
    );
}

#[test]
fn negative_background_channel() {
    assert_error(
        &with_camera("[image]\nbackground = [-1.0, 0.0, 0.0]\n"),
        &["image.background", "negative channel", "use values ≥ 0"],
    );
}

#[test]
fn negative_shininess() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ shininess = -3.0 }}")),
        &["objects[0].material.shininess", "-3", "≥ 0"],
    );
}

#[test]
fn nan_shininess() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ shininess = nan }}")),
        &["objects[0].material.shininess", "finite"],
    );
}

// ---- image --------------------------------------------------------------------------------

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
        &["line 5", "toon", "flat", "gouraud", "phong", "quadratic"],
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
    assert_eq!(scene.specular, SpecularModel::Phong);
    assert_eq!(scene.global_ambient, glam::DVec3::splat(0.1));
    assert_eq!(scene.background, glam::DVec3::ZERO);
    assert!(scene.objects.is_empty());
    assert!(scene.lights.is_empty());
}

#[test]
fn light_defaults_and_normalised_direction() {
    let scene = parse(&light("kind = \"directional\"\ndirection = [0, -2, 0]"))
        .unwrap_or_else(|e| panic!("{e}"));
    let l = &scene.lights[0];
    assert_eq!(l.diffuse, glam::DVec3::ONE);
    assert_eq!(l.specular, glam::DVec3::ONE);
    assert_eq!(l.ambient, glam::DVec3::ZERO);
    assert_eq!(
        (l.attenuation.a, l.attenuation.b, l.attenuation.c),
        (1.0, 0.0, 0.0)
    );
    match l.kind {
        vkshade::scene::LightKind::Directional { direction } => {
            assert_eq!(direction, glam::DVec3::NEG_Y)
        }
        ref other => panic!("expected a directional light, got {other:?}"),
    }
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
fn huge_direction_normalises_without_overflow() {
    let scene = parse(&light(
        "kind = \"directional\"\ndirection = [1e300, 1e300, 0.0]",
    ))
    .expect("a huge but finite direction is valid");
    let vkshade::scene::LightKind::Directional { direction } = scene.lights[0].kind else {
        panic!("not directional");
    };
    assert!((direction.length() - 1.0).abs() < 1e-12, "{direction}");
}

#[test]
fn eye_and_target_too_far_apart_is_rejected() {
    assert_error(
        &camera("eye = [-1e308, 0.0, 0.0]\ntarget = [1e308, 0.0, 0.0]"),
        &["camera.target", "too far"],
    );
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

// ---- the fuller classic model: Warn lights, depth cueing, overflow, materials --------------

const WARN: &str = "kind = \"warn\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]";

#[test]
fn warn_flap_min_not_below_max() {
    assert_error(
        &light(&format!("{WARN}\nflaps = {{ x = [1.0, -1.0] }}")),
        &["lights[0].flaps.x", "min < max"],
    );
}

#[test]
fn warn_flap_nan() {
    assert_error(
        &light(&format!("{WARN}\nflaps = {{ z = [nan, 1.0] }}")),
        &["lights[0].flaps.z", "min < max"],
    );
}

#[test]
fn warn_flap_unknown_axis() {
    assert_error(
        &light(&format!("{WARN}\nflaps = {{ w = [0, 1] }}")),
        &["unknown field `w`", "`x`"],
    );
}

#[test]
fn flaps_on_a_plain_spot() {
    assert_error(
        &light(
            "kind = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\nflaps = { x = [0, 1] }",
        ),
        &["lights[0].flaps", "kind = \"warn\""],
    );
}

#[test]
fn flaps_on_a_point_light() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 3, 0]\nflaps = { x = [0, 1] }"),
        &["lights[0].flaps", "remove it"],
    );
}

#[test]
fn warn_defaults_have_no_cone_and_no_flaps() {
    let scene = parse(&light(WARN)).expect("valid");
    let vkshade::scene::LightKind::Warn {
        cutoff_deg,
        exponent,
        flaps,
        ..
    } = scene.lights[0].kind
    else {
        panic!("not a Warn light: {:?}", scene.lights[0].kind);
    };
    assert_eq!((cutoff_deg, exponent), (180.0, 1.0));
    assert!(flaps.is_none());
    let scene = parse(&light(&format!("{WARN}\nflaps = {{ y = [-1, 2.5] }}"))).expect("valid");
    let vkshade::scene::LightKind::Warn { flaps, .. } = scene.lights[0].kind else {
        panic!("not a Warn light");
    };
    assert_eq!((flaps.lo.y, flaps.hi.y), (-1.0, 2.5));
    assert_eq!((flaps.lo.x, flaps.hi.z), (f64::NEG_INFINITY, f64::INFINITY));
}

#[test]
fn depth_cue_back_not_beyond_front() {
    assert_error(
        &with_camera("[depth_cue]\ncolor = [0, 0, 0]\nfront = 5.0\nback = 5.0"),
        &["depth_cue.back", "greater than depth_cue.front"],
    );
}

#[test]
fn depth_cue_scale_out_of_range() {
    assert_error(
        &with_camera("[depth_cue]\ncolor = [0, 0, 0]\nfront = 1\nback = 5\nback_scale = 1.5"),
        &["depth_cue.back_scale", "outside [0, 1]"],
    );
}

#[test]
fn depth_cue_missing_color() {
    assert_error(
        &with_camera("[depth_cue]\nfront = 1\nback = 5"),
        &["missing field `color`"],
    );
}

#[test]
fn unknown_overflow_mode() {
    assert_error(
        &with_camera("[shading]\noverflow = \"wrap\""),
        &["unknown variant `wrap`", "`clamp`", "`scale`"],
    );
}

#[test]
fn unknown_attenuation_form() {
    assert_error(
        &with_camera("[shading]\nattenuation = \"min\""),
        &["unknown variant `min`", "`clamped`"],
    );
}

#[test]
fn material_coefficient_given_twice() {
    assert_error(
        &object(&format!(
            "{SPHERE}\nmaterial = {{ color = [1, 0, 0], diffuse = 0.5, kd = [1, 1, 1] }}"
        )),
        &["objects[0].material.kd", "diffuse", "keep one"],
    );
}

#[test]
fn material_color_unused() {
    assert_error(
        &object(&format!(
            "{SPHERE}\nmaterial = {{ color = [1, 0, 0], ka = [0, 0, 0], kd = [1, 1, 1] }}"
        )),
        &["objects[0].material.color", "unused"],
    );
}

#[test]
fn material_negative_factor() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ specular = -0.3 }}")),
        &["objects[0].material.specular", "≥ 0"],
    );
}

#[test]
fn unknown_material_preset() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ preset = \"chrome\" }}")),
        &[
            "unknown variant `chrome`",
            "`matte`",
            "`glossy`",
            "`plastic`",
        ],
    );
}

/// Seed 000's example: color (1.0, 0.8, 0.0), factors 0.2 / 0.8 / 0.3.
#[test]
fn material_from_color_and_factors() {
    let scene = parse(&object(&format!(
        "{SPHERE}\nmaterial = {{ color = [1.0, 0.8, 0.0], ambient = 0.2, diffuse = 0.8, specular = 0.3, shininess = 1 }}"
    )))
    .expect("valid");
    let m = scene.objects[0].parts[0].material;
    let close =
        |a: glam::DVec3, b: [f64; 3]| (a - glam::DVec3::from(b)).abs().max_element() < 1e-15;
    assert!(close(m.ka, [0.2, 0.16, 0.0]), "{}", m.ka);
    assert!(close(m.kd, [0.8, 0.64, 0.0]), "{}", m.kd);
    assert!(close(m.ks, [0.3, 0.3, 0.3]), "{}", m.ks);
    assert_eq!(m.shininess, 1.0);
}

#[test]
fn material_presets_are_the_seed_table() {
    for (preset, ka, kd, ks, e) in [
        ("matte", 0.1, 1.0, 0.0, 1.0),
        ("glossy", 0.1, 0.0, 1.0, 500.0),
        ("plastic", 0.1, 0.5, 0.3, 10.0),
    ] {
        let scene = parse(&object(&format!(
            "{SPHERE}\nmaterial = {{ preset = \"{preset}\", color = [1.0, 0.5, 0.25], specular_color = [0.5, 1.0, 1.0], ke = [0.1, 0, 0] }}"
        )))
        .expect("valid");
        let m = scene.objects[0].parts[0].material;
        let od = glam::DVec3::new(1.0, 0.5, 0.25);
        let os = glam::DVec3::new(0.5, 1.0, 1.0);
        assert_eq!(m.ka, ka * od, "{preset} ka");
        assert_eq!(m.kd, kd * od, "{preset} kd");
        assert_eq!(m.ks, ks * os, "{preset} ks");
        assert_eq!(m.shininess, e, "{preset} e");
        assert_eq!(m.ke, glam::DVec3::new(0.1, 0.0, 0.0), "{preset} emission");
    }
}

#[test]
fn color_above_the_cap() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\ndiffuse = [1e7, 1, 1]"),
        &["lights[0].diffuse", "above 1e6", "at most 1e6"],
    );
}

#[test]
fn attenuation_above_the_cap() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\nattenuation = [1, 0, 1e31]"),
        &["lights[0].attenuation", "from 0 to 1e30"],
    );
}
