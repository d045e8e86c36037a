//! A beam on a prescribed rotation of the floating frame: state `[q, q']`, mass `diag(I, M)`
//! (constant, or with a tip body's lever turning with the tip), right-hand side `[q', f(t, q, q')]` with
//! `f = sum_e f_e(e, e', w(t), alpha(t)) - C q'` (FORMULATION.md §4, paper Eqs. 17-19).

use std::sync::OnceLock;

use nalgebra::DMatrix;

use super::attachments::{
    Attachments, DistributedLoad, Gravity, Lumped, PointMass, TipBody, TipLoad,
};
use super::mesh::{self, block_origin, for_each_entry, gather, scatter};
use super::{Block6, Damping, ElementKernel};
use crate::band::BandMatrix;
use crate::beam::BeamModel;
use crate::error::Error;
use crate::params::BeamParams;
use crate::rotation::Rotation;
use crate::solvers::BandLu;
use crate::system::{MassKind, OdeSystem, SecondOrder};

/// The element damping matrices `C_e = a M_e + b K0_e`, one per element (none undamped),
/// `M_e` with the lumped masses' share (the point masses and the tip body).
pub(super) fn damping_blocks<K: ElementKernel>(
    kernel: &K,
    attachments: &Attachments,
    damping: Damping,
) -> Result<Vec<Block6>, Error> {
    let Damping::Rayleigh { a, b } = damping else {
        return Ok(Vec::new());
    };
    (0..kernel.elements())
        .map(|k| {
            let (mut m, mut k0) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
            kernel.mass(k, &mut m);
            let lumped = attachments.element_mass(k, Lumped::All);
            for (row, add) in m.iter_mut().zip(&lumped) {
                for (v, l) in row.iter_mut().zip(add) {
                    *v += l;
                }
            }
            if !kernel.linear_stiffness(k, &mut k0) && b != 0.0 {
                return Err(Error::InvalidInput {
                    field: "damping",
                    reason:
                        "this system was built without the linear stiffness that \
                             stiffness-proportional damping needs (declare `damping: rayleigh(..)`)"
                            .into(),
                });
            }
            let mut c = [[0.0; 6]; 6];
            for i in 0..6 {
                for j in 0..6 {
                    c[i][j] = a * m[i][j] + b * k0[i][j];
                }
            }
            Ok(c)
        })
        .collect()
}

/// The damping's getter and setter, the same for both assemblies (fields `damping`,
/// `damping_blocks`, `kernel` and `attachments`).
macro_rules! damping_api {
    () => {
        /// The damping in use.
        pub fn damping(&self) -> Damping {
            self.damping
        }

        /// Replaces the damping (validated): it can be changed at run time, not switched on or
        /// off, for which the Jacobian pattern was not laid out.
        pub fn set_damping(&mut self, damping: Damping) -> Result<(), Error> {
            self.damping_blocks = super::prescribed::replaced_damping(
                (&self.kernel, &self.attachments),
                &self.damping_blocks,
                damping,
            )?;
            self.damping = damping;
            Ok(())
        }
    };
}
pub(super) use damping_api;

/// The damping blocks of `damping` (validated) in place of `current`: an error if it would
/// switch damping on or off, for which the Jacobian pattern was not laid out.
pub(super) fn replaced_damping<K: ElementKernel>(
    (kernel, attachments): (&K, &Attachments),
    current: &[Block6],
    damping: Damping,
) -> Result<Vec<Block6>, Error> {
    damping.validate()?;
    let blocks = damping_blocks(kernel, attachments, damping)?;
    if blocks.is_empty() != current.is_empty() {
        return Err(Error::InvalidInput {
            field: "damping",
            reason: "damping can be changed at run time, not switched on or off: the Jacobian \
                     pattern was laid out for the declared damping"
                .into(),
        });
    }
    Ok(blocks)
}

