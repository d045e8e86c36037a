//! The pipeline behind `beam_system!`: parse -> validate -> derive -> emit.
//!
//! [`expand`] is an ordinary function from tokens to tokens, so the whole generator is tested
//! without a compiler in the loop. A declaration that fails validation yields its errors (all of
//! them) and a stand-in type of its name (so that its uses do not add errors of their own); a
//! failure inside the exact arithmetic (an overflow) becomes a compile error at the declaration
//! instead of a wrapped number.

use proc_macro2::TokenStream;

use crate::cse::Program;
use crate::emit::emit;
use crate::energy::Scene;
use crate::lagrange::{element_equations, free_equations, free_jacobian, jacobian};
use crate::parse::{Input, SystemDecl};
use crate::rational::panic_message;
use crate::validate::{validate, Config, JacobianKind, MembraneKind, RotationSpec};

/// The scene a configuration asks for.
pub fn scene(cfg: &Config) -> Scene {
    Scene {
        shear: cfg.shear,
        geometric_order: cfg.geometric_order,
        shear_geometric: cfg.shear_geometric,
        corotational: cfg.corotational,
        accelerating: cfg.accelerating(),
        damping: cfg.damping.is_some(),
        averaged: cfg.membrane == MembraneKind::Averaged,
        varying: cfg.varying_sections,
    }
}

/// The symbolic stage: element equations, their Jacobian, and the shared program.
pub fn derive(cfg: &Config) -> Program {
    let sc = scene(cfg);
    let eq = element_equations(&sc);
    let jac = jacobian(&eq);
    let analytic = cfg.jacobian == JacobianKind::Analytic;
    let mut prog = Program::new(&eq, &jac, analytic);
    // The hub terms: the free hub's equation, and for a prescribed rotation the drive torque it
    // needs (`Assembly::drive_torque`), which takes no derivatives.
    let free = free_equations(&sc);
    let hub_analytic = analytic && matches!(cfg.rotation, RotationSpec::Free { .. });
    let hub_jacobian = hub_analytic.then(|| free_jacobian(&eq, &free));
    prog.add_free(&free, hub_jacobian.as_ref());
    prog
}

/// Derives and emits one validated system, turning a panic of the algebra into an error.
pub fn system(cfg: &Config) -> Result<TokenStream, syn::Error> {
    std::panic::catch_unwind(|| {
        let start = std::time::Instant::now();
        let prog = derive(cfg);
        let mut out = emit(cfg, &prog);
        // The symbolic stage's own wall time, measured while the crate compiles, so that
        // reports can quote the derivation cost beside the solve times (paper Table II).
        let seconds = start.elapsed().as_secs_f64();
        let name = &cfg.ident;
        out.extend(quote::quote! {
            impl #name {
                /// Wall time in seconds that `beam_system!` spent deriving and emitting this
                /// system (energies, Lagrange's equations, Jacobian, common subexpressions,
                /// code), measured during compilation.
                pub const DERIVATION_SECONDS: f64 = #seconds;
            }
        });
        out
    })
    .map_err(|p| {
        syn::Error::new(
            cfg.ident.span(),
            format!(
                "beam_system!: symbolic derivation failed: {}",
                panic_message(&*p)
            ),
        )
    })
}

