//! Interpretation and validation of the settings of one system: every error is a `syn::Error` at
//! the offending token saying what is allowed, and all of them are collected and reported
//! together (as serde's `Ctxt` does).

use proc_macro2::Span;
use syn::{Attribute, Expr, ExprCall, ExprLit, ExprPath, Ident, Lit, UnOp, Visibility};

use crate::parse::{Setting, SystemDecl};

/// The `geometric_order` of model 4 (`geometric_order: full`): the complete Green-Lagrange
/// strains.
pub const FULL: u8 = 3;

/// Largest number of elements a generated system may have.
pub const MAX_ELEMENTS: usize = 4096;

/// The primitive types' names, which a system may not take.
const PRIMITIVES: [&str; 17] = [
    "bool", "char", "f32", "f64", "i8", "i16", "i32", "i64", "i128", "isize", "str", "u8", "u16",
    "u32", "u64", "u128", "usize",
];

/// Whether `ident` is a primitive type's name (`f64`, `r#usize`).
pub fn is_primitive(ident: &Ident) -> bool {
    let name = syn::ext::IdentExt::unraw(ident).to_string();
    PRIMITIVES.contains(&name.as_str())
}

/// The physical parameters a system may override.
const PARAMETERS: [&str; 9] = [
    "length",
    "youngs_modulus",
    "poisson_ratio",
    "shear_modulus",
    "shear_correction",
    "area",
    "second_moment",
    "mass_per_length",
    "hub_radius",
];

/// The settings a system accepts, in the order the docs list them.
pub const KEYS: [&str; 20] = [
    "elements",
    "shear",
    "geometric_order",
    "membrane",
    "sections",
    "shear_geometric",
    "corotational",
    "tension",
    "rotation",
    "jacobian",
    "damping",
    PARAMETERS[0],
    PARAMETERS[1],
    PARAMETERS[2],
    PARAMETERS[3],
    PARAMETERS[4],
    PARAMETERS[5],
    PARAMETERS[6],
    PARAMETERS[7],
    PARAMETERS[8],
];

/// The prescribed rotation law of the floating frame.
#[derive(Clone, Debug, PartialEq)]
pub enum RotationSpec {
    /// The paper's spin-up law `spin_up(ws, ts)` (Eq. 20).
    SpinUp {
        /// Final rate (rad/s).
        ws: f64,
        /// Spin-up time (s).
        ts: f64,
    },
    /// A constant rate: no angular acceleration terms.
    Constant {
        /// The rate (rad/s).
        omega: f64,
    },
    /// A user function `fn(f64) -> Kinematics` at this path (qualified paths included:
    /// `<Spin as Law>::law`).
    Prescribed(ExprPath),
    /// Free rotation: the hub angle is a coordinate driven by a hub torque (FORMULATION.md §4).
    Free {
        /// Default hub inertia `J_hub` (kg m^2), finite and non-negative.
        hub_inertia: f64,
        /// A user function `fn(f64, &[f64]) -> f64`, the torque `tau(t, y)`.
        torque: ExprPath,
    },
}

/// How model 3 treats the membrane strain in its quartic term (FORMULATION.md §3; the run-time
/// `numeric::Membrane`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MembraneKind {
    /// The paper's pointwise `E/8 A ∫(u_y,x)^4 dx`.
    Paper,
    /// The element-averaged `E A l / 8 (mean (u_y,x)^2)^2` (locking-free).
    Averaged,
}

/// How the Jacobian is obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianKind {
    /// Derived symbolically and emitted (the paper's symb2).
    Analytic,
    /// Left to the solver's finite differences (the paper's symb1).
    FiniteDifference,
}

/// A validated system declaration.
#[derive(Clone)]
pub struct Config {
    /// Attributes passed through.
    pub attrs: Vec<Attribute>,
    /// Visibility of the type.
    pub vis: Visibility,
    /// Name of the type.
    pub ident: Ident,
    /// Number of elements, 1..=4096.
    pub elements: usize,
    /// Timoshenko shear on or off.
    pub shear: bool,
    /// 0, 1, 2 = models 1, 2, 3; [`FULL`] = model 4 (`geometric_order: full`).
    pub geometric_order: u8,
    /// Membrane treatment of the quartic term (geometric order 2) or of the membrane part of
    /// `E_xx` (model 4).
    pub membrane: MembraneKind,
    /// Whether the shear strain keeps its geometric part (`U_nl12` of models 2 and 3,
    /// `u_x,x u_x,y` in model 4's `gamma_xy`).
    pub shear_geometric: bool,
    /// Strains in each element's chord frame (`runtime::Corotational`).
    pub corotational: bool,
    /// Section properties varying along the span (`sections: varying`): every element's
    /// properties linear along it, set at run time (`runtime::Sections`).
    pub varying_sections: bool,
    /// The centrifugal tension's linear variation along each element (`tension: linear`), a
    /// run-time term of the assembly (`set_linear_tension`).
    pub linear_tension: bool,
    /// The rotation law.
    pub rotation: RotationSpec,
    /// Analytic or finite-difference Jacobian.
    pub jacobian: JacobianKind,
    /// Rayleigh damping `(a, b)`, if any.
    pub damping: Option<(f64, f64)>,
    /// Overrides of `BeamParams` defaults: field name and value (`shear_modulus` becomes `Some`).
    pub overrides: Vec<(String, f64)>,
}

impl Config {
    /// Whether every element carries one axial force, its membrane strain averaged over it:
    /// the averaged membrane of models 3 and 4 (the membrane setting means nothing below).
    pub fn one_axial_force(&self) -> bool {
        self.geometric_order >= 2 && self.membrane == MembraneKind::Averaged
    }

    /// Whether the element forces carry the frame's angular acceleration `alpha`: not for a
    /// constant rate, nor on a free hub, where `alpha` is an unknown of the mass matrix.
    pub fn accelerating(&self) -> bool {
        !matches!(
            self.rotation,
            RotationSpec::Constant { .. } | RotationSpec::Free { .. }
        )
    }
}

/// Collected errors.
#[derive(Default)]
pub struct Errors(Vec<syn::Error>);

impl Errors {
    /// Records an error at the span of `tokens`.
    pub fn at(&mut self, tokens: impl quote::ToTokens, msg: impl std::fmt::Display) {
        self.0.push(syn::Error::new_spanned(tokens, msg));
    }

    /// Records an error at `span`.
    pub fn at_span(&mut self, span: Span, msg: impl std::fmt::Display) {
        self.0.push(syn::Error::new(span, msg));
    }

    /// How many errors are recorded.
    pub fn count(&self) -> usize {
        self.0.len()
    }

    /// All errors combined into one, if any.
    pub fn combine(self) -> Option<syn::Error> {
        let mut it = self.0.into_iter();
        let mut first = it.next()?;
        for e in it {
            first.combine(e);
        }
        Some(first)
    }
}

