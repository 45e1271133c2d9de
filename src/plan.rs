//! What one renderer will do, decided once from the scene and the options, before any Vulkan
//! object exists, and handed to `gpu::Renderer`: the programs to draw, the scene's Features,
//! the color target, the anti-aliasing and the passes. `render --explain` prints a plan; the
//! renderer builds exactly what it says (falling back to the float target only where the device
//! cannot render into the narrower one).

use crate::antialias::Antialias;
pub use crate::color_target::ColorTarget;
use crate::eye::EyeScene;
use crate::features::Features;
use crate::pass::{self, Buffer, Pass};
use crate::shading::ShadingMode;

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

    /// What a frame with this program runs, as declared (the mode table's row).
    pub fn passes(self) -> &'static [Pass] {
        match self {
            Program::Shade(m) => m.spec().passes,
            Program::Floor => pass::FLOOR,
        }
    }

    /// Shades per fragment after a depth pre-pass, where shading a hidden surface costs the
    /// most.
    pub fn has_prepass(self) -> bool {
        self.passes()
            .iter()
            .any(|p| matches!(p, Pass::DepthPrepass(_)))
    }
}

impl From<ShadingMode> for Program {
    fn from(mode: ShadingMode) -> Self {
        Program::Shade(mode)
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

/// How a plan's passes use one storage buffer: what the renderer creates it with and binds it
/// to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BufferUse {
    /// Read or written by a compute pass.
    pub compute: bool,
    /// Read by a draw's vertex shader.
    pub vertex: bool,
    /// Drawn from as an index buffer.
    pub index: bool,
    /// Read by the host after a frame.
    pub host: bool,
}

impl BufferUse {
    /// Bound as a storage buffer.
    pub fn storage(&self) -> bool {
        self.compute || self.vertex
    }

    /// The plan has the buffer at all.
    pub fn any(&self) -> bool {
        self.storage() || self.index || self.host
    }
}

/// Everything a renderer needs decided, for one scene and one set of programs.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderPlan {
    /// What to draw, in the order asked, without repeats.
    pub programs: Vec<Program>,
    /// Each program's passes as this plan runs them (`pass::resolve`), in `programs` order.
    pub passes: Vec<Vec<Pass>>,
    /// What the scene needs, for the modes among `programs`: the specialization constants.
    pub features: Features,
    /// The color target asked for.
    pub target: ColorTarget,
    pub antialias: Antialias,
    /// Every feature on and a runtime light loop, instead of pipelines specialised by `features`.
    pub generic: bool,
    /// A depth-only pass before the per-fragment draws: asked for, and some program has one.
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
        let depth_prepass = options.depth_prepass && unique.iter().any(|p| p.has_prepass());
        RenderPlan {
            features: Features::of(scene, &modes),
            target: options.color_target(),
            antialias: scene.antialias,
            generic: options.generic,
            depth_prepass,
            passes: unique
                .iter()
                .map(|p| pass::resolve(p.passes(), depth_prepass))
                .collect(),
            programs: unique,
        }
    }

    /// `program`'s passes as this plan runs them (empty if it is not among the plan's).
    pub fn passes_of(&self, program: Program) -> &[Pass] {
        self.programs
            .iter()
            .position(|&p| p == program)
            .map_or(&[], |i| &self.passes[i])
    }

    /// Every pass of every program.
    pub fn all_passes(&self) -> impl Iterator<Item = &Pass> {
        self.passes.iter().flatten()
    }

    /// How the plan's passes use `buffer`.
    pub fn buffer_use(&self, buffer: Buffer) -> BufferUse {
        let mut u = BufferUse::default();
        for p in self.all_passes() {
            if p.storage().iter().any(|&(b, _)| b == buffer) {
                match p {
                    Pass::Compute(_) => u.compute = true,
                    _ => u.vertex = true,
                }
            }
            u.index |= p.index_list() == Some(buffer);
            u.host |= *p == Pass::Readback(buffer);
        }
        u
    }

    /// The pipelines a renderer builds for this plan (`pass::pipeline_count`).
    pub fn pipeline_count(&self) -> usize {
        pass::pipeline_count(&self.all_passes().copied().collect::<Vec<_>>())
    }

    /// Bytes of the buffers the plan's compute passes write (`pass::written_buffer_bytes`).
    pub fn pass_buffer_bytes(&self, vertices: u64, triangles: u64) -> u64 {
        let passes: Vec<Pass> = self.all_passes().copied().collect();
        pass::written_buffer_bytes(&passes, vertices, triangles)
    }

    /// Some pass reads vertex attributes through an index buffer (a draw that does not pull,
    /// or the depth pre-pass).
    pub fn reads_attributes(&self) -> bool {
        self.all_passes().any(Pass::reads_attributes)
    }

    /// Some program has a compute pass.
    pub fn has_compute_pass(&self) -> bool {
        self.all_passes().any(|p| matches!(p, Pass::Compute(_)))
    }

    /// What each program's frame runs, in plain words (`render --explain`).
    pub fn explain_passes(&self) -> String {
        let mut s = String::from("passes:\n");
        for (program, passes) in self.programs.iter().zip(&self.passes) {
            s.push_str(&format!("  {}:\n", program.name()));
            for p in passes {
                s.push_str(&format!("    - {}\n", p.describe()));
            }
        }
        s
    }

    /// The supersampling factor (1: none).
    pub fn supersample(&self) -> u32 {
        self.antialias.supersample.max(1)
    }
}