/// `sum_e f_e(e, e', w, alpha) - C q'` into `out` (overwritten): the assembled force of `M q'' =
/// f` at frame rate `w` and acceleration `alpha`.
pub(super) fn assemble_force<K: ElementKernel>(
    kernel: &K,
    damping_blocks: &[Block6],
    (w, alpha): (f64, f64),
    (q, qd): (&[f64], &[f64]),
    out: &mut [f64],
) {
    out.fill(0.0);
    for k in 0..kernel.elements() {
        let (e, d) = (gather(q, k), gather(qd, k));
        let mut fe = [0.0; 6];
        kernel.force(k, &e, &d, w, alpha, &mut fe);
        if let Some(c) = damping_blocks.get(k) {
            for (f, row) in fe.iter_mut().zip(c) {
                *f -= mesh::dot6(row, &d);
            }
        }
        scatter(out, k, &fe);
    }
}

/// Half-bandwidth of the assembled element matrices: an element couples the three coordinates
/// of each of its two nodes.
pub const HALF_BANDWIDTH: usize = 5;

/// `a -= b`: the damping `C_e` taken off `df_e/de'`.
fn subtract(a: &mut Block6, b: &Block6) {
    for (row, b_row) in a.iter_mut().zip(b) {
        for (x, y) in row.iter_mut().zip(b_row) {
            *x -= y;
        }
    }
}

/// The assembled constant mass matrix `M` of the elastic coordinates, in band form, with the
/// tip body's at the undeformed tip.
pub(super) fn assemble_mass<K: ElementKernel>(kernel: &K, attachments: &Attachments) -> BandMatrix {
    let n = 3 * kernel.elements();
    let mut mass = BandMatrix::zeros(n, HALF_BANDWIDTH, HALF_BANDWIDTH);
    for k in 0..kernel.elements() {
        let mut me = [[0.0; 6]; 6];
        kernel.mass(k, &mut me);
        for_each_entry(k, mesh::FULL_BLOCK, |i, j, a, b| mass.add(i, j, me[a][b]));
    }
    attachments.add_mass(&mut mass, 0);
    mass
}

/// The band matrix `b` as a dense matrix.
pub(super) fn dense(b: &BandMatrix) -> DMatrix<f64> {
    let n = b.size();
    let mut m = DMatrix::zeros(n, n);
    for j in 0..n {
        let (lo, col) = b.column(j);
        for (k, v) in col.iter().enumerate() {
            m[(lo + k, j)] = *v;
        }
    }
    m
}

/// A beam on a prescribed rotation, assembled from the element kernel `K`.
#[derive(Clone, Debug)]
pub struct Assembly<K> {
    kernel: K,
    params: BeamParams,
    rotation: Rotation,
    damping: Damping,
    /// `C_e` per element (empty without damping).
    damping_blocks: Vec<Block6>,
    /// The tip body, gravity and tip load.
    attachments: Attachments,
    mass: BandMatrix,
    /// The band LU of `mass`, factorized on first use by the output routines (`loads`).
    mass_lu: OnceLock<Option<BandLu<f64>>>,
    jacobian_pattern: Vec<(usize, usize)>,
    mass_pattern: Vec<(usize, usize)>,
}

/// Validates `rotation` and checks that `kernel` can follow it: a kernel without angular
/// acceleration terms takes constant rates only.
fn check_rotation<K: ElementKernel>(kernel: &K, rotation: &Rotation) -> Result<(), Error> {
    rotation.validate()?;
    if !kernel.accelerating() && !matches!(rotation, Rotation::Constant { .. }) {
        return Err(Error::InvalidInput {
            field: "rotation",
            reason: format!(
                "the element kernel was derived for a constant rate, without angular \
                 acceleration terms; got {rotation:?} (declare `rotation: spin_up(..)` or \
                 `prescribed(..)` for other laws)"
            ),
        });
    }
    Ok(())
}

/// The band LU of the constant mass `m`, with a tip body's lever at `q` when given (its mass
/// turns with the tip); `None` when singular.
pub(super) fn factor_mass(
    m: &BandMatrix,
    attachments: &Attachments,
    lever: Option<&[f64]>,
) -> Option<BandLu<f64>> {
    let (kl, ku) = m.widths();
    let mut lu = BandLu::new(m.size(), kl, ku);
    for i in 0..m.size() {
        for j in m.row_columns(i) {
            lu.set(i, j, m.get(i, j));
        }
    }
    if let Some(q) = lever {
        attachments.add_lever_mass(q, |i, j, v| lu.set(i, j, m.get(i, j) + v));
    }
    lu.factor().then_some(lu)
}

