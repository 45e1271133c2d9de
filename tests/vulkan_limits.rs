//! Device limits: work the device cannot take in one piece is split to fit, under the
//! validation layer. On lavapipe's own limits, flat mode at and past maxComputeWorkGroupCount
//! and maxStorageBufferRange (one object of 8.4 M and one of 11.2 M triangles, rendered
//! small); on limits a test lowers (`Context::lower_limits`), small meshes sliced and chunked
//! as huge ones would be, against the same scene unsliced; and what cannot fit is refused
//! with the setting to change.

mod common;

use std::time::Instant;

use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::{Context, DeviceLimits, Renderer};
use vkshade::mesh::{torus, Mesh};
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;
use vkshade::Error;

/// One torus, seen at an angle, lit by one point light; diffuse and ambient only, so flat and
/// Gouraud differ only by the tessellation (tiny here) and can check each other.
fn torus_scene(width: u32, height: u32, mesh: Option<Mesh>) -> Scene {
    let text = format!(
        r#"
[image]
width = {width}
height = {height}
[camera]
eye = [0.0, 2.2, 2.6]
target = [0.0, 0.0, 0.0]
fov_y_deg = 45.0
[shading]
global_ambient = [0.05, 0.05, 0.05]
[[objects]]
shape = {{ kind = "torus", major_radius = 1.0, minor_radius = 0.4, segments = 24, sides = 12 }}
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.8, 0.6, 0.4], ks = [0.0, 0.0, 0.0], shininess = 1.0 }}
[[lights]]
kind = "point"
position = [2.0, 3.0, 2.0]
"#
    );
    let mut scene = common::scene_from(&text, None);
    if let Some(mesh) = mesh {
        let part = &mut scene.objects[0].parts[0];
        part.mesh = mesh;
        part.shape = None;
    }
    scene
}

/// A torus of `segments × sides` quads cut to its first `triangles` triangles (a gap in the
/// last ring, where fewer are asked for than it has).
fn torus_mesh(segments: u32, sides: u32, triangles: usize) -> Mesh {
    let mut mesh = torus(1.0, 0.4, segments, sides);
    assert!(mesh.triangle_count() >= triangles);
    mesh.indices.truncate(3 * triangles);
    mesh
}

