//! Property-based fuzzing of the scene parser and the OBJ/MTL loader. The project rule: bad
//! input gets a clear error, never a panic.
//!
//! * Scene text: arbitrary strings (control characters included), lossy UTF-8 of random bytes,
//!   TOML-ish token soup, line-level mutations of the shipped scenes (delete, duplicate, swap,
//!   truncate, numbers replaced by extremes, values replaced by wrong types) and generated
//!   `[[objects]]` / `[[lights]]` arrays. `parse` must return Ok or Err; an Err names
//!   `fuzz.toml` first and is one short line; an Ok scene holds only finite numbers.
//! * OBJ/MTL files: random `v`/`vn`/`vt`/`f` lines (indices in and out of range, negative,
//!   huge, garbage), objects, groups and `mtllib`/`usemtl` lines naming present, missing or
//!   random MTL files with garbage values. `load_obj` must return Ok with a well-formed mesh or
//!   an Err naming the file.
//!
//! Generated tessellation counts are capped at 512: the parser accepts far larger ones, which
//! would make one case take seconds and gigabytes.
//!
//! Bounded for CI: each test runs a fixed number of cases ([`CASES`]; about 25 s for the whole
//! file in the debug test profile on 2 cores). Set `VKSHADE_FUZZ_CASES=N` to run N cases per test instead, and
//! `PROPTEST_RNG_SEED=S` to replay a run. Failure persistence is off, so nothing is written
//! into the source tree; a failure prints its shrunk input.

use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use proptest::sample::{select, Index};
use proptest::test_runner::{TestCaseError, TestRunner};

use vkshade::mesh::{self, Mesh};
use vkshade::scene::{self, LightKind, Material, Scene};

// ---------------------------------------------------------------------------------------------
// Harness

/// Cases per test by default: about 25 s for the whole file in the debug test profile on 2 cores
/// (per test 2 to 13 s; the OBJ test, writing files, is the slowest at about 0.17 ms a case).
const CASES: u32 = 80_000;

/// [`CASES`] cases per test, or `VKSHADE_FUZZ_CASES` where set; no failure persistence.
fn config() -> ProptestConfig {
    let cases = match std::env::var("VKSHADE_FUZZ_CASES") {
        Ok(n) => n
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("VKSHADE_FUZZ_CASES={n:?} is not a whole number")),
        Err(_) => CASES,
    };
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Run `test` on [`config`]'s number of values of `strategy`, panicking with the shrunk input
/// on failure.
fn run<S>(name: &str, strategy: S, test: impl Fn(S::Value) -> Result<(), TestCaseError>)
where
    S: Strategy,
    S::Value: Debug,
{
    let mut runner = TestRunner::new(config());
    if let Err(e) = runner.run(&strategy, test) {
        panic!("{name}: {e}");
    }
}

/// A folder of its own under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("vkshade-fuzz-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("create temp folder");
        TempDir(dir)
    }

    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Counts of accepted and rejected inputs, printed with `--nocapture`.
#[derive(Default)]
struct Tally {
    ok: AtomicUsize,
    err: AtomicUsize,
}

impl Tally {
    fn add(&self, ok: bool) {
        let counter = if ok { &self.ok } else { &self.err };
        counter.fetch_add(1, Ordering::Relaxed);
    }

