//! The syntax of `beam_system!`: one or more struct-like declarations whose fields are
//! `key: value` settings. Values are parsed as Rust expressions and interpreted by
//! [`crate::validate`], which keeps each original node for error spans.
//!
//! ```text
//! input   := system+
//! system  := attribute* visibility "struct" IDENT "{" (setting ("," setting)* ","?)? "}"
//! setting := IDENT ":" expression
//! ```

use proc_macro2::Span;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{braced, Attribute, Expr, Ident, Token, Visibility};

/// One `key: value` setting, as written.
#[derive(Clone)]
pub struct Setting {
    /// The key.
    pub key: Ident,
    /// The value expression.
    pub value: Expr,
}

impl Parse for Setting {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        if let Some(attr) = attrs.first() {
            return Err(syn::Error::new_spanned(
                attr,
                "a setting takes no doc comment or attribute: write `//` comments (a `cfg` \
                 belongs on the `beam_system!` invocation)",
            ));
        }
        let key: Ident = input.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected a setting `key: value`, such as `elements: 4`",
            )
        })?;
        input.parse::<Token![:]>().map_err(|e| {
            syn::Error::new(
                e.span(),
                format!("expected `:` after `{key}`: settings are written `key: value`"),
            )
        })?;
        if let Some(e) = named_arguments(input) {
            return Err(e);
        }
        let value: Expr = input.parse()?;
        Ok(Setting { key, value })
    }
}

/// An error for a free hub whose arguments are written `name: value`, as the settings are
/// (they are `name = value`), at the `:`. syn would take `free(hub_inertia` for the value and
/// report only an unexpected token at the end of the invocation.
fn named_arguments(input: ParseStream) -> Option<syn::Error> {
    use proc_macro2::{Delimiter, Spacing, TokenTree};
    let fork = input.fork();
    match fork.parse::<TokenTree>() {
        Ok(TokenTree::Ident(name)) if name == "free" => {}
        _ => return None,
    }
    let Ok(TokenTree::Group(args)) = fork.parse::<TokenTree>() else {
        return None;
    };
    if args.delimiter() != Delimiter::Parenthesis {
        return None;
    }
    let tokens: Vec<TokenTree> = args.stream().into_iter().collect();
    tokens
        .windows(2)
        .find_map(|pair| match (&pair[0], &pair[1]) {
            // A lone `:`, not the first of a path's `::`.
            (TokenTree::Ident(arg), TokenTree::Punct(colon))
                if colon.as_char() == ':' && colon.spacing() == Spacing::Alone =>
            {
                Some(syn::Error::new(
                    colon.span(),
                    format!(
                        "the arguments of `free` are written `name = value`: `{arg} = ..`, as in \
                     `free(hub_inertia = 2.5, torque = law)`"
                    ),
                ))
            }
            _ => None,
        })
}

/// One declared system, as written.
#[derive(Clone)]
pub struct SystemDecl {
    /// Outer attributes and doc comments, passed through to the generated type.
    pub attrs: Vec<Attribute>,
    /// Visibility of the generated type.
    pub vis: Visibility,
    /// Name of the generated type.
    pub ident: Ident,
    /// Span of the braces, for errors about missing settings.
    pub brace_span: Span,
    /// The settings in order (none when they do not parse).
    pub settings: Vec<Setting>,
    /// The error of settings that do not parse. The declaration's name is known all the same,
    /// so the expansion still gives it a stand-in type and reports only this error for it,
    /// and the other declarations of the invocation are expanded as usual.
    pub syntax_error: Option<syn::Error>,
    /// Whether the braces say `rotation: free`, read from the tokens alone, so that a
    /// declaration whose settings do not parse still gets the free-hub stand-in.
    pub free_hub: bool,
}

