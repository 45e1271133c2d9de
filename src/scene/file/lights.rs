//! Validation of the scene file's `[[lights]]`: each kind's required and forbidden fields,
//! positions in range, cones, exponents, flaps and attenuation.

use glam::DVec3;

use super::schema::{FlapsFile, LightFile, LightKindFile};
use super::Validator;
use crate::error::Result;
use crate::scene::{Attenuation, Flaps, Light, LightKind};
use crate::values::{exact, exponent_problem, point_problem, MAX_ATTENUATION};

impl Validator<'_> {
    fn flaps(&self, field: &str, flaps: &FlapsFile) -> Result<Flaps> {
        let mut out = Flaps::NONE;
        for (axis, range) in [(0, &flaps.x), (1, &flaps.y), (2, &flaps.z)] {
            let Some(range) = range else { continue };
            let name = format!("{field}.{}", ["x", "y", "z"][axis]);
            let [lo, hi] = exact(range, "[min, max]").map_err(|m| self.err(&name, m))?;
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(self.err(
                    name,
                    format!("[{lo}, {hi}] must be [min, max] with min < max (world units)"),
                ));
            }
            out.lo[axis] = lo;
            out.hi[axis] = hi;
        }
        Ok(out)
    }

    /// A light's position: a point, with the hint for a light meant to be far away.
    fn light_position(&self, field: &str, v: &[f64]) -> Result<DVec3> {
        let p = self.finite3(field, v)?;
        match point_problem(p) {
            Some(m) => Err(self.err(
                field,
                format!("{m}; for a light as far as the sun use kind = \"directional\""),
            )),
            None => Ok(p),
        }
    }

    pub(super) fn light(&self, i: usize, l: &LightFile) -> Result<Light> {
        let f = |name: &str| format!("lights[{i}].{name}");
        let need = |name: &str, v: &Option<Vec<f64>>| {
            v.clone().ok_or_else(|| {
                self.err(
                    f(name),
                    format!("is required for a {:?} light", l.kind).to_lowercase()
                        + &format!(": add {name} = [x, y, z]"),
                )
            })
        };
        let forbid = |name: &str, given: bool| {
            if given {
                Err(self.err(
                    f(name),
                    format!("does not apply to a {:?} light: remove it", l.kind).to_lowercase(),
                ))
            } else {
                Ok(())
            }
        };
        let kind = match l.kind {
            LightKindFile::Point => {
                forbid("direction", l.direction.is_some())?;
                forbid("cutoff_deg", l.cutoff_deg.is_some())?;
                forbid("inner_cutoff_deg", l.inner_cutoff_deg.is_some())?;
                forbid("exponent", l.exponent.is_some())?;
                forbid("flaps", l.flaps.is_some())?;
                LightKind::Point {
                    position: self
                        .light_position(&f("position"), &need("position", &l.position)?)?,
                }
            }
            LightKindFile::Directional => {
                forbid("position", l.position.is_some())?;
                forbid("cutoff_deg", l.cutoff_deg.is_some())?;
                forbid("inner_cutoff_deg", l.inner_cutoff_deg.is_some())?;
                forbid("exponent", l.exponent.is_some())?;
                forbid("flaps", l.flaps.is_some())?;
                LightKind::Directional {
                    direction: self.unit(&f("direction"), &need("direction", &l.direction)?)?,
                }
            }
            LightKindFile::Spot | LightKindFile::Warn => {
                let warn = matches!(l.kind, LightKindFile::Warn);
                // A plain spot is a cone by definition; Warn's cone is an option.
                let cutoff_deg = l.cutoff_deg.unwrap_or(if warn { 180.0 } else { 30.0 });
                if !(0.0..=180.0).contains(&cutoff_deg) {
                    return Err(self.err(
                        f("cutoff_deg"),
                        format!("{cutoff_deg} is outside [0, 180]: use e.g. 30"),
                    ));
                }
                let exponent = l.exponent.unwrap_or(1.0);
                if let Some(message) = exponent_problem(exponent) {
                    return Err(self.err(f("exponent"), message));
                }
                let position =
                    self.light_position(&f("position"), &need("position", &l.position)?)?;
                let direction = self.unit(&f("direction"), &need("direction", &l.direction)?)?;
                if warn {
                    if l.inner_cutoff_deg.is_some() {
                        return Err(self.err(
                            f("inner_cutoff_deg"),
                            "does not apply to a Warn light (its edge is its flaps and cone): use kind = \"spot\" for a soft edge",
                        ));
                    }
                    LightKind::Warn {
                        position,
                        direction,
                        cutoff_deg,
                        exponent,
                        flaps: match &l.flaps {
                            Some(flaps) => self.flaps(&f("flaps"), flaps)?,
                            None => Flaps::NONE,
                        },
                    }
                } else {
                    if l.flaps.is_some() {
                        return Err(self.err(
                            f("flaps"),
                            "does not apply to a spot light: use kind = \"warn\" for Warn's flaps",
                        ));
                    }
                    let inner_cutoff_deg = l.inner_cutoff_deg.unwrap_or(cutoff_deg);
                    if !(0.0..=cutoff_deg).contains(&inner_cutoff_deg) {
                        return Err(self.err(
                            f("inner_cutoff_deg"),
                            format!(
                                "{inner_cutoff_deg} is outside [0, cutoff_deg = {cutoff_deg}]: the inner cone lies inside the cutoff, e.g. {}",
                                (cutoff_deg * 0.8).round()
                            ),
                        ));
                    }
                    if cutoff_deg == 180.0 {
                        // GL's reading: a 180° cutoff is no cone at all, so no cos^e falloff
                        // either; the light is a point light.
                        if l.exponent.is_some_and(|e| e != 0.0) || inner_cutoff_deg < 180.0 {
                            log::warn!(
                                "{}",
                                self.err(
                                    f("cutoff_deg"),
                                    "180 makes this spot a point light (as in GL): its exponent and inner cone are ignored; for Warn's cos^e light with no cone use kind = \"warn\""
                                )
                            );
                        }
                        LightKind::Point { position }
                    } else {
                        LightKind::Spot {
                            position,
                            direction,
                            cutoff_deg,
                            inner_cutoff_deg,
                            exponent,
                        }
                    }
                }
            }
        };
        let [a, b, c]: [f64; 3] =
            exact(&l.attenuation, "[a, b, c]").map_err(|m| self.err(f("attenuation"), m))?;
        if ![a, b, c]
            .iter()
            .all(|x| x.is_finite() && (0.0..=MAX_ATTENUATION).contains(x))
        {
            return Err(self.err(
                f("attenuation"),
                format!(
                    "{:?} must be three numbers from 0 to {MAX_ATTENUATION:e} (a, b, c)",
                    [a, b, c]
                ),
            ));
        }
        if a == 0.0 && b == 0.0 && c == 0.0 {
            return Err(self.err(
                f("attenuation"),
                "a = b = c = 0 divides by zero: use [1, 0, 0] for none",
            ));
        }
        if matches!(kind, LightKind::Directional { .. }) && [a, b, c] != [1.0, 0.0, 0.0] {
            log::warn!(
                "{}",
                self.err(
                    f("attenuation"),
                    "is ignored: a directional light has no position, so no distance to attenuate by; remove it, or use kind = \"point\" far away"
                )
            );
        }
        Ok(Light {
            kind,
            ambient: self.color(&f("ambient"), &l.ambient)?,
            diffuse: self.color(&f("diffuse"), &l.diffuse)?,
            specular: self.color(&f("specular"), &l.specular)?,
            attenuation: Attenuation { a, b, c },
        })
    }
}
