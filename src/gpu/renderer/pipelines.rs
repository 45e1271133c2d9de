//! The pipelines a plan asks for, read off its passes: a compute pipeline per compute pass, a
//! graphics pipeline per draw, each specialised for the scene, and the one depth-only pipeline
//! that every depth pre-pass shares.

use ash::vk;

use super::fit::Shape;
use crate::error::Result;
use crate::gpu::context::Context;
use crate::gpu::owned::Owned;
use crate::gpu::pipeline::{
    create_compute_pipeline, create_pipeline, DepthUse, PipelineParams, VertexInput,
};
use crate::pass::{Depth, Fetch, Pass};
use crate::plan::{Program, RenderPlan};
use crate::shaders;
use crate::shading::Cull;

/// The vertex attributes a draw reads from the vertex buffer.
pub(super) fn vertex_input(fetch: Fetch) -> VertexInput {
    match fetch {
        Fetch::Pulled => VertexInput::None,
        Fetch::Positions => VertexInput::Position,
        Fetch::Attributes => VertexInput::PositionNormal,
    }
}

pub(super) struct Pipelines<'c> {
    /// For each program, in the plan's order: a pipeline for each of its passes that has one
    /// (compute and draw), None for the others, in the order of `RenderPlan::passes`.
    pub programs: Vec<(Program, Vec<Option<Owned<'c, vk::Pipeline>>>)>,
    /// Depth-only, positions only: every depth pre-pass (None unless the plan has one).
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
        let depth_prepass = plan
            .depth_prepass
            .then(|| {
                graphics(
                    shaders::depth_only(),
                    None,
                    DepthUse::TestAndWrite,
                    VertexInput::Position,
                )
            })
            .transpose()?;
        // The generic path decides two-sided lighting at run time: it needs the varyings.
        let two_sided = plan.generic || plan.features.two_sided;
        // More lights of a kind than a loop unrolls: the variants that keep the loops.
        let looped = !plan.generic && plan.features.loops_lights();
        let mut programs = Vec::with_capacity(plan.programs.len());
        for (&program, passes) in plan.programs.iter().zip(&plan.passes) {
            let mut pipelines = Vec::with_capacity(passes.len());
            for pass in passes {
                pipelines.push(match pass {
                    Pass::Compute(c) => Some(create_compute_pipeline(
                        ctx,
                        shaders::compute(c, plan.generic, looped),
                        layout,
                        &constants,
                    )?),
                    Pass::Draw(d) => {
                        let (vertex, fragment) =
                            shaders::stages(d, plan.features.interpolation, two_sided, looped);
                        let depth = match d.depth {
                            Depth::Write => DepthUse::TestAndWrite,
                            Depth::AfterPrepass => DepthUse::AfterPrepass,
                        };
                        Some(graphics(
                            vertex,
                            Some(fragment),
                            depth,
                            vertex_input(d.fetch),
                        )?)
                    }
                    Pass::DepthPrepass(_) | Pass::Readback(_) => None,
                });
            }
            programs.push((program, pipelines));
        }
        Ok(Pipelines {
            programs,
            depth_prepass,
        })
    }

    /// How many were built.
    pub fn count(&self) -> usize {
        let per_pass = self.programs.iter().flat_map(|(_, p)| p).flatten().count();
        per_pass + usize::from(self.depth_prepass.is_some())
    }

    /// The pipelines built for `program`'s passes, if it was asked for.
    pub fn of(&self, program: Program) -> Option<&[Option<Owned<'c, vk::Pipeline>>]> {
        self.programs
            .iter()
            .find(|(p, _)| *p == program)
            .map(|(_, pipelines)| &pipelines[..])
    }
}