/// Edit distance, for "did you mean" suggestions.
fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, &cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur.push(sub.min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The nearest of `options` to `word`, if reasonably near: the shortest option that contains
/// a word of three letters or more (`order` for `geometric_order`), otherwise the nearest
/// within an edit distance of a third of the word's length, two at least (a word of four
/// letters is not near every other one of four).
pub fn suggest<'a>(word: &str, options: &[&'a str]) -> Option<&'a str> {
    if word.len() >= 3 {
        if let Some(o) = options
            .iter()
            .filter(|o| o.contains(word))
            .min_by_key(|o| o.len())
        {
            return Some(o);
        }
    }
    options
        .iter()
        .map(|o| (levenshtein(word, o), *o))
        .filter(|(d, o)| *d <= 2.max(word.len() / 3) && *d < o.len())
        .min_by_key(|(d, _)| *d)
        .map(|(_, o)| o)
}

/// `e` without invisible groups (from `macro_rules!` fragments).
fn ungroup(e: &Expr) -> &Expr {
    match e {
        Expr::Group(g) => ungroup(&g.expr),
        _ => e,
    }
}

/// A number literal, possibly negated: `1`, `2.5`, `-3e-2`.
fn number(e: &Expr) -> Option<f64> {
    match e {
        Expr::Lit(ExprLit {
            lit: Lit::Float(f), ..
        }) => f.base10_parse().ok(),
        Expr::Lit(ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse::<f64>().ok(),
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => number(&u.expr).map(|v| -v),
        Expr::Paren(p) => number(&p.expr),
        Expr::Group(g) => number(&g.expr),
        _ => None,
    }
}

/// The decimal digits of a number literal, possibly negated or in parentheses.
fn literal_digits(e: &Expr) -> Option<String> {
    match e {
        Expr::Lit(ExprLit {
            lit: Lit::Float(f), ..
        }) => Some(f.base10_digits().to_string()),
        Expr::Lit(ExprLit {
            lit: Lit::Int(i), ..
        }) => Some(i.base10_digits().to_string()),
        Expr::Unary(u) if matches!(u.op, UnOp::Neg(_)) => literal_digits(&u.expr),
        Expr::Paren(p) => literal_digits(&p.expr),
        Expr::Group(g) => literal_digits(&g.expr),
        _ => None,
    }
}

/// Why a number literal has no faithful `f64`: beyond its range (`1e400`), below its normal
/// range (`1e-310`, kept to a few digits or none), or not zero but rounding to zero
/// (`1e-400`).
fn out_of_range(e: &Expr) -> Option<&'static str> {
    let x = number(e)?;
    if x.is_infinite() {
        return Some("is beyond the range of f64");
    }
    if x != 0.0 && x.abs() < f64::MIN_POSITIVE {
        return Some(
            "is below the normal range of f64 (about 2.2e-308), where it keeps few digits",
        );
    }
    let digits = literal_digits(e)?;
    let mantissa = digits.split(['e', 'E']).next().unwrap_or("");
    (x == 0.0 && mantissa.chars().any(|c| ('1'..='9').contains(&c)))
        .then_some("is not zero but rounds to zero in f64")
}

fn word(e: &Expr) -> Option<&Ident> {
    match e {
        Expr::Group(g) => word(&g.expr),
        Expr::Path(ExprPath {
            path, qself: None, ..
        }) => path.get_ident(),
        _ => None,
    }
}

/// Which of two words `e` is (its index), or an error at `e` naming both, each with its
/// meaning when it has one, and the nearer one to a misspelling.
fn choice(e: &Expr, key: &str, options: [(&str, &str); 2], errs: &mut Errors) -> Option<usize> {
    let w = word(e).map(|w| w.to_string());
    if let Some(i) = options.iter().position(|(o, _)| w.as_deref() == Some(*o)) {
        return Some(i);
    }
    let near = w
        .as_deref()
        .and_then(|o| suggest(o, &options.map(|(o, _)| o)))
        .map(|s| format!("; did you mean `{s}`?"))
        .unwrap_or_default();
    let [a, b] = options.map(|(o, meaning)| {
        if meaning.is_empty() {
            format!("`{o}`")
        } else {
            format!("`{o}` ({meaning})")
        }
    });
    errs.at(e, format!("`{key}` must be {a} or {b}{near}"));
    None
}

fn call(e: &Expr) -> Option<(&Ident, &ExprCall)> {
    match e {
        Expr::Group(g) => call(&g.expr),
        Expr::Call(c) => word(&c.func).map(|w| (w, c)),
        _ => None,
    }
}

fn numbers(c: &ExprCall, errs: &mut Errors, names: &[&str], what: &str) -> Option<Vec<f64>> {
    if c.args.len() != names.len() {
        errs.at(
            c,
            format!(
                "`{what}` takes {} argument{}: {what}({})",
                names.len(),
                if names.len() == 1 { "" } else { "s" },
                names.join(", ")
            ),
        );
        return None;
    }
    let mut out = Vec::new();
    for (a, n) in c.args.iter().zip(names) {
        if let Some(why) = out_of_range(a) {
            errs.at(a, format!("`{n}` {why}"));
            return None;
        }
        match number(a) {
            Some(v) if v.is_finite() => out.push(v),
            _ => {
                errs.at(a, format!("`{n}` must be a number literal"));
                return None;
            }
        }
    }
    Some(out)
}

const ROTATIONS: &str = "spin_up(ws, ts), constant(omega), prescribed(path::to::law) or \
                         free(hub_inertia = J, torque = path::to::torque_law)";

const FREE_USAGE: &str = "free(hub_inertia = J, torque = path::to::torque_law)";

