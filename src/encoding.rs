//! How the model's values become pixel values in an 8- or 16-bit image.
//!
//! The float frame always holds the model's value itself; the encoding is applied only where an
//! integer image is written.

use serde::Deserialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Encoding {
    /// The model's value is the display value (as in fixed-function OpenGL and the textbooks):
    /// 0.5 becomes pixel value 128.
    #[default]
    Linear,
    /// The model's value is linear light, encoded with the sRGB transfer function (IEC
    /// 61966-2-1) for an sRGB display: 0.5 becomes 188.
    Srgb,
}

impl Encoding {
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Linear => "linear",
            Encoding::Srgb => "srgb",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        [Encoding::Linear, Encoding::Srgb]
            .into_iter()
            .find(|e| e.name() == name)
    }

    /// The encoded value in [0, 1] of a model value (out-of-range values clamp first, NaN
    /// becomes 0).
    pub fn encode(self, v: f32) -> f32 {
        let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
        match self {
            Encoding::Linear => v,
            Encoding::Srgb => srgb_encode(v),
        }
    }

    /// The model value of an encoded value in [0, 1]: the inverse of `encode` on [0, 1].
    pub fn decode(self, e: f32) -> f32 {
        match self {
            Encoding::Linear => e,
            Encoding::Srgb => srgb_decode(e),
        }
    }
}

/// The sRGB OETF: linear below 0.0031308, a 1/2.4 power above, joined continuously.
pub fn srgb_encode(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of `srgb_encode`.
pub fn srgb_decode(e: f32) -> f32 {
    if e <= 0.040_45 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert_eq!(Encoding::Linear.encode(0.5), 0.5);
        assert!((Encoding::Srgb.encode(0.5) - 0.735_357).abs() < 1e-5);
        assert_eq!(Encoding::Srgb.encode(0.0), 0.0);
        assert!((Encoding::Srgb.encode(1.0) - 1.0).abs() < 1e-6);
        assert_eq!(Encoding::Srgb.encode(2.0), Encoding::Srgb.encode(1.0));
        assert_eq!(Encoding::Srgb.encode(f32::NAN), 0.0);
    }

    #[test]
    fn round_trip_and_monotone() {
        let mut last = -1.0;
        for i in 0..=10_000 {
            let v = i as f32 / 10_000.0;
            let e = Encoding::Srgb.encode(v);
            assert!(e > last || v == 0.0, "not increasing at {v}");
            last = e;
            assert!((Encoding::Srgb.decode(e) - v).abs() < 2e-6, "{v}");
        }
    }
}
