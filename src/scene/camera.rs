//! The camera, a perspective pinhole or an orthographic view, and its matrices, composed in f64.

use glam::{DMat4, DVec3};

use super::file::unit_vector;
use crate::values::{num, point_problem, MAX_COORDINATE, MAX_FOV_DEG, MIN_FOV_DEG, MIN_NEAR};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    /// The perspective's vertical field of view (unused by an orthographic camera).
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
    pub projection: Projection,
}

/// How eye space maps to the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projection {
    /// Rays from the eye through the image: things farther away look smaller.
    Perspective,
    /// Parallel rays along the view axis; `height` is the view's height in world units.
    Orthographic { height: f64 },
}

/// The largest orthographic view height: its reciprocal must stay a normal f32.
pub const MAX_ORTHO_HEIGHT: f64 = 1e18;
/// The smallest one: below it a pixel is smaller than f32 resolves positions near the axis.
pub const MIN_ORTHO_HEIGHT: f64 = 1e-12;

impl Camera {
    /// World to eye space (right-handed, looking down -z).
    pub fn view(&self) -> DMat4 {
        DMat4::look_at_rh(self.eye, self.target, self.up)
    }

    /// Eye space to Vulkan clip space, y pointing down in the image, with reversed Z: depth 1
    /// at the near plane and 0 at the far plane. Perspective depth crowds towards the far end;
    /// reversing it puts that crowding where a float depth buffer has its finest steps (near
    /// 0), so near = 1e-4 with far = 1e6 still separates surfaces 0.5 apart at depth 1000.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        // Both map their first depth plane to depth 0: give them the far plane first.
        let mut p = match self.projection {
            Projection::Perspective => {
                DMat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.far, self.near)
            }
            // Linear depth needs no reversal for precision, but reversed Z keeps one depth
            // test (GREATER) for both projections.
            Projection::Orthographic { height } => {
                let (h, w) = (height / 2.0, height * aspect / 2.0);
                DMat4::orthographic_rh(-w, w, -h, h, self.far, self.near)
            }
        };
        p.y_axis.y = -p.y_axis.y;
        p
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// Why this camera cannot be used, as the field (named as in a scene file's `[camera]`) and
    /// a message that says the fix; None when it can. `up` need not be unit length.
    pub fn problem(&self) -> Option<(&'static str, String)> {
        for (field, v) in [("eye", self.eye), ("target", self.target)] {
            if let Some(message) = point_problem(v) {
                return Some((field, message));
            }
        }
        if !self.up.is_finite() {
            return Some((
                "up",
                format!(
                    "{:?} is not finite: give three ordinary numbers",
                    self.up.to_array()
                ),
            ));
        }
        let Some(up) = unit_vector(self.up) else {
            return Some((
                "up",
                "is zero-length: give the direction as a non-zero vector".into(),
            ));
        };
        let Some(forward) = unit_vector(self.target - self.eye) else {
            return Some((
                "target",
                "equals camera.eye: move the target away from the eye".into(),
            ));
        };
        if forward.cross(up).length() < 1e-9 {
            return Some((
                "up",
                "is parallel to the view direction: pick another up".into(),
            ));
        }
        if let Projection::Orthographic { height } = self.projection {
            if !(MIN_ORTHO_HEIGHT..=MAX_ORTHO_HEIGHT).contains(&height) {
                return Some((
                    "height",
                    format!(
                        "{} is outside {MIN_ORTHO_HEIGHT:e} to {MAX_ORTHO_HEIGHT:e}: the orthographic view's height in world units, e.g. 4",
                        num(height)
                    ),
                ));
            }
        }
        if !(MIN_FOV_DEG..=MAX_FOV_DEG).contains(&self.fov_y_deg) {
            return Some((
                "fov_y_deg",
                format!(
                    "{} is outside {MIN_FOV_DEG} to {MAX_FOV_DEG} degrees: use e.g. 45",
                    num(self.fov_y_deg)
                ),
            ));
        }
        for (field, x) in [("near", self.near), ("far", self.far)] {
            if !(x.is_finite() && x > 0.0) {
                return Some((field, format!("{} must be a finite number > 0", num(x))));
            }
        }
        if !(MIN_NEAR..=MAX_COORDINATE).contains(&self.near) {
            return Some((
                "near",
                format!(
                    "{} is outside {MIN_NEAR:e} to {MAX_COORDINATE:e}: f32 depth cannot resolve \
                     a nearer plane, and a farther one clips everything away",
                    num(self.near)
                ),
            ));
        }
        if self.far <= self.near {
            return Some((
                "far",
                format!(
                    "{} must be greater than camera.near ({})",
                    self.far, self.near
                ),
            ));
        }
        None
    }
}
