//! Cross-section properties that vary along the span: a linear taper, a table of stations or a
//! user function, and what each element makes of them (FORMULATION.md §2, "Varying sections").
//!
//! An element takes every property as its best linear fit over the element, the `L2`
//! projection `p_e(xi) = mean + slope (xi - 1/2)` with `mean = ∫p dxi` and
//! `slope = 12 ∫p (xi - 1/2) dxi`, and integrates the energies exactly with it. So a linear
//! taper is represented exactly, and for any distribution the element keeps the integrals of
//! `p` against 1 and `xi` exactly: the element's mass and its first moment (the centrifugal
//! force at the root) are those of the given distribution on every mesh. The projection is
//! integrated exactly for a table of stations (piecewise linear: each element is split at the
//! stations it contains) and by five-point Gauss-Legendre quadrature for a function.
//!
//! The shear parameter of an element, `phi = 12 E I / (kappa G A l^2)`, which shapes its
//! interpolation, is taken with the element means of `E I` and `kappa G A`. A section given by
//! its stiffnesses has one material across it: `kappa G I = kappa G A (E I) / (E A)` and
//! `E J4 = c (E I)^2 / (E A)` with the beam's `c = J4 A / I^2` (9/5 for a rectangle; see
//! [`BeamParams::fourth_moment`]).

use std::fmt;
use std::sync::Arc;

use crate::error::Error;
use crate::params::BeamParams;

/// The stiffness and inertia of the cross-section at one station of the span, in SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    /// Axial stiffness `E A` (N).
    pub axial_stiffness: f64,
    /// Bending stiffness `E I` about the axis normal to the plane of motion (N m^2).
    pub bending_stiffness: f64,
    /// Shear stiffness `kappa G A` (N).
    pub shear_stiffness: f64,
    /// Mass per unit length `rho A` (kg/m).
    pub mass_per_length: f64,
    /// Rotary inertia per unit length `rho I` (kg m).
    pub rotary_inertia: f64,
}

impl Section {
    /// The uniform section of `params`.
    pub fn of(params: &BeamParams) -> Self {
        Section {
            axial_stiffness: params.youngs_modulus * params.area,
            bending_stiffness: params.youngs_modulus * params.second_moment,
            shear_stiffness: params.kappa_g() * params.area,
            mass_per_length: params.mass_per_length,
            rotary_inertia: params.density() * params.second_moment,
        }
    }

    /// Every property multiplied by `factor` (for a quick taper of a reference section).
    pub fn scaled(&self, factor: f64) -> Self {
        self.map(|v| v * factor)
    }

    fn map(&self, f: impl Fn(f64) -> f64) -> Self {
        Section {
            axial_stiffness: f(self.axial_stiffness),
            bending_stiffness: f(self.bending_stiffness),
            shear_stiffness: f(self.shear_stiffness),
            mass_per_length: f(self.mass_per_length),
            rotary_inertia: f(self.rotary_inertia),
        }
    }

    /// The straight-line interpolation `self + t (other - self)`.
    pub fn lerp(&self, other: &Section, t: f64) -> Self {
        let f = |a: f64, b: f64| a + t * (b - a);
        Section {
            axial_stiffness: f(self.axial_stiffness, other.axial_stiffness),
            bending_stiffness: f(self.bending_stiffness, other.bending_stiffness),
            shear_stiffness: f(self.shear_stiffness, other.shear_stiffness),
            mass_per_length: f(self.mass_per_length, other.mass_per_length),
            rotary_inertia: f(self.rotary_inertia, other.rotary_inertia),
        }
    }

