//! The element kernel of a generated system: its coefficient table (evaluated once per element
//! from the run-time parameters) and the derived straight-line element functions behind the
//! run-time traits `ElementKernel` and `HubKernel` (the hub row: a free hub's equation, and a
//! prescribed rotation's drive torque).

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::exprs::{
    block_assignments, coefficient_expr, coordinates, param_ident, param_value, pattern_tokens,
    preamble, sum_expr, COEFS_PER_FN,
};
use crate::cse::{Program, SplitProgram, Sum};
use crate::poly::var;
use crate::validate::Config;

/// What the functions of one kernel share: the run-time path, the kernel's name and the size of
/// its coefficient rows.
pub struct KernelNames {
    pub rt: TokenStream,
    pub kernel: Ident,
    pub nc: usize,
}

/// `#[allow(..)]` for derived code: unused bindings are expected (not every coordinate occurs in
/// every function), and clippy's style lints do not apply to straight-line arithmetic.
fn allow() -> TokenStream {
    quote!(#[allow(unused_variables, clippy::all, clippy::pedantic)])
}

/// The kernel struct, its constructor and the chunked coefficient functions.
pub fn kernel_struct(cfg: &Config, prog: &Program, k: &KernelNames) -> TokenStream {
    let KernelNames { rt, kernel, nc } = k;
    let (vis, n_el) = (&cfg.vis, cfg.elements);
    // The slopes of the section properties exist only for varying sections.
    let used: Vec<(usize, usize)> = var::PARAMS
        .iter()
        .enumerate()
        .filter(|(_, &v)| cfg.varying_sections || !var::is_slope(v))
        .map(|(i, &v)| (i, v))
        .collect();
    let names: Vec<Ident> = used.iter().map(|&(i, _)| param_ident(i)).collect();
    // Each symbol bound by name, then the array of names: in `var::PARAMS` order by
    // construction.
    let bindings = used.iter().zip(&names).map(|(&(_, v), id)| {
        let value = param_value(v);
        quote!(let #id: f64 = #value;)
    });
    let allow = allow();
    let mut fns = TokenStream::new();
    let mut calls = TokenStream::new();
    for (chunk, cs) in prog.coefs.chunks(COEFS_PER_FN).enumerate() {
        let f = format_ident!("coefficients_{}", chunk);
        let assigns = cs.iter().enumerate().map(|(i, c)| {
            let idx = chunk * COEFS_PER_FN + i;
            let e = coefficient_expr(c);
            quote!(c[#idx] = #e;)
        });
        let np = names.len();
        fns.extend(quote! {
            #allow
            fn #f(s: &[f64; #np], c: &mut [f64; #nc]) {
                let [#(#names),*] = *s;
                #(#assigns)*
            }
        });
        calls.extend(quote!(Self::#f(&s, c);));
    }
    let phi = if cfg.shear {
        quote!(sec.phi)
    } else {
        quote!(0.0)
    };
    let (pq, pqd) = (
        pattern_tokens(&prog.pattern_q),
        pattern_tokens(&prog.pattern_qd),
    );
    quote! {
        // Named after the user's type: a name the user allowed against the naming lints
        // (`my_blade`) must not bring the lint back on the kernel's.
        #[doc(hidden)]
        #[allow(non_camel_case_types)]
        #[derive(::core::clone::Clone, ::core::fmt::Debug)]
        #vis struct #kernel {
            coef: ::std::vec::Vec<[f64; #nc]>,
            phi: ::std::vec::Vec<f64>,
            sections: ::std::vec::Vec<#rt::ElementSection>,
        }

        impl #kernel {
            const LOCAL_PATTERN_Q: &'static [(usize, usize)] = #pq;
            const LOCAL_PATTERN_QD: &'static [(usize, usize)] = #pqd;

            /// The coefficient table of every element of the beam `p` (validated) with the
            /// elements' `sections`.
            fn new(p: &#rt::BeamParams, sections: ::std::vec::Vec<#rt::ElementSection>) -> Self {
                let l = p.length / (#n_el as f64);
                let mut coef = ::std::vec![[0.0; #nc]; #n_el];
                let mut phis = ::std::vec![0.0; #n_el];
                for (k, (c, sec)) in coef.iter_mut().zip(&sections).enumerate() {
                    let phi: f64 = #phi;
                    phis[k] = phi;
                    #(#bindings)*
                    let s = [#(#names),*];
                    #calls
                }
                #kernel { coef, phi: phis, sections }
            }

            #fns
        }
    }
}

/// A `fn` of the kernel trait over the coefficient row `c` of element `k`.
fn kernel_fn(signature: TokenStream, body: TokenStream) -> TokenStream {
    let allow = allow();
    quote! {
        #[inline]
        #allow
        #signature {
            let c = &self.coef[k];
            #body
        }
    }
}

/// `out[i] = sum_i` for a vector of sums.
fn vector_assignments(prog: &Program, sums: &[Sum], target: &Ident) -> TokenStream {
    let a = sums
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.is_empty())
        .map(|(i, s)| {
            let e = sum_expr(prog, s);
            quote!(#target[#i] = #e;)
        });
    quote!(#(#a)*)
}

/// `impl ElementKernel`: mass, force, (analytic) Jacobian, patterns, (damped) linear stiffness.
pub fn element_kernel_impl(cfg: &Config, prog: &Program, k: &KernelNames) -> TokenStream {
    let KernelNames { rt, kernel, .. } = k;
    let n_el = cfg.elements;
    let m = format_ident!("m");
    let mass = kernel_fn(quote!(fn mass(&self, k: usize, m: &mut [[f64; 6]; 6])), {
        let a = block_assignments(prog, &prog.mass, &m);
        quote!(*m = [[0.0; 6]; 6]; #a)
    });
    let force = kernel_fn(
        quote!(fn force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, al: f64, out: &mut [f64; 6])),
        {
            let (coords, pre) = (coordinates(prog, true), preamble(prog, prog.force.iter()));
            let a = vector_assignments(prog, &prog.force, &format_ident!("out"));
            quote!(*out = [0.0; 6]; #coords #pre #a)
        },
    );
    let jacobian = prog.jacobian.as_ref().map(|(dq, dqd)| {
        let (coords, pre) = (
            coordinates(prog, true),
            preamble(prog, dq.iter().chain(dqd).flatten()),
        );
        let aq = block_assignments(prog, dq, &format_ident!("jq"));
        let ad = block_assignments(prog, dqd, &format_ident!("jd"));
        let f = kernel_fn(
            quote! {
                fn jacobian(
                    &self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, al: f64,
                    jq: &mut [[f64; 6]; 6], jd: &mut [[f64; 6]; 6],
                )
            },
            quote!(#coords #pre #aq #ad),
        );
        quote! {
            fn has_jacobian(&self) -> bool {
                true
            }
            #f
        }
    });
    let split = prog.split.as_ref().map(|sp| split_impl(prog, sp));
    let energy = kernel_fn(
        quote!(fn strain_energy(&self, k: usize, e: &[f64; 6]) -> ::core::option::Option<f64>),
        {
            let (coords, pre) = (coordinates(prog, false), preamble(prog, [&prog.energy]));
            let u = sum_expr(prog, &prog.energy);
            quote!(#coords #pre ::core::option::Option::Some(#u))
        },
    );
    let stiffness = prog.stiffness.as_ref().map(|b| {
        let a = block_assignments(prog, b, &format_ident!("out"));
        kernel_fn(
            quote!(fn linear_stiffness(&self, k: usize, out: &mut [[f64; 6]; 6]) -> bool),
            quote!(*out = [[0.0; 6]; 6]; #a true),
        )
    });
    let one_axial_force = cfg.one_axial_force();
    let accelerating = cfg.accelerating();
    quote! {
        impl #rt::ElementKernel for #kernel {
            #[inline]
            fn elements(&self) -> usize {
                #n_el
            }

            #[inline]
            fn shear_parameter(&self, k: usize) -> f64 {
                self.phi[k]
            }

            #[inline]
            fn one_axial_force(&self) -> bool {
                #one_axial_force
            }

            #[inline]
            fn accelerating(&self) -> bool {
                #accelerating
            }

            #[inline]
            fn section(&self, k: usize) -> &#rt::ElementSection {
                &self.sections[k]
            }

            #mass
            #force
            #jacobian

            fn local_patterns(&self) -> (&#rt::assembly::LocalPattern, &#rt::assembly::LocalPattern) {
                (Self::LOCAL_PATTERN_Q, Self::LOCAL_PATTERN_QD)
            }

            #stiffness
            #split
            #energy
        }
    }
}

/// The chord-frame formulation's kernel methods: the force's inertial and elastic parts and
/// their derivatives, each straight-line code of its own.
fn split_impl(prog: &Program, sp: &SplitProgram) -> TokenStream {
    let out = format_ident!("out");
    let inertial = kernel_fn(
        quote!(fn inertial_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, al: f64, out: &mut [f64; 6])),
        {
            let (coords, pre) = (coordinates(prog, true), preamble(prog, sp.inertial.iter()));
            let a = vector_assignments(prog, &sp.inertial, &out);
            quote!(*out = [0.0; 6]; #coords #pre #a)
        },
    );
    let elastic = kernel_fn(
        quote!(fn elastic_force(&self, k: usize, e: &[f64; 6], out: &mut [f64; 6])),
        {
            let (coords, pre) = (coordinates(prog, false), preamble(prog, sp.elastic.iter()));
            let a = vector_assignments(prog, &sp.elastic, &out);
            quote!(*out = [0.0; 6]; #coords #pre #a)
        },
    );
    let derivatives = match (&sp.jacobian, &prog.jacobian) {
        (Some((dq, stiffness)), Some((_, dqd))) => {
            let inertial = kernel_fn(
                quote! {
                    fn inertial_jacobian(
                        &self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64, al: f64,
                        jq: &mut [[f64; 6]; 6], jd: &mut [[f64; 6]; 6],
                    )
                },
                {
                    let (coords, pre) = (
                        coordinates(prog, true),
                        preamble(prog, dq.iter().chain(dqd).flatten()),
                    );
                    let aq = block_assignments(prog, dq, &format_ident!("jq"));
                    let ad = block_assignments(prog, dqd, &format_ident!("jd"));
                    quote!(#coords #pre #aq #ad)
                },
            );
            let elastic = kernel_fn(
                quote!(fn elastic_stiffness(&self, k: usize, e: &[f64; 6], out: &mut [[f64; 6]; 6]) -> bool),
                {
                    let (coords, pre) = (
                        coordinates(prog, false),
                        preamble(prog, stiffness.iter().flatten()),
                    );
                    let a = block_assignments(prog, stiffness, &out);
                    quote!(*out = [[0.0; 6]; 6]; #coords #pre #a true)
                },
            );
            quote!(#inertial #elastic)
        }
        _ => TokenStream::new(),
    };
    quote!(#inertial #elastic #derivatives)
}

/// `impl HubKernel`, emitted for every system: the hub row of the mass and the hub equation's
/// force (a free hub's equation of motion, a prescribed rotation's drive torque), with their
/// derivatives for an analytic free hub.
pub fn hub_kernel_impl(prog: &Program, k: &KernelNames) -> TokenStream {
    let KernelNames { rt, kernel, .. } = k;
    let Some(fp) = &prog.free else {
        return TokenStream::new();
    };
    let mass_sums: Vec<&Sum> = std::iter::once(&fp.polar).chain(&fp.coupling).collect();
    let hub_mass = kernel_fn(
        quote!(fn hub_mass(&self, k: usize, e: &[f64; 6], r: &mut [f64; 6]) -> f64),
        {
            let (coords, pre) = (coordinates(prog, false), preamble(prog, mass_sums));
            let a = vector_assignments(prog, &fp.coupling, &format_ident!("r"));
            let polar = sum_expr(prog, &fp.polar);
            quote!(*r = [0.0; 6]; #coords #pre #a #polar)
        },
    );
    let hub_force = kernel_fn(
        quote!(fn hub_force(&self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64) -> f64),
        {
            let coords = coordinates(prog, true);
            let pre = preamble(prog, std::iter::once(&fp.theta_force));
            let g = sum_expr(prog, &fp.theta_force);
            quote!(#coords #pre #g)
        },
    );
    let hub_jacobian = fp.jacobian.as_ref().map(|(dw, de, dd, gw)| {
        let coords = coordinates(prog, true);
        let pre = preamble(
            prog,
            dw.iter().chain(de).chain(dd).chain(std::iter::once(gw)),
        );
        let (aw, ae, ad) = (
            vector_assignments(prog, dw, &format_ident!("fw")),
            vector_assignments(prog, de, &format_ident!("ge")),
            vector_assignments(prog, dd, &format_ident!("gd")),
        );
        let gw = sum_expr(prog, gw);
        kernel_fn(
            quote! {
                fn hub_jacobian(
                    &self, k: usize, e: &[f64; 6], d: &[f64; 6], w: f64,
                    fw: &mut [f64; 6], ge: &mut [f64; 6], gd: &mut [f64; 6],
                ) -> f64
            },
            quote!(#coords #pre #aw #ae #ad #gw),
        )
    });
    quote! {
        impl #rt::HubKernel for #kernel {
            #hub_mass
            #hub_force
            #hub_jacobian
        }
    }
}