impl<K: ElementKernel> Assembly<K> {
    /// Assembles the beam of `kernel` with physical parameters `params` (those the kernel was
    /// built from), driven by `rotation`, with `damping`. An error for invalid parameters and
    /// for a kernel of no elements or more than 4096 (the meshes the macro and the numeric
    /// formalism make).
    pub fn new(
        kernel: K,
        params: BeamParams,
        rotation: Rotation,
        damping: Damping,
    ) -> Result<Self, Error> {
        params.validate()?;
        super::check_kernel(&kernel, &params)?;
        check_rotation(&kernel, &rotation)?;
        damping.validate()?;
        let attachments = Attachments::new(&params, &kernel);
        let damping_blocks = damping_blocks(&kernel, &attachments, damping)?;
        let mut assembly = Assembly {
            mass: assemble_mass(&kernel, &attachments),
            mass_lu: OnceLock::new(),
            mass_pattern: mesh::prescribed_mass_pattern(kernel.elements()),
            jacobian_pattern: Vec::new(),
            attachments,
            kernel,
            params,
            rotation,
            damping,
            damping_blocks,
        };
        assembly.lay_out_jacobian();
        Ok(assembly)
    }

    /// The Jacobian pattern of the kernel's blocks, damping and the lumped masses.
    fn lay_out_jacobian(&mut self) {
        let (lq, lqd) = self.kernel.local_patterns();
        let damped = !self.damping_blocks.is_empty();
        let (elements, n) = (self.kernel.elements(), self.dof());
        let mut pattern = mesh::prescribed_jacobian_pattern(elements, lq, lqd, damped);
        let (follower, _) = self.attachments.applied_pattern();
        for k in self.attachments.full_block_elements().chain(follower) {
            pattern = mesh::with_element_block(pattern, k, (n, 0, n));
        }
        self.jacobian_pattern = pattern;
    }

    super::attachments::attachment_api!();

    /// Clamps `tip` to the tip node (validated; [`TipBody::default`], without mass or inertia,
    /// removes it). Reassembles the constant mass and the Jacobian pattern: set it before an
    /// integration, not during one (a body with a lever makes the mass state-dependent, which a
    /// [`Stepper`](crate::Stepper) refuses to change under way).
    pub fn set_tip_body(&mut self, tip: TipBody) -> Result<(), Error> {
        self.attachments.set_tip_body(tip)?;
        self.relayout();
        Ok(())
    }

    /// Places `masses` on the beam's axis, replacing those set before (each validated: a
    /// non-negative mass at a position in `(0, L]`; an empty list removes them). Reassembles the
    /// constant mass and the Jacobian pattern: set them before an integration, not during one.
    pub fn set_point_masses(&mut self, masses: Vec<PointMass>) -> Result<(), Error> {
        self.attachments.set_point_masses(masses, &self.params)?;
        self.relayout();
        Ok(())
    }

    /// The mass, its damping and the Jacobian pattern assembled again after a change of the
    /// lumped masses.
    fn relayout(&mut self) {
        self.mass = assemble_mass(&self.kernel, &self.attachments);
        self.mass_lu = OnceLock::new();
        self.damping_blocks = damping_blocks(&self.kernel, &self.attachments, self.damping)
            .expect("the damping was accepted for this kernel");
        self.lay_out_jacobian();
    }

    /// Sets gravity, fixed in the inertial frame (validated; zero removes it). In the floating
    /// frame it turns with `-theta(t)` of the rotation law.
    pub fn set_gravity(&mut self, gravity: Gravity) -> Result<(), Error> {
        self.attachments.set_gravity(gravity)
    }

    /// The tip body, gravity and tip load.
    pub(super) fn attachments(&self) -> &Attachments {
        &self.attachments
    }

    /// The element kernel.
    pub fn kernel(&self) -> &K {
        &self.kernel
    }

