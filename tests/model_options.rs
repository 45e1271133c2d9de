//! The model's options beyond the core (issue 17): two-sided lighting, back-face culling, the
//! infinite viewer, the light's ambient part attenuated or constant, soft spot edges, a 180°
//! spot cutoff, and flat shading of meshes wound clockwise. Each expected value is worked out
//! by hand in the test, and checked on the GPU (float target, every mode where the value is the
//! same in every mode) and in the f64 reference; then every option's image is checked against
//! the reference in every mode, on the specialised and the generic pipelines.
//!
//! The scenes are built so the hand arithmetic is short: a square facing the camera (or seen
//! from straight below) lit by a directional light along the view axis, so N, L and V are the
//! axis vectors at the image centre; images are 33 × 33 pixels so that the centre pixel's ray
//! is exactly the view axis.

mod common;

use std::path::Path;

use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::plan::RenderOptions;
use vkshade::reference::Reference;
use vkshade::shading::ShadingMode;

/// f32 rounding of the GPU's arithmetic, with room: every value here is a few products.
const TOLERANCE: f64 = 2e-5;

const IMAGE: &str = "[image]\nwidth = 33\nheight = 33\n";

fn pixel(frame: &Frame, x: u32, y: u32) -> [f64; 4] {
    frame.pixels[(y * frame.width + x) as usize].map(f64::from)
}

fn assert_near(what: &str, got: [f64; 3], want: [f64; 3], tolerance: f64) {
    for c in 0..3 {
        assert!(
            (got[c] - want[c]).abs() <= tolerance,
            "{what}: channel {c} is {:.7}, worked out by hand {:.7} (all: {got:?} vs {want:?})",
            got[c],
            want[c]
        );
    }
}

/// The centre pixel in `modes`, on the GPU and in the reference, against `want`.
fn check_centre(text: &str, modes: &[ShadingMode], want: [f64; 3], what: &str) {
    let scene = common::scene_from(text, None);
    let eye = EyeScene::new(&scene);
    let reference = Reference::new(&eye);
    let frames = common::render(&scene, modes);
    for (&mode, frame) in modes.iter().zip(&frames) {
        let p = pixel(frame, 16, 16);
        assert_eq!(
            p[3],
            1.0,
            "{what}, {}: the centre is not covered",
            mode.name()
        );
        assert_near(
            &format!("{what}, {} on the GPU", mode.name()),
            [p[0], p[1], p[2]],
            want,
            TOLERANCE,
        );
        let r = reference
            .pixel(16, 16, mode)
            .expect("the reference covers the centre");
        assert_near(
            &format!("{what}, {} in the reference", mode.name()),
            r.to_array(),
            want,
            1e-10,
        );
    }
}

/// A 4 × 4 square in the plane y = 0 seen from straight below (eye at y = −3): its triangles
/// wind counter-clockwise seen from above, so from the eye they are back faces. A directional
/// light shines straight up, and the viewer is infinite, so N, L and V are the same at every
/// point and every mode gives one color.
fn from_below(shading: &str) -> String {
    format!(
        "{IMAGE}[camera]\neye = [0.0, -3.0, 0.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\n\
         [shading]\nglobal_ambient = [0.1, 0.1, 0.1]\nviewer = \"infinite\"\n{shading}\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 4.0, divisions = 2 }}\n\
         material = {{ ka = [0.2, 0.2, 0.2], kd = [0.5, 0.4, 0.3], ks = [0.25, 0.25, 0.25], shininess = 30.0 }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 1.0, 0.0]\n\
         diffuse = [0.6, 0.6, 0.6]\nspecular = [1.0, 1.0, 1.0]\n"
    )
}