    fn report(&self, name: &str) {
        eprintln!(
            "{name}: {} accepted, {} rejected",
            self.ok.load(Ordering::Relaxed),
            self.err.load(Ordering::Relaxed)
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Scene properties

const SCENE_FILE: &str = "fuzz.toml";
const TESSELLATION_KEYS: [&str; 4] = ["segments", "rings", "sides", "divisions"];
/// The largest tessellation count the generators produce (see the module comment).
const MAX_FUZZ_TESSELLATION: i64 = 512;

/// True where the text's shapes ask for more tessellation than the fuzzer allows but the parser
/// accepts (a safety net behind the generators, which never produce such values).
fn tessellation_too_large(text: &str) -> bool {
    let Ok(table) = text.parse::<toml::Table>() else {
        return false;
    };
    let Some(objects) = table.get("objects").and_then(|o| o.as_array()) else {
        return false;
    };
    objects
        .iter()
        .filter_map(|o| o.get("shape")?.as_table())
        .flat_map(|shape| TESSELLATION_KEYS.iter().filter_map(|k| shape.get(*k)))
        .any(|v| {
            v.as_integer()
                .is_some_and(|n| n > MAX_FUZZ_TESSELLATION && n <= 1 << 16)
        })
}

fn check_material(m: &Material) -> Result<(), TestCaseError> {
    for (name, c) in [("ka", m.ka), ("kd", m.kd), ("ks", m.ks), ("ke", m.ke)] {
        prop_assert!(
            c.is_finite() && c.min_element() >= 0.0,
            "material {name} {c} is not finite and ≥ 0"
        );
    }
    prop_assert!(m.shininess.is_finite() && m.shininess >= 0.0);
    Ok(())
}

/// Indices in range and whole triangles, one unit normal per position.
fn check_mesh(mesh: &Mesh, finite_positions: bool) -> Result<(), TestCaseError> {
    prop_assert_eq!(mesh.indices.len() % 3, 0);
    prop_assert_eq!(mesh.normals.len(), mesh.positions.len());
    let n = mesh.positions.len();
    prop_assert!(
        mesh.indices.iter().all(|&i| (i as usize) < n),
        "an index is out of range of {} positions",
        n
    );
    if finite_positions {
        prop_assert!(
            mesh.positions.iter().flatten().all(|c| c.is_finite()),
            "a position is not finite"
        );
    }
    for normal in &mesh.normals {
        let len = normal.iter().map(|c| c * c).sum::<f32>().sqrt();
        prop_assert!((len - 1.0).abs() < 1e-3, "normal {:?} is not unit", normal);
    }
    Ok(())
}

fn check_scene_ok(s: &Scene) -> Result<(), TestCaseError> {
    prop_assert!((1..=16384).contains(&s.width), "width {}", s.width);
    prop_assert!((1..=16384).contains(&s.height), "height {}", s.height);
    prop_assert!(s.background.is_finite() && s.global_ambient.is_finite());
    let c = &s.camera;
    prop_assert!(c.eye.is_finite() && c.target.is_finite() && c.up.is_finite());
    prop_assert!((c.up.length() - 1.0).abs() < 1e-9);
    prop_assert!(c.fov_y_deg.is_finite() && c.near.is_finite() && c.far.is_finite());
    prop_assert!(c.near > 0.0 && c.far > c.near);
    for light in &s.lights {
        match light.kind {
            LightKind::Point { position } => prop_assert!(position.is_finite()),
            LightKind::Directional { direction } => {
                prop_assert!(direction.is_finite() && (direction.length() - 1.0).abs() < 1e-9)
            }
            LightKind::Spot {
                position,
                direction,
                cutoff_deg,
                exponent,
            }
            | LightKind::Warn {
                position,
                direction,
                cutoff_deg,
                exponent,
                ..
            } => {
                prop_assert!(position.is_finite() && direction.is_finite());
                prop_assert!((direction.length() - 1.0).abs() < 1e-9);
                prop_assert!(cutoff_deg.is_finite() && exponent.is_finite());
            }
        }
        if let LightKind::Warn { flaps, .. } = light.kind {
            prop_assert!(!flaps.lo.is_nan() && !flaps.hi.is_nan());
            prop_assert!(flaps.lo.cmplt(flaps.hi).all());
        }
        prop_assert!(
            light.ambient.is_finite() && light.diffuse.is_finite() && light.specular.is_finite()
        );
        let a = light.attenuation;
        prop_assert!(a.a.is_finite() && a.b.is_finite() && a.c.is_finite());
    }
    for object in &s.objects {
        prop_assert!(object.transform.is_finite(), "transform of {}", object.name);
        for part in &object.parts {
            // The base folder is empty, so no object that names a mesh can load.
            prop_assert!(part.shape.is_some(), "a mesh loaded from an empty folder");
            check_material(&part.material)?;
            // Shape positions are not required finite: sizes are only checked > 0.
            check_mesh(&part.mesh, false)?;
        }
    }
    Ok(())
}

/// Parse `text` against the empty folder `base`: Ok with finite numbers, or a one-line Err
/// that names the file first.
fn check_scene(text: &str, base: &Path, tally: &Tally) -> Result<(), TestCaseError> {
    if tessellation_too_large(text) {
        return Ok(());
    }
    match scene::parse(text, Path::new(SCENE_FILE), base) {
        Ok(s) => {
            tally.add(true);
            check_scene_ok(&s)
        }
        Err(e) => {
            tally.add(false);
            let message = e.to_string();
            prop_assert!(
                message.starts_with(&format!("{SCENE_FILE}: ")),
                "error does not start with the file name: {}",
                message
            );
            prop_assert!(
                !message.contains(['\n', '\r']),
                "error is not one line: {:?}",
                message
            );
            prop_assert!(
                message.chars().count() < 2000,
                "error is {} characters long: {:.300}…",
                message.chars().count(),
                message
            );
            Ok(())
        }
    }
}

// ---------------------------------------------------------------------------------------------
// TOML value generators

/// A float as TOML writes it.
fn toml_float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

const EXTREME_FLOATS: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-0.0",
    "+0.0",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e309",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "1e-320",
    "5e-324",
    "-1e-320",
    "1e-300",
    "1e300",
    "1e16",
    "180.0",
    "179.9999999",
    "1_000.5",
    "3.4028235e38",
    "1e39",
];

/// Integers at and past the edges of the accepted counts, and forms TOML rejects or reads
/// oddly; none lies in 513..=65536, where a tessellation count would be accepted.
const EXTREME_INTS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "-64",
    "1",
    "2",
    "3",
    "65537",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "-99999999999999999999",
    "0x7fffffffffffffff",
    "0o777",
    "0b11",
    "1_0",
    "+5",
    "007",
];

/// Extremes for keys that are not tessellation counts (image sides among them).
const EXTREME_SIDES: &[&str] = &["16384", "16385", "4096", "65536", "4294967296"];

fn float_lit() -> BoxedStrategy<String> {
    prop_oneof![
        4 => (-10.0f64..10.0).prop_map(toml_float),
        2 => select(EXTREME_FLOATS).prop_map(String::from),
        1 => any::<f64>().prop_map(toml_float),
        1 => (-100i64..100).prop_map(|i| i.to_string()),
    ]
    .boxed()
}

/// An integer literal; `tessellation` keeps accepted values ≤ 512.
fn int_lit(tessellation: bool) -> BoxedStrategy<String> {
    let safe = prop_oneof![
        4 => (-3i64..=MAX_FUZZ_TESSELLATION).prop_map(|i| i.to_string()),
        2 => select(EXTREME_INTS).prop_map(String::from),
    ];
    if tessellation {
        safe.boxed()
    } else {
        prop_oneof![
            4 => safe,
            1 => select(EXTREME_SIDES).prop_map(String::from),
            1 => any::<i64>().prop_map(|i| i.to_string()),
            1 => (1i64..2000).prop_map(|i| i.to_string()),
        ]
        .boxed()
    }
}

/// A TOML basic string of arbitrary characters, escaped.
fn string_lit() -> BoxedStrategy<String> {
    prop_oneof![
        3 => "[a-z]{0,8}",
        1 => "(?s).{0,40}",
        1 => Just("x".repeat(3000)),
    ]
    .prop_map(|s| {
        let mut out = String::from('"');
        for c in s.chars() {
            match c {
                '"' => out.push_str("\\\""),
                '\\' => out.push_str("\\\\"),
                c if c.is_control() => out.push_str(&format!("\\u{:04X}", c as u32)),
                c => out.push(c),
            }
        }
        out.push('"');
        out
    })
    .boxed()
}

/// Any value of a wrong or odd type (tessellation-safe).
fn odd_value() -> BoxedStrategy<String> {
    prop_oneof![
        2 => string_lit(),
        1 => Just("true".to_owned()),
        1 => Just("1979-05-27T07:32:00Z".to_owned()),
        1 => Just("'literal'".to_owned()),
        1 => Just("\"\"\"multi\nline\"\"\"".to_owned()),
        2 => prop::collection::vec(float_lit(), 0..6).prop_map(|v| format!("[{}]", v.join(", "))),
        1 => Just("[[1, 2, 3], [4, 5, 6]]".to_owned()),
        1 => Just("[1.0, \"a\", true]".to_owned()),
        1 => Just("{ x = 1.0 }".to_owned()),
        1 => Just("{}".to_owned()),
        1 => Just("[]".to_owned()),
        2 => float_lit(),
        1 => int_lit(true),
    ]
    .boxed()
}

/// Generators taking `dirt` draw a bad value (wrong type, extreme number) with weight `dirt`
/// against 16 for a plausible one: 0 for scenes that mostly validate, 1 to probe every check.
fn vec3_lit(lo: f64, hi: f64, dirt: u32) -> BoxedStrategy<String> {
    let plausible =
        prop::array::uniform3(lo..hi).prop_map(|v| format!("[{}]", v.map(toml_float).join(", ")));
    let wild =
        prop::collection::vec(float_lit(), 3..=3).prop_map(|v| format!("[{}]", v.join(", ")));
    prop_oneof![16 => plausible, 2 * dirt => wild, dirt => odd_value()].boxed()
}

fn scalar_lit(lo: f64, hi: f64, dirt: u32) -> BoxedStrategy<String> {
    prop_oneof![16 => (lo..hi).prop_map(toml_float), 2 * dirt => float_lit(), dirt => odd_value()]
        .boxed()
}

/// One of `valid` (quoted) mostly, else one of `invalid`, another string or another type.
fn choice_lit(
    valid: &'static [&'static str],
    invalid: &'static [&'static str],
    dirt: u32,
) -> BoxedStrategy<String> {
    prop_oneof![
        16 => select(valid).prop_map(|s| format!("\"{s}\"")),
        dirt => select(invalid).prop_map(|s| format!("\"{s}\"")),
        dirt => string_lit(),
        dirt => odd_value(),
    ]
    .boxed()
}

