//! The f64 truth and the error measures against the GPU: Phong shading of a finely tessellated
//! sphere matches the exact sphere, and the seeds' ordering of the modes holds where it must.

mod common;

// The benchmark's case runner (scenes, light rigs, one timed and compared case), as `bench`
// runs it.
use vkshade_bench::case as bench;

use bench::{Case, Geometry, RunOptions};
use vkshade::eye::EyeScene;
use vkshade::metrics;
use vkshade::reference::{render_truth, TruthOptions};
use vkshade::shading::ShadingMode;

const RUN: RunOptions = RunOptions {
    warmup: 0,
    frames: 1,
    depth_prepass: true,
    adaptive_tolerance: vkshade::shading::DEFAULT_ADAPTIVE_TOLERANCE,
};

fn case(segments: u32, lights: usize) -> Case {
    Case {
        geometry: Geometry::Sphere { segments },
        lights,
        width: 128,
        height: 128,
        antialias: Default::default(),
    }
}

#[test]
fn phong_on_a_fine_sphere_matches_the_exact_sphere_within_one_step() {
    let ctx = common::context();
    let c = case(512, 4);
    let truth = bench::truth(&c, 4);
    let (result, images) = bench::run_case(&ctx, &c, &truth, &RUN).expect("bench case");
    common::assert_validation_clean(&ctx);
    let phong = result
        .modes
        .iter()
        .find(|m| m.mode == ShadingMode::Phong)
        .expect("phong ran");
    let e = phong.errors.interior;
    eprintln!(
        "phong, 512 segments: interior RMSE {:.2e}, max {:.2e} over {} pixels",
        e.rmse, e.max_abs, e.pixels
    );
    assert!(e.pixels > 2000, "too few interior pixels: {}", e.pixels);
    assert!(e.rmse < 1.0 / 255.0, "interior RMSE {} ≥ 1/255", e.rmse);
    assert_eq!(phong.non_finite, 0);
    let frame = &images
        .frames
        .iter()
        .find(|(m, _)| *m == ShadingMode::Phong)
        .expect("frame")
        .1;
    let (_, mean) = common::coverage_and_mean(frame);
    assert!(mean > 0.05, "the sphere is black");
}

#[test]
fn coarse_tessellation_orders_the_modes_as_the_seeds_say() {
    // At 16 segments a sharp highlight falls inside triangles: Gouraud misses part of it and
    // flat shows facets, so interior error is flat > Gouraud > Phong (deterministic: no timing).
    let ctx = common::context();
    let c = case(16, 1);
    let truth = bench::truth(&c, 4);
    let (result, _) = bench::run_case(&ctx, &c, &truth, &RUN).expect("bench case");
    common::assert_validation_clean(&ctx);
    let rmse = |mode| {
        result
            .modes
            .iter()
            .find(|m| m.mode == mode)
            .expect("mode ran")
            .errors
            .interior
            .rmse
    };
    let (flat, gouraud, phong) = (
        rmse(ShadingMode::Flat),
        rmse(ShadingMode::Gouraud),
        rmse(ShadingMode::Phong),
    );
    eprintln!("16 segments: flat {flat:.3e}, gouraud {gouraud:.3e}, phong {phong:.3e}");
    assert!(
        flat > gouraud && gouraud > phong,
        "flat {flat}, gouraud {gouraud}, phong {phong}"
    );
}

#[test]
fn the_truth_compared_with_itself_has_no_error() {
    let scene = bench::scene(&case(32, 4));
    let truth = render_truth(
        &EyeScene::new(&scene),
        &TruthOptions {
            samples_per_axis: 2,
        },
    );
    let e = metrics::compare(&truth.to_frame(), &truth);
    assert!(e.interior.pixels > 1000);
    assert!(e.interior.max_abs < 1e-6, "{:?}", e.interior); // f32 rounding of the frame only
    assert!(e.ssim > 0.999, "SSIM {}", e.ssim);
}
