//! Every TOML file the repository ships under `assets/` renders from a fresh copy of the tree
//! alone (`common::fresh_copy`: nothing beside it), under the validation layer, and the
//! images are lit: a scene in every mode through `render --mode all`, a jobs file through
//! `render --batch`. A scene that reads a file outside the repository fails here.

mod common;

use std::path::{Path, PathBuf};

/// Every file under `dir` whose name ends in `.<extension>`, sorted.
fn files(dir: &Path, extension: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("read a folder entry").path();
        if path.is_dir() {
            found.extend(files(&path, extension));
        } else if path.extension().is_some_and(|e| e == extension) {
            found.push(path);
        }
    }
    found.sort();
    found
}

/// Panics unless the PNG at `path` shows something besides `background` (8-bit): at least 2 %
/// of its pixels differ from it by more than two steps, and those are not all black. A black or
/// background-only frame fails.
fn assert_lit(path: &Path, background: [u8; 3]) {
    let image = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let lit: Vec<[u8; 3]> = image
        .pixels()
        .map(|p| p.0)
        .filter(|p| (0..3).any(|c| p[c].abs_diff(background[c]) > 2))
        .collect();
    let share = lit.len() as f64 / (image.width() * image.height()) as f64;
    let brightest = lit.iter().flatten().copied().max().unwrap_or(0);
    assert!(
        share >= 0.02 && brightest >= 24,
        "{} is not a lit image: {:.1} % of its pixels differ from the background {background:?}, \
         the brightest of them {brightest}",
        path.display(),
        100.0 * share
    );
}

/// The 8-bit background of a scene file, as the renderer writes it: the scene as the library
/// loads it, its background through its own encoding.
fn background(path: &Path) -> [u8; 3] {
    let scene = vkshade::scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let bg = scene.background.as_vec3().to_array();
    bg.map(|v| (scene.encoding.encode(v).clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn is_jobs_file(path: &Path) -> bool {
    let text = std::fs::read_to_string(path).expect("read a shipped TOML file");
    let value: toml::Table = text
        .parse()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    value.contains_key("jobs")
}

#[test]
fn every_shipped_scene_renders_from_the_tree_alone() {
    let (temp, copy) = common::fresh_copy();
    let out = temp.path().join("images");
    std::fs::create_dir(&out).expect("create the output folder");
    let shipped = files(&copy.join("assets"), "toml");
    let scenes: Vec<_> = shipped.iter().filter(|f| !is_jobs_file(f)).collect();
    assert!(
        scenes.len() >= 19,
        "only {} scenes under assets/",
        scenes.len()
    );
    for scene in scenes {
        let name = scene.strip_prefix(&copy).unwrap().display().to_string();
        let base = out.join(name.replace(['/', '.'], "_") + ".png");
        // Small, so the whole set stays quick; every mode, under the validation layer.
        let args = [
            scene.to_str().unwrap(),
            "-o",
            base.to_str().unwrap(),
            "--mode",
            "all",
            "--width",
            "96",
            "--height",
            "72",
            "--validate",
        ];
        let output = common::run_render(&copy, &args);
        assert!(
            output.status.success(),
            "{name} does not render from a fresh copy:\n{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let background = background(scene);
        for mode in ["flat", "gouraud", "phong", "quadratic"] {
            let image = base.with_file_name(format!(
                "{}-{mode}.png",
                base.file_stem().unwrap().to_string_lossy()
            ));
            assert_lit(&image, background);
        }
    }
}

/// The shipped jobs files render every image they promise (their first line says how many:
/// "... N images into ..."), validation-clean and lit.
#[test]
fn every_shipped_jobs_file_renders_from_the_tree_alone() {
    let (_temp, copy) = common::fresh_copy();
    let jobs: Vec<_> = files(&copy.join("assets"), "toml")
        .into_iter()
        .filter(|f| is_jobs_file(f))
        .collect();
    assert!(!jobs.is_empty(), "no jobs file under assets/");
    for file in jobs {
        let text = std::fs::read_to_string(&file).unwrap();
        let promised: usize = text
            .lines()
            .next()
            .and_then(|l| l.split(" images").next())
            .and_then(|l| l.rsplit(' ').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| {
                panic!(
                    "{}: its first line should say how many images it renders",
                    file.display()
                )
            });
        let before = std::collections::BTreeSet::from_iter(files(&copy, "png"));
        let output = common::run_render(&copy, &["--batch", file.to_str().unwrap(), "--validate"]);
        assert!(
            output.status.success(),
            "{} does not render from a fresh copy:\n{}",
            file.display(),
            String::from_utf8_lossy(&output.stderr)
        );
        let written: Vec<_> = files(&copy, "png")
            .into_iter()
            .filter(|p| !before.contains(p))
            .collect();
        assert_eq!(written.len(), promised, "{}", file.display());
        // Every job of a shipped jobs file uses its top-level scene, so they share its background.
        let table: toml::Table = text.parse().unwrap();
        let scene = table["scene"]
            .as_str()
            .expect("a shipped jobs file names its scene");
        let background = background(&file.parent().unwrap().join(scene));
        written.iter().for_each(|p| assert_lit(p, background));
    }
}