    /// Checks that the stiffnesses and the mass are finite and positive and the rotary inertia
    /// finite and non-negative; `at` names the station in the message.
    pub fn validate(&self, at: &str) -> Result<(), Error> {
        let fields = [
            ("axial_stiffness", self.axial_stiffness, true),
            ("bending_stiffness", self.bending_stiffness, true),
            ("shear_stiffness", self.shear_stiffness, true),
            ("mass_per_length", self.mass_per_length, true),
            ("rotary_inertia", self.rotary_inertia, false),
        ];
        for (name, v, strictly) in fields {
            let ok = v.is_finite() && (v > 0.0 || (!strictly && v == 0.0));
            if !ok {
                let need = if strictly {
                    "finite and positive"
                } else {
                    "finite and non-negative"
                };
                return Err(Error::InvalidInput {
                    field: "sections",
                    reason: format!("{name} = {v} {at}: must be {need}"),
                });
            }
        }
        Ok(())
    }

    /// The seven properties the energies use, `[EA, EI, kGA, kGI, rhoA, rhoI, EJ4]`, with
    /// `j4_ratio = J4 A / I^2`.
    fn properties(&self, j4_ratio: f64) -> [f64; 7] {
        let (ea, ei, kga) = (
            self.axial_stiffness,
            self.bending_stiffness,
            self.shear_stiffness,
        );
        [
            ea,
            ei,
            kga,
            kga * ei / ea,
            self.mass_per_length,
            self.rotary_inertia,
            j4_ratio * ei * ei / ea,
        ]
    }
}

/// A user function from the span coordinate (m from the root) to the section there.
pub type SectionLaw = Arc<dyn Fn(f64) -> Section + Send + Sync>;

/// How the cross-section varies along the span. The span coordinate `r` runs from the root
/// (`r = 0`, at the hub radius) to the tip (`r = L`).
#[derive(Clone, Default)]
pub enum Sections {
    /// The uniform section of the beam's [`BeamParams`].
    #[default]
    Uniform,
    /// A linear taper from the section at the root to the one at the tip.
    Linear {
        /// The section at `r = 0`.
        root: Section,
        /// The section at `r = L`.
        tip: Section,
    },
    /// Stations `(r, section)` with `r` increasing from 0 to `L`, interpolated linearly between
    /// them (a published table of blade properties).
    Stations(Vec<(f64, Section)>),
    /// A function `r -> section`, sampled at five Gauss points per element.
    Function(SectionLaw),
}

impl fmt::Debug for Sections {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Sections::Uniform => f.write_str("Uniform"),
            Sections::Linear { root, tip } => f
                .debug_struct("Linear")
                .field("root", root)
                .field("tip", tip)
                .finish(),
            Sections::Stations(s) => f.debug_tuple("Stations").field(&s.len()).finish(),
            Sections::Function(_) => f.write_str("Function(..)"),
        }
    }
}

impl Sections {
    /// A function `r -> section`.
    pub fn function(law: impl Fn(f64) -> Section + Send + Sync + 'static) -> Self {
        Sections::Function(Arc::new(law))
    }

    /// Whether this is the beam's uniform section.
    pub fn is_uniform(&self) -> bool {
        matches!(self, Sections::Uniform)
    }

    /// Checks the description against a beam of length `length`: valid sections, stations
    /// strictly increasing from 0 to `length`.
    pub fn validate(&self, length: f64) -> Result<(), Error> {
        match self {
            Sections::Uniform | Sections::Function(_) => Ok(()),
            Sections::Linear { root, tip } => {
                root.validate("at the root")?;
                tip.validate("at the tip")
            }
            Sections::Stations(s) => {
                let bad = |reason: String| {
                    Err(Error::InvalidInput {
                        field: "sections",
                        reason,
                    })
                };
                if s.len() < 2 {
                    return bad(format!("{} station(s): at least two are needed", s.len()));
                }
                let tol = 1e-9 * length;
                let (first, last) = (s[0].0, s[s.len() - 1].0);
                if first.abs() > tol || (last - length).abs() > tol {
                    return bad(format!(
                        "the stations span r = {first} ... {last} m: they must run from the root \
                         (0) to the tip ({length} m)"
                    ));
                }
                for (i, (r, sec)) in s.iter().enumerate() {
                    // Written so that a NaN position fails too.
                    if i > 0 && r.partial_cmp(&s[i - 1].0) != Some(std::cmp::Ordering::Greater) {
                        return bad(format!(
                            "station {i} at r = {r} m does not lie beyond station {} at {} m",
                            i - 1,
                            s[i - 1].0
                        ));
                    }
                    sec.validate(&format!("at station {i} (r = {r} m)"))?;
                }
                Ok(())
            }
        }
    }