    /// `M(q)^-1 b` in place, with the band LU of the constant mass matrix factorized once
    /// (with a tip body's lever, whose mass turns with the tip, of `M(q)` each time);
    /// `false` when `M` is singular.
    pub(super) fn solve_mass(&self, q: &[f64], b: &mut [f64]) -> bool {
        let factor = |lever: bool| factor_mass(&self.mass, &self.attachments, lever.then_some(q));
        if self.attachments.has_lever() {
            return match factor(true) {
                Some(lu) => {
                    lu.solve(b);
                    true
                }
                None => false,
            };
        }
        let lu = self.mass_lu.get_or_init(|| factor(false));
        match lu {
            Some(lu) => {
                lu.solve(b);
                true
            }
            None => false,
        }
    }

    /// The damping matrix `C_e` of element `k`, if the beam is damped.
    pub(super) fn damping_block(&self, k: usize) -> Option<&Block6> {
        self.damping_blocks.get(k)
    }

    /// Number of elastic coordinates `n = 3 n_e`.
    pub fn dof(&self) -> usize {
        3 * self.kernel.elements()
    }

    /// The rotation law in use.
    pub fn rotation(&self) -> &Rotation {
        &self.rotation
    }

    /// Replaces the rotation law (validated).
    pub fn set_rotation(&mut self, rotation: Rotation) -> Result<(), Error> {
        check_rotation(&self.kernel, &rotation)?;
        self.rotation = rotation;
        Ok(())
    }

    damping_api!();

    /// The constant mass matrix `M` of the elastic coordinates (`n x n`), dense: `O(n^2)`
    /// memory, for analysis of small systems (see [`mass_band`](Self::mass_band)); a tip
    /// body's lever at the undeformed tip (turned: [`mass_matrix_at`](Self::mass_matrix_at)).
    pub fn mass_matrix(&self) -> DMatrix<f64> {
        dense(&self.mass)
    }

    /// The elastic block `M(q)` of the mass matrix at the coordinates `q`, dense: the constant
    /// [`mass_matrix`](Self::mass_matrix), which holds a tip body's lever at the undeformed
    /// tip, with the lever turned by the tip rotation of `q` (the same matrix without a lever).
    ///
    /// # Panics
    ///
    /// If `q` is not of the assembly's size [`dof`](Self::dof).
    pub fn mass_matrix_at(&self, q: &[f64]) -> DMatrix<f64> {
        super::assert_length("q", q, self.dof(), super::COORDINATES);
        let mut m = self.mass_matrix();
        self.attachments.add_lever_mass(q, |i, j, v| m[(i, j)] += v);
        m
    }

    /// The constant mass matrix `M` of the elastic coordinates in band form (a tip body's
    /// lever at the undeformed tip).
    pub fn mass_band(&self) -> &BandMatrix {
        &self.mass
    }

