//! Animations: a camera path sampled at a frame count, one camera per frame.

use glam::DVec3;

use crate::scene::{unit_vector, Camera, Projection};

#[derive(Debug, Clone, PartialEq)]
pub enum CameraPath {
    Orbit(Orbit),
    /// Cameras evenly spaced in time, the first at frame 0 and the last at the last frame,
    /// every field interpolated linearly between neighbours (`up` renormalised).
    Keyframes(Vec<Camera>),
}

/// A turntable: the eye circles the world y axis through `target`, at `radius` from it and
/// `height` above it, looking at it. Angle 0 puts the eye on the target's +z side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orbit {
    pub target: DVec3,
    pub radius: f64,
    pub height: f64,
    pub start_deg: f64,
    /// The angle covered by the frames: frame f sits at start + degrees·f/frames, so a full
    /// turn (360) does not repeat its first frame and loops seamlessly.
    pub degrees: f64,
}

impl Orbit {
    /// The full turn that passes through `camera`'s own eye, around its target.
    pub fn through(camera: &Camera) -> Orbit {
        let d = camera.eye - camera.target;
        Orbit {
            target: camera.target,
            radius: d.x.hypot(d.z),
            height: d.y,
            start_deg: d.x.atan2(d.z).to_degrees(),
            degrees: 360.0,
        }
    }
}

impl CameraPath {
    /// The camera of frame `frame` of `frames`; fields the path does not set come from `base`.
    pub fn camera(&self, base: &Camera, frame: u32, frames: u32) -> Camera {
        match self {
            CameraPath::Orbit(o) => {
                let turned = o.degrees * f64::from(frame) / f64::from(frames.max(1));
                let angle = (o.start_deg + turned).to_radians();
                let offset = DVec3::new(o.radius * angle.sin(), o.height, o.radius * angle.cos());
                Camera {
                    eye: o.target + offset,
                    target: o.target,
                    ..*base
                }
            }
            CameraPath::Keyframes(keys) => {
                let (Some(first), Some(last)) = (keys.first(), keys.last()) else {
                    return *base;
                };
                if keys.len() == 1 || frames < 2 {
                    return *first;
                }
                let t = f64::from(frame) / f64::from(frames - 1) * (keys.len() - 1) as f64;
                let i = (t.floor() as usize).min(keys.len() - 2);
                if frame + 1 >= frames {
                    return *last;
                }
                lerp(&keys[i], &keys[i + 1], t - i as f64)
            }
        }
    }
}

fn lerp(a: &Camera, b: &Camera, s: f64) -> Camera {
    let mix = |x: f64, y: f64| x + (y - x) * s;
    let up = a.up.lerp(b.up, s);
    Camera {
        eye: a.eye.lerp(b.eye, s),
        target: a.target.lerp(b.target, s),
        // Opposite ups cancel half-way: keep the first one there (the frame is checked later).
        up: unit_vector(up).unwrap_or(a.up),
        fov_y_deg: mix(a.fov_y_deg, b.fov_y_deg),
        near: mix(a.near, b.near),
        far: mix(a.far, b.far),
        projection: match (a.projection, b.projection) {
            (Projection::Orthographic { height: h0 }, Projection::Orthographic { height: h1 }) => {
                Projection::Orthographic {
                    height: mix(h0, h1),
                }
            }
            _ => a.projection,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(eye: [f64; 3]) -> Camera {
        Camera {
            eye: DVec3::from_array(eye),
            target: DVec3::new(0.0, 1.0, 0.0),
            up: DVec3::Y,
            fov_y_deg: 40.0,
            near: 0.1,
            far: 50.0,
            projection: Projection::Perspective,
        }
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn orbit_through_a_camera_starts_at_its_eye_and_turns_once() {
        let base = camera([3.0, 2.0, 4.0]);
        let path = CameraPath::Orbit(Orbit::through(&base));
        assert!(close(path.camera(&base, 0, 8).eye, base.eye));
        for f in 0..8 {
            let c = path.camera(&base, f, 8);
            let d = c.eye - c.target;
            assert!((d.x.hypot(d.z) - 5.0).abs() < 1e-12 && (d.y - 1.0).abs() < 1e-12);
        }
        // Half-way round: the opposite side of the target.
        let half = path.camera(&base, 4, 8).eye;
        assert!(close(half, DVec3::new(-3.0, 2.0, -4.0)), "{half}");
    }

    #[test]
    fn orbit_angle_zero_is_on_plus_z() {
        let path = CameraPath::Orbit(Orbit {
            target: DVec3::ZERO,
            radius: 2.0,
            height: 1.0,
            start_deg: 90.0,
            degrees: 360.0,
        });
        let base = camera([0.0, 0.0, 1.0]);
        assert!(close(
            path.camera(&base, 0, 4).eye,
            DVec3::new(2.0, 1.0, 0.0)
        ));
        assert!(close(
            path.camera(&base, 1, 4).eye,
            DVec3::new(0.0, 1.0, -2.0)
        ));
    }

    #[test]
    fn keyframes_hit_each_key_and_interpolate_between() {
        let keys = vec![
            camera([0.0, 0.0, 4.0]),
            Camera {
                fov_y_deg: 60.0,
                ..camera([4.0, 0.0, 4.0])
            },
            camera([4.0, 4.0, 4.0]),
        ];
        let path = CameraPath::Keyframes(keys.clone());
        let base = camera([9.0, 9.0, 9.0]);
        // 5 frames over 3 keys: keys at frames 0, 2 and 4, midpoints at 1 and 3.
        assert_eq!(path.camera(&base, 0, 5), keys[0]);
        assert_eq!(path.camera(&base, 2, 5), keys[1]);
        assert_eq!(path.camera(&base, 4, 5), keys[2]);
        let mid = path.camera(&base, 1, 5);
        assert!(close(mid.eye, DVec3::new(2.0, 0.0, 4.0)));
        assert!((mid.fov_y_deg - 50.0).abs() < 1e-12);
        assert!(close(
            path.camera(&base, 3, 5).eye,
            DVec3::new(4.0, 2.0, 4.0)
        ));
        // One frame: the first key.
        assert_eq!(path.camera(&base, 0, 1), keys[0]);
    }
}
