//! A perspective pinhole camera and its matrices, composed in f64.

use glam::{DMat4, DVec3};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
}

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
        // perspective_rh maps its first plane to depth 0: give it the far plane first.
        let mut p = DMat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.far, self.near);
        p.y_axis.y = -p.y_axis.y;
        p
    }
}