impl Parse for SystemDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![struct]>().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected `struct Name { elements: .., .. }` in beam_system!",
            )
        })?;
        let ident: Ident = input.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "expected the name of the system after `struct`, as in `struct Blade { elements: 4 }`",
            )
        })?;
        // Only a plain struct with braces declares a system: say so for the other forms.
        let tuple = input.peek(syn::token::Paren);
        let form = if input.peek(Token![<]) {
            Some("generics are not supported")
        } else if tuple {
            Some("a tuple struct does not declare a system")
        } else if input.peek(Token![;]) {
            Some("a unit struct does not declare a system")
        } else if input.peek(Token![where]) {
            Some("a where clause is not supported")
        } else if !input.peek(syn::token::Brace) {
            Some("the settings follow the name in braces")
        } else {
            None
        };
        if let Some(form) = form {
            let error = syn::Error::new(
                input.span(),
                format!("{form}: write `struct {ident} {{ elements: 4, .. }}`"),
            );
            // The rest of this declaration, so that the others are expanded and this one gets
            // its stand-in, as for an error in the braces: up to its braces outside the angle
            // brackets (generics, whose defaults may be braced consts), or its parentheses and
            // a `;` if one follows (a tuple struct), or its `;`.
            let (brace_span, free_hub) = input.step(|cursor| {
                use proc_macro2::{Delimiter, Spacing, TokenTree};
                let mut rest = *cursor;
                let mut depth = 0usize;
                let mut arrow = false;
                while let Some((tt, next)) = rest.token_tree() {
                    rest = next;
                    let after_dash = std::mem::take(&mut arrow);
                    match &tt {
                        TokenTree::Punct(p) if p.as_char() == '<' => depth += 1,
                        // The `>` of `->` closes no bracket.
                        TokenTree::Punct(p) if p.as_char() == '>' && !after_dash => {
                            depth = depth.saturating_sub(1)
                        }
                        TokenTree::Punct(p) if p.as_char() == '-' => {
                            arrow = p.spacing() == Spacing::Joint
                        }
                        TokenTree::Group(g) if g.delimiter() == Delimiter::Brace && depth == 0 => {
                            return Ok(((g.span(), says_free_hub(g.stream())), rest));
                        }
                        TokenTree::Group(g) if tuple && g.delimiter() == Delimiter::Parenthesis => {
                            if let Some((TokenTree::Punct(p), after)) = rest.token_tree() {
                                if p.as_char() == ';' {
                                    return Ok(((g.span(), false), after));
                                }
                            }
                            return Ok(((g.span(), false), rest));
                        }
                        TokenTree::Punct(p) if p.as_char() == ';' => {
                            return Ok(((p.span(), false), rest));
                        }
                        _ => {}
                    }
                }
                Ok(((Span::call_site(), false), rest))
            })?;
            return Ok(SystemDecl {
                attrs,
                vis,
                ident,
                brace_span,
                settings: Vec::new(),
                syntax_error: Some(error),
                free_hub,
            });
        }
        let content;
        let brace = braced!(content in input);
        let free_hub = says_free_hub(content.fork().parse()?);
        let (settings, syntax_error) =
            match Punctuated::<Setting, Token![,]>::parse_terminated(&content) {
                Ok(s) => (s.into_iter().collect(), None),
                Err(e) => {
                    // Consume what is left of the braces: unparsed tokens would otherwise fail
                    // the whole input with a vaguer error.
                    content.step(|cursor| {
                        let mut rest = *cursor;
                        while let Some((_, next)) = rest.token_tree() {
                            rest = next;
                        }
                        Ok(((), rest))
                    })?;
                    (Vec::new(), Some(e))
                }
            };
        Ok(SystemDecl {
            attrs,
            vis,
            ident,
            brace_span: brace.span.join(),
            settings,
            syntax_error,
            free_hub,
        })
    }
}

/// Whether `tokens` hold `rotation : free` in a row.
fn says_free_hub(tokens: proc_macro2::TokenStream) -> bool {
    use proc_macro2::TokenTree;
    let tokens: Vec<TokenTree> = tokens.into_iter().collect();
    tokens.windows(3).any(|w| match w {
        [TokenTree::Ident(key), TokenTree::Punct(colon), TokenTree::Ident(law)] => {
            key == "rotation" && colon.as_char() == ':' && law == "free"
        }
        _ => false,
    })
}

