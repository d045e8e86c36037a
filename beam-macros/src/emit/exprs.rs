//! Expressions of the derived program as Rust tokens: coefficient polynomials over the parameter
//! symbols, let-bindings of the shared monomials, and sums grouped by rotation factor.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::cse::{MonoDef, Program, Sum};
use crate::poly::{var, Poly};

/// Coefficients per generated evaluation function, to keep functions small for rustc.
pub const COEFS_PER_FN: usize = 48;

pub fn lit(x: f64) -> Literal {
    Literal::f64_suffixed(x)
}

pub fn param_ident(k: usize) -> Ident {
    Ident::new(&var::PARAM_NAMES[k].to_lowercase(), Span::call_site())
}

/// `c * product of parameter powers`, as an expression over the bindings of [`param_ident`].
pub fn coefficient_expr(p: &Poly) -> TokenStream {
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
                    let (rt, e) = (super::runtime(), e as i32);
                    factors.push(quote!(#rt::ipow(#id, #e)));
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
pub fn preamble<'a>(p: &Program, sums: impl IntoIterator<Item = &'a Sum> + Clone) -> TokenStream {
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
                let (rt, a, b) = (super::runtime(), a as i32, b as i32);
                out.extend(quote!(let #id = #rt::ipow(w, #a) * #rt::ipow(al, #b);));
            }
        }
    }
    out
}

/// A sum as an expression, grouped by rotation factor.
pub fn sum_expr(p: &Program, s: &Sum) -> TokenStream {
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

pub fn block_assignments(p: &Program, b: &[Vec<Sum>], target: &Ident) -> TokenStream {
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

pub fn pattern_tokens(v: &[(usize, usize)]) -> TokenStream {
    let items = v.iter().map(|&(a, b)| quote!((#a, #b)));
    quote!(&[#(#items),*])
}

/// Bindings of the element coordinates `e0..e5` (and rates `d0..d5` when `rates`), and of the
/// relative variables `r0..r3` when the program uses them (`crate::energy::relative`): the
/// differences of neighbouring nodal values are taken first, so that no large nodal value
/// enters a product, and the end rotations relative to the chord, `psi - dv / l`, are corrected
/// for the rounding of the chord slope `r1 = dv / l` (its exact remainder `dv - r1 l`, by a
/// fused multiply-add), so that they keep their relative accuracy when they are much smaller
/// than the rotations themselves (fine meshes).
pub fn coordinates(p: &Program, rates: bool) -> TokenStream {
    let mut out = quote!(let [e0, e1, e2, e3, e4, e5] = *e;);
    if rates {
        out.extend(quote!(let [d0, d1, d2, d3, d4, d5] = *d;));
    }
    if let Some((il, l)) = p.lengths {
        out.extend(quote! {
            let r0 = (e3 - e0) * c[#il];
            let dv = e4 - e1;
            let r1 = dv * c[#il];
            let rem = (-r1).mul_add(c[#l], dv) * c[#il];
            let r2 = (e2 - r1) - rem;
            let r3 = (e5 - r1) - rem;
        });
    }
    out
}

/// The run-time value of parameter symbol `v` (one of [`var::PARAMS`]) for element `k` of a
/// mesh with element length `l` and shear parameter `phi`, from the `BeamParams` `p` and the
/// element's `ElementSection` `sec` (a property's mean, or its slope for the slope symbols).
pub fn param_value(v: usize) -> TokenStream {
    match v {
        var::L => quote!(l),
        var::EA => quote!(sec.ea[0]),
        var::EI => quote!(sec.ei[0]),
        var::KGA => quote!(sec.kga[0]),
        var::KGI => quote!(sec.kgi[0]),
        var::RHOA => quote!(sec.rho_a[0]),
        var::RHOI => quote!(sec.rho_i[0]),
        var::EJ4 => quote!(sec.ej4[0]),
        var::DEA => quote!(sec.ea[1]),
        var::DEI => quote!(sec.ei[1]),
        var::DKGA => quote!(sec.kga[1]),
        var::DKGI => quote!(sec.kgi[1]),
        var::DRHOA => quote!(sec.rho_a[1]),
        var::DRHOI => quote!(sec.rho_i[1]),
        var::DEJ4 => quote!(sec.ej4[1]),
        var::PHI => quote!(phi),
        var::IP => quote!(1.0 / (1.0 + phi)),
        var::XA => quote!(p.hub_radius + k as f64 * l),
        _ => panic!("{} is not a parameter symbol", var::name(v)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The symbol array of the coefficient functions is built from `var::PARAMS` by
    /// `param_value`, so this is the whole contract between the derivation and the code:
    /// every symbol has a value (`param_value` panics on one without), and no two share one
    /// (an arm copied without its change).
    #[test]
    fn every_parameter_symbol_has_a_run_time_value_of_its_own() {
        let values: Vec<String> = var::PARAMS
            .iter()
            .map(|&v| param_value(v).to_string())
            .collect();
        for (i, a) in values.iter().enumerate() {
            for (j, b) in values.iter().enumerate().skip(i + 1) {
                assert_ne!(a, b, "{} and {}", var::PARAM_NAMES[i], var::PARAM_NAMES[j]);
            }
        }
    }
}