#[test]
fn two_sided_lighting_lights_a_back_face_with_its_normal_reversed() {
    // The plane's normal is +y; the light travels +y, so L = −direction = −y.
    // One-sided: N·L = −1, no diffuse, no specular: I = ka·Ia = 0.2·0.1 = 0.02.
    check_centre(
        &from_below(""),
        &ShadingMode::LIT,
        [0.02, 0.02, 0.02],
        "one-sided, back face",
    );
    // Two-sided: N = −y, N·L = 1; R = 2(N·L)N − L = −y = V (the infinite viewer's V is the
    // view axis, −y in world space), so S = 1^30 = 1.
    // I = 0.02 + kd·0.6·1 + 0.25·1·1 = 0.02 + (0.30, 0.24, 0.18) + 0.25.
    check_centre(
        &from_below("two_sided = true"),
        &ShadingMode::LIT,
        [0.57, 0.51, 0.45],
        "two-sided, back face",
    );
    // The same through an orthographic camera (flat mode then decides the side along −z).
    let ortho = from_below("two_sided = true").replace(
        "up = [0.0, 0.0, -1.0]\n",
        "up = [0.0, 0.0, -1.0]\nprojection = \"orthographic\"\n",
    );
    check_centre(
        &ortho,
        &ShadingMode::LIT,
        [0.57, 0.51, 0.45],
        "two-sided, back face, orthographic",
    );
}

#[test]
fn back_face_culling_drops_back_faces_and_keeps_front_faces() {
    let scene = common::scene_from(&from_below("cull = \"back\""), None);
    let frames = common::render(&scene, &ShadingMode::LIT);
    let eye = EyeScene::new(&scene);
    let reference = Reference::new(&eye);
    for (mode, frame) in ShadingMode::LIT.iter().zip(&frames) {
        let covered = frame.pixels.iter().filter(|p| p[3] > 0.5).count();
        assert_eq!(covered, 0, "{}: a back face was drawn", mode.name());
        assert!(reference.pixel(16, 16, *mode).is_none());
    }
    // The same square seen from above is all front faces: drawn, and lit (N·L = 1 with the
    // light travelling −y): 0.02 + (0.30, 0.24, 0.18) + 0.25.
    let above = from_below("cull = \"back\"")
        .replace("eye = [0.0, -3.0, 0.0]", "eye = [0.0, 3.0, 0.0]")
        .replace(
            "direction = [0.0, 1.0, 0.0]",
            "direction = [0.0, -1.0, 0.0]",
        );
    check_centre(
        &above,
        &ShadingMode::LIT,
        [0.57, 0.51, 0.45],
        "culling, front face",
    );
}

/// A square facing the camera at distance 3 (eye on +z), lit by a directional light that
/// travels −z: N = L = V-at-the-centre = +z. A corner pixel sees the square off-axis.
fn facing(shading: &str, material: &str) -> String {
    format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\nfov_y_deg = 60.0\n\
         [shading]\nglobal_ambient = [0.0, 0.0, 0.0]\n{shading}\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 8.0, divisions = 4 }}\nrotate_deg = [90.0, 0.0, 0.0]\n\
         material = {material}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"
    )
}

#[test]
fn the_infinite_viewer_sees_every_point_along_the_view_axis() {
    // Specular only (kd = 0), e = 200. With V = (0, 0, 1) everywhere, R = 2(N·L)N − L = +z = V
    // at every point of the square: S = 1 and I = ks = 0.5 at the centre and at a corner pixel.
    let material =
        "{ ka = [0.0, 0.0, 0.0], kd = [0.0, 0.0, 0.0], ks = [0.5, 0.5, 0.5], shininess = 200.0 }";
    let text = facing("viewer = \"infinite\"", material);
    check_centre(
        &text,
        &[ShadingMode::Phong, ShadingMode::Gouraud],
        [0.5; 3],
        "infinite viewer",
    );
    let scene = common::scene_from(&text, None);
    let frame = &common::render(&scene, &[ShadingMode::Phong])[0];
    assert_near(
        "infinite viewer, corner",
        pixel(frame, 2, 2)[..3].try_into().unwrap(),
        [0.5; 3],
        TOLERANCE,
    );
    // A local viewer sees the corner pixel's point off the axis: pixel (2, 2)'s centre is
    // (16.5 − 2.5)/16.5 = 0.848 of the half-width off on each axis, so the ray leaves the axis
    // by θ with tan θ = tan 30° · 0.848 · √2 = 0.692, θ = 34.7°; R = +z, V = the ray reversed,
    // R·V = cos θ = 0.822, and 0.822^200 = e^(200 · ln 0.822) ≈ 1e-17: black.
    let local = common::scene_from(&facing("", material), None);
    let frame = &common::render(&local, &[ShadingMode::Phong])[0];
    let p = pixel(frame, 2, 2);
    assert!(p[0] < 1e-6, "local viewer, corner: {p:?}");
    assert_near(
        "local viewer, centre",
        pixel(frame, 16, 16)[..3].try_into().unwrap(),
        [0.5; 3],
        TOLERANCE,
    );
}

