//! The narrow color targets a PNG renders into (8-bit unorm for linear 8-bit PNGs, 16-bit unorm
//! for sRGB and 16-bit PNGs) give files within one step of what the float target gives, in every
//! mode, validation-clean. (Anti-aliased renders keep the float target: `ImageFormat::color_target`.)

mod common;

use vkshade::encoding::Encoding;
use vkshade::frame::Frame;
use vkshade::gpu::{ColorTarget, Context, RenderOptions};
use vkshade::output::{to_u16, to_u8};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;

// A highlight bright enough to saturate (the model clamps it before the target sees it), a
// dim flank (where sRGB encoding is steepest), depth cueing and a spot light.
const SCENE: &str = r#"
[image]
width = 96
height = 72
background = [0.02, 0.03, 0.06]

[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]
fov_y_deg = 40.0

[depth_cue]
color = [0.1, 0.1, 0.2]
front = 2.5
back = 4.0
front_scale = 1.0
back_scale = 0.6

[[objects]]
shape = { kind = "torus", segments = 32 }
material = { ka = [0.2, 0.15, 0.1], kd = [0.8, 0.6, 0.4], ks = [0.9, 0.9, 0.9], shininess = 30.0 }

[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
diffuse = [1.5, 1.5, 1.5]
specular = [2.0, 2.0, 2.0]

[[lights]]
kind = "spot"
position = [-2.0, 1.0, 3.0]
direction = [0.5, -0.2, -1.0]
cutoff_deg = 25.0
exponent = 4.0
"#;

fn render_all(ctx: &Context, scene: &Scene, target: ColorTarget) -> Vec<Frame> {
    let options = RenderOptions {
        target,
        ..Default::default()
    };
    common::render_with_options(ctx, scene, &ShadingMode::LIT, &options)
}

/// The largest difference, in file steps, between the two frames written through `quantise`,
/// and how many channel values differ at all.
fn steps_apart(a: &Frame, b: &Frame, quantise: impl Fn(f32) -> i64) -> (i64, usize) {
    let mut worst = 0;
    let mut differing = 0;
    for (p, q) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..4 {
            let d = (quantise(p[c]) - quantise(q[c])).abs();
            worst = worst.max(d);
            differing += usize::from(d > 0);
        }
    }
    (worst, differing)
}

#[test]
fn narrow_targets_write_the_float_targets_files_within_one_step() {
    let ctx = common::context();
    let scene = common::scene_from(SCENE, None);
    let float = render_all(&ctx, &scene, ColorTarget::Float);
    let unorm8 = render_all(&ctx, &scene, ColorTarget::Unorm8);
    let unorm16 = render_all(&ctx, &scene, ColorTarget::Unorm16);
    for (i, mode) in ShadingMode::LIT.iter().enumerate() {
        let what = mode.name();
        let (covered, mean) = common::coverage_and_mean(&float[i]);
        assert!(
            covered > 0.2 && mean > 0.1,
            "{what}: the image is nearly empty"
        );
        let saturated = float[i].pixels.iter().filter(|p| p[0] >= 1.0).count();
        assert!(saturated > 0, "{what}: the highlight should saturate");
        let u8_of = |v: f32| i64::from(to_u8(Encoding::Linear.encode(v)));
        let srgb8 = |v: f32| i64::from(to_u8(Encoding::Srgb.encode(v)));
        let u16_of = |v: f32| i64::from(to_u16(v));
        for (name, narrow, quantise) in [
            (
                "8-bit linear PNG from the 8-bit target",
                &unorm8[i],
                &u8_of as &dyn Fn(f32) -> i64,
            ),
            (
                "8-bit sRGB PNG from the 16-bit target",
                &unorm16[i],
                &srgb8 as &dyn Fn(f32) -> i64,
            ),
            ("16-bit PNG from the 16-bit target", &unorm16[i], &u16_of),
        ] {
            let (worst, differing) = steps_apart(&float[i], narrow, quantise);
            eprintln!("{what}, {name}: {differing} channel values differ, by at most {worst}");
            assert!(
                worst <= 1,
                "{what}, {name}: {worst} steps from the float target's file"
            );
        }
    }
}

/// The 8-bit readback (`render_rgba8_into`, what `render` writes an 8-bit PNG from) holds the
/// same values as the float readback of the same target, writes the same file byte for byte,
/// and reuses its buffer from frame to frame; other targets refuse it.
#[test]
fn eight_bit_readback_is_the_float_readback_of_the_same_target() {
    use vkshade::eye::EyeScene;
    use vkshade::frame::Frame8;
    use vkshade::gpu::{Program, Renderer};
    use vkshade::output::{encode_frame, encode_frame8, ImageFormat};

    let ctx = common::context();
    let scene = common::scene_from(SCENE, None);
    let eye = EyeScene::new(&scene);
    let programs: Vec<Program> = ShadingMode::LIT.iter().map(|&m| m.into()).collect();
    let options = |target| RenderOptions {
        target,
        ..Default::default()
    };
    let mut renderer =
        Renderer::with_options(&ctx, &eye, &programs, &options(ColorTarget::Unorm8)).unwrap();
    assert!(renderer.reads_rgba8());
    let path = std::path::Path::new("out.png");
    let mut frame8 = Frame8::default();
    for &mode in &ShadingMode::LIT {
        let float = renderer.render(mode).unwrap();
        renderer
            .render_rgba8_into(mode.into(), &mut frame8)
            .unwrap();
        let kept = frame8.rgba.as_ptr();
        renderer
            .render_rgba8_into(mode.into(), &mut frame8)
            .unwrap();
        assert_eq!(
            kept,
            frame8.rgba.as_ptr(),
            "{}: the buffer was reallocated",
            mode.name()
        );
        let (covered, mean) = common::coverage_and_mean(&float);
        assert!(covered > 0.2 && mean > 0.1, "{}: nearly empty", mode.name());
        assert_eq!(frame8.to_frame().pixels, float.pixels, "{}", mode.name());
        assert_eq!(
            encode_frame8(path, &frame8).unwrap(),
            encode_frame(path, &float, ImageFormat::Png8, Encoding::Linear).unwrap(),
            "{}: the files differ",
            mode.name()
        );
    }
    assert!(encode_frame8(std::path::Path::new("out.exr"), &frame8).is_err());
    drop(renderer);

    let mut float_target =
        Renderer::with_options(&ctx, &eye, &programs, &options(ColorTarget::Float)).unwrap();
    assert!(!float_target.reads_rgba8());
    let refused = float_target.render_rgba8_into(ShadingMode::Phong.into(), &mut frame8);
    assert!(refused.is_err_and(|e| e.to_string().contains("8-bit target")));
    drop(float_target);
    common::assert_validation_clean(&ctx);
}