    /// The generalized force `f(t, q, q')` of `M q'' = f` (overwrites `out`): the element and
    /// tip-body forces of the rotation law's rate and acceleration, damping, gravity at the
    /// law's angle and the tip load.
    ///
    /// # Panics
    ///
    /// If `q`, `qd` or `out` is not of the assembly's size [`dof`](Self::dof), as
    /// [`force_at_rate`](Self::force_at_rate).
    pub fn force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let kin = self.rotation.at(t);
        self.force_at_rate(kin.omega, kin.alpha, q, qd, out);
        self.attachments.add_applied(t, kin.theta, q, out);
    }

    /// The generalized force of the motion at frame rate `w` and acceleration `alpha`
    /// (overwrites `out`): `sum_e f_e(e, e', w, alpha) - C q'` and the tip body's inertial
    /// force, without the applied loads (gravity, the tip load) that [`force`](Self::force)
    /// adds at a time and angle.
    ///
    /// # Panics
    ///
    /// If `q`, `qd` or `out` is not of the assembly's size [`dof`](Self::dof).
    pub fn force_at_rate(&self, w: f64, alpha: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        let n = self.dof();
        super::assert_length("q", q, n, super::COORDINATES);
        super::assert_length("qd", qd, n, super::COORDINATES);
        super::assert_length("out", out, n, super::COORDINATES);
        assemble_force(&self.kernel, &self.damping_blocks, (w, alpha), (q, qd), out);
        self.attachments.add_inertial((w, alpha), q, qd, out);
    }

    /// The view of this beam that its linearisation works on.
    pub(super) fn spinning(&self) -> super::linearize::Spinning<'_, K> {
        super::linearize::Spinning {
            kernel: &self.kernel,
            params: &self.params,
            damping: &self.damping_blocks,
            attachments: &self.attachments,
            mass: &self.mass,
        }
    }

    /// Writes `df/dq` and `df/dq'` at `(w, alpha, q, q')` into the lower half of `jac` (rows
    /// `row0..`, columns `col_q..` and `col_qd..`), over the element blocks (cleared first).
    pub(super) fn add_force_jacobian(
        kernel: &K,
        (damping_blocks, attachments): (&[Block6], &Attachments),
        (w, alpha): (f64, f64),
        (q, qd): (&[f64], &[f64]),
        (row0, col_q, col_qd): (usize, usize, usize),
        jac: &mut DMatrix<f64>,
    ) {
        let nr = jac.nrows();
        // Column-major storage, addressed directly, over whole element blocks: the kernel leaves
        // its blocks zero outside their patterns, and adding those zeros keeps the matrix zero
        // outside the system's pattern. Fixed-size loops are cheaper than walking the patterns.
        let data = jac.as_mut_slice();
        // First every element block cleared (they overlap at the shared nodes), so that the
        // matrix needs no clearing over its pattern: this covers every entry written below.
        for k in 0..kernel.elements() {
            let first = if k == 0 { 3 } else { 0 };
            for b in first..6 {
                let gb = 3 * k + b - 3;
                let (cq, cv) = ((col_q + gb) * nr + row0, (col_qd + gb) * nr + row0);
                let rows = 3 * k + first - 3..3 * k + 3;
                data[cq + rows.start..cq + rows.end].fill(0.0);
                data[cv + rows.start..cv + rows.end].fill(0.0);
            }
        }
        for k in 0..kernel.elements() {
            let (e, d) = (gather(q, k), gather(qd, k));
            let (mut jq, mut jd) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
            kernel.jacobian(k, &e, &d, w, alpha, &mut jq, &mut jd);
            if let Some(c) = damping_blocks.get(k) {
                subtract(&mut jd, c);
            }
            // Element coordinate `a` is global `3 k + a - 3`; the clamped node's (k = 0, a < 3)
            // are skipped.
            let first = if k == 0 { 3 } else { 0 };
            for b in first..6 {
                let gb = 3 * k + b - 3;
                let (cq, cv) = ((col_q + gb) * nr + row0, (col_qd + gb) * nr + row0);
                for a in first..6 {
                    let ga = 3 * k + a - 3;
                    data[cq + ga] += jq[a][b];
                    data[cv + ga] += jd[a][b];
                }
            }
        }
        for (rates, col) in [(false, col_q), (true, col_qd)] {
            attachments.inertial_jacobian((w, alpha), (q, qd), rates, |i, j, v| {
                jac[(row0 + i, col + j)] += v
            });
        }
    }
}

impl<K: ElementKernel> OdeSystem for Assembly<K> {
    fn size(&self) -> usize {
        2 * self.dof()
    }

    /// Constant, but with a tip body on a lever, whose mass turns with the tip.
    fn mass_kind(&self) -> MassKind {
        if self.attachments.has_lever() {
            MassKind::StateDependent
        } else {
            MassKind::Constant
        }
    }