/// A point light 1 unit in front of the square's centre (at z = 1, the eye at z = 3), with an
/// ambient part and attenuation a = 1, c = 3: at the centre d = 1, f_att = 1/(1 + 3·1²) = 1/4.
fn near_light(light_ambient: &str) -> String {
    facing(
        &format!("light_ambient = \"{light_ambient}\""),
        "{ ka = [0.5, 0.5, 0.5], kd = [0.6, 0.6, 0.6], ks = [0.0, 0.0, 0.0], shininess = 1.0 }",
    )
    .replace(
        "kind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n",
        "kind = \"point\"\nposition = [0.0, 0.0, 1.0]\nambient = [0.4, 0.2, 0.0]\nattenuation = [1.0, 0.0, 3.0]\n",
    )
}

#[test]
fn the_lights_ambient_part_is_attenuated_or_constant_as_the_scene_says() {
    // ka·Ia,i = 0.5·(0.4, 0.2, 0) = (0.2, 0.1, 0); kd·Id·N·L = 0.6·1·1 = 0.6 (L = +z = N).
    // Attenuated (GL, seed 001): 1/4 · ((0.2, 0.1, 0) + 0.6) = (0.2, 0.175, 0.15).
    let smooth = [ShadingMode::Phong, ShadingMode::Quadratic];
    check_centre(
        &near_light("attenuated"),
        &smooth,
        [0.2, 0.175, 0.15],
        "attenuated ambient",
    );
    // Constant (seeds 000, 002, 003): (0.2, 0.1, 0) + 1/4 · 0.6 = (0.35, 0.25, 0.15).
    check_centre(
        &near_light("constant"),
        &smooth,
        [0.35, 0.25, 0.15],
        "constant ambient",
    );
}

/// A spot light at the eye aimed 20° off the line to the square's centre (rotated about x, so
/// the centre sees it at γ = 20° from the axis); exponent 0, diffuse only, N·L = 1 there.
fn spot(fields: &str) -> String {
    // direction = (0, sin 20°, −cos 20°): cos γ = direction · (0, 0, −1) = cos 20°.
    facing(
        "",
        "{ ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0], shininess = 1.0 }",
    )
    .replace(
        "kind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n",
        &format!(
            "kind = \"spot\"\nposition = [0.0, 0.0, 3.0]\n\
             direction = [0.0, 0.3420201433256687, -0.9396926207859084]\nexponent = 0.0\n{fields}\n"
        ),
    )
}

