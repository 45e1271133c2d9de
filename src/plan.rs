//! What one renderer will do, decided once from the scene and the options, before any Vulkan
//! object exists, and handed to `gpu::Renderer`: the programs to draw, the scene's Features,
//! the color target, the anti-aliasing and the passes. `render --explain` prints a plan; the
//! renderer builds exactly what it says (falling back to the float target only where the device
//! cannot render into the narrower one).

use crate::antialias::Antialias;
use crate::eye::EyeScene;
use crate::features::Features;
use crate::shading::{Fetch, ShadingMode};

/// What a pipeline draws: a shading mode, or the unlit floor the benchmark measures against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Program {
    Shade(ShadingMode),
    Floor,
}

impl Program {
    pub fn name(self) -> &'static str {
        match self {
            Program::Shade(m) => m.name(),
            Program::Floor => "floor",
        }
    }

    /// Lights per fragment, where shading a hidden surface costs the most.
    pub fn shades_per_fragment(self) -> bool {
        matches!(self, Program::Shade(m) if m.spec().per_fragment)
    }

    /// Pulls its triangles from the vertex and index storage buffers (its draw, or its
    /// compute pass).
    pub fn pulls_vertices(self) -> bool {
        matches!(self, Program::Shade(m) if m.spec().fetch == Fetch::Pulled || m.spec().compute_pass)
    }

    /// A compute pass over the triangles before the draw (flat lights them, adaptive sorts them).
    pub fn has_compute_pass(self) -> bool {
        matches!(self, Program::Shade(m) if m.spec().compute_pass)
    }

    /// Draws two index lists that its compute pass writes (adaptive).
    pub fn splits(self) -> bool {
        matches!(self, Program::Shade(m) if m.spec().split)
    }
}

impl From<ShadingMode> for Program {
    fn from(mode: ShadingMode) -> Self {
        Program::Shade(mode)
    }
}

/// The color target's format: as much precision as the output needs, and no more (see
/// `output::ImageFormat::color_target`; gpu/target.rs maps it to Vulkan).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColorTarget {
    /// 32-bit float RGBA: measuring, float files, anti-aliasing.
    #[default]
    Float,
    /// 16-bit unorm: sRGB and 16-bit PNGs.
    Unorm16,
    /// 8-bit unorm: linear 8-bit PNGs.
    Unorm8,
}

impl ColorTarget {
    pub fn name(self) -> &'static str {
        match self {
            ColorTarget::Float => "32-bit float",
            ColorTarget::Unorm16 => "16-bit unorm",
            ColorTarget::Unorm8 => "8-bit unorm",
        }
    }

    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorTarget::Float => 16,
            ColorTarget::Unorm16 => 8,
            ColorTarget::Unorm8 => 4,
        }
    }
}

/// How the pipelines are compiled and used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RenderOptions {
    /// Every feature on, one loop over a runtime light count (for comparison); otherwise each
    /// pipeline is specialised for the scene's Features.
    pub generic: bool,
    /// Phong and quadratic modes first lay down depth with a depth-only pass, then shade each
    /// pixel once (GREATER_OR_EQUAL under reversed Z, no depth writes) instead of shading
    /// hidden surfaces that are later overwritten.
    pub depth_prepass: bool,
    /// The color target asked for (ignored by `generic`); the float one where the device cannot
    /// render into it.
    pub target: ColorTarget,
}

impl RenderOptions {
    /// The color target these options ask for (the device may lack it): the generic path keeps
    /// every feature on, the float target included.
    pub fn color_target(&self) -> ColorTarget {
        if self.generic {
            ColorTarget::Float
        } else {
            self.target
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            generic: false,
            depth_prepass: true,
            target: ColorTarget::Float,
        }
    }
}

/// Everything a renderer needs decided, for one scene and one set of programs.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderPlan {
    /// What to draw, in the order asked, without repeats.
    pub programs: Vec<Program>,
    /// What the scene needs, for the modes among `programs`: the specialization constants.
    pub features: Features,
    /// The color target asked for.
    pub target: ColorTarget,
    pub antialias: Antialias,
    /// Every feature on and a runtime light loop, instead of pipelines specialised by `features`.
    pub generic: bool,
    /// A depth-only pass before the per-fragment modes: asked for, and some program needs it.
    pub depth_prepass: bool,
}

impl RenderPlan {
    pub fn new(scene: &EyeScene, programs: &[Program], options: &RenderOptions) -> RenderPlan {
        let mut unique: Vec<Program> = Vec::new();
        for &p in programs {
            if !unique.contains(&p) {
                unique.push(p);
            }
        }
        let modes: Vec<ShadingMode> = unique
            .iter()
            .filter_map(|p| match p {
                Program::Shade(m) => Some(*m),
                Program::Floor => None,
            })
            .collect();
        RenderPlan {
            features: Features::of(scene, &modes),
            target: options.color_target(),
            antialias: scene.antialias,
            generic: options.generic,
            depth_prepass: options.depth_prepass && unique.iter().any(|p| p.shades_per_fragment()),
            programs: unique,
        }
    }

    /// Some program pulls vertices from storage buffers: they exist and are bound.
    pub fn pulls_vertices(&self) -> bool {
        self.programs.iter().any(|p| p.pulls_vertices())
    }

    /// Some program reads vertex attributes through the index buffer (the depth pre-pass does,
    /// for every mode).
    pub fn reads_attributes(&self) -> bool {
        self.depth_prepass
            || self.programs.iter().any(|p| match p {
                Program::Shade(m) => m.spec().fetch == Fetch::Attributes,
                Program::Floor => true,
            })
    }

    /// A compute pass and its per-triangle buffer exist.
    pub fn has_compute_pass(&self) -> bool {
        self.programs.iter().any(|p| p.has_compute_pass())
    }

    /// The adaptive mode's two index lists exist.
    pub fn splits(&self) -> bool {
        self.programs.iter().any(|p| p.splits())
    }

    /// The supersampling factor (1: none).
    pub fn supersample(&self) -> u32 {
        self.antialias.supersample.max(1)
    }
}