    /// The section at span coordinate `r` (a taper's clamped to `[0, L]`, a table's to the
    /// stations' range); an error if `r` is not finite or the sections are not valid for the
    /// beam's length (see [`validate`](Self::validate)).
    pub fn at(&self, params: &BeamParams, r: f64) -> Result<Section, Error> {
        if !r.is_finite() {
            return Err(Error::InvalidParameter {
                field: "r",
                value: r,
                reason: "a span coordinate must be finite",
            });
        }
        params.validate()?;
        self.validate(params.length)?;
        let sec = self.at_valid(params, r);
        if let Sections::Function(_) = self {
            sec.validate(&format!("at r = {r} m"))?;
        }
        Ok(sec)
    }

    /// [`at`](Self::at) for sections already validated (a table of two stations at least).
    fn at_valid(&self, params: &BeamParams, r: f64) -> Section {
        match self {
            Sections::Uniform => Section::of(params),
            Sections::Linear { root, tip } => root.lerp(tip, (r / params.length).clamp(0.0, 1.0)),
            Sections::Function(f) => f(r),
            Sections::Stations(s) => {
                let i = s.partition_point(|(ri, _)| *ri <= r).clamp(1, s.len() - 1);
                let ((r0, a), (r1, b)) = (s[i - 1], s[i]);
                a.lerp(&b, ((r - r0) / (r1 - r0)).clamp(0.0, 1.0))
            }
        }
    }

    /// What each of `elements` equal elements makes of the sections (validated; a function is
    /// checked at every point it is sampled at).
    pub fn resolve(
        &self,
        params: &BeamParams,
        elements: usize,
    ) -> Result<Vec<ElementSection>, Error> {
        params.validate()?;
        crate::params::validate_elements(elements)?;
        self.validate(params.length)?;
        let l = params.length / elements as f64;
        if self.is_uniform() {
            return Ok(vec![ElementSection::uniform(params, l); elements]);
        }
        let ratio = params.fourth_moment_or_default() * params.area
            / (params.second_moment * params.second_moment);
        (0..elements)
            .map(|k| {
                let (a, b) = (k as f64 * l, (k + 1) as f64 * l);
                let mut sum = [[0.0; 7]; 2];
                let mut add = |r: f64, w: f64| -> Result<(), Error> {
                    let sec = self.at_valid(params, r);
                    if let Sections::Function(_) = self {
                        sec.validate(&format!("at r = {r} m"))?;
                    }
                    let xi = (r - a) / l;
                    for (j, p) in sec.properties(ratio).into_iter().enumerate() {
                        sum[0][j] += w * p;
                        sum[1][j] += 12.0 * w * p * (xi - 0.5);
                    }
                    Ok(())
                };
                for (lo, hi) in self.pieces(a, b) {
                    for (x, w) in crate::numeric::GAUSS5 {
                        add(lo + x * (hi - lo), w * (hi - lo) / l)?;
                    }
                }
                let fit = ElementSection::from_fit(sum, l);
                fit.check_ends(k)?;
                Ok(fit)
            })
            .collect()
    }