/// The whole macro input: one or more systems.
pub struct Input {
    /// The systems in order.
    pub systems: Vec<SystemDecl>,
    /// What could not be read as a declaration between them (a stray `;`, an `enum`): one
    /// error each, the declarations around them kept.
    pub errors: Vec<syn::Error>,
}

impl Parse for Input {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut systems = Vec::new();
        let mut errors = Vec::new();
        while !input.is_empty() {
            let fork = input.fork();
            match fork.parse::<SystemDecl>() {
                Ok(decl) => {
                    syn::parse::discouraged::Speculative::advance_to(input, &fork);
                    systems.push(decl);
                }
                Err(e) => {
                    errors.push(e);
                    skip_to_next_declaration(input)?;
                }
            }
        }
        if systems.is_empty() {
            let mut error = syn::Error::new(
                Span::call_site(),
                "beam_system! expects at least one `struct Name { elements: .. }`",
            );
            if let Some(first) = errors.into_iter().reduce(|mut a, b| {
                a.combine(b);
                a
            }) {
                error = first;
            }
            return Err(error);
        }
        Ok(Input { systems, errors })
    }
}

/// Skips the item that failed to parse, its own attributes and visibility first, then at
/// least one token, up to the start of what may be the next declaration: an attribute's `#`,
/// a visibility's `pub` or `struct`.
fn skip_to_next_declaration(input: ParseStream) -> syn::Result<()> {
    use proc_macro2::{Delimiter, TokenTree};
    input.step(|cursor| {
        let mut rest = *cursor;
        // The item's outer attributes, `#[..]`, and its visibility, `pub` or `pub(..)`.
        loop {
            match rest.token_tree() {
                Some((TokenTree::Punct(p), next)) if p.as_char() == '#' => {
                    match next.token_tree() {
                        Some((TokenTree::Group(g), after))
                            if g.delimiter() == Delimiter::Bracket =>
                        {
                            rest = after
                        }
                        _ => break,
                    }
                }
                Some((TokenTree::Ident(i), next)) if i == "pub" => {
                    rest = match next.token_tree() {
                        Some((TokenTree::Group(g), after))
                            if g.delimiter() == Delimiter::Parenthesis =>
                        {
                            after
                        }
                        _ => next,
                    };
                    break;
                }
                _ => break,
            }
        }
        let mut first = true;
        while let Some((tt, next)) = rest.token_tree() {
            let starts = match &tt {
                TokenTree::Punct(p) => p.as_char() == '#',
                TokenTree::Ident(i) => i == "pub" || i == "struct",
                _ => false,
            };
            if starts && !first {
                break;
            }
            first = false;
            rest = next;
        }
        Ok(((), rest))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use quote::quote;

    #[test]
    fn parses_several_systems_with_attributes() {
        let input: Input = syn::parse2(quote! {
            /// Doc.
            pub struct A { elements: 4, rotation: spin_up(6.0, 15.0), }
            struct B { elements: 2 }
        })
        .unwrap();
        assert_eq!(input.systems.len(), 2);
        assert_eq!(input.systems[0].attrs.len(), 1);
        assert_eq!(input.systems[0].settings.len(), 2);
        assert_eq!(input.systems[1].ident, "B");
    }

    #[test]
    fn tokens_between_declarations_leave_them_whole() {
        let input: Input = syn::parse2(quote! {
            struct A { elements: 4 };
            /// An enum with attributes,
            #[doc = "one error"]
            pub(crate) enum E { elements: 1 }
            #[doc = "B"] struct B { elements: 2 },
        })
        .unwrap();
        let names: Vec<String> = input.systems.iter().map(|d| d.ident.to_string()).collect();
        assert_eq!(names, ["A", "B"]);
        assert_eq!(input.systems[1].attrs.len(), 1);
        assert_eq!(input.errors.len(), 3, "`;`, the enum and the trailing `,`");
    }

    #[test]
    fn rejects_non_struct_items() {
        let e = syn::parse2::<Input>(quote! { enum A { } }).err().unwrap();
        assert!(e.to_string().contains("expected `struct Name"));
    }
}
