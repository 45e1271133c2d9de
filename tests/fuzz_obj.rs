//! Property-based fuzzing of the OBJ/MTL loader. The project rule: bad input gets a clear
//! error, never a panic.
//!
//! Inputs: random `v`/`vn`/`vt`/`f` lines (indices in and out of range, negative, huge,
//! garbage), objects, groups and `mtllib`/`usemtl` lines naming present, missing or random MTL
//! files with garbage values. `load_obj` must return Ok with a well-formed mesh or an Err
//! naming the file. `found_bugs_stay_fixed` keeps the OBJ, MTL and scene inputs that once
//! panicked or broke the one-line rule.
//!
//! Bounded for CI: the test runs a fixed number of cases (`common::fuzz::CASES`). Set
//! `VKSHADE_FUZZ_CASES=N` to run N cases instead, and `PROPTEST_RNG_SEED=S` to replay a run.
//! Failure persistence is off, so nothing is written into the source tree; a failure prints
//! its shrunk input.

mod common;

use std::path::Path;

use proptest::prelude::*;
use proptest::sample::{select, Index};
use proptest::test_runner::TestCaseError;

use vkshade::mesh;
use vkshade::scene;

use common::fuzz::{check_material, check_mesh, run, Tally, TempDir, SCENE_FILE};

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