/// `free(hub_inertia = J, torque = path)`: named arguments, `torque` required, `hub_inertia`
/// (kg m^2, finite, non-negative) 0 unless given.
fn free(c: &ExprCall, errs: &mut Errors) -> Option<RotationSpec> {
    let mut hub_inertia: Option<f64> = None;
    let mut torque: Option<ExprPath> = None;
    let mut ok = true;
    for a in &c.args {
        let Expr::Assign(asg) = ungroup(a) else {
            errs.at(a, format!("`free` takes named arguments: {FREE_USAGE}"));
            ok = false;
            continue;
        };
        let Some(name) = word(&asg.left) else {
            errs.at(
                &asg.left,
                format!("expected an argument name: {FREE_USAGE}"),
            );
            ok = false;
            continue;
        };
        let key = name.to_string();
        let twice = |errs: &mut Errors| {
            errs.at(name, format!("`{key}` is given twice in `free(..)`"));
        };
        match key.as_str() {
            "hub_inertia" => {
                if hub_inertia.is_some() {
                    twice(errs);
                    ok = false;
                    continue;
                }
                if let Some(why) = out_of_range(&asg.right) {
                    errs.at(&asg.right, format!("`hub_inertia` {why}"));
                    ok = false;
                    continue;
                }
                match number(&asg.right) {
                    Some(x) if x.is_finite() && x >= 0.0 => hub_inertia = Some(x),
                    Some(x) if x.is_finite() => {
                        errs.at(
                            &asg.right,
                            format!("`hub_inertia` must be non-negative (kg m^2), got {x}"),
                        );
                        ok = false;
                    }
                    _ => {
                        errs.at(
                            &asg.right,
                            "`hub_inertia` must be a finite number literal (kg m^2)",
                        );
                        ok = false;
                    }
                }
            }
            "torque" => {
                if torque.is_some() {
                    twice(errs);
                    ok = false;
                    continue;
                }
                match ungroup(&asg.right) {
                    Expr::Path(p) => torque = Some(p.clone()),
                    _ => {
                        errs.at(
                            &asg.right,
                            "`torque` takes the path of a `fn(f64, &[f64]) -> f64` (time, state)",
                        );
                        ok = false;
                    }
                }
            }
            other => {
                let s = suggest(other, &["hub_inertia", "torque"])
                    .map(|s| format!("did you mean `{s}`? "))
                    .unwrap_or_default();
                errs.at(
                    name,
                    format!("unknown argument `{other}` of `free`: {s}expected {FREE_USAGE}"),
                );
                ok = false;
            }
        }
    }
    if torque.is_none() && ok {
        errs.at(
            c,
            format!(
                "`free` needs the hub torque: {FREE_USAGE}, the law a `fn(f64, &[f64]) -> f64` of \
                 time and state"
            ),
        );
        return None;
    }
    match (ok, torque) {
        (true, Some(torque)) => Some(RotationSpec::Free {
            hub_inertia: hub_inertia.unwrap_or(0.0),
            torque,
        }),
        _ => None,
    }
}

fn rotation(v: &Expr, errs: &mut Errors) -> Option<RotationSpec> {
    let Some((w, c)) = call(v) else {
        let hint = match word(v).map(|w| w.to_string()).as_deref() {
            Some("spin_up") => " (spin_up needs its arguments: spin_up(6.0, 15.0))",
            _ => "",
        };
        errs.at(v, format!("expected a rotation law: {ROTATIONS}{hint}"));
        return None;
    };
    match w.to_string().as_str() {
        "spin_up" => {
            let a = numbers(c, errs, &["ws", "ts"], "spin_up")?;
            if a[1] <= 0.0 {
                errs.at(
                    &c.args[1],
                    format!("the spin-up time `ts` must be positive, got {}", a[1]),
                );
                return None;
            }
            Some(RotationSpec::SpinUp { ws: a[0], ts: a[1] })
        }
        "constant" => {
            let a = numbers(c, errs, &["omega"], "constant")?;
            Some(RotationSpec::Constant { omega: a[0] })
        }
        "prescribed" => match c.args.first().map(ungroup) {
            Some(Expr::Path(p)) if c.args.len() == 1 => Some(RotationSpec::Prescribed(p.clone())),
            _ => {
                let msg =
                    "`prescribed` takes the path of a `fn(f64) -> Kinematics`: prescribed(my_law)";
                // At the argument when there is one, else at the call.
                match c.args.first().filter(|_| c.args.len() == 1) {
                    Some(arg) => errs.at(arg, msg),
                    None => errs.at(c, msg),
                }
                None
            }
        },
        "free" => free(c, errs),
        other => {
            // `custom` is the run-time law's name (`rotation::custom`); the macro's is
            // `prescribed`.
            let near = match other {
                "custom" => Some("prescribed"),
                _ => suggest(other, &["spin_up", "constant", "prescribed", "free"]),
            };
            let s = near
                .map(|s| format!("; did you mean `{s}`?"))
                .unwrap_or_default();
            errs.at(
                w,
                format!("unknown rotation law `{other}`: expected {ROTATIONS}{s}"),
            );
            None
        }
    }
}

fn boolean(v: &Expr, key: &str, errs: &mut Errors) -> Option<bool> {
    match v {
        Expr::Group(g) => boolean(&g.expr, key, errs),
        Expr::Lit(ExprLit {
            lit: Lit::Bool(b), ..
        }) => Some(b.value),
        _ => {
            errs.at(v, format!("`{key}` must be `true` or `false`"));
            None
        }
    }
}

/// The first number literal with a type suffix (`4u8`, `2.0f64`) in a setting's value, with
/// its suffix: at the top, after a minus sign, in parentheses, or among the arguments of a law
/// (`spin_up(6.0f32, 15.0)`, `free(hub_inertia = 2.5f32, ..)`).
fn suffixed_literal(v: &Expr) -> Option<(&Lit, String)> {
    match v {
        Expr::Lit(ExprLit { lit, .. }) => {
            let suffix = match lit {
                Lit::Int(i) => i.suffix(),
                Lit::Float(f) => f.suffix(),
                _ => "",
            };
            (!suffix.is_empty()).then(|| (lit, suffix.to_string()))
        }
        Expr::Group(g) => suffixed_literal(&g.expr),
        Expr::Paren(p) => suffixed_literal(&p.expr),
        Expr::Unary(u) => suffixed_literal(&u.expr),
        Expr::Assign(a) => suffixed_literal(&a.right),
        Expr::Call(c) => c.args.iter().find_map(suffixed_literal),
        Expr::Tuple(t) => t.elems.iter().find_map(suffixed_literal),
        Expr::Array(a) => a.elems.iter().find_map(suffixed_literal),
        _ => None,
    }
}

/// The first number literal with a type suffix where the setting `key` takes a number in the
/// value `v`: `elements`, `geometric_order` and the physical parameters, the arguments of
/// `spin_up`, `constant` and `rayleigh`, a free hub's `hub_inertia`. (A suffix elsewhere is a
/// value of the wrong kind, which the setting's own check names.)
fn number_suffix<'v>(key: &str, v: &'v Expr) -> Option<(&'v Lit, String)> {
    match key {
        "elements" | "geometric_order" => suffixed_literal(v),
        "rotation" | "damping" => {
            let (law, c) = call(v)?;
            match law.to_string().as_str() {
                "spin_up" | "constant" | "rayleigh" => suffixed_literal(v),
                "free" => c.args.iter().find_map(|a| match a {
                    Expr::Assign(asg) if word(&asg.left).is_some_and(|k| k == "hub_inertia") => {
                        suffixed_literal(&asg.right)
                    }
                    _ => None,
                }),
                _ => None,
            }
        }
        _ if PARAMETERS.contains(&key) => suffixed_literal(v),
        _ => None,
    }
}

fn integer(v: &Expr) -> Option<u64> {
    match v {
        Expr::Group(g) => integer(&g.expr),
        Expr::Lit(ExprLit {
            lit: Lit::Int(i), ..
        }) => i.base10_parse().ok(),
        _ => None,
    }
}

/// Whether `v` is an integer literal, whatever its size: one too large for `u64` is out of
/// range, not of the wrong kind.
fn integer_literal(v: &Expr) -> bool {
    match v {
        Expr::Group(g) => integer_literal(&g.expr),
        Expr::Lit(ExprLit {
            lit: Lit::Int(_), ..
        }) => true,
        _ => false,
    }
}

