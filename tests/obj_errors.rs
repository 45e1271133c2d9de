//! Bad OBJ and MTL files get messages with the file and the line, and the non-fatal faults
//! warnings that say so: parse errors at their line, MTL errors at their line (a warning: the
//! mesh still loads), a `usemtl` naming no material, and a `mtllib` outside the scene's and
//! the OBJ's folders. No GPU needed.

use std::path::{Path, PathBuf};

use vkshade::mesh::{self, LoadedObj, NormalOptions};

/// A fresh, empty folder under the system temp dir for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("vkshade-obj-errors-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&path, text).unwrap();
    path
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

/// The error message for an OBJ text that must not load.
fn obj_error(test: &str, text: &str) -> String {
    let path = write(&temp_dir(test), "mesh.obj", text);
    match mesh::load_obj(&path) {
        Ok(_) => panic!("accepted but must be refused:\n{text}"),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.starts_with(&format!("{}: ", path.display())),
                "message does not start with the file: {message}"
            );
            message
        }
    }
}

fn load(path: &Path) -> LoadedObj {
    mesh::load_obj(path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn obj_parse_errors_name_their_line() {
    for (text, line, what) in [
        (
            format!("# a comment\n{TRIANGLE}v 1 x 2\nf 1 2 3\n"),
            5,
            "`v` line",
        ),
        (format!("{TRIANGLE}vn 0 zero 1\nf 1 2 3\n"), 4, "`vn` line"),
        (format!("{TRIANGLE}\nvt 0 u\nf 1 2 3\n"), 5, "`vt` line"),
        (format!("{TRIANGLE}f 1 2 3\nf 1 a 3\n"), 5, "face"),
        (format!("{TRIANGLE}f 1 2 3\nusemtl\nf 1 2 3\n"), 5, "usemtl"),
    ] {
        let message = obj_error("parse", &text);
        assert!(
            message.contains(&format!(": line {line}: ")),
            "expected line {line}: {message}"
        );
        assert!(message.contains(what), "lacks {what:?}: {message}");
    }
}

#[test]
fn mtl_parse_error_is_a_warning_with_its_line() {
    let dir = temp_dir("mtl-line");
    write(&dir, "m.mtl", "newmtl red\nKd 1 0 0\nNs shiny\n");
    let obj = write(
        &dir,
        "m.obj",
        &format!("mtllib m.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n"),
    );
    let loaded = load(&obj);
    assert_eq!(loaded.parts[0].material, None);
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("m.mtl not loaded (line 3: ")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn unknown_usemtl_is_a_warning_with_its_line() {
    let dir = temp_dir("usemtl");
    write(&dir, "m.mtl", "newmtl red\nKd 1 0 0\n");
    let text = format!("mtllib m.mtl\n{TRIANGLE}usemtl red\nf 1 2 3\nusemtl blue\nf 1 2 3\n");
    let loaded = load(&write(&dir, "m.obj", &text));
    let [warning] = &loaded.warnings[..] else {
        panic!("expected one warning: {:?}", loaded.warnings)
    };
    assert!(
        warning.contains("m.obj: line 7: usemtl `blue`") && warning.contains("check the name"),
        "{warning}"
    );

    // Without any library the warning says so.
    let text = format!("{TRIANGLE}usemtl red\nf 1 2 3\n");
    let loaded = load(&write(&dir, "bare.obj", &text));
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("line 4: usemtl `red`") && w.contains("no mtllib")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn mtllib_outside_the_scene_folder_is_a_warning() {
    let root = temp_dir("outside");
    let scene = root.join("scene");
    write(&root, "elsewhere/far.mtl", "newmtl red\nKd 1 0 0\n");
    write(&scene, "near.mtl", "newmtl green\nKd 0 1 0\n");
    let text = format!("mtllib ../elsewhere/far.mtl\nmtllib near.mtl\n{TRIANGLE}f 1 2 3\n");
    let obj = write(&scene, "m.obj", &text);
    let loaded = mesh::load_obj_in(&obj, &NormalOptions::default(), &scene).unwrap();
    let outside: Vec<_> = loaded
        .warnings
        .iter()
        .filter(|w| w.contains("lies outside"))
        .collect();
    assert_eq!(outside.len(), 1, "{:?}", loaded.warnings);
    assert!(outside[0].contains("far.mtl"), "{}", outside[0]);
    assert!(
        outside[0].contains("check the mtllib line"),
        "{}",
        outside[0]
    );

    // A library beside an OBJ the scene names from another folder is no warning.
    let models = root.join("models");
    write(&models, "box.mtl", "newmtl red\nKd 1 0 0\n");
    let obj = write(
        &models,
        "box.obj",
        &format!("mtllib box.mtl\nusemtl red\n{TRIANGLE}f 1 2 3\n"),
    );
    let loaded = mesh::load_obj_in(&obj, &NormalOptions::default(), &scene).unwrap();
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn mtl_shininess_beyond_the_cap_falls_back_with_a_warning() {
    let dir = temp_dir("ns");
    write(&dir, "m.mtl", "newmtl spike\nKd 1 0 0\nNs 1e30\n");
    let text = format!("mtllib m.mtl\nusemtl spike\n{TRIANGLE}f 1 2 3\n");
    let loaded = load(&write(&dir, "m.obj", &text));
    assert_eq!(
        loaded.parts[0].material,
        Some(vkshade::material::Material::default())
    );
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("`spike`") && w.contains("Ns")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn text_that_is_not_utf8_names_its_line_and_a_byte_order_mark_is_skipped() {
    let dir = temp_dir("utf8");
    let path = dir.join("mesh.obj");
    std::fs::write(&path, b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# \xff\xfe\nf 1 2 3\n").unwrap();
    let message = mesh::load_obj(&path).unwrap_err().to_string();
    assert!(
        message.contains("line 4: is not UTF-8 text")
            && message.contains("save an OBJ file as UTF-8"),
        "{message}"
    );
    let bom = dir.join("bom.obj");
    std::fs::write(&bom, format!("\u{feff}{TRIANGLE}f 1 2 3\n")).unwrap();
    let loaded = mesh::load_obj(&bom).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.parts[0].mesh.positions.len(), 3);
    let _ = std::fs::remove_dir_all(&dir);
}
