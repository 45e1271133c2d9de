//! glTF 2.0 input: files this test writes (checked against the TOML scene that says the same
//! thing, value by value and pixel by pixel), the Khronos sample models the repository ships
//! (assets/models/khronos), and broken files, which must fail with the file and the field.

mod common;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use glam::{DMat3, DQuat, DVec3, EulerRot};
use serde_json::{json, Value};
use vkshade::eye::EyeScene;
use vkshade::scene::{self, LightKind, Projection, Scene};
use vkshade::shading::ShadingMode;

use common::gltf_file::{write_glb, write_gltf, Buffer};

const SEGMENTS: u32 = 24;
const RINGS: u32 = 12;
const ROTATE_DEG: [f64; 3] = [20.0, 30.0, 10.0];
const TRANSLATE: [f64; 3] = [0.3, -0.2, 0.1];
const SCALE: [f64; 3] = [1.2, 0.8, 1.0];
const EYE: [f64; 3] = [0.0, 0.6, 4.5];
const CAMERA_TILT_DEG: f64 = -8.0;
const YFOV_RAD: f64 = 0.7;
const POINT_AT: [f64; 3] = [2.0, 3.0, 2.0];
const SUN_TRAVELS: [f64; 3] = [-0.4, -0.6, -0.7];
const SPOT_AT: [f64; 3] = [-2.0, 2.5, 1.5];
const SPOT_CONES_RAD: [f64; 2] = [0.15, 0.35];
const BASE: [f64; 3] = [0.7, 0.3, 0.2];
const METALLIC: f64 = 0.25;
const ROUGHNESS: f64 = 0.45;
const EMISSIVE: [f64; 3] = [0.02, 0.01, 0.0];

fn quat(q: DQuat) -> [f64; 4] {
    q.to_array()
}

fn aim(from: DVec3, to: DVec3) -> DQuat {
    DQuat::from_rotation_arc(DVec3::NEG_Z, (to - from).normalize())
}

/// The twin scene as glTF: a sphere under a translated, rotated parent and a scaled child,
/// a camera, a point, a directional and a spot light, one metal-rough material.
fn twin_gltf() -> (Value, Vec<u8>) {
    let sphere = vkshade::mesh::sphere(SEGMENTS, RINGS);
    let mut b = Buffer::default();
    let positions = b.vec3(&sphere.positions);
    let normals = b.vec3(&sphere.normals);
    let indices = b.indices(&sphere.indices);
    let [rx, ry, rz] = ROTATE_DEG.map(f64::to_radians);
    let rotation = DQuat::from_euler(EulerRot::XYZ, rx, ry, rz);
    let sun = DVec3::from_array(SUN_TRAVELS);
    let doc = b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 2, 3, 4, 5]}],
        "nodes": [
            {"name": "parent", "translation": TRANSLATE, "rotation": quat(rotation), "children": [1]},
            {"name": "ball", "scale": SCALE, "mesh": 0},
            {"name": "eye", "translation": EYE, "rotation": quat(DQuat::from_rotation_x(CAMERA_TILT_DEG.to_radians())), "camera": 0},
            {"name": "bulb", "translation": POINT_AT, "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"name": "sun", "rotation": quat(DQuat::from_rotation_arc(DVec3::NEG_Z, sun.normalize())), "extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"name": "spot", "translation": SPOT_AT, "rotation": quat(aim(DVec3::from_array(SPOT_AT), DVec3::ZERO)), "extensions": {"KHR_lights_punctual": {"light": 2}}}
        ],
        "meshes": [{"name": "ball", "primitives": [{"attributes": {"POSITION": positions, "NORMAL": normals}, "indices": indices, "material": 0}]}],
        "materials": [{"name": "copperish", "pbrMetallicRoughness": {"baseColorFactor": [BASE[0], BASE[1], BASE[2], 1.0], "metallicFactor": METALLIC, "roughnessFactor": ROUGHNESS}, "emissiveFactor": EMISSIVE}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": YFOV_RAD, "aspectRatio": 4.0 / 3.0, "znear": 0.1, "zfar": 50.0}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 0.9, 0.8], "intensity": 6.0 * PI},
            {"type": "directional", "color": [0.3, 0.3, 0.4], "intensity": PI},
            {"type": "spot", "color": [1.0, 1.0, 1.0], "intensity": 8.0 * PI, "range": 10.0,
             "spot": {"innerConeAngle": SPOT_CONES_RAD[0], "outerConeAngle": SPOT_CONES_RAD[1]}}
        ]}}
    }));
    (doc, b.bytes().to_vec())
}

