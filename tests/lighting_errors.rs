//! Bad lights and materials get a clear error naming the file, the field and the fix; never a
//! panic: point, directional, spot and Warn lights, materials (coefficients, base color and
//! factors, presets), depth cueing, the overflow and attenuation forms, the caps on colors,
//! attenuation and exponents, vector lengths and light positions f32 can shade; and the
//! defaults a valid light gets. These only parse and validate, except the light-count refusal,
//! which builds a renderer on lavapipe.

mod common;

use common::scene_text::{assert_error, light, object, parse, with_camera, SPHERE};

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

// ---- valid lights ---------------------------------------------------------------------------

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

// ---- strict values: lengths and ranges ----------------------------------------------------

#[test]
fn light_beyond_f32_range_is_refused() {
    // At 1e20 the shaders' squared distances overflow f32: the light would shade nothing.
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1e20, 0]"),
        &[
            "lights[0].position",
            "beyond ±1e18",
            "kind = \"directional\"",
        ],
    );
    assert_error(
        &light("kind = \"spot\"\nposition = [1e38, 0, 0]\ndirection = [-1, 0, 0]"),
        &["lights[0].position", "beyond ±1e18"],
    );
}

#[test]
fn light_vectors_of_the_wrong_length_are_refused() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\ndiffuse = [1, 1, 1, 1]"),
        &["lights[0].diffuse", "has 4 number(s)", "give exactly 3"],
    );
    assert_error(
        &light("kind = \"point\"\nposition = [0, 1, 0]\nattenuation = [1, 0, 0, 5]"),
        &["lights[0].attenuation", "has 4 number(s)", "[a, b, c]"],
    );
    assert_error(
        &light("kind = \"directional\"\ndirection = [0, -1]"),
        &["lights[0].direction", "has 2 number(s)"],
    );
    assert_error(
        &light("kind = \"warn\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nflaps = { x = [-1, 1, 5] }"),
        &["lights[0].flaps.x", "has 3 number(s)", "give exactly 2, [min, max]"],
    );
}

#[test]
fn material_vector_of_the_wrong_length_is_refused() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ kd = [1, 0, 0, 0] }}")),
        &[
            "objects[0].material.kd",
            "has 4 number(s)",
            "give exactly 3",
        ],
    );
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ color = [1, 0] }}")),
        &["objects[0].material.color", "has 2 number(s)"],
    );
}

#[test]
fn exponents_beyond_the_cap_are_refused() {
    assert_error(
        &object(&format!("{SPHERE}\nmaterial = {{ shininess = 1e300 }}")),
        &[
            "objects[0].material.shininess",
            "outside 0 to 1e6",
            "e.g. 10",
        ],
    );
    assert_error(
        &light("kind = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nexponent = 1e10"),
        &["lights[0].exponent", "outside 0 to 1e6"],
    );
}

#[test]
fn depth_cue_planes_f32_cannot_tell_apart_are_refused() {
    assert_error(
        &with_camera("[depth_cue]\ncolor = [0, 0, 0]\nfront = 1e6\nback = 1000000.01"),
        &[
            "depth_cue.back",
            "greater than depth_cue.front",
            "millionth",
        ],
    );
    assert_error(
        &with_camera("[depth_cue]\ncolor = [0, 0, 0]\nfront = 1\nback = 1e30"),
        &["depth_cue.back", "at most 4e18"],
    );
}

#[test]
fn light_count_beyond_the_pipeline_names_lights_and_the_fix() {
    use vkshade::eye::EyeScene;
    use vkshade::gpu::Renderer;
    use vkshade::plan::{Program, RenderOptions};
    use vkshade::shading::ShadingMode;

    // Lavapipe (CPU Vulkan) is part of this project's test setup.
    let ctx = common::context();
    let lights = "[[lights]]\nkind = \"point\"\nposition = [0, 1, 5]\n".repeat(300);
    let scene = parse(&with_camera(&format!("[[objects]]\n{SPHERE}\n{lights}")))
        .unwrap_or_else(|e| panic!("{e}"));
    let eye = EyeScene::new(&scene);
    let programs = [Program::from(ShadingMode::Phong)];
    let options = RenderOptions {
        generic: true,
        ..Default::default()
    };
    let err = Renderer::with_options(&ctx, &eye, &programs, &options)
        .err()
        .expect("300 lights exceed the generic pipeline's 256");
    assert!(
        matches!(
            err,
            vkshade::Error::DeviceLimit {
                setting: "lights",
                ..
            }
        ),
        "{err:?}"
    );
    let message = err.to_string();
    for needle in ["lights: ", "300 lights", "at most", "remove lights down to"] {
        assert!(message.contains(needle), "lacks {needle:?}: {message}");
    }
    common::assert_validation_clean(&ctx);
}

// ---- the model's options (issue 17) -------------------------------------------------------

#[test]
fn inner_cone_wider_than_the_cutoff() {
    assert_error(
        &light("kind = \"spot\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ncutoff_deg = 30.0\ninner_cutoff_deg = 40.0"),
        &["lights[0].inner_cutoff_deg", "outside [0, cutoff_deg = 30]", "e.g. 24"],
    );
}

#[test]
fn inner_cone_on_a_warn_light() {
    assert_error(
        &light("kind = \"warn\"\nposition = [0, 2, 0]\ndirection = [0, -1, 0]\ninner_cutoff_deg = 10.0"),
        &["lights[0].inner_cutoff_deg", "Warn", "kind = \"spot\""],
    );
}

#[test]
fn inner_cone_on_a_point_light() {
    assert_error(
        &light("kind = \"point\"\nposition = [0, 2, 0]\ninner_cutoff_deg = 10.0"),
        &[
            "lights[0].inner_cutoff_deg",
            "does not apply to a point light",
        ],
    );
}

#[test]
fn orthographic_height_on_a_perspective_camera() {
    assert_error(
        &common::scene_text::camera("eye = [0, 0, 3]\ntarget = [0, 0, 0]\nheight = 4.0"),
        &[
            "camera.height",
            "orthographic camera only",
            "projection = \"orthographic\"",
        ],
    );
}

#[test]
fn orthographic_height_out_of_range() {
    for height in ["0.0", "-2.0", "1e300"] {
        assert_error(
            &common::scene_text::camera(&format!(
                "eye = [0, 0, 3]\ntarget = [0, 0, 0]\nprojection = \"orthographic\"\nheight = {height}"
            )),
            &["camera.height", "world units"],
        );
    }
}

#[test]
fn unknown_model_option_values() {
    for (field, value, needle) in [
        ("light_ambient", "\"sometimes\"", "attenuated"),
        ("cull", "\"front\"", "back"),
        ("viewer", "\"far\"", "infinite"),
        ("two_sided", "\"yes\"", "two_sided"),
    ] {
        assert_error(
            &with_camera(&format!("[shading]\n{field} = {value}\n")),
            &[needle],
        );
    }
    assert_error(
        &format!(
            "{}projection = \"fisheye\"\n",
            common::scene_text::camera("eye = [0, 0, 3]\ntarget = [0, 0, 0]")
        ),
        &["perspective", "orthographic"],
    );
}
