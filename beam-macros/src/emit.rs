//! Emission of the generated system: the struct, its constructor (which evaluates the
//! coefficient table once per element from run-time parameters), the straight-line element
//! functions, and the element loops that assemble `F = [q', f]`, the constant mass matrix
//! `diag(I, M)` and the Jacobian `[[0, I], [df/dq, df/dq']]` (paper Eqs. 17-19).
//!
//! A free rotation (`rotation: free(..)`, FORMULATION.md §4) has the state `[theta, q, w, q']`
//! and the state-dependent mass `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])`: the constant
//! `M` is evaluated once, the hub row (`m_tt,e(e)`, `R_e(e)`) per call from its derived element
//! functions; the right-hand side adds the hub equation `tau(t, y) + sum_e g_e(e, e', w)` and the
//! elastic force is the constant-rate one at the current `w` (alpha is in the mass matrix).
//!
//! All elements share one set of functions; only their row of the coefficient table differs
//! (through `x_a`), so the emitted code does not grow with the number of elements.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::cse::{MonoDef, Program, Sum};
use crate::poly::{var, Poly};
use crate::validate::{Config, JacobianKind, MembraneKind, RotationSpec};

/// Coefficients per generated evaluation function, to keep functions small for rustc.
const COEFS_PER_FN: usize = 48;

fn lit(x: f64) -> Literal {
    Literal::f64_suffixed(x)
}

fn param_ident(k: usize) -> Ident {
    Ident::new(&var::PARAM_NAMES[k].to_lowercase(), Span::call_site())
}