#[test]
fn a_soft_spot_edge_is_smoothstep_between_the_inner_and_outer_cones() {
    let smooth = [ShadingMode::Phong, ShadingMode::Quadratic];
    // Hard edge, cutoff 30°: 20° is inside, spot = 1, I = kd·Id·N·L = 1.
    check_centre(
        &spot("cutoff_deg = 30.0"),
        &smooth,
        [1.0; 3],
        "hard spot edge",
    );
    // Soft edge from 10° to 30°: t = (cos 20° − cos 30°)/(cos 10° − cos 30°)
    // = (0.9396926 − 0.8660254)/(0.9848078 − 0.8660254) = 0.0736672/0.1187824 = 0.6201866;
    // smoothstep = t²(3 − 2t) = 0.3846314 · 1.7596269 = 0.6768077 (0.67680770144 to 11 digits).
    check_centre(
        &spot("cutoff_deg = 30.0\ninner_cutoff_deg = 10.0"),
        &smooth,
        [0.67680770144; 3],
        "soft spot edge",
    );
    // Inside the inner cone (soft edge from 25° to 30°): full intensity, 1.
    check_centre(
        &spot("cutoff_deg = 30.0\ninner_cutoff_deg = 25.0"),
        &smooth,
        [1.0; 3],
        "inside the inner cone",
    );
}

#[test]
fn a_spot_with_a_180_degree_cutoff_is_a_point_light() {
    // Exponent 5 with the axis 20° off: a spot's falloff would be cos⁵ 20° = 0.7323; a 180°
    // cutoff makes it a point light (GL), so I = kd·Id·N·L = 1 at the centre.
    let text = spot("cutoff_deg = 180.0").replace("exponent = 0.0", "exponent = 5.0");
    check_centre(&text, &[ShadingMode::Phong], [1.0; 3], "180° spot");
    let scene = common::scene_from(&text, None);
    assert!(matches!(
        scene.lights[0].kind,
        vkshade::scene::LightKind::Point { .. }
    ));
}

#[test]
fn flat_shading_orients_the_face_normal_by_the_vertex_normals() {
    // A square in the plane z = 0 wound clockwise as seen from the eye (+z), with its normals
    // given as +z: by winding alone the face normal is −z, N·L = −1 and the square is black.
    // Turned to agree with the vertex normals it is +z: N·L = 1, I = kd·Id = (0.7, 0.5, 0.3).
    let dir = tempfile::tempdir().expect("temporary folder");
    std::fs::write(
        dir.path().join("clockwise.obj"),
        "v -2 -2 0\nv -2 2 0\nv 2 2 0\nv 2 -2 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n",
    )
    .expect("write the OBJ");
    let text = format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [shading]\nglobal_ambient = [0.0, 0.0, 0.0]\n\
         [[objects]]\nmesh = \"clockwise.obj\"\n\
         material = {{ ka = [0.0, 0.0, 0.0], kd = [0.7, 0.5, 0.3], ks = [0.0, 0.0, 0.0], shininess = 1.0 }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"
    );
    let scene = vkshade::scene::parse(&text, Path::new("clockwise.toml"), dir.path())
        .unwrap_or_else(|e| panic!("{e}"));
    let eye = EyeScene::new(&scene);
    let frame = &common::render(&scene, &[ShadingMode::Flat])[0];
    // Pixel (10, 16) lies well inside one triangle (the diagonal runs corner to corner).
    for (x, y) in [(10, 16), (22, 16)] {
        let p = pixel(frame, x, y);
        assert_near(
            "clockwise flat",
            [p[0], p[1], p[2]],
            [0.7, 0.5, 0.3],
            TOLERANCE,
        );
        let r = Reference::new(&eye).pixel(x, y, ShadingMode::Flat).unwrap();
        assert_near(
            "clockwise flat, reference",
            r.to_array(),
            [0.7, 0.5, 0.3],
            1e-12,
        );
    }
}

#[test]
fn a_directional_light_with_attenuation_gets_a_warning() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let scene = dir.path().join("s.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [[objects]]\nshape = { kind = \"sphere\" }\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\nattenuation = [1.0, 0.1, 0.0]\n",
    )
    .unwrap();
    let out = common::run_render(dir.path(), &["s.toml", "--explain"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("s.toml")
            && stderr.contains("lights[0].attenuation")
            && stderr.contains("directional light has no position"),
        "no warning naming the file and field: {stderr}"
    );
}