/// Checks an override of a physical parameter, with the run-time rules of `BeamParams::validate`.
fn parameter(key: &str, v: &Expr, errs: &mut Errors) -> Option<f64> {
    if let Some(why) = out_of_range(v) {
        errs.at(v, format!("`{key}` {why}"));
        return None;
    }
    let Some(x) = number(v).filter(|x| x.is_finite()) else {
        errs.at(v, format!("`{key}` must be a finite number literal"));
        return None;
    };
    let ok = match key {
        "poisson_ratio" => x > -1.0 && x < 0.5,
        "hub_radius" => x >= 0.0,
        _ => x > 0.0,
    };
    if !ok {
        let rule = match key {
            "poisson_ratio" => "must lie in (-1, 0.5)",
            "hub_radius" => "must be non-negative",
            _ => "must be positive",
        };
        errs.at(v, format!("`{key}` {rule}, got {x}"));
        return None;
    }
    Some(x)
}

/// Interprets and checks one declaration.
pub fn validate(decl: &SystemDecl) -> Result<Config, syn::Error> {
    let mut errs = Errors::default();
    let mut seen: Vec<&Setting> = Vec::new();
    let mut cfg = Config {
        attrs: decl.attrs.clone(),
        vis: decl.vis.clone(),
        ident: decl.ident.clone(),
        elements: 0,
        shear: true,
        geometric_order: 2,
        membrane: MembraneKind::Paper,
        shear_geometric: true,
        corotational: false,
        varying_sections: false,
        linear_tension: false,
        rotation: RotationSpec::SpinUp { ws: 6.0, ts: 15.0 },
        jacobian: JacobianKind::Analytic,
        damping: None,
        overrides: Vec::new(),
    };
    // The generated code names the primitive types bare: a struct of that name would stand
    // for them.
    if is_primitive(&decl.ident) {
        let name = syn::ext::IdentExt::unraw(&decl.ident);
        errs.at(
            &decl.ident,
            format!("`{name}` is a primitive type's name; give the system a name of its own"),
        );
    }
    let mut have_elements = false;
    let mut tension_value = None;
    // The settings whose value was refused, and the one being read with the error count before
    // it: a check across settings says nothing about one that was refused.
    let mut refused: Vec<String> = Vec::new();
    let mut reading: Option<(String, usize)> = None;
    for s in &decl.settings {
        let key = s.key.to_string();
        if let Some((k, before)) = reading.replace((key.clone(), errs.count())) {
            if errs.count() > before {
                refused.push(k);
            }
        }
        if seen.iter().any(|f| f.key == s.key) {
            errs.at(
                &s.key,
                format!("`{key}` is set twice; each setting may appear once"),
            );
            // The first value stands: the setting is not refused.
            reading = None;
            continue;
        }
        seen.push(s);
        let v = &s.value;
        // (An unknown key gets its own error below.)
        if let Some((lit, suffix)) = number_suffix(&key, v) {
            // Given, if not as it should be: no error for a missing `elements` besides.
            have_elements |= key == "elements";
            errs.at(
                lit,
                format!(
                    "`{key}` takes a literal without a type suffix: `{suffix}` would be ignored \
                     (the macro reads the number, not its Rust type)"
                ),
            );
            continue;
        }
        match key.as_str() {
            "elements" => {
                have_elements = true;
                match integer(v) {
                    Some(n) if (1..=MAX_ELEMENTS as u64).contains(&n) => cfg.elements = n as usize,
                    Some(n) => errs.at(
                        v,
                        format!(
                            "`elements` must be in 1..={MAX_ELEMENTS} (the number of finite \
                             elements), got {n}"
                        ),
                    ),
                    None if integer_literal(v) => errs.at(
                        v,
                        format!(
                            "`elements` must be in 1..={MAX_ELEMENTS} (the number of finite \
                             elements); this literal is too large"
                        ),
                    ),
                    None => errs.at(
                        v,
                        format!("`elements` must be an integer literal in 1..={MAX_ELEMENTS}"),
                    ),
                }
            }
            "shear" => {
                if let Some(b) = boolean(v, "shear", &mut errs) {
                    cfg.shear = b;
                }
            }
            "geometric_order" => match (integer(v), word(v).map(|w| w.to_string())) {
                (Some(k), _) if k <= 2 => cfg.geometric_order = k as u8,
                (_, Some(w)) if w == "full" => cfg.geometric_order = FULL,
                (k, w) => errs.at(
                    v,
                    format!(
                        "`geometric_order` must be 0, 1 or 2 (the paper's models 1, 2, 3) or \
                         `full` (model 4, the complete Green-Lagrange strains){}",
                        k.map(|k| format!(", got {k}"))
                            .or_else(|| w
                                .and_then(|w| suggest(&w, &["full"]))
                                .map(|s| format!("; did you mean `{s}`?")))
                            .unwrap_or_default()
                    ),
                ),
            },
            "shear_geometric" => {
                if let Some(b) = boolean(v, "shear_geometric", &mut errs) {
                    cfg.shear_geometric = b;
                }
            }
            "corotational" => {
                if let Some(b) = boolean(v, "corotational", &mut errs) {
                    cfg.corotational = b;
                }
            }
            "membrane" => {
                let options = [
                    ("paper", "the paper's pointwise quartic term"),
                    ("averaged", "element-averaged membrane strain"),
                ];
                match choice(v, "membrane", options, &mut errs) {
                    Some(0) => cfg.membrane = MembraneKind::Paper,
                    Some(_) => cfg.membrane = MembraneKind::Averaged,
                    None => {}
                }
            }
            "tension" => {
                let options = [
                    ("mean", "each element carries its mean axial force"),
                    (
                        "linear",
                        "the centrifugal tension's linear variation along each element",
                    ),
                ];
                match choice(v, "tension", options, &mut errs) {
                    Some(0) => cfg.linear_tension = false,
                    Some(_) => {
                        cfg.linear_tension = true;
                        tension_value = Some(v);
                    }
                    None => {}
                }
            }
            "sections" => {
                let options = [
                    ("uniform", "the section of the parameters"),
                    (
                        "varying",
                        "set along the span at run time with `with_sections`",
                    ),
                ];
                if let Some(i) = choice(v, "sections", options, &mut errs) {
                    cfg.varying_sections = i == 1;
                }
            }
            "rotation" => {
                if let Some(r) = rotation(v, &mut errs) {
                    cfg.rotation = r;
                }
            }
            "jacobian" => {
                let options = [("analytic", ""), ("finite_difference", "")];
                match choice(v, "jacobian", options, &mut errs) {
                    Some(0) => cfg.jacobian = JacobianKind::Analytic,
                    Some(_) => cfg.jacobian = JacobianKind::FiniteDifference,
                    None => {}
                }
            }
            "damping" => {
                if word(v).is_some_and(|w| w == "none") {
                    cfg.damping = None;
                } else if let Some((w, c)) = call(v).filter(|(w, _)| *w == "rayleigh") {
                    let _ = w;
                    if let Some(a) = numbers(c, &mut errs, &["a", "b"], "rayleigh") {
                        let negative = c
                            .args
                            .iter()
                            .zip(["a", "b"])
                            .zip(&a)
                            .find(|(_, &x)| x < 0.0);
                        if let Some(((arg, name), x)) = negative {
                            errs.at(
                                arg,
                                format!(
                                    "the Rayleigh factor `{name}` must be non-negative, got {x}"
                                ),
                            );
                        } else {
                            cfg.damping = Some((a[0], a[1]));
                        }
                    }
                } else {
                    // The word written, bare or called, for a suggestion.
                    let written = word(v).or_else(|| call(v).map(|(w, _)| w));
                    let near = written
                        .and_then(|w| suggest(&w.to_string(), &["none", "rayleigh"]))
                        .map(|s| format!("; did you mean `{s}`?"))
                        .unwrap_or_default();
                    errs.at(
                        v,
                        format!(
                            "`damping` must be `none` or `rayleigh(a, b)` (C = a M + b K0){near}"
                        ),
                    );
                }
            }
            k if PARAMETERS.contains(&k) => {
                if let Some(x) = parameter(&key, v, &mut errs) {
                    cfg.overrides.push((key, x));
                }
            }
            _ => {
                // Where the setting belongs when it is not a key, else the nearest key when
                // there is one, else the whole list.
                let elsewhere = match key.as_str() {
                    "hub_inertia" | "torque" => Some(format!(
                        "`{key}` is an argument of the free hub: `rotation: free(hub_inertia = \
                         .., torque = ..)`"
                    )),
                    "fourth_moment" => Some(
                        "`fourth_moment` is set at run time (`BeamParams::fourth_moment`, for \
                         `Name::new`); the declaration takes the rectangle's 9 I^2 / (5 A)"
                            .to_string(),
                    ),
                    _ => None,
                };
                let help = match (elsewhere, suggest(&key, &KEYS)) {
                    (Some(why), _) => why,
                    (None, Some(near)) => {
                        // The setting meant is as good as refused.
                        refused.push(near.to_string());
                        format!("did you mean `{near}`?")
                    }
                    (None, None) => format!("allowed are {}", KEYS.join(", ")),
                };
                errs.at(&s.key, format!("unknown setting `{key}`: {help}"));
            }
        }
    }
    if let Some((k, before)) = reading {
        if errs.count() > before {
            refused.push(k);
        }
    }
    let refused = |k: &str| refused.iter().any(|r| r == k);
    for attr in &decl.attrs {
        if attr.path().is_ident("cfg") || cfg_attr_carries_cfg(attr) {
            errs.at(
                attr,
                "a `cfg` attribute here would apply to the struct alone, not to the kernel and \
                 the impls `beam_system!` generates for it: put it on the `beam_system!` \
                 invocation instead",
            );
        }
        let applied = cfg_attr_metas(&attr.meta);
        if attr.path().is_ident("repr") || applied.iter().any(|m| m.path().is_ident("repr")) {
            errs.at(
                attr,
                "a `repr` attribute cannot apply here: the struct holds the assembled beam, \
                 whose layout is its own (a packed one cannot be borrowed)",
            );
        }
        for path in derived(attr) {
            let Some(name) = path.segments.last().map(|s| s.ident.to_string()) else {
                continue;
            };
            match name.as_str() {
                "Default" => errs.at(
                    path,
                    "`Default` is implemented by `beam_system!` (the declared parameters, \
                     validated); remove it from the derive",
                ),
                "PartialEq" | "Eq" | "PartialOrd" | "Ord" | "Hash" | "Copy" => errs.at(
                    &path,
                    format!(
                        "`{name}` cannot be derived here: the struct holds the assembled beam, \
                         which implements `Clone` and `Debug` of the standard derives"
                    ),
                ),
                _ => {}
            }
        }
    }
    // Whether a refused membrane or order could have been one that takes the tension.
    let could_take_tension = match (refused("membrane"), refused("geometric_order")) {
        (false, false) => false,
        (true, false) => cfg.geometric_order >= 2,
        (false, true) => cfg.membrane == MembraneKind::Averaged,
        (true, true) => true,
    };
    if let Some(v) = tension_value {
        if !cfg.one_axial_force() && !could_take_tension {
            errs.at(
                v,
                "`tension: linear` needs the averaged membrane of models 3 and 4 \
                 (`membrane: averaged` with `geometric_order: 2` or `full`), whose elements \
                 carry one axial force",
            );
        }
    }
    if !have_elements {
        errs.at_span(
            decl.brace_span,
            format!(
                "missing `elements: N` (the number of finite elements, 1..={MAX_ELEMENTS}) in `{}`",
                decl.ident
            ),
        );
    } else if errs.count() == 0 {
        if let Some(why) = derived_out_of_range(&cfg) {
            errs.at_span(decl.brace_span, why);
        }
    }
    match errs.combine() {
        Some(e) => Err(e),
        None => Ok(cfg),
    }
}