/// A stand-in type for a declaration that failed, so that its errors are the only ones: code
/// that uses the type — as a beam model, or through the constants, constructors and setters a
/// generated system has (whichever rotation kind it was meant to be) — still type-checks (as
/// thiserror's `fallback.rs` does). Its bodies are never run: the crate does not compile.
fn fallback(decl: &crate::parse::SystemDecl) -> TokenStream {
    let rt = quote::quote!(::flexbeam::__private);
    let (vis, name) = (&decl.vis, &decl.ident);
    let result = quote::quote!(::core::result::Result<Self, #rt::Error>);
    // The assembly of the kind the declaration asks for, so that code configuring it (a tip
    // body, gravity) type-checks too; its kernel type is the numeric beam's, any would do.
    let assembly = if decl.free_hub {
        quote::quote!(#rt::FreeAssembly<#rt::NumericKernel>)
    } else {
        quote::quote!(#rt::Assembly<#rt::NumericKernel>)
    };
    // The declaration's derives (but `Default`, implemented below), so that code relying on
    // them (a `{:?}` of the system) adds no error of its own.
    let derives: Vec<syn::Path> = decl
        .attrs
        .iter()
        .flat_map(crate::validate::derived)
        .filter(|p| p.segments.last().is_none_or(|s| s.ident != "Default"))
        .collect();
    let derive = (!derives.is_empty()).then(|| quote::quote!(#[derive(#(#derives),*)]));
    quote::quote! {
        #derive
        #vis struct #name;
        #[allow(dead_code, unused_variables, unused_mut)]
        impl #name {
            pub const ELEMENTS: usize = 0;
            pub const DOF: usize = 0;
            pub const COORDINATES: usize = 0;
            pub const STATE_SIZE: usize = 0;
            pub const DERIVATION_SECONDS: f64 = 0.0;
            pub fn default_params() -> #rt::BeamParams { ::core::unreachable!() }
            pub fn with_sections(params: #rt::BeamParams, sections: #rt::Sections) -> #result { ::core::unreachable!() }
            pub fn new(params: #rt::BeamParams) -> #result { ::core::unreachable!() }
            pub fn with_rotation(mut self, rotation: #rt::Rotation) -> #result { ::core::unreachable!() }
            pub fn set_rotation(&mut self, rotation: #rt::Rotation) -> ::core::result::Result<(), #rt::Error> { ::core::unreachable!() }
            pub fn rotation(&self) -> &#rt::Rotation { ::core::unreachable!() }
            pub fn with_damping(mut self, a: f64, b: f64) -> #result { ::core::unreachable!() }
            pub fn with_hub_inertia(mut self, hub_inertia: f64) -> #result { ::core::unreachable!() }
            pub fn hub_inertia(&self) -> f64 { ::core::unreachable!() }
            pub fn with_initial_rate(mut self, theta0: f64, omega0: f64) -> #result { ::core::unreachable!() }
            pub fn initial_rate(&self) -> (f64, f64) { ::core::unreachable!() }
            pub fn set_torque(&mut self, torque: impl ::core::ops::Fn(f64, &[f64]) -> f64 + ::core::marker::Send + ::core::marker::Sync + 'static) { ::core::unreachable!() }
            pub fn torque(&self, t: f64, y: &[f64]) -> f64 { ::core::unreachable!() }
            pub fn hub_coupling(&self, q: &[f64], r: &mut [f64]) -> f64 { ::core::unreachable!() }
            pub fn angular_momentum(&self, y: &[f64]) -> f64 { ::core::unreachable!() }
            pub fn mass_matrix(&self) -> #rt::__nalgebra::DMatrix<f64> { ::core::unreachable!() }
            pub fn mass_band(&self) -> &#rt::BandMatrix { ::core::unreachable!() }
            pub fn jacobian_pattern() -> &'static [(usize, usize)] { ::core::unreachable!() }
            pub fn mass_pattern() -> &'static [(usize, usize)] { ::core::unreachable!() }
            pub fn assembly(&self) -> &#assembly { ::core::unreachable!() }
            pub fn assembly_mut(&mut self) -> &mut #assembly { ::core::unreachable!() }
        }
        impl ::core::default::Default for #name {
            fn default() -> Self {
                ::core::unreachable!()
            }
        }
        impl #rt::OdeSystem for #name {
            fn size(&self) -> usize {
                ::core::unreachable!()
            }
            fn rhs(&mut self, _: f64, _: &[f64], _: &mut [f64]) {
                ::core::unreachable!()
            }
        }
        impl #rt::BeamModel for #name {
            fn elements(&self) -> usize {
                ::core::unreachable!()
            }
            fn params(&self) -> &#rt::BeamParams {
                ::core::unreachable!()
            }
        }
    }
}

/// The macro as a function on token streams.
pub fn expand(input: TokenStream) -> TokenStream {
    let input: Input = match syn::parse2(input) {
        Ok(i) => i,
        Err(e) => return e.to_compile_error(),
    };
    let mut out = TokenStream::new();
    for e in &input.errors {
        out.extend(e.to_compile_error());
    }
    for (k, decl) in input.systems.iter().enumerate() {
        // A second declaration of a name would give every generated item twice: one error at
        // the name instead, and the first declaration stands.
        let name = |d: &SystemDecl| syn::ext::IdentExt::unraw(&d.ident);
        if input.systems[..k].iter().any(|d| name(d) == name(decl)) {
            let message = format!(
                "`{}` is declared twice in this `beam_system!`; each system needs a name of \
                 its own",
                name(decl)
            );
            out.extend(syn::Error::new(decl.ident.span(), message).to_compile_error());
            continue;
        }
        let result = match &decl.syntax_error {
            Some(e) => Err(e.clone()),
            None => validate(decl).and_then(|cfg| system(&cfg)),
        };
        match result {
            Ok(ts) => out.extend(ts),
            Err(e) => {
                out.extend(e.to_compile_error());
                // (A stand-in named like a primitive type would shadow it for the others.)
                if !crate::validate::is_primitive(&decl.ident) {
                    out.extend(fallback(decl));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    /// The names of the functions in the expansion's `impl <trait> for <type>` blocks (`trait`
    /// empty for inherent impls), as `"trait::fn"`.
    fn impl_fns(file: &syn::File) -> Vec<String> {
        let mut out = Vec::new();
        for item in &file.items {
            if let syn::Item::Impl(im) = item {
                let tr = im
                    .trait_
                    .as_ref()
                    .map(|(_, p, _)| p.segments.last().unwrap().ident.to_string())
                    .unwrap_or_default();
                for it in &im.items {
                    if let syn::ImplItem::Fn(f) = it {
                        out.push(format!("{tr}::{}", f.sig.ident));
                    }
                }
            }
        }
        out
    }

    /// The body of function `name` in the impl of `tr`, as text.
    fn fn_text(file: &syn::File, tr: &str, name: &str) -> Option<String> {
        file.items.iter().find_map(|item| match item {
            syn::Item::Impl(im)
                if im
                    .trait_
                    .as_ref()
                    .is_some_and(|(_, p, _)| p.segments.last().unwrap().ident == tr) =>
            {
                im.items.iter().find_map(|it| match it {
                    syn::ImplItem::Fn(f) if f.sig.ident == name => Some(quote!(#f).to_string()),
                    _ => None,
                })
            }
            _ => None,
        })
    }

    fn expand_file(input: TokenStream) -> syn::File {
        syn::parse2(expand(input)).expect("expansion parses as items")
    }

    #[test]
    fn expansion_is_valid_rust_with_the_api() {
        let file = expand_file(quote! {
            /// A blade.
            pub struct Blade { elements: 4, geometric_order: 2, rotation: spin_up(6.0, 15.0) }
            struct Rod { elements: 2, shear: false, geometric_order: 0, rotation: constant(2.0),
                         jacobian: finite_difference, damping: rayleigh(0.1, 0.001) }
        });
        let fns = impl_fns(&file);
        for needed in [
            "ElementKernel::force",
            "ElementKernel::mass",
            "ElementKernel::jacobian",
            "ElementKernel::linear_stiffness",
            "::with_damping",
            "::with_rotation",
            "::new",
            "Default::default",
            "::jacobian_pattern",
        ] {
            assert!(fns.iter().any(|f| f == needed), "missing `{needed}`");
        }
        // Only Blade has an analytic Jacobian, only Rod (damped) a linear stiffness.
        let count = |f: &str| fns.iter().filter(|x| *x == f).count();
        assert_eq!(count("ElementKernel::jacobian"), 1);
        assert_eq!(count("ElementKernel::linear_stiffness"), 1);
        let text = quote!(#file).to_string();
        assert!(text.contains("pub const ELEMENTS : usize = 4usize"));
        assert!(text.contains("__forward_beam_system ! (Blade , assembly)"));
    }

    #[test]
    fn scene_terms_are_left_out() {
        // Euler-Bernoulli, constant rate: no shear symbols, no alpha; finite differences: no
        // Jacobian code; no damping: no linear stiffness.
        let file = expand_file(quote! {
            struct Rod { elements: 3, shear: false, rotation: constant(2.0), jacobian: finite_difference }
        });
        let text = quote!(#file).to_string();
        // The symbol bindings are destructured whole; look at the expressions after them.
        let coefs: String = text
            .split("= * s ;")
            .skip(1)
            .map(|b| b.split("fn ").next().unwrap())
            .collect();
        assert!(coefs.contains("rhoa"));
        for absent in ["kga", "phi", "ip"] {
            let word = format!(" {absent} ");
            assert!(!coefs.contains(&word), "found `{absent}` in a coefficient");
        }
        let force = fn_text(&file, "ElementKernel", "force").unwrap();
        assert!(!force.contains("al *"));
        let fns = impl_fns(&file);
        assert!(!fns.iter().any(|f| f == "ElementKernel::jacobian"));
        assert!(!fns.iter().any(|f| f == "ElementKernel::linear_stiffness"));
        assert!(!text.contains("* 0.0") && !text.contains("0.0f64 *"));
        // The elastic force is written in the relative variables.
        assert!(force.contains("let dv = e4 - e1 ;") && force.contains("let r2 ="));
    }

    #[test]
    fn varying_sections_add_the_slopes_and_their_constructor() {
        let coefficients = |file: &syn::File| -> String {
            let text = quote!(#file).to_string();
            text.split("= * s ;")
                .skip(1)
                .map(|b| b.split("fn ").next().unwrap().to_string())
                .collect()
        };
        let varying = expand_file(quote! { struct T { elements: 2, sections: varying } });
        let uniform = expand_file(quote! { struct U { elements: 2 } });
        let (cv, cu) = (coefficients(&varying), coefficients(&uniform));
        for slope in ["dea", "dei", "dkga", "drhoa", "drhoi"] {
            let word = format!(" {slope} ");
            assert!(
                cv.contains(&word),
                "no `{slope}` in a varying section's coefficients"
            );
            assert!(
                !cu.contains(&word),
                "`{slope}` in a uniform section's coefficients"
            );
        }
        assert!(impl_fns(&varying).iter().any(|f| f == "::with_sections"));
        assert!(!impl_fns(&uniform).iter().any(|f| f == "::with_sections"));
    }

    #[test]
    fn free_rotation_has_the_hub_terms_and_prescribed_their_values_only() {
        let file = expand_file(quote! {
            pub struct Hub { elements: 3, rotation: free(hub_inertia = 4.0, torque = my::tau) }
        });
        let fns = impl_fns(&file);
        for needed in [
            "HubKernel::hub_mass",
            "HubKernel::hub_force",
            "HubKernel::hub_jacobian",
            "::with_hub_inertia",
            "::with_initial_rate",
            "::angular_momentum",
        ] {
            assert!(fns.iter().any(|f| f == needed), "missing `{needed}`");
        }
        let text = quote!(#file).to_string();
        assert!(text.contains("FreeAssembly") && text.contains("my :: tau"));
        // No prescribed rotation law, no alpha in the elastic force (it is in the mass).
        assert!(!fns.iter().any(|f| f == "::with_rotation"));
        let force = fn_text(&file, "ElementKernel", "force").unwrap();
        assert!(!force.contains("al *"));
        // A prescribed rotation has the hub terms for its drive torque, without derivatives.
        let file = expand_file(quote! { struct Blade { elements: 3 } });
        let fns = impl_fns(&file);
        assert!(fns.iter().any(|f| f == "HubKernel::hub_mass"));
        assert!(!fns.iter().any(|f| f == "HubKernel::hub_jacobian"));
        // symb1: the hub terms but no Jacobian code.
        let file = expand_file(quote! {
            struct Hub { elements: 3, jacobian: finite_difference, rotation: free(torque = tau) }
        });
        let fns = impl_fns(&file);
        assert!(fns.iter().any(|f| f == "HubKernel::hub_mass"));
        assert!(!fns.iter().any(|f| f == "HubKernel::hub_jacobian"));
    }

    #[test]
    fn a_syntax_error_in_one_declaration_leaves_the_others_whole() {
        let out = expand(quote! {
            struct A { elements: 4,, }
            struct B { elements: 3 }
        });
        let text = out.to_string();
        assert_eq!(text.matches("compile_error").count(), 1);
        let file: syn::File = syn::parse2(out).expect("items");
        let fns = impl_fns(&file);
        // A's stand-in has the constructors and setters, B is generated in full.
        assert!(text.contains("struct A ;"));
        assert!(fns.iter().any(|f| f == "::with_rotation"));
        assert!(fns.iter().any(|f| f == "ElementKernel::force"));
        assert!(text.contains("__forward_beam_system ! (B , assembly)"));
    }

    #[test]
    fn errors_become_compile_errors() {
        let out = expand(quote! { struct A { elements: 0, shear: 1 } }).to_string();
        assert_eq!(out.matches("compile_error").count(), 2);
        // Only a stand-in type, no derivation.
        assert!(out.contains("struct A ;"));
        assert!(!out.contains("ElementKernel"));
    }
}

#[cfg(test)]
mod snapshots {
    //! The whole expansion of a few small scenes, pretty-printed, against the files in
    //! `src/snapshots/`: every emitted function, so that a change of the generated code is
    //! reviewed as a diff. Element counts are small, but the code does not depend on them.

    use super::*;
    use quote::quote;

    fn pretty(input: TokenStream) -> String {
        let file: syn::File = syn::parse2(expand(input)).expect("the expansion parses as items");
        let text = prettyplease::unparse(&file);
        // The derivation's own wall time is measured at expansion: not part of the snapshot.
        text.lines()
            .map(|l| {
                if l.contains("pub const DERIVATION_SECONDS: f64 =") {
                    "    pub const DERIVATION_SECONDS: f64 = <measured>;"
                } else {
                    l
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn euler_bernoulli_model_1_constant_rate() {
        insta::assert_snapshot!(pretty(quote! {
            /// A rod.
            pub struct Rod { elements: 2, shear: false, geometric_order: 0, rotation: constant(2.0) }
        }));
    }

    #[test]
    fn euler_bernoulli_model_2_free_hub_damped_finite_difference() {
        insta::assert_snapshot!(pretty(quote! {
            struct Arm {
                elements: 2, shear: false, geometric_order: 1, jacobian: finite_difference,
                damping: rayleigh(0.1, 0.001), rotation: free(hub_inertia = 3.0, torque = tau),
            }
        }));
    }

    #[test]
    fn a_failed_declaration_gets_a_stand_in() {
        insta::assert_snapshot!(pretty(quote! {
            pub struct Bad { elements: 0 }
        }));
    }
}

#[cfg(test)]
mod robustness {
    use super::*;
    use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenTree};
    use proptest::prelude::*;

    const WORDS: &[&str] = &[
        "struct",
        "pub",
        "Blade",
        "elements",
        "shear",
        "geometric_order",
        "membrane",
        "rotation",
        "spin_up",
        "constant",
        "prescribed",
        "free",
        "hub_inertia",
        "torque",
        "jacobian",
        "damping",
        "rayleigh",
        "analytic",
        "finite_difference",
        "paper",
        "averaged",
        "length",
        "true",
        "false",
        "none",
        "derive",
        "Default",
        "doc",
        "crate",
    ];

    /// One token tree: a word, a literal, punctuation, or a group of up to `depth` levels.
    fn tree(depth: u32) -> impl Strategy<Value = TokenTree> {
        let leaf = prop_oneof![
            proptest::sample::select(WORDS)
                .prop_map(|w| TokenTree::Ident(Ident::new(w, Span::call_site()))),
            proptest::sample::select(&[0.0f64, 4.0, 2.5, 1e-3, 513.0, 4096.0, 1e308][..])
                .prop_map(|x| TokenTree::Literal(Literal::f64_unsuffixed(x))),
            (0u64..6000).prop_map(|n| TokenTree::Literal(Literal::u64_unsuffixed(n))),
            Just(TokenTree::Literal(Literal::string("text"))),
            proptest::sample::select(&[':', ',', '=', '-', ';', '#', '!', '.'][..])
                .prop_map(|c| TokenTree::Punct(Punct::new(c, Spacing::Alone))),
        ];
        leaf.prop_recursive(depth, 48, 8, |inner| {
            (
                proptest::sample::select(
                    &[Delimiter::Brace, Delimiter::Parenthesis, Delimiter::Bracket][..],
                ),
                proptest::collection::vec(inner, 0..8),
            )
                .prop_map(|(d, v)| {
                    TokenTree::Group(Group::new(d, v.into_iter().collect::<TokenStream>()))
                })
        })
    }

    /// A valid declaration with tokens deleted, replaced or inserted at random.
    fn mutated() -> impl Strategy<Value = TokenStream> {
        let valid: Vec<TokenTree> = quote::quote! {
            pub struct Blade { elements: 3, shear: false, geometric_order: 1, rotation: constant(2.0), damping: rayleigh(0.1, 0.001) }
        }
        .into_iter()
        .collect();
        let n = valid.len();
        (
            proptest::collection::vec((0..n, 0u8..3, tree(1)), 1..4),
            Just(valid),
        )
            .prop_map(|(edits, mut v)| {
                for (at, kind, t) in edits {
                    let at = at.min(v.len().saturating_sub(1));
                    match kind {
                        0 if !v.is_empty() => {
                            v.remove(at);
                        }
                        1 if !v.is_empty() => v[at] = t,
                        _ => v.insert(at, t),
                    }
                }
                v.into_iter().collect()
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        #[test]
        fn random_tokens_give_errors_not_panics(
            input in prop_oneof![
                proptest::collection::vec(tree(3), 0..12).prop_map(|v| v.into_iter().collect::<TokenStream>()),
                mutated(),
            ]
        ) {
            let out = std::panic::catch_unwind(|| expand(input.clone()));
            prop_assert!(out.is_ok(), "expand panicked on `{}`", input);
            let out = out.unwrap();
            prop_assert!(syn::parse2::<syn::File>(out).is_ok(), "the expansion of `{}` is not items", input);
        }
    }
}

#[cfg(test)]
mod cost {
    use super::*;
    use std::time::Instant;

    /// Expansion time against the number of elements (run with `--ignored --nocapture`).
    /// The element loop is not unrolled, so the time is independent of the element count.
    #[test]
    #[ignore]
    fn expansion_time_by_elements() {
        for shear in [true, false] {
            for n in [4usize, 16, 64, 512, 4096] {
                let n_lit = proc_macro2::Literal::usize_unsuffixed(n);
                let input = quote::quote! {
                    struct Blade { elements: #n_lit, shear: #shear, geometric_order: 2 }
                };
                let t0 = Instant::now();
                let out = expand(input);
                let dt = t0.elapsed();
                println!(
                    "shear {shear:5} elements {n:3}: expansion {:8.2} ms, {} bytes of code",
                    dt.as_secs_f64() * 1e3,
                    out.to_string().len()
                );
            }
        }
    }
}