/// Saves `frame` for a person to look at; asserts it is lit, agrees with the reference within
/// a quarter of an 8-bit step, and compares at least `min_compared` pixels.
fn assert_lit_and_agrees(
    eye: &EyeScene,
    frame: &Frame,
    mode: ShadingMode,
    what: &str,
    min_compared: usize,
) {
    common::save(frame, what);
    let (coverage, mean) = common::coverage_and_mean(frame);
    assert!(
        coverage > 0.1 && mean > 0.03,
        "{what}: empty or black image"
    );
    let a = common::assert_agrees(eye, frame, mode, 3, 1.0 / 1024.0, what);
    assert!(
        a.compared >= min_compared,
        "{what}: only {} pixels compared",
        a.compared
    );
}

/// Every option, on a scene with curved surfaces, several lights and both sides in view: the
/// GPU agrees with the reference in every mode, specialised and generic.
#[test]
fn every_option_agrees_with_the_reference_in_every_mode() {
    let base = r#"
[image]
width = 120
height = 90
[camera]
eye = [0.3, -1.2, 3.2]
target = [0.0, 0.0, 0.0]
[[objects]]
shape = { kind = "plane", size = 3.0, divisions = 3 }
material = { ka = [0.2, 0.2, 0.1], kd = [0.6, 0.5, 0.3], ks = [0.4, 0.4, 0.4], shininess = 20.0 }
[[objects]]
shape = { kind = "sphere", segments = 20, rings = 10 }
scale = 0.6
translate = [0.4, -0.7, 0.3]
material = { ka = [0.2, 0.1, 0.1], kd = [0.8, 0.4, 0.3], ks = [0.6, 0.6, 0.6], shininess = 40.0 }
[[lights]]
kind = "point"
position = [1.0, -2.0, 2.0]
ambient = [0.1, 0.1, 0.1]
attenuation = [1.0, 0.05, 0.02]
[[lights]]
kind = "spot"
position = [-1.5, -2.5, 1.5]
direction = [0.5, 0.8, -0.4]
cutoff_deg = 35.0
inner_cutoff_deg = 20.0
exponent = 2.0
ambient = [0.05, 0.05, 0.1]
diffuse = [0.3, 0.4, 0.9]
[[lights]]
kind = "directional"
direction = [0.2, -1.0, -0.3]
diffuse = [0.3, 0.3, 0.3]
"#;
    let variants = [
        ("two-sided", "two_sided = true"),
        ("cull", "cull = \"back\"\ntwo_sided = true"),
        ("infinite-viewer", "viewer = \"infinite\""),
        ("constant-ambient", "light_ambient = \"constant\""),
        (
            "everything",
            "two_sided = true\nviewer = \"infinite\"\nlight_ambient = \"constant\"\nspecular = \"blinn\"",
        ),
    ];
    let ctx = common::context();
    for (name, shading) in variants {
        let text = format!("{base}[shading]\nglobal_ambient = [0.05, 0.05, 0.05]\n{shading}\n");
        let scene = common::scene_from(&text, None);
        let eye = EyeScene::new(&scene);
        let specialised = common::render_with(&ctx, &scene, &ShadingMode::LIT);
        let generic = common::render_with_options(
            &ctx,
            &scene,
            &ShadingMode::LIT,
            &RenderOptions {
                generic: true,
                ..RenderOptions::default()
            },
        );
        for (i, &mode) in ShadingMode::LIT.iter().enumerate() {
            for (path, frame) in [("specialised", &specialised[i]), ("generic", &generic[i])] {
                // Culling leaves the sphere alone, and flat mode samples away from edges.
                let what = format!("options-{name}-{}-{path}", mode.name());
                assert_lit_and_agrees(&eye, frame, mode, &what, 80);
            }
        }
    }
}

