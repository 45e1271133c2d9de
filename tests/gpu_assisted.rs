//! GPU-assisted validation (shader instrumentation that checks buffer and descriptor accesses
//! on the GPU) on every mode, with several objects (dynamic offsets) and flat mode's storage
//! buffers, with each kind's lights unrolled and, past `UNROLLED_LIGHTS`, in a loop. Opt-in
//! elsewhere (`VKSHADE_GPU_AV=1`) because it slows every draw.

mod common;

use vkshade::shading::ShadingMode;

#[test]
fn every_mode_is_clean_under_gpu_assisted_validation() {
    // Past the limit, the point lights' loop stays a loop (glsl/lighting.glsl, add_lights).
    let many = vkshade::interface::UNROLLED_LIGHTS + 1;
    let points =
        "[[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\ndiffuse = [0.2, 0.2, 0.2]\n"
            .repeat(many as usize);
    let text = "[image]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 1.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\
        [[objects]]\nshape = { kind = \"sphere\", segments = 16 }\ntranslate = [-1.0, 0.0, 0.0]\n\
        [[objects]]\nshape = { kind = \"torus\", segments = 16 }\ntranslate = [1.0, 0.0, 0.0]\n\
        [[objects]]\nshape = { kind = \"plane\", size = 6.0 }\ntranslate = [0.0, -1.0, 0.0]\n\
        [[lights]]\nkind = \"point\"\nposition = [2.0, 3.0, 4.0]\n\
        [[lights]]\nkind = \"spot\"\nposition = [0.0, 3.0, 3.0]\ndirection = [0.0, -1.0, -1.0]\n\
        [[lights]]\nkind = \"directional\"\ndirection = [0.0, -1.0, -0.5]\n";
    let ctx = common::context_with(true);
    for text in [text.to_string(), format!("{text}{points}")] {
        let scene = common::scene_from(&text, None);
        let frames = common::render_with(&ctx, &scene, &ShadingMode::ALL);
        for (mode, frame) in ShadingMode::ALL.iter().zip(&frames) {
            let (coverage, mean) = common::coverage_and_mean(frame);
            assert!(
                coverage > 0.2 && mean > 0.05,
                "{} with {} lights: empty or black",
                mode.name(),
                scene.lights.len()
            );
        }
    }
}
