//! The system trait shared by the integrators, the numeric beam formalism and the code that
//! `beam_system!` generates.
//!
//! A system is the first-order implicit ODE `M(t, y) y' = F(t, y)` (paper Eqs. 17-19). Every
//! capability beyond the right-hand side is optional and declared, so a solver can take the
//! cheapest route a system allows: an identity or constant mass matrix is factorized once, an
//! analytic Jacobian replaces finite differences, and a second-order structure lets the Newton
//! matrix shrink from size 2n to n.

use nalgebra::DMatrix;

use crate::band::BandMatrix;

/// How the mass matrix `M(t, y)` of a system depends on time and state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassKind {
    /// `M = I`: an explicit ODE `y' = F(t, y)`.
    Identity,
    /// `M` is constant: evaluated and factorized once per integration.
    Constant,
    /// `M = M(t, y)`, as for a beam whose hub angle is a coordinate (free rotation).
    StateDependent,
}

/// The second-order structure of a mechanical system.
///
/// The state is `y = [q, q']` with `q` of length `n`, the right-hand side is `F = [q', f(t, q, q')]`
/// and the mass matrix is `diag(I, M_q)`. A solver may use this to reduce its Newton matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SecondOrder {
    /// Number of generalized coordinates `n` (half the state size).
    pub coordinates: usize,
}

/// A first-order system `M(t, y) y' = F(t, y)` that the integrators can solve.
///
/// Methods take `&mut self` so that an implementation may keep scratch buffers and allocate
/// nothing per evaluation. Output buffers are provided by the caller with the right size.
pub trait OdeSystem {
    /// Size of the state vector `y`.
    fn size(&self) -> usize;

    /// How the mass matrix depends on time and state. Defaults to the identity.
    fn mass_kind(&self) -> MassKind {
        MassKind::Identity
    }

    /// Writes `M(t, y)` into `m` (a `size x size` matrix). Every entry must be written, except
    /// for a system that declares a [`mass_pattern`](Self::mass_pattern): `m` is then zero
    /// outside the pattern and only the pattern's entries need be written.
    ///
    /// Called only when [`mass_kind`](Self::mass_kind) is not [`MassKind::Identity`]; for
    /// [`MassKind::Constant`] the arguments `t` and `y` are those of the initial point.
    fn mass(&mut self, t: f64, y: &[f64], m: &mut DMatrix<f64>) {
        let _ = (t, y);
        m.fill_with_identity();
    }