/// `BeamParams::default()`, the paper's Table I, for the checks of the declared parameters
/// together (`table_i_is_the_run_times_default` checks that the two agree).
pub const TABLE_I: [(&str, f64); 8] = [
    ("length", 10.0),
    ("youngs_modulus", 7e10),
    ("poisson_ratio", 0.3),
    ("shear_correction", 5.0 / 6.0),
    ("area", 4e-4),
    ("second_moment", 2e-7),
    ("mass_per_length", 1.2),
    ("hub_radius", 0.0),
];

/// Why the declared parameters, each in range, leave the uniform elements' properties out of
/// the range of f64 together (a length of 1e-300 over 4 elements makes `E I / l^3` infinite):
/// the quantities the run time checks to be finite when the beam is built (`BeamParams::
/// validate` and the assembly's check of the element properties), here so that they are
/// compile errors, and, as products of positive parameters, refused too where they underflow
/// to zero.
fn derived_out_of_range(cfg: &Config) -> Option<String> {
    let value = |key: &str| {
        cfg.overrides
            .iter()
            .rev()
            .find(|(k, _)| k == key)
            .map(|&(_, v)| v)
            .or_else(|| TABLE_I.iter().find(|(k, _)| *k == key).map(|&(_, v)| v))
    };
    let get = |key: &str| value(key).unwrap_or(f64::NAN);
    let (e, nu, kappa) = (
        get("youngs_modulus"),
        get("poisson_ratio"),
        get("shear_correction"),
    );
    let (a, i, rho_a) = (get("area"), get("second_moment"), get("mass_per_length"));
    let g = value("shear_modulus").unwrap_or(e / (2.0 * (1.0 + nu)));
    let l = get("length") / cfg.elements as f64;
    let j4 = 1.8 * i * i / a;
    let (kga, rho_i) = (kappa * g * a, rho_a / a * i);
    let derived = [
        ("the element length l", l),
        ("the default fourth moment 1.8 I^2 / A", j4),
        ("E A", e * a),
        ("E I", e * i),
        ("kappa G A", kga),
        ("rho I", rho_i),
        ("E J4", e * j4),
        ("E A / l", e * a / l),
        ("E I / l^3", e * i / (l * l * l)),
        ("kappa G A / l", kga / l),
        ("kappa G I / l", kappa * g * i / l),
        ("rho A l", rho_a * l),
        ("rho I / l", rho_i / l),
        ("E J4 / l^3", e * j4 / (l * l * l)),
    ];
    // The shear parameter only needs to be finite: zero is the Euler-Bernoulli limit.
    let phi = 12.0 * e * i / (kga * l * l);
    let (what, v) = derived
        .into_iter()
        .find(|(_, v)| !(v.is_finite() && *v > 0.0))
        .or((!phi.is_finite()).then_some(("the shear parameter 12 E I / (kappa G A l^2)", phi)))?;
    let declared: Vec<String> = cfg
        .overrides
        .iter()
        .map(|(k, v)| format!("{k} = {v:e}"))
        .collect();
    Some(format!(
        "the declared parameters ({}) with {} elements give {what} = {v:e}, out of the range \
         of f64: the beam could not be built",
        declared.join(", "),
        cfg.elements
    ))
}

