//! Property-based fuzzing of the glTF loader. The project rule: bad input gets a clear error,
//! never a panic.
//!
//! Inputs: a small valid glTF scene (an octahedron under two nodes, a camera, three lights, a
//! material) with one to three of its fields set to hostile or ordinary values (counts,
//! offsets, strides, component types, indices into other arrays, transforms, cones, wrong
//! JSON types), written as `.gltf`; and the same scene as `.glb` with random bytes
//! overwritten. Loading it as a scene's `[gltf]` must return a scene whose meshes, materials,
//! camera and lights are well formed, or a one-line error naming the scene file.
//!
//! Bounded for CI: `common::fuzz::CASES / 20` cases per test (`run_share`) (`VKSHADE_FUZZ_CASES` overrides
//! the base, as for the other fuzz tests; `PROPTEST_RNG_SEED` replays a run).

mod common;

use std::f64::consts::PI;

use proptest::prelude::*;
use proptest::sample::{select, Index};
use proptest::test_runner::TestCaseError;
use serde_json::{json, Value};

use vkshade::scene::{self, LightKind};

use common::fuzz::{check_material, check_mesh, run_share, Tally, TempDir};
use common::gltf_file::{write_glb, write_gltf, Buffer};

/// The scene every case starts from.
fn valid() -> (Value, Vec<u8>) {
    let positions: [[f32; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let indices: [u32; 24] = [
        0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5,
    ];
    let mut b = Buffer::default();
    let p = b.vec3(&positions);
    let n = b.vec3(&positions);
    let i = b.indices(&indices);
    let doc = b.document(json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 2, 3, 4]}],
        "nodes": [
            {"translation": [0.1, 0.2, 0.3], "rotation": [0.0, 0.38268343, 0.0, 0.92387953], "children": [1]},
            {"scale": [1.0, 2.0, 1.0], "mesh": 0},
            {"translation": [0.0, 0.0, 5.0], "camera": 0},
            {"translation": [2.0, 2.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
            {"rotation": [-0.38268343, 0.0, 0.0, 0.92387953], "children": [5, 6]},
            {"extensions": {"KHR_lights_punctual": {"light": 1}}},
            {"translation": [0.0, 3.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": 2}}}
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": 0, "mode": 4}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.4, 0.3, 1.0], "metallicFactor": 0.5, "roughnessFactor": 0.5}, "emissiveFactor": [0.0, 0.1, 0.0],
                       "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 2.0}}}],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100.0}}],
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "point", "color": [1.0, 1.0, 1.0], "intensity": 10.0 * PI},
            {"type": "directional", "intensity": 2.0},
            {"type": "spot", "intensity": 5.0, "range": 4.0, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}}
        ]}}
    }));
    (doc, b.bytes().to_vec())
}

/// Where a mutation lands: a JSON pointer to an object and the key it sets there.
const FIELDS: &[(&str, &str)] = &[
    ("/accessors/0", "count"),
    ("/accessors/0", "byteOffset"),
    ("/accessors/0", "componentType"),
    ("/accessors/0", "type"),
    ("/accessors/0", "bufferView"),
    ("/accessors/0", "normalized"),
    ("/accessors/1", "count"),
    ("/accessors/1", "componentType"),
    ("/accessors/2", "count"),
    ("/accessors/2", "componentType"),
    ("/accessors/2", "byteOffset"),
    ("/bufferViews/0", "byteOffset"),
    ("/bufferViews/0", "byteLength"),
    ("/bufferViews/0", "byteStride"),
    ("/bufferViews/1", "buffer"),
    ("/bufferViews/2", "byteLength"),
    ("/buffers/0", "byteLength"),
    ("/nodes/0", "translation"),
    ("/nodes/0", "rotation"),
    ("/nodes/0", "matrix"),
    ("/nodes/0", "children"),
    ("/nodes/1", "scale"),
    ("/nodes/1", "mesh"),
    ("/nodes/1", "children"),
    ("/nodes/2", "camera"),
    ("/nodes/2", "rotation"),
    ("/nodes/4", "scale"),
    ("/meshes/0/primitives/0", "mode"),
    ("/meshes/0/primitives/0", "indices"),
    ("/meshes/0/primitives/0", "material"),
    ("/meshes/0/primitives/0/attributes", "POSITION"),
    ("/meshes/0/primitives/0/attributes", "NORMAL"),
    ("/materials/0/pbrMetallicRoughness", "baseColorFactor"),
    ("/materials/0/pbrMetallicRoughness", "metallicFactor"),
    ("/materials/0/pbrMetallicRoughness", "roughnessFactor"),
    ("/materials/0", "emissiveFactor"),
    (
        "/materials/0/extensions/KHR_materials_emissive_strength",
        "emissiveStrength",
    ),
    ("/cameras/0", "type"),
    ("/cameras/0/perspective", "yfov"),
    ("/cameras/0/perspective", "znear"),
    ("/cameras/0/perspective", "zfar"),
    ("/cameras/0/perspective", "aspectRatio"),
    ("/extensions/KHR_lights_punctual/lights/0", "intensity"),
    ("/extensions/KHR_lights_punctual/lights/0", "color"),
    ("/extensions/KHR_lights_punctual/lights/0", "type"),
    ("/extensions/KHR_lights_punctual/lights/2", "range"),
    (
        "/extensions/KHR_lights_punctual/lights/2/spot",
        "innerConeAngle",
    ),
    (
        "/extensions/KHR_lights_punctual/lights/2/spot",
        "outerConeAngle",
    ),
    ("/scenes/0", "nodes"),
    ("", "scene"),
    ("", "extensionsRequired"),
];

