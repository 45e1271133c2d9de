//! Property-based fuzzing of the scene parser. The project rule: bad input gets a clear error,
//! never a panic.
//!
//! Inputs: arbitrary strings (control characters included), lossy UTF-8 of random bytes,
//! TOML-ish token soup, line-level mutations of the shipped scenes (delete, duplicate, swap,
//! truncate, numbers replaced by extremes, values replaced by wrong types) and generated
//! `[[objects]]` / `[[lights]]` arrays (`fuzz_scene/generators.rs`). `parse` must return Ok or
//! Err; an Err names `fuzz.toml` first and is one short line; an Ok scene holds only finite
//! numbers.
//!
//! Bounded for CI: each test runs a fixed number of cases (`common::fuzz::CASES`). Set
//! `VKSHADE_FUZZ_CASES=N` to run N cases per test instead, and `PROPTEST_RNG_SEED=S` to replay
//! a run. Failure persistence is off, so nothing is written into the source tree; a failure
//! prints its shrunk input.

mod common;
#[path = "fuzz_scene/generators.rs"]
mod generators;

use std::path::Path;

use proptest::prelude::*;
use proptest::sample::{select, Index};
use proptest::test_runner::TestCaseError;

use vkshade::scene::{self, LightKind, Scene};

use common::fuzz::{check_material, check_mesh, run, Tally, TempDir, SCENE_FILE};
use generators::{
    float_lit, int_lit, odd_value, structured_scene, value_for, MAX_FUZZ_TESSELLATION,
    TESSELLATION_KEYS,
};

// ---------------------------------------------------------------------------------------------
// Scene properties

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
                ..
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
    "inner_cutoff_deg",
    "projection",
    "two_sided",
    "viewer",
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
