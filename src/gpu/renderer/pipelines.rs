//! The pipelines a plan asks for: one per program, each specialised for the scene (two for the
//! adaptive mode: Gouraud's and Phong's shaders), plus the compute passes (flat's, adaptive's)
//! and the depth pre-pass where used.

use crate::shading::Cull;
use ash::vk;

use super::fit::Shape;
use crate::error::Result;
use crate::gpu::context::Context;
use crate::gpu::owned::Owned;
use crate::gpu::pipeline::{
    create_compute_pipeline, create_pipeline, DepthUse, PipelineParams, VertexInput,
};
use crate::plan::{Program, RenderPlan};
use crate::shaders;
use crate::shading::{Fetch, Interpolation, ShadingMode};

/// The Vulkan side of a program: its shaders and how its vertices arrive.
impl Program {
    fn stages(
        self,
        interpolation: Interpolation,
        two_sided: bool,
    ) -> (&'static [u8], &'static [u8]) {
        match self {
            Program::Shade(m) => shaders::stages(m, interpolation, two_sided),
            Program::Floor => shaders::floor_stages(),
        }
    }

    pub(super) fn vertex_input(self) -> VertexInput {
        match self {
            Program::Shade(m) => match m.spec().fetch {
                Fetch::Pulled => VertexInput::None,
                Fetch::Attributes => VertexInput::PositionNormal,
            },
            Program::Floor => VertexInput::Position,
        }
    }
}

pub(super) struct Pipelines<'c> {
    /// One per program, in the plan's order (for adaptive: its Gouraud list's).
    pub shading: Vec<(Program, Owned<'c, vk::Pipeline>)>,
    /// The adaptive mode's pipeline for its Phong list (None unless adaptive is asked for).
    pub per_fragment_part: Option<Owned<'c, vk::Pipeline>>,
    /// The modes' compute passes: flat's lighting per triangle, adaptive's sorting.
    pub compute: Vec<(ShadingMode, Owned<'c, vk::Pipeline>)>,
    /// Depth-only pass before per-fragment shading (None unless used).
    pub depth_prepass: Option<Owned<'c, vk::Pipeline>>,
}

impl<'c> Pipelines<'c> {
    pub fn new(
        ctx: &'c Context,
        plan: &RenderPlan,
        shape: &Shape,
        layout: vk::PipelineLayout,
        render_pass: vk::RenderPass,
    ) -> Result<Self> {
        let constants = plan
            .features
            .constants(plan.generic, shape.uniforms.light_capacity);
        let graphics = |vertex_spirv, fragment_spirv, depth, vertex_input| {
            create_pipeline(
                ctx,
                &PipelineParams {
                    vertex_spirv,
                    fragment_spirv,
                    depth,
                    vertex_input,
                    layout,
                    render_pass,
                    samples: shape.samples,
                    constants: &constants,
                    cull_back_faces: plan.features.cull == Cull::Back,
                },
            )
        };
        let prepass = plan.depth_prepass;
        let depth_prepass = prepass
            .then(|| {
                graphics(
                    shaders::floor_stages().0,
                    None,
                    DepthUse::TestAndWrite,
                    VertexInput::Position,
                )
            })
            .transpose()?;
        let mut shading = Vec::with_capacity(plan.programs.len());
        let mut per_fragment_part = None;
        let mut compute = Vec::new();
        // The generic path decides two-sided lighting at run time: it needs the varyings.
        let two_sided = plan.generic || plan.features.two_sided;
        for &program in &plan.programs {
            if let Program::Shade(mode) = program {
                if mode.spec().compute_pass {
                    let spirv = shaders::compute(mode, plan.generic);
                    compute.push((
                        mode,
                        create_compute_pipeline(ctx, spirv, layout, &constants)?,
                    ));
                }
                if mode.spec().split {
                    // Gouraud's list first, laying down depth; then the pre-pass over Phong's
                    // list alone, so each of its pixels is shaded once (all three compute
                    // bit-identical depths: clip_position).
                    let part = |m: ShadingMode, depth| {
                        let (vertex, fragment) =
                            shaders::stages(m, plan.features.interpolation, two_sided);
                        let input = Program::Shade(m).vertex_input();
                        graphics(vertex, Some(fragment), depth, input)
                    };
                    let after = if prepass {
                        DepthUse::AfterPrepass
                    } else {
                        DepthUse::TestAndWrite
                    };
                    shading.push((program, part(ShadingMode::Gouraud, DepthUse::TestAndWrite)?));
                    per_fragment_part = Some(part(ShadingMode::Phong, after)?);
                    continue;
                }
            }
            let (vertex, fragment) = program.stages(plan.features.interpolation, two_sided);
            let depth = if prepass && program.shades_per_fragment() {
                DepthUse::AfterPrepass
            } else {
                DepthUse::TestAndWrite
            };
            let pipeline = graphics(vertex, Some(fragment), depth, program.vertex_input())?;
            shading.push((program, pipeline));
        }
        Ok(Pipelines {
            shading,
            per_fragment_part,
            compute,
            depth_prepass,
        })
    }

    /// The compute pass built for `program`, if it has one.
    pub fn compute_for(&self, program: Program) -> Option<vk::Pipeline> {
        self.compute
            .iter()
            .find(|(m, _)| Program::Shade(*m) == program)
            .map(|(_, pipeline)| pipeline.raw())
    }

    /// The pipeline built for `program`, if it was asked for.
    pub fn for_program(&self, program: Program) -> Option<vk::Pipeline> {
        self.shading
            .iter()
            .find(|(p, _)| *p == program)
            .map(|(_, pipeline)| pipeline.raw())
    }
}
