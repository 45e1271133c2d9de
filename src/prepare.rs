//! The library's one way from a scene to images: a scene with the programs to draw and the
//! options, taken to eye space and planned once (`Prepared::new`); then a renderer built from
//! that plan on a device, or the images themselves. `render`, `render --batch`, the Python
//! module and the benchmark all start here instead of wiring eye space, plan and renderer
//! each in their own way.

use crate::error::Result;
use crate::eye::EyeScene;
use crate::frame::Frame;
use crate::gpu::{Context, Program, RenderOptions, RenderPlan, Renderer};
use crate::scene::Scene;
use crate::shading::ShadingMode;

/// A scene prepared for rendering: in eye space, with the plan decided.
#[derive(Debug, Clone)]
pub struct Prepared<'s> {
    pub eye: EyeScene<'s>,
    pub plan: RenderPlan,
}

impl<'s> Prepared<'s> {
    /// `scene` in eye space, planned for `programs` with `options`.
    pub fn new(scene: &'s Scene, programs: &[Program], options: &RenderOptions) -> Self {
        Self::from_eye(EyeScene::new(scene), programs, options)
    }

    /// A scene already in eye space, planned for `programs` with `options`.
    pub fn from_eye(eye: EyeScene<'s>, programs: &[Program], options: &RenderOptions) -> Self {
        let plan = RenderPlan::new(&eye, programs, options);
        Prepared { eye, plan }
    }

    /// As `new`, for shading modes.
    pub fn of_modes(scene: &'s Scene, modes: &[ShadingMode], options: &RenderOptions) -> Self {
        let programs: Vec<Program> = modes.iter().map(|&m| m.into()).collect();
        Self::new(scene, &programs, options)
    }

    /// A renderer on `ctx` built as the plan says, the scene uploaded.
    pub fn renderer<'c>(&self, ctx: &'c Context) -> Result<Renderer<'c>> {
        Renderer::with_plan(ctx, &self.eye, self.plan.clone())
    }

    /// Every program of the plan rendered once, in the plan's order, as float frames.
    pub fn render(&self, ctx: &Context) -> Result<Vec<Frame>> {
        let mut renderer = self.renderer(ctx)?;
        self.plan
            .programs
            .iter()
            .map(|&p| renderer.render_program(p))
            .collect()
    }
}