/// The attributes `meta` applies if it is a `cfg_attr(predicate, attr, ..)`, those of nested
/// `cfg_attr`s included (none for another attribute).
fn cfg_attr_metas(meta: &syn::Meta) -> Vec<syn::Meta> {
    let syn::Meta::List(list) = meta else {
        return Vec::new();
    };
    if !list.path.is_ident("cfg_attr") {
        return Vec::new();
    }
    let metas = list
        .parse_args_with(syn::punctuated::Punctuated::<syn::Meta, syn::Token![,]>::parse_terminated)
        .map(|metas| metas.into_iter().skip(1).collect::<Vec<_>>())
        .unwrap_or_default();
    metas
        .iter()
        .flat_map(|m| std::iter::once(m.clone()).chain(cfg_attr_metas(m)))
        .collect()
}

/// Whether `attr` is a `cfg_attr` that applies a `cfg`.
fn cfg_attr_carries_cfg(attr: &Attribute) -> bool {
    cfg_attr_metas(&attr.meta)
        .iter()
        .any(|m| m.path().is_ident("cfg"))
}

/// The paths a `#[derive(..)]` attribute names, or one a `cfg_attr` applies.
pub(crate) fn derived(attr: &Attribute) -> Vec<syn::Path> {
    let applied = cfg_attr_metas(&attr.meta);
    std::iter::once(attr.meta.clone())
        .chain(applied)
        .filter_map(|m| {
            let syn::Meta::List(list) = m else {
                return None;
            };
            if !list.path.is_ident("derive") {
                return None;
            }
            list.parse_args_with(
                syn::punctuated::Punctuated::<syn::Path, syn::Token![,]>::parse_terminated,
            )
            .ok()
        })
        .flatten()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::Input;
    use quote::quote;

    fn check(tokens: proc_macro2::TokenStream) -> Result<Config, String> {
        let input: Input = syn::parse2(tokens).unwrap();
        validate(&input.systems[0]).map_err(|e| {
            e.into_iter()
                .map(|e| e.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        })
    }

    /// The macro's copy of Table I is the run time's `BeamParams::default()`.
    #[test]
    fn table_i_is_the_run_times_default() {
        let d = beam_runtime::BeamParams::default();
        let runtime = [
            ("length", d.length),
            ("youngs_modulus", d.youngs_modulus),
            ("poisson_ratio", d.poisson_ratio),
            ("shear_correction", d.shear_correction),
            ("area", d.area),
            ("second_moment", d.second_moment),
            ("mass_per_length", d.mass_per_length),
            ("hub_radius", d.hub_radius),
        ];
        assert_eq!(TABLE_I, runtime);
        assert_eq!((d.shear_modulus, d.fourth_moment), (None, None));
    }

    /// Parameters each in range that leave the element properties out of the range of f64
    /// together are a compile error naming the property (the generated `Default` panicked at
    /// run time); extreme values that stay in range are accepted.
    #[test]
    fn parameters_out_of_range_together_are_refused() {
        for (tokens, what) in [
            (
                quote! { struct A { elements: 4, length: 1e-300 } },
                "E I / l^3",
            ),
            (
                quote! { struct A { elements: 4, second_moment: 1e-170 } },
                "fourth moment",
            ),
            (
                quote! { struct A { elements: 4, mass_per_length: 1e300, area: 1e-10 } },
                "rho I",
            ),
            (
                quote! { struct A { elements: 4, youngs_modulus: 1e300, second_moment: 1e5 } },
                "E J4",
            ),
            // Every stiffness positive (kappa G I / l a subnormal 6.7e-309), but the shear
            // parameter 8e308 overflows: the run time refused it, and `Default` panicked.
            (
                quote! { struct A { elements: 4, shear_modulus: 1e-301 } },
                "shear parameter",
            ),
            (quote! { struct A { elements: 4, area: 1e300 } }, "E A"),
        ] {
            let e = check(tokens).err().expect("refused");
            assert!(
                e.contains(what) && e.contains("out of the range of f64"),
                "{e}"
            );
        }
        assert!(check(quote! { struct A { elements: 4096, length: 1e-3, area: 1e-12 } }).is_ok());
    }

    #[test]
    fn a_derived_default_is_refused_at_its_token() {
        let Err(e) = check(quote! {
            #[derive(Clone, Debug, Default)]
            struct A { elements: 4 }
        }) else {
            panic!("a derived Default was accepted");
        };
        assert!(
            e.contains("`Default` is implemented by `beam_system!`"),
            "{e}"
        );
        assert!(check(quote! { #[derive(Clone, Debug)] struct A { elements: 4 } }).is_ok());
    }

    #[test]
    fn defaults_and_full_settings() {
        let c = check(quote! { struct A { elements: 4 } }).ok().unwrap();
        assert_eq!((c.elements, c.shear, c.geometric_order), (4, true, 2));
        assert_eq!(c.rotation, RotationSpec::SpinUp { ws: 6.0, ts: 15.0 });
        let c = check(quote! { struct A {
            elements: 7, shear: false, geometric_order: 0, rotation: prescribed(my::law),
            jacobian: finite_difference, damping: rayleigh(0.1, 1e-4), length: 12, hub_radius: 0.5,
        } })
        .ok()
        .unwrap();
        assert!(matches!(c.rotation, RotationSpec::Prescribed(_)));
        assert_eq!(c.jacobian, JacobianKind::FiniteDifference);
        assert_eq!(c.damping, Some((0.1, 1e-4)));
        assert_eq!(
            c.overrides,
            vec![("length".into(), 12.0), ("hub_radius".into(), 0.5)]
        );
    }

    #[test]
    fn all_errors_are_reported_together() {
        let e = check(quote! { struct A {
            elemnts: 4,
            shear: 1,
            shear: true,
            geometric_order: 3,
            rotation: spin_up(6.0),
            jacobian: symbolic,
            length: -1.0,
        } })
        .err()
        .unwrap();
        let lines: Vec<&str> = e.lines().collect();
        assert!(lines[0].contains("unknown setting `elemnts`: did you mean `elements`?"));
        assert!(lines[1].contains("`shear` must be `true` or `false`"));
        assert!(lines[2].contains("`shear` is set twice"));
        assert!(lines[3].contains("`geometric_order` must be 0, 1 or 2"));
        assert!(lines[4].contains("`spin_up` takes 2 arguments: spin_up(ws, ts)"));
        assert!(lines[5].contains("`jacobian` must be `analytic` or `finite_difference`"));
        assert!(lines[6].contains("`length` must be positive, got -1"));
        assert!(lines[7].contains("missing `elements: N`"));
        assert_eq!(lines.len(), 8);
    }

    #[test]
    fn element_counts_rotations_and_words() {
        for n in ["0", "4097", "4.0"] {
            let n: proc_macro2::TokenStream = n.parse().unwrap();
            let e = check(quote! { struct A { elements: #n } }).err().unwrap();
            assert!(e.contains("1..=4096"), "{e}");
        }
        let e = check(quote! { struct A { elements: 1, rotation: spin_up(6.0, 0.0) } });
        assert!(e.err().unwrap().contains("`ts` must be positive"));
        let e = check(quote! { struct A { elements: 1, rotation: spin_upp(6.0, 1.0) } });
        assert!(e.err().unwrap().contains("did you mean `spin_up`?"));
        let e = check(quote! { struct A { elements: 1, jacobian: analytical } });
        assert!(e.err().unwrap().contains("did you mean `analytic`?"));
        let e = check(quote! { struct A { elements: 1, damping: rayleigh(-1.0, 0.0) } });
        assert!(e.err().unwrap().contains("non-negative"));
        let e = check(quote! { struct A { elements: 1, poisson_ratio: 0.5 } });
        assert!(e.err().unwrap().contains("(-1, 0.5)"));
    }

    #[test]
    fn free_rotation_arguments() {
        let c = check(quote! { struct A { elements: 1,
        rotation: free(hub_inertia = 5.0, torque = my::torque) } });
        match c.ok().unwrap().rotation {
            RotationSpec::Free {
                hub_inertia,
                torque,
            } => {
                assert_eq!(hub_inertia, 5.0);
                assert_eq!(quote!(#torque).to_string(), "my :: torque");
            }
            r => panic!("{r:?}"),
        }
        // A qualified path names a function too.
        let c = check(quote! { struct A { elements: 1,
        rotation: free(torque = <Pd as Law>::torque) } });
        assert!(matches!(
            c.ok().unwrap().rotation,
            RotationSpec::Free { .. }
        ));
        let c = check(quote! { struct A { elements: 1,
        rotation: prescribed(<Spin as Law>::law) } });
        assert!(matches!(
            c.ok().unwrap().rotation,
            RotationSpec::Prescribed(_)
        ));
        // Order is free; the hub inertia defaults to 0 (a massless hub).
        let c = check(quote! { struct A { elements: 1, rotation: free(torque = tau) } });
        assert!(
            matches!(c.ok().unwrap().rotation, RotationSpec::Free { hub_inertia, .. } if hub_inertia == 0.0)
        );
        // (rotation, number of errors, what they say)
        let cases: [(proc_macro2::TokenStream, usize, &[&str]); 9] = [
            (
                quote!(free(hub_inertia = 5.0)),
                1,
                &["`free` needs the hub torque"],
            ),
            (quote!(free()), 1, &["`free` needs the hub torque"]),
            (
                quote!(free(hub_inertia = -1.0, torque = tau)),
                1,
                &["`hub_inertia` must be non-negative (kg m^2), got -1"],
            ),
            (
                quote!(free(hub_inertia = big, torque = tau)),
                1,
                &["`hub_inertia` must be a finite number literal"],
            ),
            (
                quote!(free(hub_inertia = 1.0, torque = tau, damping = 2.0)),
                1,
                &["unknown argument `damping` of `free`"],
            ),
            (
                quote!(free(hub_inerta = 1.0, torque = tau)),
                1,
                &[
                    "unknown argument `hub_inerta`",
                    "did you mean `hub_inertia`?",
                ],
            ),
            (quote!(free(1.0, tau)), 2, &["`free` takes named arguments"]),
            (
                quote!(free(torque = 3.0)),
                1,
                &["`torque` takes the path of a `fn(f64, &[f64]) -> f64`"],
            ),
            (
                quote!(free(torque = a, torque = b)),
                1,
                &["`torque` is given twice"],
            ),
        ];
        for (rot, count, want) in cases {
            let e = check(quote! { struct A { elements: 1, rotation: #rot } })
                .err()
                .unwrap();
            assert_eq!(e.lines().count(), count, "{rot}: {e}");
            for w in want {
                assert!(e.contains(w), "{rot}: {e}");
            }
        }
        let e = check(quote! { struct A { elements: 1, rotation: fre(torque = t) } });
        assert!(e.err().unwrap().contains("did you mean `free`?"));
        let e = check(quote! { struct A { elements: 1, rotation: free } });
        assert!(e
            .err()
            .unwrap()
            .contains("free(hub_inertia = J, torque = path::to::torque_law)"));
    }

    /// Suffixes are named only where a number belongs; elsewhere the setting's own check says
    /// what it takes.
    #[test]
    fn suffixes_only_where_numbers_belong() {
        for (value, want) in [
            (quote!(shear: 1u8), "`shear` must be `true` or `false`"),
            (quote!(jacobian: 2u8), "`jacobian` must be"),
            (quote!(damping: 0.01f64), "`damping` must be"),
            (
                quote!(rotation: spn_up(6.0f32, 15.0)),
                "did you mean `spin_up`?",
            ),
            (
                quote!(damping: raleigh(0.1f32, 0.0)),
                "`damping` must be `none` or `rayleigh(a, b)`",
            ),
            (
                quote!(rotation: prescribed(1u8)),
                "`prescribed` takes the path",
            ),
            (
                quote!(rotation: free(hub_inertia = 2.0f32, torque = tau)),
                "`rotation` takes a literal without a type suffix",
            ),
            (
                quote!(length: 10.0f64),
                "`length` takes a literal without a type suffix",
            ),
            (
                quote!(rotation: spin_up(6.0f32, 15.0)),
                "`rotation` takes a literal without a type suffix",
            ),
        ] {
            let e = check(quote! { struct A { elements: 1, #value } })
                .err()
                .unwrap();
            assert!(e.contains(want), "{value}: {e}");
        }
    }

    /// Literals beyond the range of `f64`, or non-zero ones that round to zero, are named as
    /// such, not as missing numbers or zeros.
    #[test]
    fn literals_out_of_the_f64_range() {
        for (value, want) in [
            (
                quote!(rotation: spin_up(1e400, 15.0)),
                "`ws` is beyond the range of f64",
            ),
            (
                quote!(rotation: spin_up(6.0, 1e-400)),
                "`ts` is not zero but rounds to zero",
            ),
            (
                quote!(damping: rayleigh(1e400, 0.0)),
                "`a` is beyond the range of f64",
            ),
            (
                quote!(length: 1e-400),
                "`length` is not zero but rounds to zero",
            ),
            (
                quote!(rotation: free(hub_inertia = 1e-400, torque = tau)),
                "`hub_inertia` is not zero but rounds to zero",
            ),
        ] {
            let e = check(quote! { struct A { elements: 1, #value } })
                .err()
                .unwrap();
            assert!(e.contains(want), "{value}: {e}");
            assert_eq!(e.lines().count(), 1, "{value}: {e}");
        }
        // Zero itself is zero.
        let c = check(quote! { struct A { elements: 1, hub_radius: 0.0e5 } });
        assert!(c.is_ok());
    }

    /// A misspelt membrane gives its error alone, not also the tension's check against the
    /// membrane the misspelling left in place.
    #[test]
    fn a_refused_setting_is_not_checked_again_across_settings() {
        let e = check(quote! { struct A { elements: 4, geometric_order: full,
        membrane: averagd, tension: linear } })
        .err()
        .unwrap();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains("did you mean `averaged`?"), "{e}");
        // So does a misspelt key.
        let e = check(quote! { struct A { elements: 4, geometric_order: full,
        membrn: averaged, tension: linear } })
        .err()
        .unwrap();
        assert_eq!(e.lines().count(), 1, "{e}");
        // Without the misspelling the check stands, and also where no membrane could make
        // the tension valid (order 1), or where the first of two values stands.
        for settings in [
            quote!(tension: linear),
            quote!(geometric_order: 1, membrane: averagd, tension: linear),
            quote!(membrane: paper, membrane: averaged, tension: linear),
        ] {
            let e = check(quote! { struct A { elements: 4, #settings } })
                .err()
                .unwrap();
            assert!(e.contains("needs the averaged membrane"), "{settings}: {e}");
        }
    }

    /// Derives the assembly does not implement, and names of primitive types, are refused at
    /// their token.
    #[test]
    fn derives_and_names_the_struct_cannot_take() {
        let e = check(quote! { #[derive(Clone, Debug, PartialEq, Hash)] struct A { elements: 1 } })
            .err()
            .unwrap();
        assert_eq!(e.lines().count(), 2, "{e}");
        assert!(e.contains("`PartialEq` cannot be derived here") && e.contains("`Hash`"));
        // Others' derives are theirs to judge.
        let c = check(quote! { #[derive(Clone, Debug, Component)] struct A { elements: 1 } });
        assert!(c.is_ok());
        for name in [quote!(f64), quote!(r#usize), quote!(bool)] {
            let e = check(quote! { struct #name { elements: 1 } })
                .err()
                .unwrap();
            assert!(e.contains("is a primitive type's name"), "{e}");
        }
    }

    #[test]
    fn section_words() {
        let c = check(quote! { struct A { elements: 1 } });
        assert!(!c.ok().unwrap().varying_sections);
        let c = check(quote! { struct A { elements: 1, sections: varying } });
        assert!(c.ok().unwrap().varying_sections);
        let e = check(quote! { struct A { elements: 1, sections: varyng } })
            .err()
            .unwrap();
        assert!(e.contains("did you mean `varying`?"), "{e}");
        assert!(e.contains("`sections` must be `uniform`"), "{e}");
    }

    #[test]
    fn tension_words_and_the_models_that_take_them() {
        let c = check(quote! { struct A { elements: 1 } });
        assert!(!c.ok().unwrap().linear_tension);
        let c = check(quote! {
            struct A { elements: 1, geometric_order: full, membrane: averaged, tension: linear }
        });
        assert!(c.ok().unwrap().linear_tension);
        let c = check(quote! { struct A { elements: 1, tension: mean } });
        assert!(!c.ok().unwrap().linear_tension);
        let e = check(quote! { struct A { elements: 1, tension: linaer } })
            .err()
            .unwrap();
        assert!(e.contains("did you mean `linear`?"), "{e}");
        // The paper's membrane, or a model without the quartic membrane term, has no single
        // axial force per element to correct.
        for decl in [
            quote! { struct A { elements: 1, membrane: paper, tension: linear } },
            quote! { struct A { elements: 1, geometric_order: 1, membrane: averaged, tension: linear } },
        ] {
            let e = check(decl).err().unwrap();
            assert!(
                e.contains("`tension: linear` needs the averaged membrane"),
                "{e}"
            );
        }
    }

    #[test]
    fn membrane_words() {
        let c = check(quote! { struct A { elements: 1 } }).ok().unwrap();
        assert_eq!(c.membrane, MembraneKind::Paper);
        let c = check(quote! { struct A { elements: 1, membrane: averaged } });
        assert_eq!(c.ok().unwrap().membrane, MembraneKind::Averaged);
        let c = check(quote! { struct A { elements: 1, geometric_order: 0, membrane: paper } });
        assert_eq!(c.ok().unwrap().membrane, MembraneKind::Paper);
        let e = check(quote! { struct A { elements: 1, membrane: averagd } })
            .err()
            .unwrap();
        assert!(e.contains("`membrane` must be `paper`"), "{e}");
        assert!(e.contains("did you mean `averaged`?"), "{e}");
        let e = check(quote! { struct A { elements: 1, membrane: true } })
            .err()
            .unwrap();
        assert!(e.contains("`membrane` must be `paper`") && !e.contains("did you mean"));
        let e = check(quote! { struct A { elements: 1, membrn: paper } })
            .err()
            .unwrap();
        assert!(e.contains("did you mean `membrane`?"), "{e}");
    }

    #[test]
    fn errors_point_at_the_offending_token() {
        let src = "struct A {\n    elements: 4,\n    length: -2.0,\n    jacobian: analytc,\n    colour: 3,\n}";
        let input: Input = syn::parse_str(src).unwrap();
        let e = validate(&input.systems[0]).err().unwrap();
        let at: Vec<(usize, usize, String)> = e
            .into_iter()
            .map(|e| {
                let s = e.span().start();
                (s.line, s.column, e.to_string())
            })
            .collect();
        // `-2.0` starts at line 3, column 12; `analytc` at line 4, column 14; `colour` at 5, 4.
        assert_eq!((at[0].0, at[0].1), (3, 12), "{at:?}");
        assert_eq!((at[1].0, at[1].1), (4, 14), "{at:?}");
        assert_eq!((at[2].0, at[2].1), (5, 4), "{at:?}");
        assert!(at[2].2.contains("unknown setting `colour`"));
        let input: Input = syn::parse_str("struct B {\n    shear: true,\n}").unwrap();
        let e = validate(&input.systems[0]).err().unwrap();
        assert_eq!(
            e.span().start().line,
            1,
            "missing elements points at the braces"
        );
    }
}