    /// [`resolve`](Self::resolve) for model 4, whose energy also takes `E J4` and, with the
    /// shear strain's geometric part (`shear_geometric`: Timoshenko elements keeping it),
    /// `kappa G I` from fits of their own (`c E I^2 / E A` and `kappa G A E I / E A`, sampled
    /// and fitted linearly): an error if such a fit falls to zero or below at an element's
    /// end, as a strong taper on a coarse mesh makes the fit of the convex `E I^2 / E A` do (a
    /// negative quartic term in the strain energy).
    pub fn resolve_model_4(
        &self,
        params: &BeamParams,
        elements: usize,
        shear_geometric: bool,
    ) -> Result<Vec<ElementSection>, Error> {
        let sections = self.resolve(params, elements)?;
        for (k, sec) in sections.iter().enumerate() {
            sec.check_model_4_ends(k, shear_geometric)?;
        }
        Ok(sections)
    }

    /// `[a, b]` split at the stations inside it (a table's interpolant is linear on each piece,
    /// so Gauss quadrature on the pieces is exact).
    fn pieces(&self, a: f64, b: f64) -> Vec<(f64, f64)> {
        let mut cuts = vec![a];
        if let Sections::Stations(s) = self {
            cuts.extend(s.iter().map(|(r, _)| *r).filter(|&r| r > a && r < b));
        }
        cuts.push(b);
        cuts.windows(2).map(|w| (w[0], w[1])).collect()
    }
}

/// One element's section properties as `[mean, slope]` of its linear fit
/// `p(xi) = mean + slope (xi - 1/2)`, and its shear parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementSection {
    /// Axial stiffness `E A`.
    pub ea: [f64; 2],
    /// Bending stiffness `E I`.
    pub ei: [f64; 2],
    /// Shear stiffness `kappa G A`.
    pub kga: [f64; 2],
    /// `kappa G I`, the shear stiffness of the section's `eta^2` moment (model 4).
    pub kgi: [f64; 2],
    /// Mass per length `rho A`.
    pub rho_a: [f64; 2],
    /// Rotary inertia per length `rho I`.
    pub rho_i: [f64; 2],
    /// `E J4` (model 4).
    pub ej4: [f64; 2],
    /// `phi = 12 E I / (kappa G A l^2)` with the element means.
    pub phi: f64,
}

impl ElementSection {
    /// An element of length `l` of the uniform beam `params`: no slopes, and the values
    /// computed as the uniform formalisms always have.
    pub fn uniform(params: &BeamParams, l: f64) -> Self {
        let (e, kg) = (params.youngs_modulus, params.kappa_g());
        ElementSection {
            ea: [e * params.area, 0.0],
            ei: [e * params.second_moment, 0.0],
            kga: [kg * params.area, 0.0],
            kgi: [kg * params.second_moment, 0.0],
            rho_a: [params.mass_per_length, 0.0],
            rho_i: [params.density() * params.second_moment, 0.0],
            ej4: [e * params.fourth_moment_or_default(), 0.0],
            phi: params.phi(l),
        }
    }

    fn from_fit(fit: [[f64; 7]; 2], l: f64) -> Self {
        let p = |j: usize| [fit[0][j], fit[1][j]];
        ElementSection {
            ea: p(0),
            ei: p(1),
            kga: p(2),
            kgi: p(3),
            rho_a: p(4),
            rho_i: p(5),
            ej4: p(6),
            phi: 12.0 * fit[0][1] / (fit[0][2] * l * l),
        }
    }

    /// An error if a linear fit falls to zero or below at an end of element `k` (where a linear
    /// function has its minimum): the fit of a table that jumps, or of a steep function, inside
    /// the element. The energies would then have a negative stiffness or mass there.
    fn check_ends(&self, k: usize) -> Result<(), Error> {
        Self::check_fits(
            k,
            &[
                ("axial_stiffness", self.ea, true),
                ("bending_stiffness", self.ei, true),
                ("shear_stiffness", self.kga, true),
                ("mass_per_length", self.rho_a, true),
                ("rotary_inertia", self.rho_i, false),
            ],
        )
    }