/// `c * product of parameter powers`, as an expression over the bindings of [`param_ident`].
fn coefficient_expr(p: &Poly) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, (m, c)) in p.terms().enumerate() {
        let mut factors = Vec::new();
        for (k, &v) in var::PARAMS.iter().enumerate() {
            let e = m[v];
            let id = param_ident(k);
            match e {
                0 => {}
                1 => factors.push(quote!(#id)),
                2 => factors.push(quote!(#id * #id)),
                _ => {
                    let e = e as i32;
                    factors.push(quote!(#id.powi(#e)));
                }
            }
        }
        let mag = lit(c.to_f64().abs());
        let unit = c.num().abs() == c.den();
        let term = match factors.split_first() {
            None => quote!(#mag),
            Some((f0, rest)) if unit => quote!(#f0 #(* #rest)*),
            Some(_) => quote!(#mag #(* #factors)*),
        };
        match (i, c.is_negative()) {
            (0, false) => out.extend(term),
            (0, true) => out.extend(quote!(-#term)),
            (_, false) => out.extend(quote!(+ #term)),
            (_, true) => out.extend(quote!(- #term)),
        }
    }
    out
}

fn mono_ident(p: &Program, k: usize) -> Ident {
    match p.defs[k] {
        MonoDef::Var(v) => Ident::new(&var::name(v), Span::call_site()),
        _ => format_ident!("m{}", k),
    }
}

fn rot_ident(rot: (i8, i8)) -> Ident {
    match rot {
        (1, 0) => format_ident!("w"),
        (2, 0) => format_ident!("w2"),
        (0, 1) => format_ident!("al"),
        (a, b) => format_ident!("r{}_{}", a as u32, b as u32),
    }
}

/// Let-bindings of the monomials and rotation factors used by `sums`.
fn preamble<'a>(p: &Program, sums: impl IntoIterator<Item = &'a Sum> + Clone) -> TokenStream {
    let mut out = TokenStream::new();
    for k in p.needed(sums.clone()) {
        if let MonoDef::Product(a, v) = p.defs[k] {
            let (id, pa) = (mono_ident(p, k), mono_ident(p, a));
            let x = Ident::new(&var::name(v), Span::call_site());
            out.extend(quote!(let #id = #pa * #x;));
        }
    }
    let mut rots: Vec<(i8, i8)> = sums.into_iter().flatten().map(|t| t.rot).collect();
    rots.sort();
    rots.dedup();
    for r in rots {
        let id = rot_ident(r);
        match r {
            (0, 0) | (1, 0) | (0, 1) => {}
            (2, 0) => out.extend(quote!(let w2 = w * w;)),
            (a, b) => {
                let (a, b) = (a as i32, b as i32);
                out.extend(quote!(let #id = w.powi(#a) * al.powi(#b);));
            }
        }
    }
    out
}

/// A sum as an expression, grouped by rotation factor.
fn sum_expr(p: &Program, s: &Sum) -> TokenStream {
    let mut out = TokenStream::new();
    let mut groups: Vec<((i8, i8), TokenStream)> = Vec::new();
    for t in s {
        let c = t.coef;
        let term = if t.mono == 0 {
            quote!(c[#c])
        } else {
            let m = mono_ident(p, t.mono);
            quote!(c[#c] * #m)
        };
        if groups.last().map(|g| g.0) != Some(t.rot) {
            let first = if t.neg { quote!(-#term) } else { term };
            groups.push((t.rot, first));
        } else {
            let g = &mut groups.last_mut().unwrap().1;
            if t.neg {
                g.extend(quote!(- #term));
            } else {
                g.extend(quote!(+ #term));
            }
        }
    }
    for (i, (rot, g)) in groups.into_iter().enumerate() {
        let part = if rot == (0, 0) {
            g
        } else {
            let r = rot_ident(rot);
            quote!(#r * (#g))
        };
        if i == 0 {
            out.extend(part);
        } else {
            out.extend(quote!(+ #part));
        }
    }
    if out.is_empty() {
        quote!(0.0)
    } else {
        out
    }
}

fn block_assignments(p: &Program, b: &[Vec<Sum>], target: &Ident) -> TokenStream {
    let mut out = TokenStream::new();
    for (i, row) in b.iter().enumerate() {
        for (j, s) in row.iter().enumerate() {
            if !s.is_empty() {
                let e = sum_expr(p, s);
                out.extend(quote!(#target[#i][#j] = #e;));
            }
        }
    }
    out
}

fn pattern_tokens(v: &[(usize, usize)]) -> TokenStream {
    let items = v.iter().map(|&(a, b)| quote!((#a, #b)));
    quote!(&[#(#items),*])
}

/// Emits the whole system for a validated configuration and its derived program.
pub fn emit(cfg: &Config, prog: &Program) -> TokenStream {
    let rt = quote!(::flexbeam::__private);
    let name = &cfg.ident;
    // The `OdeSystem` methods both state layouts share: the second-order structure over
    // `coords` coordinates and the structural non-zeros of Jacobian and mass.
    let structure_methods = |coords: TokenStream| {
        quote! {
            fn second_order(&self) -> ::core::option::Option<#rt::SecondOrder> {
                ::core::option::Option::Some(#rt::SecondOrder { coordinates: #coords })
            }

            fn jacobian_pattern(&self) -> ::core::option::Option<&[(usize, usize)]> {
                ::core::option::Option::Some(#name::jacobian_pattern())
            }

            fn mass_pattern(&self) -> ::core::option::Option<&[(usize, usize)]> {
                ::core::option::Option::Some(#name::mass_pattern())
            }
        }
    };
    let structure_free = structure_methods(quote!(Self::COORDINATES));
    let structure_prescribed = structure_methods(quote!(Self::DOF));
    let vis = &cfg.vis;
    let attrs = &cfg.attrs;
    let n_el = cfg.elements;
    let nc = prog.coefs.len().max(1);
    let analytic = cfg.jacobian == JacobianKind::Analytic;

    // Coefficient evaluation, chunked.
    let names: Vec<Ident> = (0..var::PARAMS.len()).map(param_ident).collect();
    let mut coef_fns = TokenStream::new();
    let mut coef_calls = TokenStream::new();
    for (chunk, cs) in prog.coefs.chunks(COEFS_PER_FN).enumerate() {
        let f = format_ident!("__coefficients_{}", chunk);
        let assigns = cs.iter().enumerate().map(|(i, c)| {
            let k = chunk * COEFS_PER_FN + i;
            let e = coefficient_expr(c);
            quote!(c[#k] = #e;)
        });
        coef_fns.extend(quote! {
            #[allow(unused_variables, clippy::all, clippy::pedantic)]
            fn #f(s: &[f64; 12], c: &mut [f64; #nc]) {
                let [#(#names),*] = *s;
                #(#assigns)*
            }
        });
        coef_calls.extend(quote!(Self::#f(&s, &mut self.coef[k]);));
    }

    let force_pre = preamble(prog, prog.force.iter());
    let force_assign = prog.force.iter().enumerate().map(|(i, s)| {
        let e = sum_expr(prog, s);
        quote!(out[#i] = #e;)
    });
    let mass_assign = block_assignments(prog, &prog.mass, &format_ident!("m"));
    let coords = quote! {
        let [e0, e1, e2, e3, e4, e5] = *e;
        let [d0, d1, d2, d3, d4, d5] = *d;
    };

    let jac_fn = if let Some((dq, dqd)) = &prog.jacobian {
        let sums = dq.iter().chain(dqd).flatten();
        let pre = preamble(prog, sums);
        let aq = block_assignments(prog, dq, &format_ident!("jq"));
        let ad = block_assignments(prog, dqd, &format_ident!("jd"));
        quote! {
            /// `df_e/de` and `df_e/de'` of one element (straight-line code from the derivation).
            #[doc(hidden)]
            #[inline]
            #[allow(unused_variables, clippy::all, clippy::pedantic)]
            fn __element_jacobian(
                c: &[f64; #nc], e: &[f64; 6], d: &[f64; 6], w: f64, al: f64,
                jq: &mut [[f64; 6]; 6], jd: &mut [[f64; 6]; 6],
            ) {
                #coords
                #pre
                #aq
                #ad
            }
        }
    } else {
        TokenStream::new()
    };

    let pattern_q = pattern_tokens(&prog.pattern_q);
    let pattern_qd = pattern_tokens(&prog.pattern_qd);

    // Rotation law: fields, rates, and the run-time switch of ws/ts or omega.
    let (rot_field, rot_init, rates, rot_api) = match &cfg.rotation {
        RotationSpec::SpinUp { ws, ts } => {
            let (ws, ts) = (lit(*ws), lit(*ts));
            (
                quote!(rotation: #rt::Rotation,),
                quote!(rotation: #rt::Rotation::SpinUp { ws: #ws, ts: #ts },),
                quote! {
                    let k = self.rotation.at(t);
                    (k.omega, k.alpha)
                },
                quote! {
                    /// Replaces the rotation law (any law: the generated equations keep the
                    /// angular acceleration terms). The default is the macro's `spin_up(ws, ts)`.
                    pub fn with_rotation(mut self, rotation: #rt::Rotation) -> ::core::result::Result<Self, #rt::Error> {
                        rotation.validate()?;
                        self.rotation = rotation;
                        Ok(self)
                    }
                    /// The rotation law in use.
                    pub fn rotation(&self) -> &#rt::Rotation {
                        &self.rotation
                    }
                },
            )
        }
        RotationSpec::Constant { omega } => {
            let omega = lit(*omega);
            (
                quote!(rotation: #rt::Rotation,),
                quote!(rotation: #rt::Rotation::Constant { omega: #omega },),
                quote!((self.rotation.at(t).omega, 0.0)),
                quote! {
                    /// Replaces the constant rate. Only `Rotation::Constant` is accepted: this
                    /// system was generated without angular acceleration terms.
                    pub fn with_rotation(mut self, rotation: #rt::Rotation) -> ::core::result::Result<Self, #rt::Error> {
                        rotation.validate()?;
                        if !matches!(rotation, #rt::Rotation::Constant { .. }) {
                            return Err(#rt::Error::InvalidInput {
                                field: "rotation",
                                reason: ::std::format!(
                                    "{} was generated for a constant rate; got {:?} (declare `rotation: spin_up(..)` or `prescribed(..)` for other laws)",
                                    ::core::stringify!(#name), rotation
                                ),
                            });
                        }
                        self.rotation = rotation;
                        Ok(self)
                    }
                    /// The rotation law in use.
                    pub fn rotation(&self) -> &#rt::Rotation {
                        &self.rotation
                    }
                },
            )
        }
        RotationSpec::Prescribed(path) => (
            TokenStream::new(),
            TokenStream::new(),
            quote! {
                let law: fn(f64) -> #rt::Kinematics = #path;
                let k = law(t);
                (k.omega, k.alpha)
            },
            TokenStream::new(),
        ),
        RotationSpec::Free { hub_inertia, .. } => {
            let j = lit(*hub_inertia);
            (
                quote!(hub_inertia: f64, theta0: f64, omega0: f64, scratch: ::std::vec::Vec<f64>,),
                quote!(hub_inertia: #j, theta0: 0.0, omega0: 0.0, scratch: ::std::vec::Vec::new(),),
                TokenStream::new(),
                quote! {
                    /// Replaces the hub's moment of inertia `J_hub` (kg m^2; finite and
                    /// non-negative). The default is the macro's `hub_inertia`.
                    pub fn with_hub_inertia(mut self, hub_inertia: f64) -> ::core::result::Result<Self, #rt::Error> {
                        if !(hub_inertia.is_finite() && hub_inertia >= 0.0) {
                            return Err(#rt::Error::InvalidParameter {
                                field: "hub_inertia",
                                value: hub_inertia,
                                reason: "must be finite and non-negative",
                            });
                        }
                        self.hub_inertia = hub_inertia;
                        Ok(self)
                    }
                    /// The hub's moment of inertia `J_hub` in use (kg m^2).
                    pub fn hub_inertia(&self) -> f64 {
                        self.hub_inertia
                    }
                    /// Sets the initial hub angle `theta0` (rad) and rate `omega0` (rad/s) of
                    /// [`initial_state`](#rt::BeamModel::initial_state); both finite, 0 by default.
                    pub fn with_initial_rate(mut self, theta0: f64, omega0: f64) -> ::core::result::Result<Self, #rt::Error> {
                        for (field, value) in [("theta0", theta0), ("omega0", omega0)] {
                            if !value.is_finite() {
                                return Err(#rt::Error::InvalidParameter { field, value, reason: "must be finite" });
                            }
                        }
                        self.theta0 = theta0;
                        self.omega0 = omega0;
                        Ok(self)
                    }
                    /// The initial hub angle and rate `(theta0, omega0)`.
                    pub fn initial_rate(&self) -> (f64, f64) {
                        (self.theta0, self.omega0)
                    }
                },
            )
        }
    };

    let (damp_field, damp_init, damp_sym, damp_api) = match cfg.damping {
        Some((a, b)) => {
            let (a, b) = (lit(a), lit(b));
            (
                quote!(damping: (f64, f64),),
                quote!(damping: (#a, #b),),
                quote!(self.damping),
                quote! {
                    /// Replaces the Rayleigh factors of `C = a M + b K0` (both finite, non-negative).
                    pub fn with_damping(mut self, a: f64, b: f64) -> ::core::result::Result<Self, #rt::Error> {
                        for (field, value) in [("damping.a", a), ("damping.b", b)] {
                            if !(value.is_finite() && value >= 0.0) {
                                return Err(#rt::Error::InvalidParameter { field, value, reason: "must be finite and non-negative" });
                            }
                        }
                        self.damping = (a, b);
                        self.__evaluate();
                        Ok(self)
                    }
                },
            )
        }
        None => (
            TokenStream::new(),
            TokenStream::new(),
            quote!((0.0, 0.0)),
            TokenStream::new(),
        ),
    };

    let overrides = cfg.overrides.iter().map(|(k, v)| {
        let f = Ident::new(k, Span::call_site());
        let v = lit(*v);
        if k == "shear_modulus" {
            quote!(p.#f = ::core::option::Option::Some(#v);)
        } else {
            quote!(p.#f = #v;)
        }
    });

    let phi = if cfg.shear {
        quote!(p.phi(l))
    } else {
        quote!(0.0)
    };

    let (jac_has, jac_impl) = if analytic {
        (
            quote!(
                fn has_jacobian(&self) -> bool {
                    true
                }
            ),
            quote! {
                fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut #rt::nalgebra::DMatrix<f64>) {
                    const N: usize = #name::DOF;
                    let (w, al) = self.__rates(t);
                    let (q, qd) = y.split_at(N);
                    // Outside the pattern `jac` is zero on entry (the trait's contract): only
                    // the pattern is cleared, O(DOF) instead of the O(DOF^2) of the whole matrix.
                    for &(i, j) in #name::jacobian_pattern() {
                        jac[(i, j)] = 0.0;
                    }
                    for i in 0..N {
                        jac[(i, N + i)] = 1.0;
                    }
                    for k in 0..#name::ELEMENTS {
                        let e = Self::__gather(q, k);
                        let d = Self::__gather(qd, k);
                        let mut jq = [[0.0; 6]; 6];
                        let mut jd = [[0.0; 6]; 6];
                        Self::__element_jacobian(&self.coef[k], &e, &d, w, al, &mut jq, &mut jd);
                        for a in 0..6 {
                            let Some(ga) = (3 * k + a).checked_sub(3) else { continue };
                            for b in 0..6 {
                                let Some(gb) = (3 * k + b).checked_sub(3) else { continue };
                                jac[(N + ga, gb)] += jq[a][b];
                                jac[(N + ga, N + gb)] += jd[a][b];
                            }
                        }
                    }
                }
            },
        )
    } else {
        (TokenStream::new(), TokenStream::new())
    };

    let coords_e = quote! {
        let [e0, e1, e2, e3, e4, e5] = *e;
    };
    let (state_consts, pattern_body, (mass_head, mass_offset), rates_fn, free_fns, ode_impl) =
        match (&cfg.rotation, &prog.free) {
            (RotationSpec::Free { torque, .. }, Some(fp)) => {
                let mass_sums: Vec<&Sum> = std::iter::once(&fp.polar).chain(&fp.coupling).collect();
                let mass_pre = preamble(prog, mass_sums.iter().copied());
                let polar = sum_expr(prog, &fp.polar);
                let coupling = fp.coupling.iter().enumerate().map(|(i, s)| {
                    let e = sum_expr(prog, s);
                    quote!(r[#i] = #e;)
                });
                let theta_pre = preamble(prog, std::iter::once(&fp.theta_force));
                let theta = sum_expr(prog, &fp.theta_force);
                let free_jac_fn = match &fp.jacobian {
                    Some((dw, de, dd, gw)) => {
                        let pre = preamble(
                            prog,
                            dw.iter().chain(de).chain(dd).chain(std::iter::once(gw)),
                        );
                        let row = |v: &[Sum], t: Ident| {
                            let a = v.iter().enumerate().filter(|(_, s)| !s.is_empty()).map(
                                |(i, s)| {
                                    let e = sum_expr(prog, s);
                                    quote!(#t[#i] = #e;)
                                },
                            );
                            quote!(#(#a)*)
                        };
                        let (aw, ae, ad) = (
                            row(dw, format_ident!("fw")),
                            row(de, format_ident!("ge")),
                            row(dd, format_ident!("gd")),
                        );
                        let gw = sum_expr(prog, gw);
                        quote! {
                            /// `df_e/dw`, `dg_e/de`, `dg_e/de'` (written) and `dg_e/dw` (returned) of
                            /// one element (straight-line code from the derivation).
                            #[doc(hidden)]
                            #[inline]
                            #[allow(unused_variables, clippy::all, clippy::pedantic)]
                            fn __element_free_jacobian(
                                c: &[f64; #nc], e: &[f64; 6], d: &[f64; 6], w: f64,
                                fw: &mut [f64; 6], ge: &mut [f64; 6], gd: &mut [f64; 6],
                            ) -> f64 {
                                #coords
                                #pre
                                #aw
                                #ae
                                #ad
                                #gw
                            }
                        }
                    }
                    None => TokenStream::new(),
                };
                let free_fns = quote! {
                    /// `m_tt,e(e) = ∫rho |s|^2 dV` (returned) and `R_e(e) = R0_e + Gh_e e` (written)
                    /// of one element: its part of the hub row of the mass matrix.
                    #[doc(hidden)]
                    #[inline]
                    #[allow(unused_variables, clippy::all, clippy::pedantic)]
                    fn __element_hub_mass(c: &[f64; #nc], e: &[f64; 6], r: &mut [f64; 6]) -> f64 {
                        #coords_e
                        #mass_pre
                        #(#coupling)*
                        #polar
                    }

                    /// `g_e(e, e', w) = -2 w S_e(e)^T e'`: the element's part of the hub equation's
                    /// right-hand side.
                    #[doc(hidden)]
                    #[inline]
                    #[allow(unused_variables, clippy::all, clippy::pedantic)]
                    fn __element_theta_force(c: &[f64; #nc], e: &[f64; 6], d: &[f64; 6], w: f64) -> f64 {
                        #coords
                        #theta_pre
                        #theta
                    }

                    #free_jac_fn

                    /// The hub torque `tau(t, y)` of the declared law.
                    #[inline]
                    pub fn torque(&self, t: f64, y: &[f64]) -> f64 {
                        let law: fn(f64, &[f64]) -> f64 = #torque;
                        law(t, y)
                    }

                    /// The polar moment of inertia `m_tt(q) = ∫rho |s|^2 dV` of the deformed beam
                    /// about the hub axis, writing `R(q) = R0 + Gh q` into `r` (length `DOF`).
                    pub fn hub_coupling(&self, q: &[f64], r: &mut [f64]) -> f64 {
                        r.fill(0.0);
                        let mut m = 0.0;
                        for k in 0..Self::ELEMENTS {
                            let e = Self::__gather(q, k);
                            let mut re = [0.0; 6];
                            m += Self::__element_hub_mass(&self.coef[k], &e, &mut re);
                            for (a, x) in re.iter().enumerate() {
                                if let Some(g) = (3 * k + a).checked_sub(3) {
                                    r[g] += x;
                                }
                            }
                        }
                        m
                    }

                    /// Angular momentum about the hub axis, `(J_hub + m_tt(q)) w + R(q)^T q'`, of a
                    /// state `[theta, q, w, q']` (conserved without torque or damping).
                    pub fn angular_momentum(&self, y: &[f64]) -> f64 {
                        let o = Self::COORDINATES;
                        let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
                        let mut h = self.hub_inertia * w;
                        for k in 0..Self::ELEMENTS {
                            let (e, d) = (Self::__gather(q, k), Self::__gather(qd, k));
                            let mut re = [0.0; 6];
                            h += Self::__element_hub_mass(&self.coef[k], &e, &mut re) * w;
                            h += re.iter().zip(&d).map(|(a, b)| a * b).sum::<f64>();
                        }
                        h
                    }
                };
                let jac = if analytic {
                    quote! {
                        fn has_jacobian(&self) -> bool {
                            true
                        }

                        /// `dF/dy`, analytic except for the user's torque law, whose derivative is
                        /// taken by central differences (exactly zero for a law that does not read
                        /// the state). The mass matrix's own state dependence is not part of it: the
                        /// integrators' Newton matrix `M(y) - h g dF/dy` freezes `M(y)` over a step
                        /// (leaving out `d(M(y) v)/dy`, as ode15s does for weak state dependence).
                        fn jacobian(&mut self, t: f64, y: &[f64], jac: &mut #rt::nalgebra::DMatrix<f64>) {
                            const N: usize = #name::DOF;
                            const O: usize = N + 1;
                            let (q, w, qd) = (&y[1..O], y[O], &y[O + 1..]);
                            // Zero outside the pattern on entry: only the pattern is cleared.
                            for &(i, j) in #name::jacobian_pattern() {
                                jac[(i, j)] = 0.0;
                            }
                            for i in 0..O {
                                jac[(i, O + i)] = 1.0;
                            }
                            for k in 0..#name::ELEMENTS {
                                let e = Self::__gather(q, k);
                                let d = Self::__gather(qd, k);
                                let mut jq = [[0.0; 6]; 6];
                                let mut jd = [[0.0; 6]; 6];
                                Self::__element_jacobian(&self.coef[k], &e, &d, w, 0.0, &mut jq, &mut jd);
                                let (mut fw, mut ge, mut gd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
                                jac[(O, O)] += Self::__element_free_jacobian(&self.coef[k], &e, &d, w, &mut fw, &mut ge, &mut gd);
                                for a in 0..6 {
                                    let Some(ga) = (3 * k + a).checked_sub(3) else { continue };
                                    jac[(O + 1 + ga, O)] += fw[a];
                                    jac[(O, 1 + ga)] += ge[a];
                                    jac[(O, O + 1 + ga)] += gd[a];
                                    for b in 0..6 {
                                        let Some(gb) = (3 * k + b).checked_sub(3) else { continue };
                                        jac[(O + 1 + ga, 1 + gb)] += jq[a][b];
                                        jac[(O + 1 + ga, O + 1 + gb)] += jd[a][b];
                                    }
                                }
                            }
                            // The torque row: central differences of the user's law.
                            let mut yp = ::std::mem::take(&mut self.scratch);
                            yp.clear();
                            yp.extend_from_slice(y);
                            for j in 0..y.len() {
                                let h = 6.0e-6 * y[j].abs().max(1.0);
                                let (up, dn) = (y[j] + h, y[j] - h);
                                yp[j] = up;
                                let tp = self.torque(t, &yp);
                                yp[j] = dn;
                                let tm = self.torque(t, &yp);
                                yp[j] = y[j];
                                if tp != tm {
                                    jac[(O, j)] += (tp - tm) / (up - dn);
                                }
                            }
                            self.scratch = yp;
                        }
                    }
                } else {
                    TokenStream::new()
                };
                let ode_impl = quote! {
                    impl #rt::OdeSystem for #name {
                        fn size(&self) -> usize {
                            Self::STATE_SIZE
                        }

                        fn mass_kind(&self) -> #rt::MassKind {
                            #rt::MassKind::StateDependent
                        }

                        /// `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])`: the constant `M` is
                        /// copied, the hub row and column are evaluated from the derived
                        /// `m_tt,e(e)` and `R_e(e)` at `q`.
                        fn mass(&mut self, _t: f64, y: &[f64], m: &mut #rt::nalgebra::DMatrix<f64>) {
                            let n = Self::DOF;
                            let o = Self::COORDINATES;
                            let q = &y[1..o];
                            // Over the pattern only (the matrix is zero elsewhere); the hub row and
                            // column are accumulated below.
                            for &(i, j) in #name::mass_pattern() {
                                m[(i, j)] = if i < o {
                                    1.0
                                } else if i == o || j == o {
                                    0.0
                                } else {
                                    self.mass[(i - o - 1, j - o - 1)]
                                };
                            }
                            let mut mtt = self.hub_inertia;
                            for k in 0..Self::ELEMENTS {
                                let e = Self::__gather(q, k);
                                let mut r = [0.0; 6];
                                mtt += Self::__element_hub_mass(&self.coef[k], &e, &mut r);
                                for (a, x) in r.iter().enumerate() {
                                    if let Some(g) = (3 * k + a).checked_sub(3) {
                                        m[(o, o + 1 + g)] += x;
                                        m[(o + 1 + g, o)] += x;
                                    }
                                }
                            }
                            m[(o, o)] = mtt;
                        }

                        /// `[x', tau(t, y) - 2 w S(q)^T q', w^2 S(q) - 2 w Gh q' - dU/dq - C q']`,
                        /// `x = [theta, q]`.
                        fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
                            let o = Self::COORDINATES;
                            let (q, w, qd) = (&y[1..o], y[o], &y[o + 1..]);
                            f[..o].copy_from_slice(&y[o..]);
                            let mut ft = self.torque(t, y);
                            let ff = &mut f[o + 1..];
                            ff.fill(0.0);
                            for k in 0..Self::ELEMENTS {
                                let e = Self::__gather(q, k);
                                let d = Self::__gather(qd, k);
                                let mut out = [0.0; 6];
                                Self::__element_force(&self.coef[k], &e, &d, w, 0.0, &mut out);
                                for (a, x) in out.iter().enumerate() {
                                    if let Some(g) = (3 * k + a).checked_sub(3) {
                                        ff[g] += x;
                                    }
                                }
                                ft += Self::__element_theta_force(&self.coef[k], &e, &d, w);
                            }
                            f[o] = ft;
                        }

                        #jac

                        #structure_free
                    }

                    impl #rt::BeamModel for #name {
                        fn elements(&self) -> usize {
                            Self::ELEMENTS
                        }

                        fn params(&self) -> &#rt::BeamParams {
                            &self.params
                        }

                        fn elastic_offset(&self) -> usize {
                            1
                        }

                        fn initial_state(&self) -> ::std::vec::Vec<f64> {
                            let mut y = ::std::vec![0.0; Self::STATE_SIZE];
                            y[0] = self.theta0;
                            y[Self::COORDINATES] = self.omega0;
                            y
                        }
                    }
                };
                let consts = quote! {
                    /// Number of coordinates `x = [theta, q]`, `DOF + 1`.
                    pub const COORDINATES: usize = 3 * #n_el + 1;
                    /// Size of the state `[theta, q, w, q']`.
                    pub const STATE_SIZE: usize = 2 * (3 * #n_el + 1);
                };
                let pattern = quote! {
                    || {
                        let o = Self::COORDINATES;
                        let mut v: ::std::vec::Vec<(usize, usize)> = (0..o).map(|i| (i, o + i)).collect();
                        // The hub row: the torque law may read any state component.
                        v.extend((0..2 * o).map(|j| (o, j)));
                        for k in 0..Self::ELEMENTS {
                            let g = |a: usize| (3 * k + a).checked_sub(3);
                            for a in 0..6 {
                                if let Some(ga) = g(a) {
                                    v.push((o + 1 + ga, o));
                                }
                            }
                            for &(a, b) in Self::LOCAL_PATTERN_Q {
                                if let (Some(ga), Some(gb)) = (g(a), g(b)) {
                                    v.push((o + 1 + ga, 1 + gb));
                                }
                            }
                            for &(a, b) in Self::LOCAL_PATTERN_QD {
                                if let (Some(ga), Some(gb)) = (g(a), g(b)) {
                                    v.push((o + 1 + ga, o + 1 + gb));
                                }
                            }
                        }
                        v.sort_unstable();
                        v.dedup();
                        v
                    }
                };
                // The mass's non-zeros besides the element blocks (at offset `o + 1`): the
                // identity of the `x` rows, the hub entry and the hub row and column.
                let mass_pattern = (
                    quote! {
                        let (n, o) = (Self::DOF, Self::COORDINATES);
                        let mut v: ::std::vec::Vec<(usize, usize)> = (0..=o).map(|i| (i, i)).collect();
                        for g in 0..n {
                            v.push((o, o + 1 + g));
                            v.push((o + 1 + g, o));
                        }
                    },
                    quote!(Self::COORDINATES + 1),
                );
                (
                    consts,
                    pattern,
                    mass_pattern,
                    TokenStream::new(),
                    free_fns,
                    ode_impl,
                )
            }
            _ => {
                let consts = quote! {
                    /// Size of the state `[q, q']`.
                    pub const STATE_SIZE: usize = 6 * #n_el;
                };
                let pattern = quote! {
                    || {

                        let n = Self::DOF;
                        let mut v: ::std::vec::Vec<(usize, usize)> = (0..n).map(|i| (i, n + i)).collect();
                        for k in 0..Self::ELEMENTS {
                            let g = |a: usize| (3 * k + a).checked_sub(3);
                            for &(a, b) in Self::LOCAL_PATTERN_Q {
                                if let (Some(ga), Some(gb)) = (g(a), g(b)) {
                                    v.push((n + ga, gb));
                                }
                            }
                            for &(a, b) in Self::LOCAL_PATTERN_QD {
                                if let (Some(ga), Some(gb)) = (g(a), g(b)) {
                                    v.push((n + ga, n + gb));
                                }
                            }
                        }
                        v.sort_unstable();
                        v.dedup();
                        v
                    }
                };
                let rates_fn = quote! {
                    /// Angular rate and acceleration of the frame at `t`.
                    #[inline]
                    fn __rates(&self, t: f64) -> (f64, f64) {
                        #rates
                    }
                };
                let ode_impl = quote! {
                impl #rt::OdeSystem for #name {
                    fn size(&self) -> usize {
                        Self::STATE_SIZE
                    }

                    fn mass_kind(&self) -> #rt::MassKind {
                        #rt::MassKind::Constant
                    }

                    /// `diag(I, M)`, written over [`mass_pattern`](Self::mass_pattern) only (the
                    /// matrix is zero elsewhere).
                    fn mass(&mut self, _t: f64, _y: &[f64], m: &mut #rt::nalgebra::DMatrix<f64>) {
                        let n = Self::DOF;
                        for &(i, j) in #name::mass_pattern() {
                            m[(i, j)] = if i < n { 1.0 } else { self.mass[(i - n, j - n)] };
                        }
                    }

                    fn rhs(&mut self, t: f64, y: &[f64], f: &mut [f64]) {
                        let n = Self::DOF;
                        let (w, al) = self.__rates(t);
                        let (q, qd) = y.split_at(n);
                        let (fq, ff) = f.split_at_mut(n);
                        fq.copy_from_slice(qd);
                        ff.fill(0.0);
                        for k in 0..Self::ELEMENTS {
                            let e = Self::__gather(q, k);
                            let d = Self::__gather(qd, k);
                            let mut out = [0.0; 6];
                            Self::__element_force(&self.coef[k], &e, &d, w, al, &mut out);
                            for (a, x) in out.iter().enumerate() {
                                if let Some(g) = (3 * k + a).checked_sub(3) {
                                    ff[g] += x;
                                }
                            }
                        }
                    }

                    #jac_has
                    #jac_impl

                    #structure_prescribed
                }

                impl #rt::BeamModel for #name {
                    fn elements(&self) -> usize {
                        Self::ELEMENTS
                    }

                    fn params(&self) -> &#rt::BeamParams {
                        &self.params
                    }
                }
                    };
                // The identity of the `q` rows; the element blocks follow at offset `DOF`.
                let mass_pattern = (
                    quote! {
                        let n = Self::DOF;
                        let mut v: ::std::vec::Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
                    },
                    quote!(Self::DOF),
                );
                (
                    consts,
                    pattern,
                    mass_pattern,
                    rates_fn,
                    TokenStream::new(),
                    ode_impl,
                )
            }
        };
    // Every element couples its two nodes' coordinates in a full 6 x 6 block of the mass.
    let mass_pattern_body = quote! {
        || {
            #mass_head
            for k in 0..Self::ELEMENTS {
                let g = |a: usize| (3 * k + a).checked_sub(3);
                for a in 0..6 {
                    for b in 0..6 {
                        if let (Some(ga), Some(gb)) = (g(a), g(b)) {
                            v.push((#mass_offset + ga, #mass_offset + gb));
                        }
                    }
                }
            }
            v.sort_unstable();
            v.dedup();
            v
        }
    };

    let model = cfg.geometric_order + 1;
    let averaged = cfg.geometric_order == 2 && cfg.membrane == MembraneKind::Averaged;
    let summary = format!(
        " Generated by `beam_system!`: {} element{}, model {}{} ({}), {} Jacobian, {} coefficients per element.",
        n_el,
        if n_el == 1 { "" } else { "s" },
        model,
        if averaged { " with averaged membrane strain" } else { "" },
        if cfg.shear { "Timoshenko" } else { "Euler-Bernoulli" },
        if analytic { "analytic" } else { "finite-difference" },
        prog.coefs.len(),
    );
    let (ft, jt) = prog.term_counts();
    let layout = if prog.free.is_some() {
        "free hub: state layout `[theta, q, w, q']`, state-dependent mass \
         `diag(I, [[J_hub + m_tt(q), R(q)^T], [R(q), M]])`"
    } else {
        "state layout `[q, q']`"
    };
    let terms_doc = format!(
        " The element force has {ft} terms and its Jacobian {jt}; {layout}, \
         `q` the `[u, v, psi]` of nodes 1..={n_el}."
    );

    quote! {
        #(#attrs)*
        #[doc = ""]
        #[doc = #summary]
        #[doc = #terms_doc]
        #vis struct #name {
            params: #rt::BeamParams,
            #rot_field
            #damp_field
            coef: ::std::vec::Vec<[f64; #nc]>,
            mass: #rt::nalgebra::DMatrix<f64>,
        }

        impl #name {
            /// Number of finite elements.
            pub const ELEMENTS: usize = #n_el;
            /// Number of elastic coordinates `n = 3 n_e`.
            pub const DOF: usize = 3 * #n_el;
            #state_consts
            #[doc(hidden)]
            pub const COEFFICIENTS: usize = #nc;
            const LOCAL_PATTERN_Q: &'static [(usize, usize)] = #pattern_q;
            const LOCAL_PATTERN_QD: &'static [(usize, usize)] = #pattern_qd;

            /// The paper's Table I values with this system's overrides.
            pub fn default_params() -> #rt::BeamParams {
                #[allow(unused_mut)]
                let mut p = #rt::BeamParams::default();
                #(#overrides)*
                p
            }

            /// A system with these physical parameters (validated); evaluates the coefficient
            /// table and the mass matrix once.
            pub fn new(params: #rt::BeamParams) -> ::core::result::Result<Self, #rt::Error> {
                params.validate()?;
                let mut s = #name {
                    params,
                    #rot_init
                    #damp_init
                    coef: ::std::vec![[0.0; #nc]; #n_el],
                    mass: #rt::nalgebra::DMatrix::zeros(3 * #n_el, 3 * #n_el),
                };
                s.__evaluate();
                Ok(s)
            }

            #rot_api
            #damp_api

            /// The constant mass matrix `M` of the elastic coordinates (`n x n`).
            pub fn mass_matrix(&self) -> &#rt::nalgebra::DMatrix<f64> {
                &self.mass
            }

            /// The structural non-zeros `(row, column)` of `dF/dy`, sorted; known at compile
            /// time element by element.
            pub fn jacobian_pattern() -> &'static [(usize, usize)] {
                static PATTERN: ::std::sync::OnceLock<::std::vec::Vec<(usize, usize)>> = ::std::sync::OnceLock::new();
                PATTERN.get_or_init(#pattern_body)
            }

            /// The structural non-zeros `(row, column)` of the mass matrix, sorted.
            pub fn mass_pattern() -> &'static [(usize, usize)] {
                static PATTERN: ::std::sync::OnceLock<::std::vec::Vec<(usize, usize)>> = ::std::sync::OnceLock::new();
                PATTERN.get_or_init(#mass_pattern_body)
            }

            #rates_fn

            #free_fns

            fn __evaluate(&mut self) {
                let p = self.params;
                let l = p.length / (#n_el as f64);
                let phi: f64 = #phi;
                let (ra, rb): (f64, f64) = #damp_sym;
                for k in 0..#n_el {
                    // Bound one by one: the symbol array then holds plain names.
                    let ea = p.youngs_modulus * p.area;
                    let ei = p.youngs_modulus * p.second_moment;
                    let kga = p.kappa_g() * p.area;
                    let kgi = p.kappa_g() * p.second_moment;
                    let rhoi = p.density() * p.second_moment;
                    let ip = 1.0 / (1.0 + phi);
                    let xa = p.hub_radius + k as f64 * l;
                    let s = [l, ea, ei, kga, kgi, p.mass_per_length, rhoi, phi, ip, xa, ra, rb];
                    #coef_calls
                }
                let n = Self::DOF;
                self.mass = #rt::nalgebra::DMatrix::zeros(n, n);
                for k in 0..#n_el {
                    let m = Self::__element_mass(&self.coef[k]);
                    for a in 0..6 {
                        let Some(ga) = (3 * k + a).checked_sub(3) else { continue };
                        for b in 0..6 {
                            let Some(gb) = (3 * k + b).checked_sub(3) else { continue };
                            self.mass[(ga, gb)] += m[a][b];
                        }
                    }
                }
            }

            #coef_fns

            #[allow(unused_variables, clippy::all, clippy::pedantic)]
            fn __element_mass(c: &[f64; #nc]) -> [[f64; 6]; 6] {
                let mut m = [[0.0; 6]; 6];
                #mass_assign
                m
            }

            /// The element force `f_e(e, e', omega, alpha)` (straight-line code).
            #[doc(hidden)]
            #[inline]
            #[allow(unused_variables, clippy::all, clippy::pedantic)]
            fn __element_force(c: &[f64; #nc], e: &[f64; 6], d: &[f64; 6], w: f64, al: f64, out: &mut [f64; 6]) {
                #coords
                #force_pre
                #(#force_assign)*
            }

            #jac_fn

            /// The coordinates of element `k` (node `k` to node `k + 1`; node 0 is clamped).
            #[inline]
            fn __gather(q: &[f64], k: usize) -> [f64; 6] {
                let mut e = [0.0; 6];
                for (a, x) in e.iter_mut().enumerate() {
                    if let Some(g) = (3 * k + a).checked_sub(3) {
                        *x = q[g];
                    }
                }
                e
            }
        }

        impl ::core::default::Default for #name {
            /// The macro's parameters (validated at compile time).
            fn default() -> Self {
                match Self::new(Self::default_params()) {
                    Ok(s) => s,
                    Err(e) => panic!("beam_system! defaults rejected at run time: {e}"),
                }
            }
        }

        #ode_impl
    }
}
