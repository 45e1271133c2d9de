//! Hand-worked checks (tests/hand_worked.rs): a pixel whose value a test worked out by hand,
//! checked against the f64 reference and the GPU's specialised and generic pipelines, with a
//! report that tells a wrong implementation from a wrong hand-worked number. The tolerances
//! are explained in tests/hand_worked.rs.

use vkshade::eye::EyeScene;
use vkshade::frame::Frame;
use vkshade::gpu::RenderOptions;
use vkshade::reference::Reference;
use vkshade::scene::Scene;
use vkshade::shading::ShadingMode;

pub const EXACT: f64 = 1e-12;
pub const F32_INPUT: f64 = 1e-7;
pub const GPU: f64 = 1e-5;

/// One pixel to check: in which mode, where, and the hand-worked RGB.
pub struct Probe {
    pub what: &'static str,
    pub mode: ShadingMode,
    pub pixel: (u32, u32),
    pub want: [f64; 3],
}

pub fn probe(what: &'static str, mode: ShadingMode, pixel: (u32, u32), want: [f64; 3]) -> Probe {
    Probe {
        what,
        mode,
        pixel,
        want,
    }
}

pub fn grey(v: f64) -> [f64; 3] {
    [v; 3]
}

/// The largest channel difference.
pub fn error_of(got: [f64; 3], want: [f64; 3]) -> f64 {
    (0..3).map(|c| (got[c] - want[c]).abs()).fold(0.0, f64::max)
}

/// Checks every probe against the f64 reference's pixel (within `reference_tolerance`) and the
/// GPU's (within `GPU`), rendering each mode the probes name once, under validation; `direct`
/// is `Lighting::illuminate`'s value for the first probe, where the test has one (within
/// `EXACT`). A failure names every value, so it tells a mistake in one implementation from a
/// mistake in the hand-worked number (both off by the same).
pub fn check(
    name: &str,
    scene: &Scene,
    reference_tolerance: f64,
    probes: &[Probe],
    direct: Option<[f64; 3]>,
) {
    let eye = EyeScene::new(scene);
    let reference = Reference::new(&eye);
    let mut modes: Vec<ShadingMode> = Vec::new();
    for p in probes {
        if !modes.contains(&p.mode) {
            modes.push(p.mode);
        }
    }
    // The specialised pipelines (the scene's Features as constants) and the generic one (every
    // feature on, light kinds and model choices read at run time): two paths through the GLSL.
    let ctx = super::context();
    let specialised = super::render_with(&ctx, scene, &modes);
    let generic = RenderOptions {
        generic: true,
        ..RenderOptions::default()
    };
    let generic = super::render_with_options(&ctx, scene, &modes, &generic);
    for (i, p) in probes.iter().enumerate() {
        let label = format!(
            "{name}, {} ({}, pixel {:?})",
            p.what,
            p.mode.name(),
            p.pixel
        );
        let (x, y) = p.pixel;
        // A pixel centre exactly on an edge two triangles share (the tilted quad's (10, 4)): the rasteriser
        // gives it to one (the top-left rule), the reference's watertight ray test to both (the
        // lower triangle wins the tie); an edge point's value depends on that edge alone.
        let r = reference
            .pixel(x, y, p.mode)
            .unwrap_or_else(|| panic!("{label}: the reference sees nothing at this pixel"))
            .to_array();
        let m = modes.iter().position(|&m| m == p.mode).unwrap();
        let gpu = |frames: &[Frame]| {
            let g = frames[m].pixel(x, y);
            assert!(g[3] > 0.5, "{label}: the GPU covers nothing at this pixel");
            [0, 1, 2].map(|c| f64::from(g[c]))
        };
        let (g, h) = (gpu(&specialised), gpu(&generic));
        let (r_err, g_err, h_err) = (
            error_of(r, p.want),
            error_of(g, p.want),
            error_of(h, p.want),
        );
        let mut ok = r_err <= reference_tolerance && g_err <= GPU && h_err <= GPU;
        let mut report = format!(
            "{label}: hand-worked {:?}\n  f64 reference {r:?}, off by {r_err:.1e} (allowed {reference_tolerance:e})\n  GPU           {g:?}, off by {g_err:.1e} (allowed {GPU:e})\n  GPU, generic  {h:?}, off by {h_err:.1e} (allowed {GPU:e})",
            p.want
        );
        if let (0, Some(d)) = (i, direct) {
            let d_err = error_of(d, p.want);
            ok &= d_err <= EXACT;
            report += &format!(
                "\n  Lighting::illuminate at the hand-given P, N, V {d:?}, off by {d_err:.1e} (allowed {EXACT:e})"
            );
        }
        assert!(ok, "{report}");
        eprintln!(
            "{label}: reference off by {r_err:.1e}, GPU by {g_err:.1e}, generic by {h_err:.1e}"
        );
    }
}
