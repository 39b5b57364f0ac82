//! Names a generated Rust identifier must not take.
//!
//! - Strict and reserved keywords of every edition (The Rust Reference,
//!   "Keywords": strict keywords, reserved keywords, with `async`, `await`,
//!   `dyn`, `try` (2018) and `gen` (2024)), and the weak keywords `union`,
//!   `macro_rules`, `raw` and `safe`. The generated code never uses raw
//!   identifiers (`r#fn`), because `crate`, `self`, `super` and `Self` cannot be
//!   raw: every reserved name gets the namer's `r_` prefix instead.
//! - The primitive types (`f64`, `f32`, `usize`, `str`, …) and the crate roots
//!   the generated code names (`core`, `std`, `libm`), so that no parameter or
//!   function shadows what the code refers to.
//! - The module's own items `DOF` and `JOINT_NAMES`.
//! - A lone `_` and names starting with `_` are never produced by the mangler.

/// Rust keywords (strict, reserved and weak) of editions 2015 to 2024.
pub const KEYWORDS: &[&str] = &[
    // strict
    "as",
    "break",
    "const",
    "continue",
    "crate",
    "else",
    "enum",
    "extern",
    "false",
    "fn",
    "for",
    "if",
    "impl",
    "in",
    "let",
    "loop",
    "match",
    "mod",
    "move",
    "mut",
    "pub",
    "ref",
    "return",
    "self",
    "Self",
    "static",
    "struct",
    "super",
    "trait",
    "true",
    "type",
    "unsafe",
    "use",
    "where",
    "while",
    "async",
    "await",
    "dyn",
    // reserved
    "abstract",
    "become",
    "box",
    "do",
    "final",
    "macro",
    "override",
    "priv",
    "typeof",
    "unsized",
    "virtual",
    "yield",
    "try",
    "gen",
    // weak
    "union",
    "macro_rules",
    "raw",
    "safe",
];

/// Names the generated code itself refers to.
pub const USED: &[&str] = &[
    "f32",
    "f64",
    "i8",
    "i16",
    "i32",
    "i64",
    "i128",
    "isize",
    "u8",
    "u16",
    "u32",
    "u64",
    "u128",
    "usize",
    "bool",
    "char",
    "str",
    "core",
    "std",
    "alloc",
    "libm",
    "DOF",
    "JOINT_NAMES",
];

/// Whether `name` must not be used as an identifier in generated Rust.
pub fn is_reserved(name: &str) -> bool {
    name.starts_with('_') || KEYWORDS.contains(&name) || USED.contains(&name)
}

#[cfg(test)]
mod tests {
    use super::is_reserved;

    #[test]
    fn keywords_and_used_names_are_reserved() {
        for name in [
            "fn", "loop", "type", "self", "Self", "crate", "super", "gen", "f64", "libm",
        ] {
            assert!(is_reserved(name), "{name}");
        }
        for name in ["q", "tau", "fk_tool", "selfish", "types"] {
            assert!(!is_reserved(name), "{name}");
        }
    }
}