const SHAPE_KINDS: &[&str] = &["sphere", "torus", "plane", "cube"];
const LIGHT_KINDS: &[&str] = &["point", "directional", "spot", "warn"];
const BAD_KINDS: &[&str] = &["Sphere", "cone", "Point", "area", "point ", ""];

/// A value suited to `key`, sometimes of the wrong type. Tessellation counts stay ≤ 512.
fn value_for(key: &str, dirt: u32) -> BoxedStrategy<String> {
    let d = dirt;
    match key {
        "width" | "height" => prop_oneof![16 => (1i64..1024).prop_map(|i| i.to_string()),
            2 * d => int_lit(false), d => odd_value()]
        .boxed(),
        k if TESSELLATION_KEYS.contains(&k) => prop_oneof![
            16 => (3i64..48).prop_map(|i| i.to_string()),
            2 * d => int_lit(true),
            d => odd_value(),
        ]
        .boxed(),
        "eye" | "target" | "translate" | "position" => vec3_lit(-10.0, 10.0, d),
        "up" | "direction" => vec3_lit(-1.0, 1.0, d),
        "rotate_deg" => vec3_lit(-360.0, 360.0, d),
        "background" | "global_ambient" | "ka" | "kd" | "ks" | "ke" | "ambient" | "diffuse"
        | "attenuation" => vec3_lit(0.0, 1.0, d),
        "specular" => vec3_lit(0.0, 1.0, d),
        "specular:model" => choice_lit(&["phong", "blinn"], &["Blinn", "phong-blinn"], d),
        "overflow" => choice_lit(&["clamp", "scale"], &["Scale", "divide"], d),
        "attenuation:form" => choice_lit(&["plain", "clamped"], &["clamp", "min"], d),
        "preset" => choice_lit(&["matte", "glossy", "plastic"], &["Matte", "shiny"], d),
        "ambient:factor" | "diffuse:factor" | "specular:factor" | "front_scale"
        | "back_scale" => scalar_lit(0.0, 1.0, d),
        "front" => scalar_lit(0.0, 5.0, d),
        "back" => scalar_lit(3.0, 50.0, d),
        "color" | "specular_color" => vec3_lit(0.0, 1.0, d),
        "range" => prop_oneof![
            4 => (-10.0..0.0f64, 0.0..10.0f64).prop_map(|(a, b)| format!("[{a}, {b}]")),
            d => (-10.0..10.0f64, -10.0..10.0f64).prop_map(|(a, b)| format!("[{a}, {b}]")),
            d => odd_value(),
        ]
        .boxed(),
        "flaps" => prop_oneof![
            6 => inline_table(&[("x:range", 0.5), ("y:range", 0.5), ("z:range", 0.5)], d),
            d => odd_value(),
        ]
        .boxed(),
        "scale" => prop_oneof![scalar_lit(0.1, 3.0, d), vec3_lit(0.1, 3.0, d)].boxed(),
        "fov_y_deg" | "cutoff_deg" => scalar_lit(1.0, 179.0, d),
        "x:range" | "y:range" | "z:range" => value_for("range", d),
        "near" => scalar_lit(0.001, 1.0, d),
        "far" => scalar_lit(1.0, 1000.0, d),
        "size" | "major_radius" | "minor_radius" | "shininess" | "exponent" => {
            scalar_lit(0.01, 100.0, d)
        }
        "mode" => choice_lit(
            &["flat", "gouraud", "phong", "quadratic"],
            &["Phong", "smooth"],
            d,
        ),
        "msaa" | "supersample" => prop_oneof![
            16 => (0i64..10).prop_map(|i| i.to_string()),
            2 * d => int_lit(true),
            d => odd_value(),
        ]
        .boxed(),
        "filter" => choice_lit(&["box", "tent"], &["Box", "gauss"], d),
        "encoding" => choice_lit(&["linear", "srgb"], &["sRGB", "gamma"], d),
        "interpolation" => choice_lit(
            &["perspective", "screen-linear"],
            &["screen_linear", "affine"],
            d,
        ),
        "flat_method" => choice_lit(
            &["centroid", "vertex-average"],
            &["average", "vertex_average"],
            d,
        ),
        "kind" => prop_oneof![
            choice_lit(SHAPE_KINDS, BAD_KINDS, d),
            choice_lit(LIGHT_KINDS, BAD_KINDS, d)
        ]
        .boxed(),
        "kind:light" => choice_lit(LIGHT_KINDS, BAD_KINDS, d),
        k if k.starts_with("kind:") => {
            let kind = format!("\"{}\"", &k[5..]);
            prop_oneof![16 => Just(kind), d => choice_lit(SHAPE_KINDS, BAD_KINDS, d)].boxed()
        }
        "name" => string_lit(),
        "mesh" => prop_oneof![
            3 => "[a-z][a-z0-9_ ]{0,8}(/[a-z0-9_]{1,6}){0,2}(\\.obj)?",
            d => Just("".to_owned()),
            d => Just(".".to_owned()),
            d => string_lit().prop_map(|s| s.trim_matches('"').trim_start_matches(['/', '.']).to_owned()),
        ]
        .prop_map(|p| format!("\"{p}\""))
        .boxed(),
        "shape" => shape_table(d),
        "normals" => prop_oneof![
            6 => inline_table(&[("source:normals", 0.5), ("weighting", 0.5), ("crease_deg", 0.5)], d),
            d => odd_value(),
        ]
        .boxed(),
        "source:normals" => choice_lit(&["file", "generate"], &["File", "smooth"], d),
        "weighting" => choice_lit(&["uniform", "area", "angle"], &["Area", "cotangent"], d),
        "crease_deg" => scalar_lit(1.0, 180.0, d),
        "material" => material_table(d),
        _ => odd_value(),
    }
}

