//! Scene texts for `scene_errors.rs` and `lighting_errors.rs`: a valid camera, light and
//! object blocks around the field under test, parsed as `bad.toml`, and the assertion that a
//! scene is rejected with a message naming the file and the field.

use std::path::Path;

use vkshade::scene::{self, Scene};

/// A camera that passes validation, for scenes whose fault lies elsewhere.
pub const CAMERA: &str = "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n";

/// Mesh paths resolve against this (it need not exist: only the missing-mesh test reaches it).
pub fn base() -> &'static Path {
    Path::new("scenes")
}

pub fn parse(text: &str) -> vkshade::Result<Scene> {
    scene::parse(text, Path::new("bad.toml"), base())
}

/// The error's Display for a scene that must be rejected.
pub fn error(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("scene was accepted but must be rejected:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts the scene is rejected with a message naming bad.toml and every one of `needles`.
#[track_caller]
pub fn assert_error(text: &str, needles: &[&str]) {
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
pub fn with_camera(rest: &str) -> String {
    format!("{CAMERA}{rest}")
}

/// A camera block with these fields (eye and target must be among them).
pub fn camera(fields: &str) -> String {
    format!("[camera]\n{fields}\n")
}

pub fn light(fields: &str) -> String {
    with_camera(&format!("[[lights]]\n{fields}\n"))
}

pub fn object(fields: &str) -> String {
    with_camera(&format!("[[objects]]\n{fields}\n"))
}

pub const SPHERE: &str = "shape = { kind = \"sphere\" }";
