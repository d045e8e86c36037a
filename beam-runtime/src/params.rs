//! Physical parameters of the beam, with the defaults of the paper's Table I
//! (FORMULATION.md §5), and their validation.

use crate::error::Error;

/// Physical parameters of a uniform beam. All values in SI units.
///
/// Defaults are the paper's Table I: L = 10 m, E = 7e10 Pa, A = 4e-4 m^2, I = 2e-7 m^4,
/// rho A = 1.2 kg/m; the paper gives no shear data, so nu = 0.3 and kappa = 5/6.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BeamParams {
    /// Length `L` of the beam (m).
    pub length: f64,
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: f64,
    /// Poisson's ratio `nu`, giving `G = E / (2 (1 + nu))` unless `shear_modulus` is set.
    pub poisson_ratio: f64,
    /// Shear modulus `G` (Pa); overrides the value from `poisson_ratio` when `Some`.
    pub shear_modulus: Option<f64>,
    /// Timoshenko shear correction factor `kappa`.
    pub shear_correction: f64,
    /// Cross-section area `A` (m^2).
    pub area: f64,
    /// Second moment of area `I` (m^4).
    pub second_moment: f64,
    /// Mass per unit length `rho A` (kg/m).
    pub mass_per_length: f64,
    /// Hub radius: the undeformed beam spans `x` in `[r_hub, r_hub + L]` (m).
    pub hub_radius: f64,
    /// Fourth moment of area `J4 = ∫y^4 dA` (m^6), about the bending axis. Only model 4 uses
    /// it (the `E J4 kappa^4 / 8` part of its strain energy); `None` takes the rectangle's
    /// `9 I^2 / (5 A)` (see [`fourth_moment_or_default`](Self::fourth_moment_or_default)).
    pub fourth_moment: Option<f64>,
}

impl Default for BeamParams {
    fn default() -> Self {
        BeamParams {
            length: 10.0,
            youngs_modulus: 7e10,
            poisson_ratio: 0.3,
            shear_modulus: None,
            shear_correction: 5.0 / 6.0,
            area: 4e-4,
            second_moment: 2e-7,
            mass_per_length: 1.2,
            hub_radius: 0.0,
            fourth_moment: None,
        }
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), Error> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field,
            value,
            reason: "must be finite and positive",
        })
    }
}

impl BeamParams {
    /// Checks every field: lengths, moduli, section data and density finite and positive,
    /// `-1 < nu < 0.5`, the hub radius finite and non-negative, and the stiffnesses and
    /// inertias the equations form of them (`E A`, `E I`, `kappa G A`, `rho I`, `E J4`)
    /// positive finite numbers.
    pub fn validate(&self) -> Result<(), Error> {
        positive("length", self.length)?;
        positive("youngs_modulus", self.youngs_modulus)?;
        if !(self.poisson_ratio.is_finite()
            && self.poisson_ratio > -1.0
            && self.poisson_ratio < 0.5)
        {
            return Err(Error::InvalidParameter {
                field: "poisson_ratio",
                value: self.poisson_ratio,
                reason: "must lie in (-1, 0.5)",
            });
        }
        if let Some(g) = self.shear_modulus {
            positive("shear_modulus", g)?;
        }
        positive("shear_correction", self.shear_correction)?;
        positive("area", self.area)?;
        positive("second_moment", self.second_moment)?;
        positive("mass_per_length", self.mass_per_length)?;
        if !(self.hub_radius.is_finite() && self.hub_radius >= 0.0) {
            return Err(Error::InvalidParameter {
                field: "hub_radius",
                value: self.hub_radius,
                reason: "must be finite and non-negative",
            });
        }
        if let Some(j4) = self.fourth_moment {
            // Cauchy-Schwarz: (∫y^2 dA)^2 <= ∫1 dA ∫y^4 dA for every section.
            let least = self.second_moment * self.second_moment / self.area;
            if !(j4.is_finite() && j4 >= least * (1.0 - 1e-12)) {
                return Err(Error::InvalidParameter {
                    field: "fourth_moment",
                    value: j4,
                    reason: "must be finite and at least I^2 / A (no section has less)",
                });
            }
        }
        // The equations read the fields' products: each in range alone, two of them can still
        // give an infinite or vanishing stiffness or inertia (an area of 1e300 with steel's
        // E), which would show only as a run that is not finite.
        let (e, a, i) = (self.youngs_modulus, self.area, self.second_moment);
        // Model 4 and tapered sections use `J4` and `E J4`: a default `J4 = 1.8 I^2 / A` that
        // underflows to zero (an `I` of 1e-170) or overflows is no section's, and later read
        // as a section that changes too abruptly. It is the second moment's fault.
        let j4 = self.fourth_moment_or_default();
        let (j4_field, j4_value, j4_reason) = match self.fourth_moment {
            Some(j4) => (
                "fourth_moment",
                j4,
                "gives a stiffness E J4 out of the range of f64",
            ),
            None => (
                "second_moment",
                i,
                "gives a fourth moment 1.8 I^2 / A (and E J4) that is not a positive finite \
                 number: I and A are out of the range of f64 together",
            ),
        };
        let products: [(&'static str, f64, f64, &'static str); 5] = [
            (
                "area",
                a,
                e * a,
                "gives an axial stiffness E A out of the range of f64",
            ),
            (
                "second_moment",
                i,
                e * i,
                "gives a bending stiffness E I out of the range of f64",
            ),
            (
                "shear_correction",
                self.shear_correction,
                self.kappa_g() * a,
                "gives a shear stiffness kappa G A out of the range of f64",
            ),
            (
                "mass_per_length",
                self.mass_per_length,
                self.density() * i,
                "gives a rotary inertia rho I out of the range of f64",
            ),
            (j4_field, j4_value, e * j4, j4_reason),
        ];
        for (field, value, product, reason) in products {
            if !(product.is_finite() && product > 0.0) {
                return Err(Error::InvalidParameter {
                    field,
                    value,
                    reason,
                });
            }
        }
        Ok(())
    }