/// `key = value` for each key drawn with its probability, plus sometimes an unknown key. A
/// key `name:variant` is written `name`, with [`value_for`]`("name:variant")`'s values.
fn fields(keys: &'static [(&'static str, f64)], dirt: u32) -> BoxedStrategy<Vec<String>> {
    let mut parts: Vec<BoxedStrategy<Option<String>>> = keys
        .iter()
        .map(|&(key, p)| {
            let value = value_for(key, dirt);
            let value = if p < 1.0 {
                prop::option::weighted(p, value).boxed()
            } else {
                value.prop_map(Some).boxed()
            };
            value
                .prop_map(move |v| v.map(|v| format!("{} = {v}", key.split(':').next().unwrap())))
                .boxed()
        })
        .collect();
    parts.push(
        prop::option::weighted(
            0.01 * f64::from(dirt.min(1)) + 1e-9,
            ("[a-z_]{1,8}", odd_value()),
        )
        .prop_map(|kv| kv.map(|(k, v)| format!("{k} = {v}")))
        .boxed(),
    );
    parts
        .prop_map(|v| v.into_iter().flatten().collect())
        .boxed()
}

fn inline_table(keys: &'static [(&'static str, f64)], dirt: u32) -> BoxedStrategy<String> {
    fields(keys, dirt)
        .prop_map(|f| format!("{{ {} }}", f.join(", ")))
        .boxed()
}

fn shape_table(dirt: u32) -> BoxedStrategy<String> {
    prop_oneof![
        2 => inline_table(&[("kind:sphere", 1.0), ("segments", 0.5), ("rings", 0.5)], dirt),
        2 => inline_table(&[
            ("kind:torus", 1.0),
            ("major_radius", 0.5),
            ("minor_radius", 0.5),
            ("segments", 0.5),
            ("sides", 0.5),
        ], dirt),
        2 => inline_table(&[("kind:plane", 1.0), ("size", 0.5), ("divisions", 0.5)], dirt),
        2 => inline_table(&[("kind:cube", 0.95), ("size", 0.5)], dirt),
        dirt => odd_value(),
    ]
    .boxed()
}

fn material_table(dirt: u32) -> BoxedStrategy<String> {
    prop_oneof![
        6 => inline_table(&[
            ("ka", 0.5),
            ("kd", 0.5),
            ("ks", 0.5),
            ("ke", 0.3),
            ("shininess", 0.5),
        ], dirt),
        4 => inline_table(&[
            ("preset", 0.5),
            ("color", 0.6),
            ("ambient:factor", 0.3),
            ("diffuse:factor", 0.3),
            ("specular:factor", 0.3),
            ("specular_color", 0.3),
            ("ke", 0.2),
            ("shininess", 0.2),
        ], dirt),
        dirt => odd_value(),
    ]
    .boxed()
}

fn section(
    header: &'static str,
    keys: &'static [(&'static str, f64)],
    dirt: u32,
) -> BoxedStrategy<String> {
    fields(keys, dirt)
        .prop_map(move |f| format!("{header}\n{}\n", f.join("\n")))
        .boxed()
}

/// A whole scene: sections with random fields, 0–3 objects and 0–3 lights.
fn structured_scene(dirt: u32) -> BoxedStrategy<String> {
    let image = section(
        "[image]",
        &[
            ("width", 0.5),
            ("height", 0.5),
            ("background", 0.5),
            ("msaa", 0.2),
            ("supersample", 0.2),
            ("filter", 0.2),
            ("encoding", 0.2),
        ],
        dirt,
    );
    let camera = section(
        "[camera]",
        &[
            ("eye", 0.97),
            ("target", 0.97),
            ("up", 0.4),
            ("fov_y_deg", 0.4),
            ("near", 0.3),
            ("far", 0.3),
        ],
        dirt,
    );
    let shading = section(
        "[shading]",
        &[
            ("mode", 0.5),
            ("specular:model", 0.5),
            ("flat_method", 0.5),
            ("interpolation", 0.3),
            ("global_ambient", 0.5),
            ("overflow", 0.3),
            ("attenuation:form", 0.3),
        ],
        dirt,
    );
    let depth_cue = section(
        "[depth_cue]",
        &[
            ("color", 0.95),
            ("front", 0.95),
            ("back", 0.95),
            ("front_scale", 0.5),
            ("back_scale", 0.5),
        ],
        dirt,
    );
    let object = |keys| section("[[objects]]", keys, dirt);
    let object = prop_oneof![
        18 => object(&[
            ("name", 0.5),
            ("shape", 1.0),
            ("translate", 0.5),
            ("rotate_deg", 0.4),
            ("scale", 0.4),
            ("material", 0.5),
            ("normals", 0.2),
        ]),
        1 + dirt => object(&[("mesh", 1.0), ("translate", 0.5), ("material", 0.5), ("normals", 0.3)]),
        dirt => object(&[("name", 0.5), ("shape", 0.5), ("mesh", 0.5), ("scale", 0.5)]),
    ];
    let light = prop_oneof![
        section(
            "[[lights]]\nkind = \"point\"",
            &[("position", 0.95), ("diffuse", 0.3), ("attenuation", 0.4)],
            dirt,
        ),
        section(
            "[[lights]]\nkind = \"directional\"",
            &[("direction", 0.95), ("ambient", 0.3), ("specular", 0.3)],
            dirt,
        ),
        section(
            "[[lights]]\nkind = \"spot\"",
            &[
                ("position", 0.95),
                ("direction", 0.95),
                ("cutoff_deg", 0.5),
                ("exponent", 0.5),
                ("attenuation", 0.3),
            ],
            dirt,
        ),
        section(
            "[[lights]]\nkind = \"warn\"",
            &[
                ("position", 0.95),
                ("direction", 0.95),
                ("cutoff_deg", 0.3),
                ("exponent", 0.5),
                ("flaps", 0.6),
            ],
            dirt,
        ),
        section(
            "[[lights]]",
            &[
                ("kind:light", 0.9),
                ("position", 0.5),
                ("direction", 0.5),
                ("ambient", 0.3),
                ("diffuse", 0.3),
                ("specular", 0.3),
                ("attenuation", 0.3),
                ("cutoff_deg", 0.2),
                ("exponent", 0.2),
            ],
            dirt,
        ),
    ];
    (
        prop::option::weighted(0.6, image),
        camera,
        prop::option::weighted(0.5, shading),
        prop::option::weighted(0.2, depth_cue),
        prop::collection::vec(object, 0..4),
        prop::collection::vec(light, 0..4),
    )
        .prop_map(|(image, camera, shading, depth_cue, objects, lights)| {
            let mut text = image.unwrap_or_default();
            text += &camera;
            text += &shading.unwrap_or_default();
            text += &depth_cue.unwrap_or_default();
            text += &objects.concat();
            text += &lights.concat();
            text
        })
        .boxed()
}

