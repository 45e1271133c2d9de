//! The usable range of the scene format's numbers, and the checks that hold values to it. A
//! value is refused where the renderer cannot represent it in f32 (the GPU's precision) after
//! the transforms it applies, or where it would lose the image; each message names the range.
//! The ranges are listed in README.md.

use glam::DVec3;

/// Largest image side in pixels: the scene file's image.width/height, the jobs file's, the
/// CLI's --width/--height and Python's width/height (a device may allow less: gpu's fit.rs
/// refuses what it cannot render).
pub const MAX_IMAGE_SIDE: u32 = 16384;

/// An image side of `v` pixels, or why not ("… is out of range: use 1 to 16384").
pub fn image_side(v: i64) -> Result<u32, String> {
    if (1..=i64::from(MAX_IMAGE_SIDE)).contains(&v) {
        Ok(v as u32)
    } else {
        Err(format!("{v} is out of range: use 1 to {MAX_IMAGE_SIDE}"))
    }
}

/// Largest supersampling factor: the target is k× wider and higher.
pub const MAX_SUPERSAMPLE: u32 = 8;

/// Largest multisample count asked for (a power of two; the device offers a subset).
pub const MAX_MSAA: u32 = 64;

/// The adaptive tolerance's range, in 8-bit steps: 0 shades every triangle per fragment, 255
/// every triangle per vertex.
pub const MAX_TOLERANCE_STEPS: f64 = 255.0;

/// Largest |coordinate| of a placed point: camera eye and target, light positions, object
/// translations and every vertex once scaled and moved. Eye-space distances (at most 2·√3
/// times this) are squared in f32 by length() and normalize(), which overflow past ~1.8e19,
/// leaving a blank or unlit image.
pub const MAX_COORDINATE: f64 = 1e18;

/// Field of view: below 0.01° a pixel's angle is under f32's resolution of eye-space
/// positions; towards 180° the projection's scale goes to 0.
pub const MIN_FOV_DEG: f64 = 0.01;
pub const MAX_FOV_DEG: f64 = 179.99;

/// Nearest near plane: reversed-Z depth is about near / distance, and must stay a normal f32
/// (≥ 1.2e-38) at the farthest distance a placed object can have.
pub const MIN_NEAR: f64 = 1e-12;

/// Smallest |scale| per axis and smallest shape dimension: their product stays a normal f32.
pub const MIN_SIZE: f64 = 1e-15;

/// Largest |rotation| in degrees: beyond it an f64 angle no longer places a vertex to f32
/// precision, so the value means nothing (reduce it modulo 360).
pub const MAX_ANGLE_DEG: f64 = 1e6;

/// Largest attenuation coefficient: finite in f32.
pub const MAX_ATTENUATION: f64 = 1e30;

/// Largest depth-cue plane: beyond any eye-space depth a placed point can have.
pub const MAX_DEPTH: f64 = 4.0 * MAX_COORDINATE;

/// `x` as a message shows it: plain where that is short, else in exponent form (`{}` would
/// write 1e300 with 300 digits).
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:?}")
    }
}

/// `v` as exactly `N` numbers, or a message saying how many it has; `shape` shows the
/// expected form, e.g. `[x, y, z]`. (serde reads `[f64; 3]` from the first three elements of
/// a longer array and drops the rest, so lengths are checked here.)
pub(crate) fn exact<const N: usize>(v: &[f64], shape: &str) -> Result<[f64; N], String> {
    v.try_into()
        .map_err(|_| format!("has {} number(s): give exactly {N}, {shape}", v.len()))
}

/// Why `v` is no usable point, or None: finite and within ±MAX_COORDINATE.
pub(crate) fn point_problem(v: DVec3) -> Option<String> {
    if !v.is_finite() {
        return Some(format!(
            "{:?} is not finite: give three ordinary numbers",
            v.to_array()
        ));
    }
    (v.abs().max_element() > MAX_COORDINATE).then(|| {
        format!(
            "{:?} lies beyond ±{MAX_COORDINATE:e}: keep coordinates within ±{MAX_COORDINATE:e} \
             (distances are squared in f32); move the scene towards the origin or use larger units",
            v.to_array()
        )
    })
}

/// Why `x` is no usable exponent (shininess, spot falloff), or None.
pub(crate) fn exponent_problem(x: f64) -> Option<String> {
    let max = crate::material::MAX_EXPONENT;
    if !(x.is_finite() && x >= 0.0) {
        Some(format!(
            "{} must be finite and ≥ 0 (at most {max:e})",
            num(x)
        ))
    } else if x > max {
        Some(format!(
            "{} is outside 0 to {max:e}: use e.g. 10 for a broad highlight, 1000 for a tight one",
            num(x)
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_takes_only_the_expected_length() {
        assert_eq!(
            exact::<3>(&[1.0, 2.0, 3.0], "[x, y, z]"),
            Ok([1.0, 2.0, 3.0])
        );
        let long = exact::<3>(&[1.0, 2.0, 3.0, 4.0], "[x, y, z]").unwrap_err();
        assert_eq!(long, "has 4 number(s): give exactly 3, [x, y, z]");
        assert!(exact::<2>(&[1.0], "[min, max]").is_err());
    }

    #[test]
    fn numbers_print_short() {
        assert_eq!(num(45.0), "45");
        assert_eq!(num(-3.5), "-3.5");
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(1e-30), "1e-30");
        assert_eq!(num(f64::NAN), "NaN");
    }

    #[test]
    fn points_are_finite_and_bounded() {
        assert_eq!(point_problem(DVec3::splat(MAX_COORDINATE)), None);
        assert!(point_problem(DVec3::new(0.0, 1e20, 0.0)).is_some());
        assert!(point_problem(DVec3::new(f64::NAN, 0.0, 0.0)).is_some());
    }
}