    /// `diag(I, M)`, written over the mass pattern only (the matrix is zero elsewhere).
    fn mass(&mut self, _t: f64, y: &[f64], m: &mut DMatrix<f64>) {
        let n = self.dof();
        for &(i, j) in &self.mass_pattern {
            m[(i, j)] = if i < n {
                1.0
            } else {
                self.mass.get(i - n, j - n)
            };
        }
        self.attachments
            .add_lever_mass(&y[..n], |i, j, v| m[(n + i, n + j)] += v);
    }

    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
        let n = self.dof();
        let (q, qd) = y.split_at(n);
        let (fq, fv) = f.split_at_mut(n);
        fq.copy_from_slice(qd);
        self.force(t, q, qd, fv);
    }

    fn has_jacobian(&self) -> bool {
        self.kernel.has_jacobian()
    }

    fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut DMatrix<f64>) {
        let n = self.dof();
        let kin = self.rotation.at(t);
        // Outside the pattern `jac` is zero on entry (the trait's contract): the upper block row
        // is the identity, the lower one the element blocks, cleared and written below.
        for i in 0..n {
            jac[(i, n + i)] = 1.0;
        }
        Self::add_force_jacobian(
            &self.kernel,
            (&self.damping_blocks, &self.attachments),
            (kin.omega, kin.alpha),
            y.split_at(n),
            (n, 0, n),
            jac,
        );
        self.attachments
            .applied_jacobian(t, kin.theta, &y[..n], |i, j, v| jac[(n + i, j)] += v);
    }

    fn second_order(&self) -> Option<SecondOrder> {
        Some(SecondOrder {
            coordinates: self.dof(),
        })
    }

    fn jacobian_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.jacobian_pattern)
    }

    fn mass_pattern(&self) -> Option<&[(usize, usize)]> {
        Some(&self.mass_pattern)
    }

    fn band_widths(&self) -> Option<(usize, usize)> {
        self.kernel
            .has_jacobian()
            .then_some((HALF_BANDWIDTH, HALF_BANDWIDTH))
    }

    /// The elastic forces are evaluated in element-relative variables: the coordinates' sizes
    /// relative to their neighbours, and the rates themselves.
    fn rounding_scale(&self, y: &[f64], scale: &mut [f64]) -> bool {
        let n = self.dof();
        let l = self.params.length / self.kernel.elements() as f64;
        mesh::relative_scale(&y[..n], l, &mut scale[..n]);
        for (s, v) in scale[n..].iter_mut().zip(&y[n..]) {
            *s = v.abs();
        }
        true
    }

    fn jacobian_bands(&mut self, t: f64, y: &[f64], jq: &mut BandMatrix, jv: &mut BandMatrix) {
        let kin = self.rotation.at(t);
        let (q, qd) = y.split_at(self.dof());
        add_force_bands(
            &self.kernel,
            (&self.damping_blocks, &self.attachments),
            (kin.omega, kin.alpha),
            (q, qd),
            0,
            jq,
            jv,
        );
        self.attachments
            .applied_jacobian(t, kin.theta, q, |i, j, v| jq.add(i, j, v));
    }

    fn mass_band(&mut self, _t: f64, y: &[f64], m: &mut BandMatrix) {
        m.clone_from(&self.mass);
        self.attachments
            .add_lever_mass(&y[..self.dof()], |i, j, v| m.add(i, j, v));
    }
}

/// `df/dq` and `df/dq'` at `(w, alpha, q, q')` added into band matrices, element by element in
/// the order of [`Assembly::add_force_jacobian`] (the same sums, so the same values; the kernel
/// leaves its blocks zero outside their patterns).
pub(super) fn add_force_bands<K: ElementKernel>(
    kernel: &K,
    (damping_blocks, attachments): (&[Block6], &Attachments),
    (w, alpha): (f64, f64),
    (q, qd): (&[f64], &[f64]),
    offset: usize,
    jq: &mut BandMatrix,
    jv: &mut BandMatrix,
) {
    for k in 0..kernel.elements() {
        let (e, d) = (gather(q, k), gather(qd, k));
        let (mut bq, mut bd) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        kernel.jacobian(k, &e, &d, w, alpha, &mut bq, &mut bd);
        if let Some(c) = damping_blocks.get(k) {
            subtract(&mut bd, c);
        }
        // (After `offset` leading coordinates.)
        let (r0, skip) = block_origin(k);
        let r0 = offset + r0;
        jq.add_block(r0, skip, &bq);
        jv.add_block(r0, skip, &bd);
    }
    let o = offset;
    attachments.inertial_jacobian((w, alpha), (q, qd), false, |i, j, v| {
        jq.add(o + i, o + j, v)
    });
    attachments.inertial_jacobian((w, alpha), (q, qd), true, |i, j, v| jv.add(o + i, o + j, v));
}

impl<K: ElementKernel> BeamModel for Assembly<K> {
    fn elements(&self) -> usize {
        self.kernel.elements()
    }

    fn params(&self) -> &BeamParams {
        &self.params
    }

    fn root_loads(&self, t: f64, y: &[f64]) -> Option<Result<super::RootLoads, Error>> {
        Some(Assembly::root_loads(self, t, y))
    }
}