// ---------------------------------------------------------------------------------------------
// Mutations of the shipped scenes

const DEFAULT_SCENE: &str = include_str!("../assets/scenes/default.toml");
const README: &str = include_str!("../README.md");

/// The README's "Scene format" example, as given (its mesh cannot load here) and with the
/// commented-out sphere in place of the mesh.
fn readme_scenes() -> [String; 2] {
    let section = &README[README
        .find("## Scene format")
        .expect("README: Scene format")..];
    let start = section.find("```toml\n").expect("README: toml example") + "```toml\n".len();
    let example = &section[start..];
    let example = &example[..example.find("```").expect("README: end of example")];
    let with_shape = example
        .replace("mesh = \"models/teapot.obj\"", "# mesh")
        .replace("# shape = {", "shape = {");
    assert!(with_shape.contains("\nshape = {"), "README example changed");
    [example.to_owned(), with_shape]
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(Index),
    Duplicate(Index, Index),
    Swap(Index, Index),
    /// Replace one number of a line: with the first value, or the second (≤ 512) where the
    /// number is a tessellation count.
    Number(Index, Index, String, String),
    /// Replace what follows a line's first `=`.
    Value(Index, String),
    Insert(Index, String),
    Truncate(Index),
}

const INSERT_KEYS: &[&str] = &[
    "width",
    "height",
    "background",
    "eye",
    "target",
    "up",
    "fov_y_deg",
    "near",
    "far",
    "mode",
    "specular",
    "kind",
    "position",
    "direction",
    "attenuation",
    "cutoff_deg",
    "exponent",
    "shape",
    "material",
    "mesh",
    "scale",
    "segments",
    "divisions",
    "unknown",
];

