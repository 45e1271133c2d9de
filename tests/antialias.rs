//! Multisampling and supersampling: validation-clean in every mode (Phong's and quadratic's
//! depth pre-pass on and off, flat's compute pass), silhouettes closer to the 4×4-supersampled
//! f64 truth, the interior unchanged, and clear refusals of what the device cannot do.

mod common;

use std::path::Path;

use vkshade::antialias::{Antialias, Filter};
use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{msaa_sample_counts, Context, RenderOptions, Renderer};
use vkshade::metrics::{self, ErrorStats};
use vkshade::reference::{render_truth, Reference, Truth, TruthOptions};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;

const SCENE: &str = r#"
[image]
width = 96
height = 72
background = [0.05, 0.05, 0.1]

[camera]
eye = [0.0, 0.4, 3.2]
target = [0.0, 0.0, 0.0]
fov_y_deg = 40.0

[[objects]]
shape = { kind = "sphere", segments = 64 }
material = { ka = [0.2, 0.15, 0.1], kd = [0.8, 0.6, 0.4], ks = [0.5, 0.5, 0.5], shininess = 30.0 }

[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
"#;

fn scene_with(antialias: Antialias) -> Scene {
    let mut scene = common::scene_from(SCENE, None);
    scene.antialias = antialias;
    scene
}

fn truth() -> Truth {
    let scene = scene_with(Antialias::default());
    render_truth(&EyeScene::new(&scene), &TruthOptions::default())
}

/// Every mode of `scene`, in one renderer, under validation.
fn render_all(ctx: &Context, scene: &Scene, depth_prepass: bool) -> Vec<(ShadingMode, Frame)> {
    let options = RenderOptions {
        depth_prepass,
        ..Default::default()
    };
    let frames = common::render_with_options(ctx, scene, &ShadingMode::LIT, &options);
    ShadingMode::LIT.into_iter().zip(frames).collect()
}

/// Pixels whose four corners lie on one triangle (so all of the pixel does: it is convex).
fn pixels_inside_one_triangle(scene: &Scene) -> Vec<(u32, u32)> {
    let eye = EyeScene::new(scene);
    let reference = Reference::new(&eye);
    let mut inside = Vec::new();
    for y in 0..scene.height {
        for x in 0..scene.width {
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                .map(|(dx, dy)| reference.hit(f64::from(x) + dx, f64::from(y) + dy));
            let one = corners.iter().all(|h| {
                h.as_ref()
                    .zip(corners[0].as_ref())
                    .is_some_and(|(h, first)| (h.draw, h.triangle) == (first.draw, first.triangle))
            });
            if one {
                inside.push((x, y));
            }
        }
    }
    inside
}

fn errors(frame: &Frame, truth: &Truth) -> (ErrorStats, ErrorStats) {
    assert_eq!((frame.width, frame.height), (truth.width, truth.height));
    assert_eq!(frame.non_finite_count(), 0);
    metrics::pixel_errors(frame, truth)
}

/// Compares each mode of `frames` with the same mode without anti-aliasing: the silhouette
/// error must fall to `at_most` of it; the interior error must not grow by more than `slack`
/// (if given).
fn assert_smoother(
    label: &str,
    frames: &[(ShadingMode, Frame)],
    plain: &[(ShadingMode, Frame)],
    truth: &Truth,
    at_most: f64,
    slack: Option<f64>,
) {
    for ((mode, frame), (_, without)) in frames.iter().zip(plain) {
        let (interior, silhouette) = errors(frame, truth);
        let (interior0, silhouette0) = errors(without, truth);
        eprintln!(
            "{label} {}: silhouette RMSE {:.3e} (without {:.3e}), interior {:.3e} (without {:.3e})",
            mode.name(),
            silhouette.rmse,
            silhouette0.rmse,
            interior.rmse,
            interior0.rmse
        );
        assert!(
            silhouette.rmse < at_most * silhouette0.rmse,
            "{label} {}: silhouette RMSE {:.3e} is not below {at_most} × {:.3e}",
            mode.name(),
            silhouette.rmse,
            silhouette0.rmse
        );
        if let Some(slack) = slack {
            assert!(
                interior.rmse <= interior0.rmse * (1.0 + slack) + 1e-4,
                "{label} {}: interior RMSE {:.3e} grew from {:.3e}",
                mode.name(),
                interior.rmse,
                interior0.rmse
            );
        }
        common::save(frame, &format!("aa-{label}-{}", mode.name()));
    }
}

#[test]
fn multisampling_smooths_silhouettes_in_every_mode() {
    let ctx = common::context();
    let counts = msaa_sample_counts(&ctx);
    eprintln!("{}: sample counts {counts:?}", ctx.device_name());
    assert!(counts.contains(&1), "{counts:?}");
    let Some(&samples) = counts.iter().find(|&&n| n > 1) else {
        eprintln!("SKIPPED: this device offers no multisampling");
        return;
    };
    let truth = truth();
    let plain_scene = scene_with(Antialias::default());
    let msaa = Antialias {
        msaa: samples,
        ..Antialias::default()
    };
    for prepass in [true, false] {
        let plain = render_all(&ctx, &scene_with(Antialias::default()), prepass);
        let multi = render_all(&ctx, &scene_with(msaa), prepass);
        let label = format!("msaa{samples}{}", if prepass { "" } else { "-no-prepass" });
        // A pixel two triangles share is shaded at its centre by each, which lies outside one
        // of them: extrapolated, slightly off (most at the rim, where normals turn fast), so
        // the interior RMSE is not the measure. A pixel inside one triangle is unchanged.
        assert_smoother(&label, &multi, &plain, &truth, 0.7, None);
        let inside = pixels_inside_one_triangle(&plain_scene);
        assert!(inside.len() > 200, "{} pixels", inside.len());
        for ((mode, a), (_, b)) in multi.iter().zip(&plain) {
            let diff = inside
                .iter()
                .flat_map(|&(x, y)| {
                    let (p, q) = (a.pixel(x, y), b.pixel(x, y));
                    (0..4).map(move |c| (p[c] - q[c]).abs())
                })
                .fold(0.0, f32::max);
            // Unchanged up to f32 rounding: the multisampled pipeline is compiled on its own,
            // and the specular power (30) amplifies a rounding of the normal about 30-fold.
            assert!(diff < 4e-6, "{label} {}: changed by {diff}", mode.name());
        }
        if prepass {
            common::save(&plain[2].1, "aa-none-phong");
        }
    }
    // The pre-pass changes nothing but cost, multisampled too (it uses the same samples).
    let with = render_all(&ctx, &scene_with(msaa), true);
    let without = render_all(&ctx, &scene_with(msaa), false);
    for ((mode, a), (_, b)) in with.iter().zip(&without) {
        let diff = a.max_difference(b);
        assert!(
            diff < 1e-5,
            "{}: pre-pass changes the image by {diff}",
            mode.name()
        );
    }
}

#[test]
fn supersampling_smooths_silhouettes_with_either_filter() {
    let ctx = common::context();
    let truth = truth();
    let plain = render_all(&ctx, &scene_with(Antialias::default()), true);
    for (k, filter, slack) in [
        (2, Filter::Box, 0.05),
        (3, Filter::Box, 0.05),
        (2, Filter::Tent, 0.3),
    ] {
        let aa = Antialias {
            supersample: k,
            filter,
            ..Antialias::default()
        };
        let frames = render_all(&ctx, &scene_with(aa), true);
        assert_smoother(&aa.label(), &frames, &plain, &truth, 0.8, Some(slack));
        for (_, f) in &frames {
            assert!(f.timings.downsample_ms > 0.0, "no downsampling time");
        }
    }
    // Both at once, where the device multisamples.
    if msaa_sample_counts(&ctx).contains(&4) {
        let aa = Antialias {
            msaa: 4,
            supersample: 2,
            filter: Filter::Box,
        };
        let frames = render_all(&ctx, &scene_with(aa), true);
        assert_smoother(&aa.label(), &frames, &plain, &truth, 0.7, Some(0.05));
    }
}

#[test]
fn an_unoffered_sample_count_is_refused_naming_the_offered_ones() {
    let ctx = common::context();
    let counts = msaa_sample_counts(&ctx);
    let Some(missing) = (0..7).map(|i| 1u32 << i).find(|n| !counts.contains(n)) else {
        eprintln!("SKIPPED: this device offers every sample count");
        return;
    };
    let scene = scene_with(Antialias {
        msaa: missing,
        ..Antialias::default()
    });
    let eye = EyeScene::new(&scene);
    let err = Renderer::new(&ctx, &eye, &[ShadingMode::Phong])
        .err()
        .expect("an unoffered sample count must fail")
        .to_string();
    let offered: Vec<String> = counts.iter().map(u32::to_string).collect();
    assert!(err.contains(&format!("msaa = {missing}")), "{err}");
    assert!(err.contains(&offered.join(", ")), "{err}");
    common::assert_validation_clean(&ctx);
}

#[test]
fn a_supersampled_target_beyond_the_device_limit_is_refused() {
    let ctx = common::context();
    let mut scene = scene_with(Antialias {
        supersample: 2,
        ..Antialias::default()
    });
    scene.width = ctx.max_image_side();
    scene.height = 2;
    let eye = EyeScene::new(&scene);
    let err = Renderer::new(&ctx, &eye, &[ShadingMode::Flat])
        .err()
        .expect("a target beyond the device's limit must fail");
    // A typed error that names the setting to change.
    assert!(
        matches!(
            err,
            vkshade::Error::DeviceLimit {
                setting: "image.supersample",
                ..
            }
        ),
        "{err:?}"
    );
    let err = err.to_string();
    assert!(
        err.contains("supersample = 2") && err.contains("larger than this device allows"),
        "{err}"
    );
    assert!(err.contains("lower image.supersample"), "{err}");
    common::assert_validation_clean(&ctx);
}

#[test]
fn scene_file_anti_aliasing_fields() {
    let with = |image: &str| {
        let text = SCENE.replace("[image]\n", &format!("[image]\n{image}\n"));
        vkshade::scene::parse(&text, Path::new("aa.toml"), Path::new("."))
    };
    let scene = with("msaa = 4\nsupersample = 2\nfilter = \"tent\"").expect("valid");
    assert_eq!(
        scene.antialias,
        Antialias {
            msaa: 4,
            supersample: 2,
            filter: Filter::Tent
        }
    );
    assert_eq!(with("").expect("valid").antialias, Antialias::default());
    for (field, bad, says) in [
        ("image.msaa", "msaa = 3", "use 1 (off), 2, 4"),
        ("image.msaa", "msaa = 0", "use 1 (off), 2, 4"),
        ("image.supersample", "supersample = 0", "use 1 (off) to 8"),
        ("image.supersample", "supersample = 100", "use 1 (off) to 8"),
    ] {
        let err = with(bad).expect_err(bad).to_string();
        assert!(
            err.starts_with("aa.toml: ") && err.contains(field) && err.contains(says),
            "{bad}: {err}"
        );
    }
    let err = with("filter = \"gauss\"")
        .expect_err("bad filter")
        .to_string();
    assert!(
        err.contains("aa.toml: line") && err.contains("box"),
        "{err}"
    );
}