/// Render `modes` of `scene` with one renderer; the renderer's slices and windows too.
fn render(ctx: &Context, scene: &Scene, modes: &[ShadingMode]) -> (Vec<Frame>, (usize, usize)) {
    let eye = EyeScene::new(scene);
    let mut renderer = Renderer::new(ctx, &eye, modes).unwrap_or_else(|e| panic!("{e}"));
    let frames = modes
        .iter()
        .map(|&m| renderer.render(m).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let slicing = renderer.slicing();
    drop(renderer);
    common::assert_validation_clean(ctx);
    (frames, slicing)
}

fn assert_lit(frame: &Frame, what: &str) {
    let (coverage, mean) = common::coverage_and_mean(frame);
    assert_eq!(frame.non_finite_count(), 0, "{what}");
    assert!(coverage > 0.2, "{what}: covers only {coverage:.2}");
    assert!(mean > 0.1, "{what}: black (mean {mean:.3})");
}

/// Flat against Gouraud on pixels inside the surface (the pixel and its four neighbours
/// covered): with triangles far below a pixel, a face's color and its corners' agree to the
/// tessellation's angle, while a triangle given another's color (a wrong slice or window
/// offset) or none (a slice not dispatched) is off by far more.
fn assert_flat_matches_gouraud(flat: &Frame, gouraud: &Frame, what: &str) {
    let (w, h) = (flat.width, flat.height);
    let inside = |x: u32, y: u32| {
        [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]
            .iter()
            .all(|&(dx, dy)| {
                let (x, y) = (x as i64 + dx, y as i64 + dy);
                x >= 0
                    && y >= 0
                    && x < w as i64
                    && y < h as i64
                    && flat.covered(x as u32, y as u32)
                    && gouraud.covered(x as u32, y as u32)
            })
    };
    let (mut compared, mut worst, mut sum) = (0usize, 0f32, 0f64);
    for y in 0..h {
        for x in 0..w {
            if !inside(x, y) {
                continue;
            }
            let (a, b) = (flat.pixel(x, y), gouraud.pixel(x, y));
            let d = (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max);
            worst = worst.max(d);
            sum += f64::from(d);
            compared += 1;
        }
    }
    assert!(compared > 500, "{what}: only {compared} interior pixels");
    let mean = sum / compared as f64;
    eprintln!("{what}: flat - Gouraud: max {worst:.5}, mean {mean:.6} over {compared} pixels");
    assert!(
        worst < 0.01 && mean < 0.001,
        "{what}: flat and Gouraud differ by up to {worst:.4} (mean {mean:.5}) on {compared} pixels"
    );
}

/// Flat and Gouraud of `mesh` on this device's own limits: validation-clean, lit, flat within
/// the tessellation of Gouraud. Returns the flat frame and the slicing.
fn render_huge(ctx: &Context, mesh: Mesh, name: &str) -> (Frame, (usize, usize)) {
    let triangles = mesh.triangle_count();
    let scene = torus_scene(64, 48, Some(mesh));
    let start = Instant::now();
    let (frames, slicing) = render(ctx, &scene, &[ShadingMode::Flat, ShadingMode::Gouraud]);
    eprintln!(
        "{name}: {triangles} triangles in {} slices, {} windows: {:.1} s",
        slicing.0,
        slicing.1,
        start.elapsed().as_secs_f64()
    );
    common::save(&frames[0], &format!("vulkan-limits-{name}-flat"));
    common::save(&frames[1], &format!("vulkan-limits-{name}-gouraud"));
    assert_lit(&frames[0], name);
    assert_flat_matches_gouraud(&frames[0], &frames[1], name);
    (frames.into_iter().next().unwrap(), slicing)
}

/// Lavapipe's limits, which the two large tests are sized for (elsewhere they still render
/// and check, only not exactly at the limit).
const LAVAPIPE_GROUPS: u32 = 65535;
const LAVAPIPE_STORAGE_RANGE: u32 = 1 << 27;

#[test]
fn flat_exactly_at_the_dispatch_and_storage_limits() {
    let ctx = common::context();
    let limits = ctx.limits();
    // 2^23 triangles: the triangle colors fill exactly 128 MiB, one whole window; the first
    // two slices are exactly 65535 groups of 64 triangles.
    let triangles = 1usize << 23;
    if (
        limits.compute_work_group_count_x,
        limits.storage_buffer_range,
    ) != (LAVAPIPE_GROUPS, LAVAPIPE_STORAGE_RANGE)
    {
        eprintln!("not lavapipe's limits ({limits:?}): the sizes are not at this device's limits");
    }
    let (_, (slices, windows)) = render_huge(&ctx, torus_mesh(2048, 2048, triangles), "at");
    if limits.compute_work_group_count_x == LAVAPIPE_GROUPS {
        // 4,194,240 + 4,194,240 + 128.
        assert_eq!(slices, 3);
    }
    if limits.storage_buffer_range == LAVAPIPE_STORAGE_RANGE {
        assert_eq!(windows, 1, "128 MiB of colors fit one window exactly");
    }
}

#[test]
fn flat_past_the_dispatch_and_storage_limits() {
    let ctx = common::context();
    let limits = ctx.limits();
    // 2048 × 2732 quads: 5.6 M vertices and 11.2 M triangles, so the vertices (134.3 MB),
    // the indices (134.3 MB) and the triangle colors (179 MB) each pass 128 MiB, and the
    // triangles 2.7 times one dispatch.
    let mesh = torus_mesh(2048, 2732, 2 * 2048 * 2732);
    let (flat, (slices, windows)) = render_huge(&ctx, mesh.clone(), "past");
    if limits.compute_work_group_count_x == LAVAPIPE_GROUPS {
        assert_eq!(slices, 3);
    }
    if limits.storage_buffer_range == LAVAPIPE_STORAGE_RANGE {
        assert!(windows >= 2, "{windows} windows");
    }
    // Cut smaller, the image is the same: slices and windows change nothing but cost.
    ctx.lower_limits(|l| {
        l.compute_work_group_count_x = 40_000;
        l.storage_buffer_range = 100 << 20;
    });
    let scene = torus_scene(64, 48, Some(mesh));
    let (frames, (smaller, _)) = render(&ctx, &scene, &[ShadingMode::Flat]);
    assert!(smaller > slices);
    let d = flat.max_difference(&frames[0]);
    assert!(d <= 1e-6, "sliced smaller, flat differs by {d}");
}

/// A change to the device limits a test makes.
type Lower = fn(&mut DeviceLimits);

/// Small limits: every mode of a few objects (one of them an OBJ whose vertices are not in
/// triangle order), sliced and windowed, against the same scene's images on the device's
/// limits (one slice per object, one window): identical within 1e-6.
#[test]
fn lowered_limits_slice_and_window_without_changing_the_image() {
    let text = r#"
[image]
width = 96
height = 72
[camera]
eye = [0.0, 1.5, 5.0]
target = [0.0, 0.0, 0.0]
[shading]
global_ambient = [0.05, 0.05, 0.05]
[[objects]]
shape = { kind = "sphere", segments = 24, rings = 12 }
translate = [-1.3, 0.0, 0.0]
scale = 0.8
material = { ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
[[objects]]
mesh = "assets/models/teapot.obj"
translate = [1.2, -0.4, 0.0]
scale = 0.45
material = { ka = [0.2, 0.2, 0.2], kd = [0.3, 0.6, 0.7], ks = [0.4, 0.4, 0.4], shininess = 30.0 }
[[objects]]
shape = { kind = "torus", major_radius = 1.0, minor_radius = 0.3, segments = 20, sides = 10 }
translate = [0.0, -1.0, -1.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.8, 0.8, 0.3], ks = [0.3, 0.3, 0.3], shininess = 10.0 }
[[lights]]
kind = "point"
position = [2.0, 3.0, 4.0]
"#;
    let scene = common::scene_from(text, None);
    let modes = ShadingMode::ALL;
    let ctx = common::context();
    let (expected, (slices, windows)) = render(&ctx, &scene, &modes);
    let draws = EyeScene::new(&scene).draws.len();
    assert_eq!((slices, windows), (draws, 1), "on the device's limits");
    for (mode, frame) in modes.iter().zip(&expected) {
        assert_lit(frame, mode.name());
    }
    common::save(&expected[0], "vulkan-limits-unsliced-flat");
    let cases: [(&str, Lower); 4] = [
        // 3 groups: 192 triangles per dispatch.
        ("dispatch", |l| l.compute_work_group_count_x = 3),
        // Windows of 4 KiB: 170 vertices, 1024 indices, 256 colors.
        ("storage", |l| l.storage_buffer_range = 4096),
        // Index values up to 99: slices of 100 vertices.
        ("index value", |l| l.draw_indexed_index_value = 99),
        ("all", |l| {
            l.compute_work_group_count_x = 2;
            l.storage_buffer_range = 3 * 1024;
            l.draw_indexed_index_value = 50;
        }),
    ];
    for (name, lower) in cases {
        // Each case on a fresh context: lowering is for good.
        let ctx = common::context();
        ctx.lower_limits(lower);
        let (frames, (slices, windows)) = render(&ctx, &scene, &modes);
        assert!(slices > 3, "{name}: {slices} slices");
        if name != "index value" && name != "dispatch" {
            assert!(windows > 1, "{name}: {windows} windows");
        }
        for ((mode, frame), expected) in modes.iter().zip(&frames).zip(&expected) {
            let d = frame.max_difference(expected);
            if d > 1e-6 {
                common::save(frame, &format!("vulkan-limits-{name}-{}", mode.name()));
            }
            assert!(d <= 1e-6, "{name}: {} differs by {d}", mode.name());
        }
        if name == "all" {
            common::save(&frames[0], "vulkan-limits-sliced-flat");
        }
    }
}

/// At a lowered dispatch limit exactly: one slice of exactly that many groups; one triangle
/// more takes two.
#[test]
fn a_slice_at_the_dispatch_limit_is_one_dispatch() {
    // 24 × 11 quads: 528 triangles, 8.25 groups of 64.
    for (groups, triangles, slices) in [(8, 512, 1), (8, 513, 2), (9, 528, 1)] {
        let ctx = common::context();
        ctx.lower_limits(|l| l.compute_work_group_count_x = groups);
        let scene = torus_scene(64, 48, Some(torus_mesh(24, 11, triangles)));
        let (frames, (n, _)) = render(&ctx, &scene, &[ShadingMode::Flat]);
        assert_eq!(n, slices, "{triangles} triangles, {groups} groups");
        assert_lit(&frames[0], "at the lowered dispatch limit");
    }
}

#[test]
fn limits_are_lowered_never_raised() {
    let ctx = common::context();
    let device = ctx.limits();
    eprintln!("{} limits: {device:?}", ctx.device_name());
    ctx.lower_limits(|l| {
        l.storage_buffer_range = u32::MAX;
        l.compute_work_group_count_x = 7;
    });
    let lowered = ctx.limits();
    assert_eq!(lowered.storage_buffer_range, device.storage_buffer_range);
    assert_eq!(
        lowered.compute_work_group_count_x,
        7.min(device.compute_work_group_count_x)
    );
}

fn refusal(lower: impl FnOnce(&mut DeviceLimits), scene: &Scene) -> (&'static str, String) {
    let ctx = common::context();
    ctx.lower_limits(lower);
    let eye = EyeScene::new(scene);
    let err = Renderer::new(&ctx, &eye, &ShadingMode::ALL)
        .err()
        .expect("beyond the limit, the renderer must refuse");
    common::assert_validation_clean(&ctx);
    assert_eq!(ctx.live_objects(), 0);
    match err {
        Error::DeviceLimit { setting, message } => (setting, message),
        other => panic!("expected a DeviceLimit refusal, got {other:?}"),
    }
}

#[test]
fn what_cannot_be_split_is_refused_with_the_setting_to_change() {
    let scene = torus_scene(64, 48, None);
    // A 64×48 float target is 48 KiB; a torus of 64 × 64 quads has 96 KiB of vertices.
    let (setting, message) = refusal(|l| l.memory_allocation_size = 4096, &scene);
    assert_eq!(setting, "image.width/height", "{message}");
    let finer = torus_scene(64, 48, Some(torus_mesh(64, 64, 2 * 64 * 64)));
    let (setting, message) = refusal(|l| l.memory_allocation_size = 64 * 48 * 16, &finer);
    assert_eq!(setting, "objects", "{message}");
    assert!(
        message.contains("more than this device allocates at once")
            && message.contains("use fewer or coarser objects"),
        "{message}"
    );
    // A render target beyond one allocation.
    let big = torus_scene(1024, 1024, None);
    let (setting, message) = refusal(|l| l.memory_allocation_size = 1 << 20, &big);
    assert_eq!(setting, "image.width/height");
    assert!(message.contains("render target"), "{message}");
    // A storage range too small for one triangle.
    let (setting, message) = refusal(|l| l.storage_buffer_range = 16, &scene);
    assert_eq!(setting, "device");
    assert!(message.contains("cannot hold one triangle"), "{message}");
    // Fixed needs below Vulkan's minima (a device that is not conformant).
    let (setting, message) = refusal(|l| l.push_constants_size = 8, &scene);
    assert_eq!(setting, "device");
    assert!(
        message.contains("8 push constant bytes, and vkshade needs 16"),
        "{message}"
    );
    let (_, message) = refusal(|l| l.per_stage_storage_buffers = 2, &scene);
    assert!(message.contains("storage buffers per stage"), "{message}");
    // The image side follows the lowered limit.
    let (setting, message) = refusal(|l| l.image_side = 32, &scene);
    assert_eq!(setting, "image.width/height");
    assert!(message.contains("(32 per side)"), "{message}");
}