/// An orthographic camera: a unit sphere 3 or 10 units away, a view 4 units high on 33 × 33
/// pixels, a directional light along the view axis, the infinite viewer (the default for an
/// orthographic camera).
fn orthographic(distance: f64) -> String {
    format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, {distance:.1}]\ntarget = [0.0, 0.0, 0.0]\nprojection = \"orthographic\"\nheight = 4.0\n\
         [shading]\nglobal_ambient = [0.0, 0.0, 0.0]\n\
         [[objects]]\nshape = {{ kind = \"sphere\", segments = 256 }}\n\
         material = {{ ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0], shininess = 1.0 }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"
    )
}

#[test]
fn an_orthographic_camera_sees_parallel_rays() {
    // Pixel x's centre is at eye-space x = (2(x + 0.5)/33 − 1) · 4/2. The unit sphere covers
    // |x| < 1, i.e. 8.25 < x + 0.5 < 24.75: pixels 8 to 24 of the middle row, 17 of them, at
    // any distance.
    for distance in [3.0, 10.0] {
        let scene = common::scene_from(&orthographic(distance), None);
        assert_eq!(
            scene.model.viewer,
            vkshade::shading::Viewer::Infinite,
            "the orthographic default"
        );
        for (mode, frame) in ShadingMode::LIT
            .iter()
            .zip(&common::render(&scene, &ShadingMode::LIT))
        {
            let row: Vec<u32> = (0..33).filter(|&x| pixel(frame, x, 16)[3] > 0.5).collect();
            assert_eq!(
                row,
                (8..=24).collect::<Vec<_>>(),
                "{} at distance {distance}: covered pixels of the middle row",
                mode.name()
            );
        }
    }
    // Pixel (20, 16): x = (41/33 − 1) · 2 = 16/33 = 0.4848485, y = 0; on the unit sphere the
    // normal is the point, N = (0.4848485, 0, √(1 − 0.2350781)) = (0.4848485, 0, 0.8745982),
    // L = +z, so I = kd · N·L = 0.8745982 (exactly, in the truth's exact sphere at the pixel
    // centre; Phong on the 256-segment mesh within 1e-3).
    let scene = common::scene_from(&orthographic(3.0), None);
    let eye = EyeScene::new(&scene);
    let truth = vkshade::reference::render_truth(
        &eye,
        &vkshade::reference::TruthOptions {
            samples_per_axis: 1,
        },
    );
    let t = truth.color[(16 * 33 + 20) as usize];
    assert_near("orthographic, exact sphere", t, [0.8745982; 3], 1e-7);
    let frame = &common::render(&scene, &[ShadingMode::Phong])[0];
    let p = pixel(frame, 20, 16);
    assert_near(
        "orthographic, Phong",
        [p[0], p[1], p[2]],
        [0.8745982; 3],
        1e-3,
    );
}

#[test]
fn orthographic_images_agree_with_the_reference_in_every_mode() {
    for (name, shading) in [
        ("ortho", ""),
        ("ortho-local", "viewer = \"local\"\ntwo_sided = true"),
    ] {
        let text = format!(
            r#"
[image]
width = 120
height = 90
[camera]
eye = [1.0, 1.5, 4.0]
target = [0.0, 0.0, 0.0]
projection = "orthographic"
[shading]
specular = "blinn"
{shading}
[[objects]]
shape = {{ kind = "torus", major_radius = 1.0, minor_radius = 0.4, segments = 24, sides = 12 }}
rotate_deg = [50.0, 0.0, 10.0]
material = {{ ka = [0.2, 0.1, 0.1], kd = [0.8, 0.4, 0.3], ks = [0.6, 0.6, 0.6], shininess = 40.0 }}
[[objects]]
shape = {{ kind = "plane", size = 4.0, divisions = 2 }}
translate = [0.0, -1.0, 0.0]
[[lights]]
kind = "point"
position = [2.0, 3.0, 2.0]
attenuation = [1.0, 0.05, 0.01]
[[lights]]
kind = "spot"
position = [-2.0, 2.0, 1.0]
direction = [0.6, -0.7, -0.3]
cutoff_deg = 40.0
inner_cutoff_deg = 25.0
diffuse = [0.3, 0.4, 0.9]
"#
        );
        let scene = common::scene_from(&text, None);
        let eye = EyeScene::new(&scene);
        for (&mode, frame) in ShadingMode::LIT
            .iter()
            .zip(&common::render(&scene, &ShadingMode::LIT))
        {
            let what = format!("options-{name}-{}", mode.name());
            assert_lit_and_agrees(&eye, frame, mode, &what, 200);
        }
    }
}

