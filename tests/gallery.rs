//! Every gallery scene (assets/gallery/*.toml, rendered to the README by
//! `scripts/run.sh gallery`) parses, renders validation-clean and not black in each mode it is
//! shown in, and agrees with the f64 reference (1/1024, as in reference_agreement.rs), at a
//! reduced size so the suite stays quick; its PNG from the color target `render` picks is within
//! one step of the float target's.

mod common;

use vkshade::eye::EyeScene;
use vkshade::gpu::RenderOptions;
use vkshade::output::{to_u8, ImageFormat};
use vkshade::shading::ShadingMode;

const TOLERANCE: f64 = 1.0 / 1024.0;
const WIDTH: u32 = 128;

/// The modes a scene's `# render: ... --mode LIST` line asks for (scripts/run.sh gallery).
fn render_modes(text: &str) -> Option<Vec<ShadingMode>> {
    let line = text.lines().find_map(|l| l.strip_prefix("# render: "))?;
    let mut words = line.split_whitespace();
    words.find(|&w| w == "--mode")?;
    let list = words.next()?;
    if list == "all" {
        return Some(ShadingMode::LIT.to_vec());
    }
    Some(
        list.split(',')
            .map(|m| ShadingMode::from_name(m).unwrap_or_else(|| panic!("bad mode {m:?}")))
            .collect(),
    )
}

#[test]
fn gallery_scenes_render_and_agree_with_the_reference() {
    let dir = common::manifest_dir().join("assets/gallery");
    let mut scenes: Vec<_> = std::fs::read_dir(&dir)
        .expect("assets/gallery")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 10, "only {} gallery scenes", scenes.len());
    let ctx = common::context();
    for path in &scenes {
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let text = std::fs::read_to_string(path).expect("read scene");
        let mut scene = vkshade::scene::parse(&text, path, &dir).unwrap_or_else(|e| panic!("{e}"));
        scene.height = (scene.height * WIDTH).div_ceil(scene.width);
        scene.width = WIDTH;
        let modes = render_modes(&text).unwrap_or_else(|| vec![scene.mode]);
        let eye = EyeScene::new(&scene);
        let frames = common::render_with(&ctx, &scene, &modes);
        // The PNG `render` writes comes from the narrow target its output needs: within one
        // step of the float target's.
        let target = ImageFormat::Png8.color_target(scene.encoding, &scene.antialias);
        let options = RenderOptions {
            target,
            ..RenderOptions::default()
        };
        let pngs = common::render_with_options(&ctx, &scene, &modes, &options);
        for ((&mode, frame), png) in modes.iter().zip(&frames).zip(&pngs) {
            let quantise = |v: f32| i32::from(to_u8(scene.encoding.encode(v)));
            let steps = frame
                .pixels
                .iter()
                .zip(&png.pixels)
                .flat_map(|(p, q)| (0..3).map(move |c| (quantise(p[c]) - quantise(q[c])).abs()))
                .max()
                .unwrap_or(0);
            assert!(
                steps <= 1,
                "gallery-{name}-{}: the {} target's PNG is {steps} steps from the float target's",
                mode.name(),
                target.name()
            );
        }
        for (&mode, frame) in modes.iter().zip(&frames) {
            let label = format!("gallery-{name}-{}", mode.name());
            let (coverage, mean) = common::coverage_and_mean(frame);
            assert!(
                coverage > 0.05 && mean > 0.01,
                "{label}: empty or black image"
            );
            let a = common::assert_agrees(&eye, frame, mode, 2, TOLERANCE, &label);
            assert!(
                a.compared >= 100,
                "{label}: only {} pixels compared",
                a.compared
            );
            eprintln!(
                "{label:>36}: {:>5} pixels, max error {:.2e}",
                a.compared, a.max_error
            );
        }
    }
    common::assert_validation_clean(&ctx);
}