const IMAGE: &str = "[image]\nwidth = 160\nheight = 120\n\n[shading]\nspecular = \"blinn\"\n";

/// The same scene in vkshade's own TOML, every number written out by the rules README.md
/// states (material: kd = base·(1 − m), ks = 0.04·(1 − m) + base·m, ka = kd + ks,
/// e = 2/α² − 2 with α = roughness²; lights: color · intensity / π, 1/d² falloff).
fn twin_toml() -> String {
    let tilt = DQuat::from_rotation_x(CAMERA_TILT_DEG.to_radians());
    let eye = DVec3::from_array(EYE);
    let target = eye + tilt * DVec3::NEG_Z;
    let up = tilt * DVec3::Y;
    let base = DVec3::from_array(BASE);
    let kd = base * (1.0 - METALLIC);
    let ks = DVec3::splat(0.04 * (1.0 - METALLIC)) + base * METALLIC;
    let ka = kd + ks;
    let shininess = 2.0 / ROUGHNESS.powi(4) - 2.0;
    let spot_dir = (DVec3::ZERO - DVec3::from_array(SPOT_AT)).normalize();
    let v = |v: DVec3| format!("[{}, {}, {}]", v.x, v.y, v.z);
    format!(
        "{IMAGE}
[camera]
eye = {eye}
target = {target}
up = {up}
fov_y_deg = {fov}
near = 0.1
far = 50.0

[[objects]]
shape = {{ kind = \"sphere\", segments = {SEGMENTS}, rings = {RINGS} }}
translate = {translate:?}
rotate_deg = {rotate:?}
scale = {scale:?}
material = {{ ka = {ka}, kd = {kd}, ks = {ks}, ke = {ke:?}, shininess = {shininess} }}

[[lights]]
kind = \"point\"
position = {point:?}
diffuse = [6.0, 5.4, 4.8]
specular = [6.0, 5.4, 4.8]
attenuation = [0.0, 0.0, 1.0]

[[lights]]
kind = \"directional\"
direction = {sun:?}
diffuse = [0.3, 0.3, 0.4]
specular = [0.3, 0.3, 0.4]

[[lights]]
kind = \"spot\"
position = {spot:?}
direction = {spot_dir}
cutoff_deg = {outer}
inner_cutoff_deg = {inner}
exponent = 0.0
diffuse = [8.0, 8.0, 8.0]
specular = [8.0, 8.0, 8.0]
attenuation = [0.0, 0.0, 1.0]
",
        eye = v(eye),
        target = v(target),
        up = v(up),
        fov = YFOV_RAD.to_degrees(),
        translate = TRANSLATE,
        rotate = ROTATE_DEG,
        scale = SCALE,
        ka = v(ka),
        kd = v(kd),
        ks = v(ks),
        ke = EMISSIVE,
        point = POINT_AT,
        sun = SUN_TRAVELS,
        spot = SPOT_AT,
        spot_dir = v(spot_dir),
        outer = SPOT_CONES_RAD[1].to_degrees(),
        inner = SPOT_CONES_RAD[0].to_degrees(),
    )
}

fn folder() -> tempfile::TempDir {
    common::temp_folder("gltf")
}

/// Write `toml` as scene.toml in `dir` and load it as the CLI does.
fn load(dir: &Path, toml: &str) -> vkshade::Result<Scene> {
    let path = dir.join("scene.toml");
    std::fs::write(&path, toml).unwrap();
    scene::load(&path)
}

fn close(a: DVec3, b: DVec3, tolerance: f64) -> bool {
    (a - b).abs().max_element() <= tolerance * (1.0 + a.abs().max_element())
}

#[track_caller]
fn assert_close(what: &str, a: DVec3, b: DVec3, tolerance: f64) {
    assert!(close(a, b, tolerance), "{what}: {a} against {b}");
}

fn written_twin(dir: &Path) -> (Scene, Scene) {
    let (doc, bytes) = twin_gltf();
    write_gltf(&dir.join("twin.gltf"), &doc, &bytes);
    let from_gltf = load(dir, &format!("{IMAGE}\n[gltf]\nfile = \"twin.gltf\"\n"))
        .unwrap_or_else(|e| panic!("{e}"));
    let from_toml = common::scene_from(&twin_toml(), None);
    (from_gltf, from_toml)
}

/// Every value the glTF scene yields equals its TOML twin's: the camera's view, each light,
/// the material, and every vertex and normal in world space.
#[test]
fn a_written_gltf_is_the_scene_its_toml_twin_describes() {
    let dir = folder();
    let (g, t) = written_twin(dir.path());

    let (vg, vt) = (g.camera.view(), t.camera.view());
    for c in 0..4 {
        assert_close(
            "camera view column",
            vg.col(c).truncate(),
            vt.col(c).truncate(),
            1e-6,
        );
    }
    assert_eq!(g.camera.projection, Projection::Perspective);
    assert!((g.camera.fov_y_deg - t.camera.fov_y_deg).abs() < 1e-5);
    assert!((g.camera.near - 0.1).abs() < 1e-7 && (g.camera.far - 50.0).abs() < 1e-5);

    assert_eq!(g.lights.len(), 3);
    for (a, b) in g.lights.iter().zip(&t.lights) {
        assert_close("light diffuse", a.diffuse, b.diffuse, 1e-6);
        assert_close("light specular", a.specular, b.specular, 1e-6);
        assert_eq!(a.ambient, DVec3::ZERO);
        assert_eq!(
            (a.attenuation.a, a.attenuation.b),
            (b.attenuation.a, b.attenuation.b)
        );
        match (a.kind, b.kind) {
            (LightKind::Point { position: p }, LightKind::Point { position: q }) => {
                assert_close("point position", p, q, 1e-6)
            }
            (LightKind::Directional { direction: p }, LightKind::Directional { direction: q }) => {
                assert_close("sun direction", p, q, 1e-6)
            }
            (
                LightKind::Spot {
                    position: p,
                    direction: d,
                    cutoff_deg: c,
                    inner_cutoff_deg: i,
                    exponent: e,
                },
                LightKind::Spot {
                    position: q,
                    direction: f,
                    cutoff_deg: c2,
                    inner_cutoff_deg: i2,
                    exponent: e2,
                },
            ) => {
                assert_close("spot position", p, q, 1e-6);
                assert_close("spot direction", d, f, 1e-6);
                assert!((c - c2).abs() < 1e-5 && (i - i2).abs() < 1e-5 && e == e2);
            }
            other => panic!("light kinds differ: {other:?}"),
        }
    }

    let (mg, mt) = (
        g.objects[0].parts[0].material,
        t.objects[0].parts[0].material,
    );
    for (what, a, b) in [
        ("ka", mg.ka, mt.ka),
        ("kd", mg.kd, mt.kd),
        ("ks", mg.ks, mt.ks),
        ("ke", mg.ke, mt.ke),
    ] {
        assert_close(what, a, b, 1e-6);
    }
    assert!(
        (mg.shininess - mt.shininess).abs() < 1e-4 * mt.shininess,
        "{} vs {}",
        mg.shininess,
        mt.shininess
    );

    // The glTF's vertices are placed by their nodes; the twin's by its object transform.
    let (pg, pt) = (&g.objects[0].parts[0].mesh, &t.objects[0].parts[0].mesh);
    assert_eq!(g.objects[0].transform, glam::DMat4::IDENTITY);
    assert_eq!(
        (pg.positions.len(), pg.indices.len()),
        (pt.positions.len(), pt.indices.len())
    );
    assert_eq!(
        pg.indices, pt.indices,
        "no mirroring node: the winding is kept"
    );
    let to_world = t.objects[0].transform;
    let carry = DMat3::from_mat4(to_world).inverse().transpose();
    let f = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
    for k in 0..pg.positions.len() {
        assert_close(
            "vertex",
            f(pg.positions[k]),
            to_world.transform_point3(f(pt.positions[k])),
            1e-6,
        );
        assert_close(
            "normal",
            f(pg.normals[k]),
            (carry * f(pt.normals[k])).normalize(),
            1e-5,
        );
    }
}

/// The glTF scene renders as its twin, under validation, in every mode, and agrees with the
/// f64 reference of itself.
#[test]
fn a_written_gltf_renders_as_its_toml_twin() {
    let dir = folder();
    let (g, t) = written_twin(dir.path());
    let ctx = common::context();
    let modes = [ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong];
    let fg = common::render_with(&ctx, &g, &modes);
    let ft = common::render_with(&ctx, &t, &modes);
    let eye = EyeScene::new(&g);
    for ((a, b), mode) in fg.iter().zip(&ft).zip(modes) {
        let (coverage, mean) = common::coverage_and_mean(a);
        assert!(
            coverage > 0.1 && mean > 0.05,
            "{mode:?}: coverage {coverage}, mean {mean}: nearly empty or black"
        );
        common::save(a, &format!("gltf-twin-{}", mode.name()));
        let differ = a
            .pixels
            .iter()
            .zip(&b.pixels)
            .filter(|(p, q)| (0..4).any(|c| (p[c] - q[c]).abs() > 1.5 / 255.0))
            .count();
        // Baked f32 vertices against a transform applied on the GPU: the same surface to
        // rounding, so at most a few silhouette pixels flip coverage.
        eprintln!("{mode:?}: {differ} pixels differ from the twin by more than 1.5 steps");
        assert!(
            differ <= 8,
            "{mode:?}: {differ} pixels differ by more than 1.5 steps from the TOML twin"
        );
        common::assert_agrees(
            &eye,
            a,
            mode,
            3,
            1.0 / 1024.0,
            &format!("gltf-twin-{}", mode.name()),
        );
    }
}

/// A `.glb` named by an object is that object's geometry, placed by the object's transform;
/// its cameras and lights are not taken.
#[test]
fn a_glb_object_is_placed_by_the_scene_and_lends_no_camera_or_lights() {
    let dir = folder();
    let (doc, bytes) = twin_gltf();
    write_glb(&dir.path().join("twin.glb"), &doc, &bytes);
    write_gltf(&dir.path().join("twin.gltf"), &doc, &bytes);
    let toml = |mesh: &str| {
        common::scene_text::with_camera(&format!(
            "[[objects]]\nmesh = \"{mesh}\"\ntranslate = [1.0, 0.0, 0.0]\n"
        ))
    };
    let glb = load(dir.path(), &toml("twin.glb")).unwrap_or_else(|e| panic!("{e}"));
    let gltf = load(dir.path(), &toml("twin.gltf")).unwrap_or_else(|e| panic!("{e}"));
    assert!(glb.lights.is_empty(), "an object's file lends no lights");
    assert_eq!(glb.objects[0].transform.w_axis.truncate(), DVec3::X);
    assert_eq!(
        glb.objects[0].parts[0].mesh, gltf.objects[0].parts[0].mesh,
        ".glb and .gltf hold the same data"
    );
    assert_eq!(glb.objects[0].parts[0].name, "ball");
}

/// `render model.glb` renders it as a scene: its camera and lights (a headlight where it has
/// none), the scene file's defaults for the rest.
#[test]
fn render_takes_a_gltf_file_as_the_scene() {
    let dir = folder();
    let (doc, bytes) = twin_gltf();
    write_glb(&dir.path().join("twin.glb"), &doc, &bytes);
    let out = common::run_render(dir.path(), &["twin.glb", "--validate", "-o", "twin.png"]);
    common::assert_ok(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("range 10 is ignored"),
        "the spot's range is warned about:\n{err}"
    );
    let img = image::open(dir.path().join("twin.png")).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (640, 480));
    assert!(
        img.pixels().filter(|p| p.0.iter().any(|&c| c > 40)).count() > 10_000,
        "nearly black"
    );

    let box_scene =
        scene::load(&common::manifest_dir().join("assets/models/khronos/Box/Box.gltf")).unwrap();
    assert_eq!(box_scene.lights.len(), 1, "a headlight");
    assert!(
        matches!(box_scene.lights[0].kind, LightKind::Directional { direction } if close(direction, DVec3::NEG_Z, 1e-12))
    );
}

fn khronos(model: &str) -> PathBuf {
    let path = common::manifest_dir().join(format!("assets/models/khronos/{model}/{model}.gltf"));
    assert!(
        path.is_file(),
        "{} is missing: it is part of the repository",
        path.display()
    );
    assert!(
        path.with_file_name("LICENSE.md").is_file(),
        "{model} ships without its licence"
    );
    path
}

/// The Khronos samples: Box (a parent node's matrix turns it, metal-rough defaults), Cameras
/// (a perspective and an orthographic camera, no normals) and SimpleMeshes (one mesh in two
/// nodes), each read as the file says and rendered validation-clean.
#[test]
fn the_khronos_samples_load_as_their_files_say_and_render_clean() {
    let dir = folder();
    let scene_for = |model: &str, extra: &str| {
        let path = khronos(model);
        load(
            dir.path(),
            &format!("[image]\nwidth = 96\nheight = 96\n\n[gltf]\nfile = {:?}\nheadlight = true\n{extra}", path.display().to_string()),
        )
        .unwrap_or_else(|e| panic!("{model}: {e}"))
    };

    let b = scene_for("Box", "");
    let part = &b.objects[0].parts[0];
    assert_eq!(
        (part.mesh.triangle_count(), part.mesh.positions.len()),
        (12, 24)
    );
    // No metallic or roughness factor: glTF's defaults 1 and 1, a rough metal.
    assert_eq!(part.material.kd, DVec3::ZERO);
    assert_close("Box ks", part.material.ks, DVec3::new(0.8, 0.0, 0.0), 1e-6);
    assert_eq!(part.material.shininess, 1.0);
    // The root's matrix turns +y into −z: a face whose file normal is +y now faces −z.
    let f = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
    for (p, n) in part.mesh.positions.iter().zip(&part.mesh.normals) {
        assert!((f(*p).abs().max_element() - 0.5).abs() < 1e-6);
        assert!((f(*n).length() - 1.0).abs() < 1e-6);
    }
    assert!(part
        .mesh
        .normals
        .iter()
        .any(|n| close(f(*n), DVec3::NEG_Z, 1e-6)));

    let c = scene_for("Cameras", "");
    assert_eq!(c.camera.projection, Projection::Perspective);
    assert_close("Cameras eye", c.camera.eye, DVec3::new(0.5, 0.5, 3.0), 1e-6);
    assert!((c.camera.fov_y_deg - 0.7f64.to_degrees()).abs() < 1e-4);
    let ortho = scene_for("Cameras", "camera = 1\n");
    assert_eq!(
        ortho.camera.projection,
        Projection::Orthographic { height: 2.0 }
    );
    // No NORMAL: generated, the square's face normal turned by its node's rotation.
    let q = DQuat::from_xyzw(-0.383, 0.0, 0.0, 0.92375).normalize();
    for n in &c.objects[0].parts[0].mesh.normals {
        assert_close("generated normal", f(*n), q * DVec3::Z, 1e-4);
    }

    let s = scene_for("SimpleMeshes", "");
    let parts = &s.objects[0].parts;
    assert_eq!(parts.len(), 2, "one mesh used by two nodes is two parts");
    for (a, b) in parts[0].mesh.positions.iter().zip(&parts[1].mesh.positions) {
        assert_close("instance offset", f(*b) - f(*a), DVec3::X, 1e-6);
    }

    let ctx = common::context();
    for (name, scene) in [
        ("Box", &b),
        ("Cameras", &c),
        ("Cameras-ortho", &ortho),
        ("SimpleMeshes", &s),
    ] {
        let frames = common::render_with(&ctx, scene, &ShadingMode::ALL);
        for (frame, mode) in frames.iter().zip(ShadingMode::ALL) {
            let (coverage, mean) = common::coverage_and_mean(frame);
            assert!(
                coverage > 0.02 && mean > 0.02,
                "{name} {mode:?}: coverage {coverage}, mean {mean}"
            );
        }
        common::save(&frames[2], &format!("gltf-khronos-{name}"));
    }
}

/// Normals: `source = "generate"` replaces the file's; a mirroring node turns the winding back
/// so front faces stay counter-clockwise, and carries the normals with it.
#[test]
fn generated_normals_and_a_mirroring_node() {
    let dir = folder();
    let (mut doc, bytes) = twin_gltf();
    doc["nodes"][1]["scale"] = json!([-1.0, 1.0, 1.0]);
    write_gltf(&dir.path().join("mirror.gltf"), &doc, &bytes);
    let s = load(
        dir.path(),
        &format!("{IMAGE}\n[gltf]\nfile = \"mirror.gltf\"\n"),
    )
    .unwrap();
    let m = &s.objects[0].parts[0].mesh;
    let f = |k: usize| DVec3::from_array(m.positions[k].map(f64::from));
    let mut agree = 0;
    for t in 0..m.triangle_count() {
        let [a, b, c] = m.triangle(t);
        let face = (f(b) - f(a)).cross(f(c) - f(a));
        let n = DVec3::from_array(m.normals[a].map(f64::from));
        agree += (face.dot(n) > 0.0) as usize;
    }
    assert_eq!(
        agree,
        m.triangle_count(),
        "every face winds counter-clockwise about its normals"
    );

    let generated = load(
        dir.path(),
        &format!("{IMAGE}\n[gltf]\nfile = \"mirror.gltf\"\nnormals = {{ source = \"generate\", crease_deg = 1.0 }}\n"),
    )
    .unwrap();
    let g = &generated.objects[0].parts[0].mesh;
    assert!(
        g.positions.len() > m.positions.len(),
        "a 1° crease splits every vertex of the sphere"
    );
}

/// A file's overrides from the scene: part_materials by the node's name, light_scale.
#[test]
fn the_scene_overrides_a_part_and_scales_the_lights() {
    let dir = folder();
    let (doc, bytes) = twin_gltf();
    write_gltf(&dir.path().join("twin.gltf"), &doc, &bytes);
    let s = load(
        dir.path(),
        &format!("{IMAGE}\n[gltf]\nfile = \"twin.gltf\"\nlight_scale = 0.5\npart_materials.ball = {{ kd = [0.0, 1.0, 0.0] }}\n"),
    )
    .unwrap();
    assert_eq!(s.objects[0].parts[0].material.kd, DVec3::Y);
    assert_close(
        "scaled point light",
        s.lights[0].diffuse,
        DVec3::new(3.0, 2.7, 2.4),
        1e-6,
    );
}

/// Broken or unsupported files fail with the scene file, the field and the fix; none panics.
#[test]
fn broken_gltf_files_fail_with_the_file_and_the_field() {
    let dir = folder();
    let d = dir.path();
    let (doc, bytes) = twin_gltf();
    let scene = |file: &str| format!("{IMAGE}\n[gltf]\nfile = \"{file}\"\n");
    let case = |name: &str, doc: &Value, bytes: &[u8], needles: &[&str]| {
        write_gltf(&d.join(name), doc, bytes);
        let e = load(d, &scene(name))
            .err()
            .unwrap_or_else(|| panic!("{name} loaded"))
            .to_string();
        for n in needles.iter().chain(&["scene.toml", "gltf.file", name]) {
            assert!(e.contains(n), "{name}: {n:?} not in: {e}");
        }
    };
    case(
        "short.gltf",
        &doc,
        &bytes[..bytes.len() / 2],
        &["fewer than its byteLength"],
    );

    let mut past = doc.clone();
    past["accessors"][0]["count"] = json!(1_000_000);
    case(
        "past.gltf",
        &past,
        &bytes,
        &["primitives[0]", "accessor 0", "reaches past its buffer"],
    );

    let mut index = bytes.clone();
    let at = doc["bufferViews"][2]["byteOffset"].as_u64().unwrap() as usize;
    index[at..at + 4].copy_from_slice(&99_999u32.to_le_bytes());
    case(
        "index.gltf",
        &doc,
        &index,
        &["primitives[0]", "holds 99999", "past its"],
    );

    let mut draco = doc.clone();
    draco["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    draco["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    case(
        "draco.gltf",
        &draco,
        &bytes,
        &[
            "requires the extension KHR_draco_mesh_compression",
            "export",
        ],
    );

    let mut cycle = doc.clone();
    cycle["nodes"][1]["children"] = json!([0]);
    case("cycle.gltf", &cycle, &bytes, &["reached twice"]);

    let mut quantized = doc.clone();
    quantized["accessors"][0]["componentType"] = json!(5123);
    case(
        "quantized.gltf",
        &quantized,
        &bytes,
        &["POSITION", "not float VEC3"],
    );

    let mut wide = doc.clone();
    wide["extensions"]["KHR_lights_punctual"]["lights"][2]["spot"]["innerConeAngle"] = json!(0.5);
    case(
        "cones.gltf",
        &wide,
        &bytes,
        &["lights[2]", "innerConeAngle < outerConeAngle"],
    );

    let mut missing = doc.clone();
    missing["buffers"][0]["uri"] = json!("nowhere.bin");
    std::fs::write(
        d.join("missing.gltf"),
        serde_json::to_vec(&missing).unwrap(),
    )
    .unwrap();
    let e = load(d, &scene("missing.gltf")).unwrap_err().to_string();
    assert!(
        e.contains("buffers[0].uri")
            && e.contains("nowhere.bin")
            && e.contains("relative to the glTF"),
        "{e}"
    );

    std::fs::write(d.join("text.gltf"), "not json").unwrap();
    let e = load(d, &scene("text.gltf")).unwrap_err().to_string();
    assert!(e.contains("cannot be read as glTF 2.0"), "{e}");

    write_gltf(&d.join("twin.gltf"), &doc, &bytes);
    let e = load(d, &format!("{}camera = 7\n", scene("twin.gltf")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("gltf.camera") && e.contains("use one of 0"),
        "{e}"
    );
    let both =
        common::scene_text::with_camera(&scene("twin.gltf").replace(IMAGE, "")) + "camera = 0\n";
    let e = load(d, &both).unwrap_err().to_string();
    assert!(
        e.contains("gltf.camera") && e.contains("[camera] replaces"),
        "{e}"
    );
    let e = load(d, &scene("teapot.obj")).unwrap_err().to_string();
    assert!(
        e.contains("gltf.file") && e.contains("not a glTF file") && e.contains("[[objects]]"),
        "{e}"
    );
    let e = load(d, "[image]\nwidth = 10\n").unwrap_err().to_string();
    assert!(
        e.contains("missing field `camera`") && e.contains("[gltf]"),
        "{e}"
    );
}

/// Strips and fans are unrolled into triangles, points and lines are dropped with a warning,
/// a primitive without indices uses its vertices in order, and KHR_materials_emissive_strength
/// multiplies the emission.
#[test]
fn primitive_modes_and_emissive_strength() {
    let dir = folder();
    let quad: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut b = Buffer::default();
    let p = b.vec3(&quad);
    let strip = b.indices(&[0, 1, 3, 2]);
    let prim = |mode: u32, indices: Option<usize>| {
        let mut v = json!({"attributes": {"POSITION": p}, "mode": mode, "material": 0});
        if let Some(i) = indices {
            v["indices"] = json!(i);
        }
        v
    };
    let doc = b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "quads", "mesh": 0}],
        "meshes": [{"primitives": [prim(6, None), prim(5, Some(strip)), prim(0, None)]}],
        "materials": [{"emissiveFactor": [0.1, 0.2, 0.0],
                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 5.0}}}],
        "extensionsUsed": ["KHR_materials_emissive_strength"]
    }));
    write_gltf(&dir.path().join("modes.gltf"), &doc, b.bytes());
    let s = load(
        dir.path(),
        &common::scene_text::with_camera("[[objects]]\nmesh = \"modes.gltf\"\n"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let parts = &s.objects[0].parts;
    assert_eq!(parts.len(), 2, "the points primitive is dropped");
    assert_eq!(
        (parts[0].name.as_str(), parts[1].name.as_str()),
        ("quads.0", "quads.1")
    );
    let f = |v: [f32; 3]| DVec3::from_array(v.map(f64::from));
    for part in parts {
        assert_eq!(part.mesh.triangle_count(), 2);
        for n in &part.mesh.normals {
            assert_close("a counter-clockwise quad faces +z", f(*n), DVec3::Z, 1e-6);
        }
        assert_close("ke", part.material.ke, DVec3::new(0.5, 1.0, 0.0), 1e-6);
    }
}

/// Buffers are counted against the memory budget before they are read: a 3 GiB buffer (a
/// sparse file, so instant) under `--max-memory 1G` is refused without reading it.
#[test]
fn a_buffer_over_the_memory_budget_is_refused_before_it_is_read() {
    let dir = folder();
    let (mut doc, _) = twin_gltf();
    let big = std::fs::File::create(dir.path().join("big.bin")).unwrap();
    big.set_len(3 << 30).unwrap();
    doc["buffers"][0] = json!({"uri": "big.bin", "byteLength": 3u64 << 30});
    std::fs::write(
        dir.path().join("big.gltf"),
        serde_json::to_vec(&doc).unwrap(),
    )
    .unwrap();
    let start = std::time::Instant::now();
    let out = common::run_render(
        dir.path(),
        &["big.gltf", "--max-memory", "1G", "-o", "x.png"],
    );
    let err = common::assert_fails(&out);
    assert!(
        err.contains("1.0 GiB (--max-memory)") && err.contains("gltf.file"),
        "{err}"
    );
    assert!(
        start.elapsed().as_secs() < 20,
        "took {:?}: was the buffer read?",
        start.elapsed()
    );
    assert!(!dir.path().join("x.png").exists());
}

/// KHR_materials_unlit: the base colour is all there is, whatever the lights (ke = base,
/// ka = kd = ks = 0); required, it is read rather than refused.
#[test]
fn an_unlit_material_is_its_base_colour() {
    let dir = folder();
    let (mut doc, bytes) = twin_gltf();
    doc["materials"][0]["extensions"] = json!({"KHR_materials_unlit": {}});
    doc["extensionsUsed"] = json!(["KHR_lights_punctual", "KHR_materials_unlit"]);
    doc["extensionsRequired"] = json!(["KHR_materials_unlit"]);
    write_gltf(&dir.path().join("unlit.gltf"), &doc, &bytes);
    let s = load(
        dir.path(),
        &format!("{IMAGE}\n[gltf]\nfile = \"unlit.gltf\"\n"),
    )
    .unwrap();
    let m = s.objects[0].parts[0].material;
    assert_eq!((m.ka, m.kd, m.ks), (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO));
    assert_close("ke", m.ke, DVec3::from_array(BASE), 1e-6);
    let frame = &common::render(&s, &[ShadingMode::Phong])[0];
    let covered: Vec<_> = frame.pixels.iter().filter(|p| p[3] > 0.5).collect();
    assert!(covered.len() > 1000);
    for p in covered {
        let got = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        assert_close("an unlit pixel", got, DVec3::from_array(BASE), 1e-5);
    }
}