/// Which side a triangle is seen from depends on the projection: a square off to the side,
/// turned nearly edge-on, faces an orthographic view but shows its back to the eye point.
#[test]
fn an_orthographic_view_decides_the_side_along_the_view_axis() {
    // The square (plane normal +y) turned −90° about z (+y → +x), then −6° about y (+x →
    // (cos 6°, 0, sin 6°) = (0.9945219, 0, 0.1045285)), centred at x = 2, camera on +z.
    // (rotate_deg turns about z first, then y, then x: R = Rx·Ry·Rz.)
    // Orthographic, looking along −z: N·(0, 0, 1) = 0.1045 > 0, a front face. From the eye
    // point (0, 0, 12) the centre's direction to the eye is (−2, 0, 12): N·that = −1.989 +
    // 1.254 < 0, a back face. Two-sided lighting must not flip it: with L = +z (the light travels
    // −z), I = kd · N·L = 0.1045285; flipped it would be 0.
    let text = format!(
        "{IMAGE}[camera]\neye = [0.0, 0.0, 12.0]\ntarget = [0.0, 0.0, 0.0]\nprojection = \"orthographic\"\nheight = 6.0\n\
         [shading]\nglobal_ambient = [0.0, 0.0, 0.0]\ntwo_sided = true\n\
         [[objects]]\nshape = {{ kind = \"plane\", size = 20.0 }}\nrotate_deg = [0.0, -6.0, -90.0]\ntranslate = [2.0, 0.0, 0.0]\n\
         material = {{ ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.0, 0.0, 0.0], shininess = 1.0 }}\n\
         [[lights]]\nkind = \"directional\"\ndirection = [0.0, 0.0, -1.0]\n"
    );
    let scene = common::scene_from(&text, None);
    let eye = EyeScene::new(&scene);
    let reference = Reference::new(&eye);
    let frames = common::render(&scene, &ShadingMode::LIT);
    // The square's in-plane axes are (0, −1, 0) and (−0.1045, 0, 0.9945), 10 units each way,
    // so it spans x = 2 ± 1.045 (nearly edge-on) and depths 12 ± 9.9: columns 22 to 32 of a 6-unit-wide, 33-pixel
    // view (x = (2(c + 0.5)/33 − 1) · 3). The side seen is the same at every point of it:
    // N·(P − eye) is N·(centre − eye) for every P in its plane.
    for (mode, frame) in ShadingMode::LIT.iter().zip(&frames) {
        for x in 23..=25 {
            let p = pixel(frame, x, 16);
            assert_eq!(p[3], 1.0, "{}: pixel {x} not covered", mode.name());
            assert_near(
                &format!("orthographic side, {} pixel {x}", mode.name()),
                [p[0], p[1], p[2]],
                [0.1045285; 3],
                1e-5,
            );
            let r = reference.pixel(x, 16, *mode).expect("covered");
            assert_near("reference", r.to_array(), [0.1045285; 3], 1e-6);
        }
    }
}

