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

    /// Eye space to Vulkan clip space: depth in [0, 1], y pointing down in the image.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let mut p = DMat4::perspective_rh(self.fov_y_deg.to_radians(), aspect, self.near, self.far);
        p.y_axis.y = -p.y_axis.y;
        p
    }
}