    /// `J4 = ∫y^4 dA`: [`fourth_moment`](Self::fourth_moment), or the rectangle's
    /// `A h^4 / 80 = 9 I^2 / (5 A)` (a solid circle has `2 I^2 / A`, a thin-walled box or
    /// I-section less, down to `I^2 / A` for two flanges).
    pub fn fourth_moment_or_default(&self) -> f64 {
        self.fourth_moment
            .unwrap_or(1.8 * self.second_moment * self.second_moment / self.area)
    }

    /// The shear modulus in effect: `shear_modulus`, or `E / (2 (1 + nu))`.
    pub fn g(&self) -> f64 {
        self.shear_modulus
            .unwrap_or(self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio)))
    }

    /// Shear stiffness per unit area `kappa G`.
    pub fn kappa_g(&self) -> f64 {
        self.shear_correction * self.g()
    }

    /// Density `rho = (rho A) / A`.
    pub fn density(&self) -> f64 {
        self.mass_per_length / self.area
    }

    /// Timoshenko shear parameter of an element of length `l`: `phi = 12 E I / (kappa G A l^2)`.
    pub fn phi(&self, l: f64) -> f64 {
        12.0 * self.youngs_modulus * self.second_moment / (self.kappa_g() * self.area * l * l)
    }
}

/// Checks the number of elements of a mesh: 1..=4096.
pub fn validate_elements(elements: usize) -> Result<(), Error> {
    if (1..=4096).contains(&elements) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            field: "elements",
            value: elements as f64,
            reason: "must be between 1 and 4096",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_moment_whose_fourth_moment_is_not_representable_is_refused() {
        for second_moment in [1e-170, 1e170] {
            let p = BeamParams {
                second_moment,
                ..BeamParams::default()
            };
            let e = p.validate().unwrap_err().to_string();
            assert!(
                e.contains("second_moment") && e.contains("fourth moment"),
                "{e}"
            );
        }
        // An explicit fourth moment is checked by its own rule instead.
        let p = BeamParams {
            second_moment: 1e-170,
            fourth_moment: Some(1e-300),
            ..BeamParams::default()
        };
        assert!(p.validate().is_ok());
    }

    #[test]
    fn defaults_are_valid_and_table_one() {
        let p = BeamParams::default();
        p.validate().unwrap();
        assert!((p.density() - 3000.0).abs() < 1e-9);
        assert!((p.g() - 7e10 / 2.6).abs() < 1.0);
    }

    #[test]
    fn invalid_values_name_the_field() {
        type Case = (&'static str, fn(&mut BeamParams));
        let cases: [Case; 11] = [
            ("length", |p| p.length = -1.0),
            ("youngs_modulus", |p| p.youngs_modulus = f64::NAN),
            ("area", |p| p.area = 0.0),
            ("poisson_ratio", |p| p.poisson_ratio = 0.5),
            ("shear_modulus", |p| p.shear_modulus = Some(f64::INFINITY)),
            ("hub_radius", |p| p.hub_radius = -0.1),
            ("fourth_moment", |p| p.fourth_moment = Some(f64::NAN)),
            // Below I^2 / A = 1e-10.
            ("fourth_moment", |p| p.fourth_moment = Some(0.9e-10)),
            // Each in range, but E A, E J4 and kappa G A are not.
            ("area", |p| p.area = 1e300),
            ("fourth_moment", |p| p.fourth_moment = Some(1e300)),
            ("shear_correction", |p| {
                p.shear_modulus = Some(1e300);
                p.shear_correction = 1e10;
            }),
        ];
        for (name, set) in cases {
            let mut p = BeamParams::default();
            set(&mut p);
            match p.validate() {
                Err(Error::InvalidParameter { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: expected InvalidParameter, got {other:?}"),
            }
        }
        assert!(validate_elements(0).is_err());
        assert!(validate_elements(256).is_ok());
    }
}