const INSERT_LINES: &[&str] = &[
    "[image]",
    "[camera]",
    "[shading]",
    "[[objects]]",
    "[[lights]]",
    "[objects]",
    "[lights]",
    "[[camera]]",
    "[objects.shape]",
    "kind = \"sphere\"",
    "[",
    "]",
    "=",
    "\"",
    "\u{0}",
    "\t\r",
    "eye = [0.0, 0.0,",
    "objects = []",
    "lights = [{ kind = \"point\", position = [1, 2, 3] }]",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    let number = prop_oneof![
        3 => float_lit(),
        2 => int_lit(false),
        1 => odd_value(),
    ];
    let tess = prop_oneof![3 => int_lit(true), 1 => float_lit(), 1 => odd_value()];
    let insert = prop_oneof![
        3 => select(INSERT_KEYS).prop_flat_map(|k| value_for(k, 1).prop_map(move |v| format!("{k} = {v}"))),
        2 => select(INSERT_LINES).prop_map(String::from),
    ];
    prop_oneof![
        2 => any::<Index>().prop_map(Mutation::Delete),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Duplicate(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Swap(a, b)),
        5 => (any::<Index>(), any::<Index>(), number, tess)
            .prop_map(|(l, n, v, t)| Mutation::Number(l, n, v, t)),
        2 => (any::<Index>(), odd_value()).prop_map(|(l, v)| Mutation::Value(l, v)),
        2 => (any::<Index>(), insert).prop_map(|(l, s)| Mutation::Insert(l, s)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of the number-like tokens of `line`.
fn numbers(line: &str) -> Vec<(usize, usize)> {
    let bytes = line.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let signed =
            matches!(bytes[i], b'-' | b'+') && bytes.get(i + 1).is_some_and(u8::is_ascii_digit);
        let starts = bytes[i].is_ascii_digit() || signed;
        let in_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !in_word {
            let mut j = i + 1;
            while j < bytes.len()
                && (bytes[j].is_ascii_digit()
                    || matches!(bytes[j], b'.' | b'e' | b'E' | b'_' | b'-' | b'+'))
            {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// The key whose value holds byte `at` of `line`: the word before the last `=` before it.
fn key_before(line: &str, at: usize) -> &str {
    let Some(eq) = line[..at].rfind('=') else {
        return "";
    };
    let before = line[..eq].trim_end();
    let key = before
        .bytes()
        .rev()
        .take_while(|&b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-')
        .count();
    &before[before.len() - key..]
}

fn apply(base: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = base.lines().map(str::to_owned).collect();
    for m in mutations {
        if lines.is_empty() {
            lines.push(String::new());
        }
        let n = lines.len();
        match m {
            Mutation::Delete(i) => {
                lines.remove(i.index(n));
            }
            Mutation::Duplicate(i, to) => {
                let line = lines[i.index(n)].clone();
                lines.insert(to.index(n + 1), line);
            }
            Mutation::Swap(a, b) => lines.swap(a.index(n), b.index(n)),
            Mutation::Number(l, k, value, tess) => {
                let line = &mut lines[l.index(n)];
                let spans = numbers(line);
                if !spans.is_empty() {
                    let (s, e) = spans[k.index(spans.len())];
                    let key = key_before(line, s);
                    let v = if TESSELLATION_KEYS.contains(&key) {
                        tess
                    } else {
                        value
                    };
                    line.replace_range(s..e, v);
                }
            }
            Mutation::Value(l, value) => {
                let line = &mut lines[l.index(n)];
                if let Some(eq) = line.find('=') {
                    let key = line[..eq].trim();
                    if !TESSELLATION_KEYS.contains(&key) {
                        line.replace_range(eq + 1.., &format!(" {value}"));
                    }
                }
            }
            Mutation::Insert(i, line) => lines.insert(i.index(n + 1), line.clone()),
            Mutation::Truncate(i) => {
                let text = lines.join("\n");
                let mut cut = i.index(text.len() + 1);
                while !text.is_char_boundary(cut) {
                    cut -= 1;
                }
                lines = text[..cut].lines().map(str::to_owned).collect();
            }
        }
    }
    lines.join("\n")
}

fn mutated_scene() -> BoxedStrategy<String> {
    let [readme, readme_shape] = readme_scenes();
    let bases = vec![DEFAULT_SCENE.to_owned(), readme, readme_shape];
    (
        select(bases),
        prop::collection::vec(mutation(), 1..8),
        any::<bool>(),
    )
        .prop_map(|(base, mutations, crlf)| {
            let text = apply(&base, &mutations);
            if crlf {
                text.replace('\n', "\r\n")
            } else {
                text
            }
        })
        .boxed()
}

// ---------------------------------------------------------------------------------------------
// Arbitrary scene text

const TOKENS: &[&str] = &[
    "[image]",
    "[camera]",
    "[shading]",
    "[[objects]]",
    "[[lights]]",
    "eye",
    "target",
    "width",
    "shape",
    "kind",
    "segments",
    "mesh",
    " = ",
    "=",
    "\n",
    "\r\n",
    "\r",
    "\t",
    " ",
    "\"",
    "'",
    "\"\"\"",
    "'''",
    "[",
    "]",
    "{",
    "}",
    ",",
    ".",
    "#",
    "\\",
    "\\u",
    "\\U0010FFFF",
    "\u{0}",
    "\u{7f}",
    "\u{feff}",
    "\u{202e}",
    "é",
    "1e308",
    "nan",
    "-inf",
    "0x",
    "-",
    "+",
    "_",
    "1",
    "0.5",
    "true",
    "1979-05-27",
    "sphere",
    "point",
];

fn token_soup() -> BoxedStrategy<String> {
    let fragment = prop_oneof![
        3 => any::<char>().prop_map(String::from),
        5 => select(TOKENS).prop_map(String::from),
        1 => float_lit(),
    ];
    prop::collection::vec(fragment, 0..80)
        .prop_map(|v| v.concat())
        .boxed()
}

fn arbitrary_text() -> BoxedStrategy<String> {
    prop_oneof![
        2 => "(?s).{0,300}",
        2 => prop::collection::vec(any::<u8>(), 0..300)
            .prop_map(|b| String::from_utf8_lossy(&b).into_owned()),
        3 => token_soup(),
        1 => token_soup().prop_map(|s| format!("[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n{s}")),
    ]
    .boxed()
}

// ---------------------------------------------------------------------------------------------
// Scene tests

#[test]
fn scene_arbitrary_text() {
    let base = TempDir::new("scene-text");
    let tally = Tally::default();
    run("scene_arbitrary_text", arbitrary_text(), |text| {
        check_scene(&text, base.path(), &tally)
    });
    tally.report("scene_arbitrary_text");
}

#[test]
fn scene_mutations() {
    let base = TempDir::new("scene-mutations");
    let tally = Tally::default();
    run("scene_mutations", mutated_scene(), |text| {
        check_scene(&text, base.path(), &tally)
    });
    tally.report("scene_mutations");
}

#[test]
fn scene_objects_and_lights() {
    let base = TempDir::new("scene-structured");
    let tally = Tally::default();
    run(
        "scene_objects_and_lights",
        prop_oneof![structured_scene(0), structured_scene(1)],
        |text| check_scene(&text, base.path(), &tally),
    );
    tally.report("scene_objects_and_lights");
}

/// The shipped scenes parse unmutated, and a mesh in an empty folder is a clean error.
#[test]
fn scene_bases_and_missing_mesh() {
    let base = TempDir::new("scene-bases");
    let [readme, readme_shape] = readme_scenes();
    for text in [DEFAULT_SCENE, &readme_shape] {
        let scene = scene::parse(text, Path::new(SCENE_FILE), base.path()).unwrap();
        check_scene_ok(&scene).unwrap();
    }
    let message = scene::parse(&readme, Path::new(SCENE_FILE), base.path())
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("fuzz.toml: objects[0].mesh: cannot read "),
        "{message}"
    );
}

// ---------------------------------------------------------------------------------------------
// OBJ / MTL generators

const OBJ_NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1e39",
    "-1e39",
    "3.4e38",
    "3.4028236e38",
    "1e-45",
    "1e-46",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "infinity",
    "1e308",
    "99999999999999999999",
    "",
    "x",
    "1,5",
    "0x1",
    "--1",
    "1e",
    "+1",
    ".5",
    "5.",
    "1/2",
    "#",
];

fn obj_number() -> BoxedStrategy<String> {
    prop_oneof![
        8 => (-10.0f32..10.0).prop_map(|x| x.to_string()),
        1 => any::<f32>().prop_map(|x| x.to_string()),
        2 => select(OBJ_NUMBERS).prop_map(String::from),
    ]
    .boxed()
}

/// `word` followed by `n` numbers, `n` usually `usual`.
fn numbers_line(word: &'static str, usual: usize) -> BoxedStrategy<String> {
    prop_oneof![6 => Just(usual), 1 => 0usize..8]
        .prop_flat_map(move |n| prop::collection::vec(obj_number(), n))
        .prop_map(move |v| format!("{word} {}", v.join(" ")))
        .boxed()
}

const OBJ_INDICES: &[&str] = &[
    "0",
    "-0",
    "9223372036854775807",
    "-9223372036854775808",
    "9223372036854775806",
    "4611686018427387904",
    "6148914691236517206",
    "6148914691236517207",
    "-4611686018427387904",
    "99999999999999999999",
    "x",
    "1.5",
    "+1",
    "",
];

fn obj_index() -> BoxedStrategy<String> {
    prop_oneof![
        8 => (1i64..=9).prop_map(|i| i.to_string()),
        3 => (-9i64..=-1).prop_map(|i| i.to_string()),
        1 => (10i64..100).prop_map(|i| i.to_string()),
        2 => select(OBJ_INDICES).prop_map(String::from),
    ]
    .boxed()
}

/// One face corner: `v`, `v/t`, `v//n`, `v/t/n` or odd forms.
fn corner() -> BoxedStrategy<String> {
    prop_oneof![
        6 => obj_index(),
        2 => (obj_index(), obj_index()).prop_map(|(v, t)| format!("{v}/{t}")),
        2 => (obj_index(), obj_index()).prop_map(|(v, n)| format!("{v}//{n}")),
        2 => (obj_index(), obj_index(), obj_index()).prop_map(|(v, t, n)| format!("{v}/{t}/{n}")),
        1 => Just("1/2/3/4".to_owned()),
        1 => Just("/".to_owned()),
        1 => Just("//".to_owned()),
    ]
    .boxed()
}

fn face_line() -> BoxedStrategy<String> {
    (
        select(&["f", "f", "f", "f", "l", "p"][..]),
        prop_oneof![6 => 3usize..=4, 2 => 0usize..=8],
    )
        .prop_flat_map(|(word, n)| {
            prop::collection::vec(corner(), n).prop_map(move |c| format!("{word} {}", c.join(" ")))
        })
        .boxed()
}

const MTL_FILES: &[&str] = &["a.mtl", "b.mtl", "c d.mtl"];
const MTLLIB_NAMES: &[&str] = &[
    "a.mtl",
    "b.mtl",
    "c d.mtl",
    "a.mtl b.mtl",
    "missing.mtl",
    "",
    ".",
    "..",
    "mesh.obj",
];
const MATERIAL_NAMES: &[&str] = &["red", "blue", "red ", "", "x y"];

fn obj_line() -> BoxedStrategy<String> {
    prop_oneof![
        5 => numbers_line("v", 3),
        1 => numbers_line("v", 4),
        1 => numbers_line("v", 6),
        2 => numbers_line("vn", 3),
        2 => numbers_line("vt", 2),
        6 => face_line(),
        1 => (select(&["o", "g"][..]), "[a-z ]{0,6}").prop_map(|(w, n)| format!("{w} {n}")),
        1 => Just("s 1".to_owned()),
        1 => Just("# comment".to_owned()),
        1 => prop_oneof![select(MTLLIB_NAMES).prop_map(String::from), "[a-z. ]{0,8}"]
            .prop_map(|n| format!("mtllib {n}")),
        1 => prop_oneof![select(MATERIAL_NAMES).prop_map(String::from), "[a-z]{0,4}"]
            .prop_map(|n| format!("usemtl {n}")),
        1 => Just("mtllib".to_owned()),
        1 => Just("usemtl".to_owned()),
        1 => "(?s).{0,30}",
        1 => Just(String::new()),
    ]
    .boxed()
}

fn mtl_line() -> BoxedStrategy<String> {
    prop_oneof![
        3 => prop_oneof![select(MATERIAL_NAMES).prop_map(String::from), "[a-z]{0,4}"]
            .prop_map(|n| format!("newmtl {n}")),
        4 => (select(&["Ka", "Kd", "Ks", "Ke"][..])).prop_flat_map(|w| plain_line(w, 3, 0.0..1.0)),
        4 => (select(&["Ka", "Kd", "Ks", "Ke", "Tf"][..])).prop_flat_map(|w| numbers_line(w, 3)),
        2 => select(&["Ns", "Ni", "d", "illum"][..]).prop_flat_map(|w| numbers_line(w, 1)),
        1 => Just("map_Kd missing.png".to_owned()),
        1 => Just("map_Kd".to_owned()),
        1 => Just("newmtl".to_owned()),
        1 => Just("# comment".to_owned()),
        1 => "(?s).{0,30}",
    ]
    .boxed()
}

/// An OBJ file and the MTL files beside it.
#[derive(Debug, Clone)]
struct ObjCase {
    obj: String,
    mtls: Vec<(&'static str, String)>,
}

fn plain_line(word: &'static str, n: usize, range: std::ops::Range<f32>) -> BoxedStrategy<String> {
    prop::collection::vec(range, n)
        .prop_map(move |v| {
            let v: Vec<String> = v.iter().map(f32::to_string).collect();
            format!("{word} {}", v.join(" "))
        })
        .boxed()
}

/// A corner naming one of nine vertices, texture coordinates and normals.
fn valid_corner() -> BoxedStrategy<String> {
    let index = prop_oneof![4 => 1i64..=9, 1 => -9i64..=-1];
    (index.clone(), index.clone(), index, 0..4)
        .prop_map(|(v, t, n, form)| match form {
            0 => format!("{v}"),
            1 => format!("{v}/{t}"),
            2 => format!("{v}//{n}"),
            _ => format!("{v}/{t}/{n}"),
        })
        .boxed()
}

fn valid_face() -> BoxedStrategy<String> {
    prop::collection::vec(valid_corner(), 3..7)
        .prop_map(|c| format!("f {}", c.join(" ")))
        .boxed()
}

/// Nine vertices (with nine normals and texture coordinates or not) and faces on them, then
/// a few arbitrary lines inserted anywhere.
fn mostly_valid_obj() -> BoxedStrategy<Vec<String>> {
    let body_line = prop_oneof![
        8 => valid_face(),
        1 => (select(&["o", "g"][..]), "[a-z]{1,4}").prop_map(|(w, n)| format!("{w} {n}")),
        1 => select(&["red", "blue", "green"][..]).prop_map(|n| format!("usemtl {n}")),
        1 => select(MTLLIB_NAMES).prop_map(|n| format!("mtllib {n}")),
    ];
    (
        prop::option::weighted(0.5, select(MTLLIB_NAMES)),
        prop::collection::vec(plain_line("v", 3, -10.0..10.0), 9),
        prop::option::weighted(
            0.5,
            prop::collection::vec(plain_line("vn", 3, -1.0..1.0), 9),
        ),
        prop::option::weighted(0.3, prop::collection::vec(plain_line("vt", 2, 0.0..1.0), 9)),
        prop::collection::vec(body_line, 1..16),
        prop::collection::vec((any::<Index>(), obj_line()), 0..3),
    )
        .prop_map(|(mtllib, v, vn, vt, body, extra)| {
            let mut lines: Vec<String> =
                mtllib.map(|m| format!("mtllib {m}")).into_iter().collect();
            lines.extend(v);
            lines.extend(vn.unwrap_or_default());
            lines.extend(vt.unwrap_or_default());
            lines.extend(body);
            for (at, line) in extra {
                lines.insert(at.index(lines.len() + 1), line);
            }
            lines
        })
        .boxed()
}

fn obj_case() -> BoxedStrategy<ObjCase> {
    let random = prop::collection::vec(obj_line(), 0..40);
    let lines = prop_oneof![3 => mostly_valid_obj(), 1 => random];
    let mtl = prop::collection::vec(mtl_line(), 0..12).prop_map(|l| l.join("\n"));
    let mtls = prop::collection::vec((select(MTL_FILES), mtl), 0..3);
    (lines, mtls, any::<bool>(), any::<bool>())
        .prop_map(|(lines, mtls, crlf, indent)| {
            let lines: Vec<String> = if indent {
                lines.into_iter().map(|l| format!("  {l}")).collect()
            } else {
                lines
            };
            let obj = lines.join(if crlf { "\r\n" } else { "\n" });
            ObjCase { obj, mtls }
        })
        .boxed()
}

// ---------------------------------------------------------------------------------------------
// OBJ test

/// Write the case into `dir` and load it. The folder is reused and the previous case's files
/// are removed rather than overwritten: on ext4, truncating a file waits for its data to reach
/// the disk, which made this test several times slower.
fn check_obj(case: &ObjCase, dir: &Path, tally: &Tally) -> Result<(), TestCaseError> {
    for name in MTL_FILES.iter().chain(&["mesh.obj"]) {
        let _ = std::fs::remove_file(dir.join(name));
    }
    for (name, text) in &case.mtls {
        std::fs::write(dir.join(name), text).expect("write MTL file");
    }
    let path = dir.join("mesh.obj");
    std::fs::write(&path, &case.obj).expect("write OBJ file");
    match mesh::load_obj(&path) {
        Ok(obj) => {
            tally.add(true);
            prop_assert!(!obj.parts.is_empty());
            for part in &obj.parts {
                check_mesh(&part.mesh, true)?;
                prop_assert!(!part.mesh.indices.is_empty());
                if let Some(m) = &part.material {
                    check_material(m)?;
                }
            }
        }
        Err(e) => {
            tally.add(false);
            let message = e.to_string();
            let name = path.display().to_string();
            prop_assert!(
                message.contains(&name),
                "error does not name {}: {}",
                name,
                message
            );
            prop_assert!(
                !message.contains('\n'),
                "error is not one line: {:?}",
                message
            );
        }
    }
    Ok(())
}

#[test]
fn obj_and_mtl_files() {
    let dir = TempDir::new("obj");
    let tally = Tally::default();
    run("obj_and_mtl_files", obj_case(), |case| {
        check_obj(&case, dir.path(), &tally)
    });
    tally.report("obj_and_mtl_files");
}

/// The inputs that panicked or broke the one-line rule before their fixes, kept as plain tests.
#[test]
fn found_bugs_stay_fixed() {
    let dir = TempDir::new("found");
    let obj = |name: &str, text: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        mesh::load_obj(&path)
    };
    const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    // tobj computed `vt * 2 + 1` and `vn * 3 + 2` unchecked: an overflow panic in debug builds;
    // in release the wrapped bound passes, then the read panics out of bounds (…206) or takes
    // the wrong normal (…207).
    for (faces, what) in [
        ("vt 0 0\nf 1/-3 2/1 3/1", "texture coordinate"),
        (
            "vt 0 0\nf 1/-9223372036854775808 2/1 3/1",
            "texture coordinate",
        ),
        ("vn 0 0 1\nf 1//1 2//1 3//9000000000000000000", "normal"),
        (
            "vn 0 0 1\nvn 0 1 0\nf 1//6148914691236517206 2//1 3//1",
            "normal",
        ),
        (
            "vn 0 0 1\nvn 0 1 0\nf 1//6148914691236517207 2//1 3//1",
            "normal",
        ),
        ("vn 0 0 1\nl 1//1 2//-3 3//1", "normal"),
    ] {
        let message = obj("index.obj", &format!("{TRIANGLE}{faces}\n"))
            .unwrap_err()
            .to_string();
        assert!(message.contains("index.obj: line "), "{message}");
        assert!(message.contains(what), "{message}");
    }
    // Relative or zero attribute indices that tobj reads as "none" still load.
    let loaded = obj(
        "none.obj",
        &format!("{TRIANGLE}vn 0 0 1\nf 1//0 2//-2 3//1\n"),
    )
    .unwrap();
    assert_eq!(loaded.parts[0].mesh.triangle_count(), 1);

    // tobj unwrapped a short `Kd` (fewer than three numbers): now a warning, the mesh loads.
    for kd in ["Kd", "Kd 1", "Kd 1 0"] {
        std::fs::write(dir.path().join("short.mtl"), format!("newmtl red\n{kd}\n")).unwrap();
        let text = format!("mtllib short.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n");
        let loaded = obj("short.obj", &text).unwrap();
        assert_eq!(loaded.parts[0].material, None);
        assert!(
            loaded
                .warnings
                .iter()
                .any(|w| w.contains("Kd needs three numbers")),
            "{:?}",
            loaded.warnings
        );
    }

    // Scene errors quoting the file: control characters escaped, long values cut, and the mesh
    // path (which may hold a newline) escaped too.
    let camera = "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n";
    let long = "x".repeat(3000);
    for text in [
        "!\r!".to_owned(),
        format!("{camera}[image]\nwidth = \"{long}\"\n"),
        format!("{camera}[[objects]]\nmesh = \"a\\nb.obj\"\n"),
        format!("{camera}[[objects]]\nmesh = \"{long}\"\n"),
    ] {
        let message = scene::parse(&text, Path::new(SCENE_FILE), dir.path())
            .unwrap_err()
            .to_string();
        assert!(message.starts_with("fuzz.toml: "), "{message}");
        assert!(!message.contains(['\n', '\r']), "{message:?}");
        assert!(message.chars().count() < 2000, "{message}");
    }
}