fn hostile() -> BoxedStrategy<Value> {
    let fixed = select(vec![
        json!(0),
        json!(-1),
        json!(1),
        json!(2),
        json!(3),
        json!(7),
        json!(255),
        json!(4294967295u64),
        json!(18446744073709551615u64),
        json!(1e30),
        json!(-1e30),
        json!(1e-30),
        json!(0.5),
        json!(3.2),
        json!(5120),
        json!(5121),
        json!(5123),
        json!(5125),
        json!(5126),
        json!("VEC3"),
        json!("SCALAR"),
        json!("MAT4"),
        json!("spot"),
        json!("orthographic"),
        json!("x"),
        Value::Null,
        json!(true),
        json!([]),
        json!({}),
        json!([0, 0, 0]),
        json!([0, 0, 0, 0]),
        json!([0, 0, 0, 1]),
        json!([1e30, 1e30, 1e30]),
        json!([-1, 1, 1]),
        json!([1e20, 0, 0, 0]),
        json!([0, 1]),
        json!([6]),
        json!([0, 0]),
        json!(["KHR_draco_mesh_compression"]),
        json!([1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 1e30, 0, 0, 1]),
    ]);
    // Ordinary numbers and vectors too, so that many mutated files stay valid and exercise
    // what is accepted: transforms, factors, cones, counts within range.
    let small = -4.0f64..4.0;
    prop_oneof![
        3 => fixed,
        1 => any::<f64>().prop_map(|x| json!(x)),
        2 => small.clone().prop_map(|x| json!(x)),
        3 => (0u32..8).prop_map(|x| json!(x)),
        2 => prop::collection::vec(small.clone(), 3).prop_map(|v| json!(v)),
        2 => prop::collection::vec(small, 4).prop_map(|v| json!(v)),
    ]
    .boxed()
}

fn mutate(doc: &mut Value, (at, key): (&str, &str), value: Value) {
    if let Some(Value::Object(map)) = doc.pointer_mut(at) {
        map.insert(key.to_string(), value);
    }
}

/// Load `file` in `dir` as a scene's `[gltf]`; check what comes back.
fn check(dir: &std::path::Path, file: &str, tally: &Tally) -> Result<(), TestCaseError> {
    let toml = format!("[image]\nwidth = 8\nheight = 8\n\n[gltf]\nfile = \"{file}\"\n");
    let scene_path = dir.join("fuzz.toml");
    match scene::parse(&toml, &scene_path, dir) {
        Ok(scene) => {
            tally.add(true);
            for part in scene.objects.iter().flat_map(|o| &o.parts) {
                check_mesh(&part.mesh, true)?;
                check_material(&part.material)?;
                let m = part.material;
                for k in [m.ka, m.kd, m.ks, m.ke] {
                    prop_assert!(k.max_element() <= vkshade::material::MAX_COEFFICIENT);
                }
            }
            prop_assert!(scene.camera.problem().is_none());
            for light in &scene.lights {
                prop_assert!(light.diffuse.is_finite() && light.specular.is_finite());
                if let LightKind::Spot {
                    cutoff_deg,
                    inner_cutoff_deg,
                    ..
                } = light.kind
                {
                    prop_assert!(inner_cutoff_deg <= cutoff_deg && cutoff_deg <= 90.0);
                }
            }
        }
        Err(e) => {
            tally.add(false);
            let message = e.to_string();
            prop_assert!(
                message.starts_with(&*scene_path.to_string_lossy()),
                "{}",
                message
            );
            prop_assert!(!message.contains('\n'), "not one line: {}", message);
        }
    }
    Ok(())
}

/// A twentieth of the other fuzz tests' cases: each writes and parses a glTF file.
const SHARE: u32 = 20;

#[test]
fn hostile_fields_fail_cleanly_or_load_well_formed() {
    let dir = TempDir::new("gltf-fields");
    let tally = Tally::default();
    let (doc, bytes) = valid();
    // The starting point loads: every failure below is the mutation's.
    write_gltf(&dir.path().join("valid.gltf"), &doc, &bytes);
    check(dir.path(), "valid.gltf", &tally).unwrap();
    let strategy = prop::collection::vec((select(FIELDS), hostile()), 1..=3);
    run_share("gltf fields", SHARE, strategy, |mutations| {
        let mut doc = doc.clone();
        for (field, value) in mutations {
            mutate(&mut doc, field, value);
        }
        write_gltf(&dir.path().join("case.gltf"), &doc, &bytes);
        check(dir.path(), "case.gltf", &tally)
    });
    tally.report("gltf fields");
}

#[test]
fn overwritten_glb_bytes_fail_cleanly_or_load_well_formed() {
    let dir = TempDir::new("gltf-bytes");
    let tally = Tally::default();
    let (doc, bytes) = valid();
    let glb = dir.path().join("valid.glb");
    write_glb(&glb, &doc, &bytes);
    let original = std::fs::read(&glb).unwrap();
    check(dir.path(), "valid.glb", &tally).unwrap();
    let strategy = prop::collection::vec((any::<Index>(), any::<u8>()), 1..=8);
    run_share("glb bytes", SHARE, strategy, |writes| {
        let mut data = original.clone();
        for (at, byte) in writes {
            let i = at.index(data.len());
            data[i] = byte;
        }
        std::fs::write(dir.path().join("case.glb"), &data).unwrap();
        check(dir.path(), "case.glb", &tally)
    });
    tally.report("glb bytes");
}
