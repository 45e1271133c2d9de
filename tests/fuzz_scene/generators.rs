//! TOML value generators for `fuzz_scene.rs`: numbers, strings and values of wrong types, a
//! value suited to each scene key (`dirt` sets how often it is bad), and whole scenes with
//! random sections, objects and lights.
//!
//! Generated tessellation counts are capped at 512: the parser accepts far larger ones, which
//! would make one case take seconds and gigabytes.

use proptest::prelude::*;
use proptest::sample::select;

pub const TESSELLATION_KEYS: [&str; 4] = ["segments", "rings", "sides", "divisions"];
/// The largest tessellation count the generators produce (see the module comment).
pub const MAX_FUZZ_TESSELLATION: i64 = 512;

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

pub fn float_lit() -> BoxedStrategy<String> {
    prop_oneof![
        4 => (-10.0f64..10.0).prop_map(toml_float),
        2 => select(EXTREME_FLOATS).prop_map(String::from),
        1 => any::<f64>().prop_map(toml_float),
        1 => (-100i64..100).prop_map(|i| i.to_string()),
    ]
    .boxed()
}

/// An integer literal; `tessellation` keeps accepted values ≤ 512.
pub fn int_lit(tessellation: bool) -> BoxedStrategy<String> {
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
pub fn odd_value() -> BoxedStrategy<String> {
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
pub fn value_for(key: &str, dirt: u32) -> BoxedStrategy<String> {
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
        "light_ambient" => choice_lit(&["attenuated", "constant"], &["Constant", "none"], d),
        "cull" => choice_lit(&["none", "back"], &["front", "Back"], d),
        "viewer" => choice_lit(&["local", "infinite"], &["far", "Infinite"], d),
        "projection" => choice_lit(&["perspective", "orthographic"], &["ortho", "Perspective"], d),
        "two_sided" => prop_oneof![4 => Just("true".to_owned()), 4 => Just("false".to_owned()), d => odd_value()].boxed(),
        "height:ortho" => scalar_lit(0.1, 20.0, d),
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
        "fov_y_deg" | "cutoff_deg" | "inner_cutoff_deg" => scalar_lit(1.0, 179.0, d),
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
pub fn structured_scene(dirt: u32) -> BoxedStrategy<String> {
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
            ("projection", 0.2),
            ("height:ortho", 0.1),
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
            ("light_ambient", 0.2),
            ("two_sided", 0.2),
            ("cull", 0.2),
            ("viewer", 0.2),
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
                ("inner_cutoff_deg", 0.3),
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