    /// [`check_ends`](Self::check_ends) for the fits only model 4 uses: `E J4`, and
    /// `kappa G I` where the shear strain's geometric part needs it.
    fn check_model_4_ends(&self, k: usize, shear_geometric: bool) -> Result<(), Error> {
        Self::check_fits(k, &[("the fourth moment's E J4", self.ej4, true)])?;
        if shear_geometric {
            Self::check_fits(k, &[("kappa G I", self.kgi, true)])?;
        }
        Ok(())
    }

    /// An error naming the first of `fits` (name, `[mean, slope]`, whether zero is excluded)
    /// that is negative, or zero where excluded, at an end of element `k`.
    fn check_fits(k: usize, fits: &[(&str, [f64; 2], bool)]) -> Result<(), Error> {
        for &(name, pair, strictly) in fits {
            for (end, xi) in [("root", 0.0), ("tip", 1.0)] {
                let v = Self::at(pair, xi);
                // Written so that a fit of NaN fails too.
                let admissible = if strictly { v > 0.0 } else { v >= 0.0 };
                if !admissible {
                    return Err(Error::InvalidInput {
                        field: "sections",
                        reason: format!(
                            "the linear fit of {name} over element {k} is {v:e} at its {end} \
                             end: the sections change too abruptly within the element (use \
                             more elements, or put the change at an element boundary)"
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// `p(xi) = mean + slope (xi - 1/2)` of one of the pairs.
    #[inline]
    pub fn at(pair: [f64; 2], xi: f64) -> f64 {
        pair[0] + pair[1] * (xi - 0.5)
    }

    /// The element's mass `∫rho A dx` over its length `l`.
    pub fn mass(&self, l: f64) -> f64 {
        self.rho_a[0] * l
    }

    /// The first moment `∫rho A x dx` of the element starting at `x_a`, of length `l`.
    pub fn first_moment(&self, x_a: f64, l: f64) -> f64 {
        l * (self.rho_a[0] * (x_a + 0.5 * l) + self.rho_a[1] * l / 12.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn params() -> BeamParams {
        BeamParams::default()
    }

    #[test]
    fn parameters_and_meshes_that_are_not_valid_are_refused() {
        let sec = Section::of(&params());
        let taper = Sections::Linear {
            root: sec,
            tip: sec,
        };
        let zero_moment = BeamParams {
            second_moment: 0.0,
            ..params()
        };
        // A zero second moment made every fourth-moment fit NaN, which passed the fit check.
        let e = taper.resolve_model_4(&zero_moment, 4, true).unwrap_err();
        assert!(e.to_string().contains("second_moment"), "{e}");
        let e = Sections::Uniform.at(&zero_moment, 1.0).unwrap_err();
        assert!(e.to_string().contains("second_moment"), "{e}");
        let e = taper.resolve(&params(), 0).unwrap_err();
        assert!(e.to_string().contains("elements"), "{e}");
        // A fit of NaN is not admissible, whether zero is or not.
        for strictly in [true, false] {
            let e = ElementSection::check_fits(2, &[("EJ4", [f64::NAN, 0.0], strictly)]);
            assert!(e.unwrap_err().to_string().contains("element 2"));
        }
    }

    #[test]
    fn uniform_sections_resolve_to_the_parameters() {
        let p = params();
        let s = Sections::Uniform.resolve(&p, 4).unwrap();
        assert_eq!(s.len(), 4);
        assert_eq!(s[2].ea, [p.youngs_modulus * p.area, 0.0]);
        assert_eq!(s[2].phi, p.phi(2.5));
        // The same values from a linear "taper" between two equal sections.
        let sec = Section::of(&p);
        let lin = Sections::Linear {
            root: sec,
            tip: sec,
        }
        .resolve(&p, 4)
        .unwrap();
        for (a, b) in s.iter().zip(&lin) {
            assert_relative_eq!(a.ei[0], b.ei[0], max_relative = 1e-14);
            assert_relative_eq!(a.kgi[0], b.kgi[0], max_relative = 1e-14);
            assert_relative_eq!(a.ej4[0], b.ej4[0], max_relative = 1e-14);
            assert!(b.ei[1].abs() < 1e-12 * a.ei[0]);
            assert_relative_eq!(a.phi, b.phi, max_relative = 1e-14);
        }
    }

    /// Outside the span a taper is its end section (extrapolated, a taper to a tenth turned
    /// negative beyond the tip), and a span coordinate that is not a number is an error.
    #[test]
    fn a_taper_read_outside_the_span_is_its_end_section() {
        let p = params();
        let root = Section::of(&p);
        let tip = Section {
            mass_per_length: 0.1 * root.mass_per_length,
            ..root
        };
        let taper = Sections::Linear { root, tip };
        let beyond = taper.at(&p, 1.2 * p.length).unwrap();
        assert_relative_eq!(
            beyond.mass_per_length,
            tip.mass_per_length,
            max_relative = 1e-14
        );
        let before = taper.at(&p, -0.5).unwrap();
        assert_eq!(before.mass_per_length, root.mass_per_length);
        assert!(taper.at(&p, f64::NAN).is_err());
    }

    #[test]
    fn a_fit_that_turns_negative_is_an_error() {
        // A table that jumps tenfold late in the only element: the least-squares line of the
        // bending stiffness over it falls below zero at the root end.
        let p = params();
        let sec = Section::of(&p);
        let stiff = sec.scaled(10.0);
        let table = Sections::Stations(vec![
            (0.0, sec),
            (0.9 * p.length, sec),
            (0.95 * p.length, stiff),
            (p.length, stiff),
        ]);
        let e = table.resolve(&p, 1).unwrap_err().to_string();
        assert!(e.contains("element 0") && e.contains("root end"), "{e}");
        // The same table on a mesh that resolves the jump is accepted.
        assert!(table.resolve(&p, 20).is_ok());
    }

    #[test]
    fn model_4_refuses_a_fourth_moment_fit_that_turns_negative() {
        // E I falling to a tenth along the span, on two elements: E I itself is fitted exactly,
        // but the fit of c E I^2 / E A over the outer element falls below zero near the tip.
        let p = params();
        let root = Section::of(&p);
        let tip = Section {
            bending_stiffness: 0.1 * root.bending_stiffness,
            ..root
        };
        let taper = Sections::Linear { root, tip };
        assert!(taper.resolve(&p, 2).is_ok());
        let e = taper.resolve_model_4(&p, 2, true).unwrap_err().to_string();
        assert!(e.contains("E J4") && e.contains("element 1"), "{e}");
        // Finer elements follow the convex E I^2 closely enough.
        assert!(taper.resolve_model_4(&p, 8, true).is_ok());
        // kappa G I (the product kappa G A E I / E A, falling from 1 to 0.015) turns negative
        // on the outer of two elements, while E J4 stays positive: an error only where the
        // shear strain's geometric part uses it.
        let tip = Section {
            bending_stiffness: 0.3 * root.bending_stiffness,
            shear_stiffness: 0.05 * root.shear_stiffness,
            ..root
        };
        let taper = Sections::Linear { root, tip };
        assert!(taper.resolve_model_4(&p, 2, false).is_ok());
        let e = taper.resolve_model_4(&p, 2, true).unwrap_err().to_string();
        assert!(e.contains("kappa G I") && e.contains("element 1"), "{e}");
    }

    #[test]
    fn a_section_of_an_invalid_description_is_an_error() {
        let p = params();
        let sec = Section::of(&p);
        // One station, no station: the interpolation had no interval (a panic).
        for table in [vec![(0.0, sec)], vec![]] {
            let e = Sections::Stations(table).at(&p, 1.0).unwrap_err();
            assert!(e.to_string().contains("sections"), "{e}");
        }
        let half = Sections::Stations(vec![(0.0, sec), (0.5 * p.length, sec)]);
        assert!(half.at(&p, 1.0).is_err());
        let full = Sections::Stations(vec![(0.0, sec), (p.length, sec)]);
        assert_eq!(
            full.at(&p, 1.0).unwrap().mass_per_length,
            sec.mass_per_length
        );
    }

    #[test]
    fn a_linear_taper_is_fitted_exactly_by_every_description() {
        let p = params();
        let root = Section::of(&p);
        let tip = root.scaled(0.25);
        let linear = Sections::Linear { root, tip };
        let stations =
            Sections::Stations(vec![(0.0, root), (3.0, root.lerp(&tip, 0.3)), (10.0, tip)]);
        let function = Sections::function(move |r| root.lerp(&tip, r / 10.0));
        let exact = linear.resolve(&p, 3).unwrap();
        for other in [stations, function] {
            for (a, b) in exact.iter().zip(other.resolve(&p, 3).unwrap()) {
                for (x, y) in [(a.ea, b.ea), (a.rho_a, b.rho_a), (a.ei, b.ei)] {
                    assert_relative_eq!(x[0], y[0], max_relative = 1e-13);
                    assert_relative_eq!(x[1], y[1], max_relative = 1e-12);
                }
            }
        }
        // Element 0 spans r in [0, 10/3]: mean at r = 5/3, slope = the change over it.
        let (m0, m1) = (root.mass_per_length, tip.mass_per_length);
        let e0 = exact[0];
        assert_relative_eq!(e0.rho_a[0], m0 + (m1 - m0) / 6.0, max_relative = 1e-14);
        assert_relative_eq!(e0.rho_a[1], (m1 - m0) / 3.0, max_relative = 1e-13);
    }

    #[test]
    fn the_fit_keeps_mass_and_first_moment_of_any_distribution() {
        let p = params();
        let law = |r: f64| Section::of(&params()).scaled(1.0 + 0.5 * (r / 3.0).sin());
        let s = Sections::function(law).resolve(&p, 5).unwrap();
        let l = 2.0;
        // Reference integrals by a fine midpoint rule.
        let n = 200_000;
        let (mut mass, mut moment) = (0.0, 0.0);
        for i in 0..n {
            let r = (i as f64 + 0.5) * 10.0 / n as f64;
            let m = law(r).mass_per_length * 10.0 / n as f64;
            mass += m;
            moment += m * r;
        }
        let fit_mass: f64 = s.iter().map(|e| e.mass(l)).sum();
        let fit_moment: f64 = s
            .iter()
            .enumerate()
            .map(|(k, e)| e.first_moment(k as f64 * l, l))
            .sum();
        assert_relative_eq!(fit_mass, mass, max_relative = 1e-9);
        assert_relative_eq!(fit_moment, moment, max_relative = 1e-9);
    }

    #[test]
    fn bad_stations_are_named() {
        let p = params();
        let sec = Section::of(&p);
        let err = |s: Sections| s.resolve(&p, 2).unwrap_err().to_string();
        let e = err(Sections::Stations(vec![
            (0.0, sec),
            (6.0, sec),
            (5.0, sec),
            (10.0, sec),
        ]));
        assert!(e.contains("station 2 at r = 5"), "{e}");
        let e = err(Sections::Stations(vec![(0.0, sec), (9.0, sec)]));
        assert!(e.contains("to the tip (10 m)"), "{e}");
        let mut bad = sec;
        bad.bending_stiffness = f64::NAN;
        let e = err(Sections::Stations(vec![(0.0, sec), (10.0, bad)]));
        assert!(e.contains("bending_stiffness = NaN at station 1"), "{e}");
        let e = err(Sections::function(move |r| if r > 7.0 { bad } else { sec }));
        assert!(e.contains("bending_stiffness = NaN at r = 7."), "{e}");
        let e = err(Sections::Linear {
            root: sec,
            tip: sec.scaled(-1.0),
        });
        assert!(e.contains("at the tip"), "{e}");
    }
}