    /// Writes the right-hand side `F(t, y)` into `f`.
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]);

    /// Whether [`jacobian`](Self::jacobian) is implemented. Without it solvers use finite
    /// differences of [`rhs`](Self::rhs).
    fn has_jacobian(&self) -> bool {
        false
    }

    /// Writes the Jacobian `dF/dy (t, y)` into `jac`.
    ///
    /// Every entry must be written, except for a system that declares a
    /// [`jacobian_pattern`](Self::jacobian_pattern): the integrators then pass a matrix that is
    /// zero outside the pattern (they never write there), and only the pattern's entries need
    /// be written. That keeps a Jacobian evaluation proportional to the number of non-zeros,
    /// not to the square of the state size.
    ///
    /// Only called when [`has_jacobian`](Self::has_jacobian) returns `true`.
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        let _ = (t, y, jac);
    }

    /// The second-order structure, when the system has one.
    fn second_order(&self) -> Option<SecondOrder> {
        None
    }

    /// The structural non-zeros `(row, column)` of the Jacobian `dF/dy`, when known (a
    /// generated system knows them at compile time). Solvers then take the band of the Newton
    /// matrix from it instead of scanning every Jacobian, and check only these entries for
    /// non-finite values; entries outside it must be zero. With an analytic Jacobian, the
    /// matrix handed to [`jacobian`](Self::jacobian) is kept zero outside the pattern.
    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        None
    }

    /// The structural non-zeros `(row, column)` of the mass matrix, when known. The
    /// integrators then keep the matrix handed to [`mass`](Self::mass) zero outside them, take
    /// the mass's band and second-order block form from the list, and check only these entries
    /// for non-finite values, so that setting up a large banded system costs time in proportion
    /// to its non-zeros. Entries outside the pattern must be zero.
    fn mass_pattern(&self) -> Option<&[(usize, usize)]> {
        None
    }

    /// `(kl, ku)` of the second-order blocks, when the system writes them in band form: the
    /// Jacobian blocks `J_q = df/dq`, `J_v = df/dq'` through
    /// [`jacobian_bands`](Self::jacobian_bands) and the mass block `M_q` through
    /// [`mass_band`](Self::mass_band), all `n x n` with this band. Large systems are then
    /// integrated without any dense matrix of the state's size: memory and time per step in
    /// proportion to `n` times the bandwidth.
    ///
    /// Only for a system with a [`second_order`](Self::second_order) structure, an analytic
    /// Jacobian and a mass, constant or state-dependent (then [`mass_band`](Self::mass_band) is
    /// called at every state where the mass is needed); the integrators use the band form above a size where it
    /// pays (otherwise they call [`jacobian`](Self::jacobian) and [`mass`](Self::mass), which
    /// must stay implemented).
    fn band_widths(&self) -> Option<(usize, usize)> {
        None
    }

    /// The number of leading coordinates that couple to all the others (a free hub's angle):
    /// their rows and columns of `J_q`, `J_v` and `M_q` are dense (the matrices handed to
    /// [`jacobian_bands`](Self::jacobian_bands) and [`mass_band`](Self::mass_band) are
    /// [`BandMatrix::bordered`]), the rest lies in the band.
    fn band_border(&self) -> usize {
        0
    }

    /// The magnitudes against which the right-hand side rounds, per state component, written
    /// into `scale` (returns `true`), for the integrators' estimate of the rounding noise of a
    /// second-order system's accelerations, `eps sum_j |J_ij| scale_j`. The default (`false`)
    /// is `|y|`, right for a right-hand side that multiplies the state components themselves; a
    /// beam whose elastic forces are evaluated in differences of neighbouring nodal values
    /// reports the sizes of those differences.
    fn rounding_scale(&self, y: &[f64], scale: &mut [f64]) -> bool {
        let _ = (y, scale);
        false
    }

    /// Writes `J_q = df/dq` into `jq` and `J_v = df/dq'` into `jv` (both zero on entry, with the
    /// band of [`band_widths`](Self::band_widths)): the lower block row of `dF/dy`, whose upper
    /// block row is `[0, I]`.
    fn jacobian_bands(&mut self, t: f64, y: &[f64], jq: &mut BandMatrix, jv: &mut BandMatrix) {
        let _ = (t, y, jq, jv);
    }

    /// Writes the mass block `M_q` of `diag(I, M_q)` into `m` (zero on entry, with the band of
    /// [`band_widths`](Self::band_widths)).
    fn mass_band(&mut self, t: f64, y: &[f64], m: &mut BandMatrix) {
        let _ = (t, y, m);
    }
}

impl<S: OdeSystem + ?Sized> OdeSystem for &mut S {
    fn size(&self) -> usize {
        (**self).size()
    }
    fn mass_kind(&self) -> MassKind {
        (**self).mass_kind()
    }
    fn mass(&mut self, t: f64, y: &[f64], m: &mut DMatrix<f64>) {
        (**self).mass(t, y, m)
    }
    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        (**self).rhs(t, y, f)
    }
    fn has_jacobian(&self) -> bool {
        (**self).has_jacobian()
    }
    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        (**self).jacobian(t, y, jac)
    }
    fn second_order(&self) -> Option<SecondOrder> {
        (**self).second_order()
    }
    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        (**self).jacobian_pattern()
    }
    fn mass_pattern(&self) -> Option<&[(usize, usize)]> {
        (**self).mass_pattern()
    }
    fn band_widths(&self) -> Option<(usize, usize)> {
        (**self).band_widths()
    }
    fn band_border(&self) -> usize {
        (**self).band_border()
    }
    fn rounding_scale(&self, y: &[f64], scale: &mut [f64]) -> bool {
        (**self).rounding_scale(y, scale)
    }
    fn jacobian_bands(&mut self, t: f64, y: &[f64], jq: &mut BandMatrix, jv: &mut BandMatrix) {
        (**self).jacobian_bands(t, y, jq, jv)
    }
    fn mass_band(&mut self, t: f64, y: &[f64], m: &mut BandMatrix) {
        (**self).mass_band(t, y, m)
    }
}