/// The hard spot edge aliases: one sample per pixel puts each edge pixel wholly inside or
/// outside the cone, half a jump from the area average the truth has there. A soft edge is a
/// smooth signal and has no such error; supersampling only shrinks the hard edge's.
/// Measured against the truth at 8 × 8 samples per pixel, Phong on a plane (exact there).
#[test]
fn the_hard_spot_edge_aliases_and_the_soft_one_does_not() {
    let scene = |edge: &str, supersample: u32| {
        format!(
            "[image]\nwidth = 128\nheight = 128\nsupersample = {supersample}\n\
             [camera]\neye = [0.0, 6.0, 0.01]\ntarget = [0.0, 0.0, 0.0]\n\
             [shading]\nglobal_ambient = [0.0, 0.0, 0.0]\n\
             [[objects]]\nshape = {{ kind = \"plane\", size = 12.0 }}\n\
             material = {{ ka = [0.0, 0.0, 0.0], kd = [0.8, 0.8, 0.8], ks = [0.0, 0.0, 0.0], shininess = 1.0 }}\n\
             [[lights]]\nkind = \"spot\"\nposition = [0.3, 3.0, 0.2]\ndirection = [0.0, -1.0, 0.0]\nexponent = 0.0\n{edge}\n"
        )
    };
    let measure = |edge: &str, supersample: u32| {
        let scene = common::scene_from(&scene(edge, supersample), None);
        let eye = EyeScene::new(&scene);
        let frame = &common::render(&scene, &[ShadingMode::Phong])[0];
        let truth = vkshade::reference::render_truth(
            &eye,
            &vkshade::reference::TruthOptions {
                samples_per_axis: 8,
            },
        );
        let e = vkshade::metrics::compare(frame, &truth).interior;
        eprintln!(
            "{:>42}, supersample {supersample}: RMSE {:.2e}, max {:.3}, over 8/255 {:.2}%",
            edge.replace('\n', ", "),
            e.rmse,
            e.max_abs,
            100.0 * e.over_8_255
        );
        e
    };
    let hard = measure("cutoff_deg = 30.0", 1);
    let hard_ss = measure("cutoff_deg = 30.0", 4);
    let soft = measure("cutoff_deg = 30.0\ninner_cutoff_deg = 22.0", 1);
    // The jump at the edge is kd · cos θ ≈ 0.8 · 0.87; an edge pixel's error reaches a good
    // part of it.
    assert!(hard.max_abs > 0.2, "hard edge, 1 spp: {hard:?}");
    assert!(
        hard_ss.max_abs < hard.max_abs && hard_ss.rmse < hard.rmse / 2.0,
        "{hard_ss:?}"
    );
    assert!(soft.max_abs < 8.0 / 255.0, "soft edge, 1 spp: {soft:?}");
    assert!(
        soft.rmse < hard.rmse / 10.0,
        "soft {soft:?} vs hard {hard:?}"
    );
}

/// The specular term is on exactly where N·L > 0 (no threshold). With e = 0 it is ks·Is
/// wherever it is on (x^0 = 1), so its switch shows directly.
#[test]
fn the_specular_term_switches_exactly_at_n_dot_l_zero() {
    // A square facing the camera (N = +z), a directional light travelling (−cos α, 0, −sin α)
    // so L = (cos α, 0, sin α) and N·L = sin α; the infinite viewer.
    let text = |sin_alpha: f64| {
        let cos_alpha = (1.0 - sin_alpha * sin_alpha).sqrt();
        facing(
            "viewer = \"infinite\"",
            "{ ka = [0.0, 0.0, 0.0], kd = [1.0, 1.0, 1.0], ks = [0.5, 0.5, 0.5], shininess = 0.0 }",
        )
        .replace(
            "direction = [0.0, 0.0, -1.0]",
            &format!("direction = [{:.17}, 0.0, {:.17}]", -cos_alpha, -sin_alpha),
        )
    };
    // N·L = 5e-5: I = kd·N·L + ks·1 = 0.00005 + 0.5 = 0.50005 (a 1e-4 threshold gave 0.00005).
    check_centre(&text(5e-5), &ShadingMode::LIT, [0.50005; 3], "N·L = 5e-5");
    // N·L = 0 exactly (the light in the square's plane): no diffuse, no specular, I = 0.
    check_centre(&text(0.0), &ShadingMode::LIT, [0.0; 3], "N·L = 0");
}
