//! Names a generated C identifier must not take.
//!
//! - Keywords of C99 (ISO/IEC 9899:1999 §6.4.1), C11 (ISO/IEC 9899:2011 §6.4.1)
//!   and C23 (ISO/IEC 9899:2024 §6.4.1), and of C++ (ISO/IEC 14882:2020
//!   [lex.key], [lex.name] alternative tokens), since the header is meant to be
//!   included from C++ too.
//! - Identifiers of `<math.h>` (C99 §7.12, every function in its `f` and `l`
//!   variants, and its macros), which the source includes, plus common POSIX
//!   additions (`M_PI`, `j0`, `y1`, …) and a few names every C program sees
//!   (`NULL`, `errno`, `main`, `assert`).
//! - Reserved patterns (C99 §7.1.3 and the future library directions §7.26):
//!   a leading underscore, a double underscore anywhere (reserved in C++),
//!   `E[0-9A-Z]…`, `is[a-z]…`, `to[a-z]…`, `str[a-z]…`, `mem[a-z]…`, `wcs[a-z]…`,
//!   `SIG[A-Z_]…`, `LC_[A-Z]…`, `PRI[a-zX]…`, `SCN[a-zX]…`, `FE_[A-Z]…`,
//!   `FP_[A-Z]…`, `int…_t`, `uint…_t`, and names ending in `_t` (POSIX).

/// C and C++ keywords.
pub const KEYWORDS: &[&str] = &[
    // C99
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "_Bool",
    "_Complex",
    "_Imaginary",
    // C11
    "_Alignas",
    "_Alignof",
    "_Atomic",
    "_Generic",
    "_Noreturn",
    "_Static_assert",
    "_Thread_local",
    // C23
    "alignas",
    "alignof",
    "bool",
    "constexpr",
    "false",
    "nullptr",
    "static_assert",
    "thread_local",
    "true",
    "typeof",
    "typeof_unqual",
    "_BitInt",
    "_Decimal128",
    "_Decimal32",
    "_Decimal64",
    // C++
    "and",
    "and_eq",
    "asm",
    "bitand",
    "bitor",
    "catch",
    "char8_t",
    "char16_t",
    "char32_t",
    "class",
    "co_await",
    "co_return",
    "co_yield",
    "compl",
    "concept",
    "consteval",
    "constinit",
    "const_cast",
    "decltype",
    "delete",
    "dynamic_cast",
    "explicit",
    "export",
    "friend",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "not",
    "not_eq",
    "operator",
    "or",
    "or_eq",
    "private",
    "protected",
    "public",
    "reinterpret_cast",
    "requires",
    "static_cast",
    "template",
    "this",
    "throw",
    "try",
    "typeid",
    "typename",
    "using",
    "virtual",
    "wchar_t",
    "xor",
    "xor_eq",
    "final",
    "override",
    "import",
    "module",
];

/// `<math.h>` functions; each is reserved with and without the `f` and `l` suffixes.
pub const MATH_FUNCTIONS: &[&str] = &[
    "acos",
    "asin",
    "atan",
    "atan2",
    "cos",
    "sin",
    "tan",
    "acosh",
    "asinh",
    "atanh",
    "cosh",
    "sinh",
    "tanh",
    "exp",
    "exp2",
    "expm1",
    "frexp",
    "ilogb",
    "ldexp",
    "log",
    "log10",
    "log1p",
    "log2",
    "logb",
    "modf",
    "scalbn",
    "scalbln",
    "cbrt",
    "fabs",
    "hypot",
    "pow",
    "sqrt",
    "erf",
    "erfc",
    "lgamma",
    "tgamma",
    "ceil",
    "floor",
    "nearbyint",
    "rint",
    "lrint",
    "llrint",
    "round",
    "lround",
    "llround",
    "trunc",
    "fmod",
    "remainder",
    "remquo",
    "copysign",
    "nan",
    "nextafter",
    "nexttoward",
    "fdim",
    "fmax",
    "fmin",
    "fma",
    "j0",
    "j1",
    "jn",
    "y0",
    "y1",
    "yn",
    "gamma",
    "drem",
    "finite",
    "significand",
    "sincos",
    "exp10",
    "pow10",
];

/// Other names a translation unit including `<math.h>` may see.
pub const OTHER_NAMES: &[&str] = &[
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "INFINITY",
    "NAN",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
    "fpclassify",
    "isfinite",
    "isinf",
    "isnan",
    "isnormal",
    "signbit",
    "isgreater",
    "isgreaterequal",
    "isless",
    "islessequal",
    "islessgreater",
    "isunordered",
    "float_t",
    "double_t",
    "signgam",
    "M_E",
    "M_LOG2E",
    "M_LOG10E",
    "M_LN2",
    "M_LN10",
    "M_PI",
    "M_PI_2",
    "M_PI_4",
    "M_1_PI",
    "M_2_PI",
    "M_2_SQRTPI",
    "M_SQRT2",
    "M_SQRT1_2",
    "NULL",
    "errno",
    "main",
    "assert",
    "offsetof",
    "EOF",
    "stdin",
    "stdout",
    "stderr",
    "abs",
    "exit",
    "free",
    "malloc",
    "memcpy",
    "memset",
    "printf",
];

/// Whether a name is reserved in generated C (see the module documentation).
pub fn is_reserved(name: &str) -> bool {
    if KEYWORDS.contains(&name) || OTHER_NAMES.contains(&name) {
        return true;
    }
    let base = name
        .strip_suffix('f')
        .or_else(|| name.strip_suffix('l'))
        .filter(|b| MATH_FUNCTIONS.contains(b));
    if MATH_FUNCTIONS.contains(&name) || base.is_some() {
        return true;
    }
    reserved_pattern(name)
}

fn reserved_pattern(name: &str) -> bool {
    let b = name.as_bytes();
    let at = |i: usize| b.get(i).copied().unwrap_or(0);
    let lower = |c: u8| c.is_ascii_lowercase();
    let upper = |c: u8| c.is_ascii_uppercase();
    if name.starts_with('_') || name.contains("__") || name.ends_with("_t") {
        return true;
    }
    if at(0) == b'E' && (at(1).is_ascii_digit() || upper(at(1))) {
        return true;
    }
    for p in ["is", "to"] {
        if name.starts_with(p) && lower(at(2)) {
            return true;
        }
    }
    for p in ["str", "mem", "wcs"] {
        if name.starts_with(p) && lower(at(3)) {
            return true;
        }
    }
    if name.starts_with("SIG") && (upper(at(3)) || at(3) == b'_') {
        return true;
    }
    for p in ["LC_", "FE_", "FP_"] {
        if name.starts_with(p) && upper(at(3)) {
            return true;
        }
    }
    for p in ["PRI", "SCN"] {
        if name.starts_with(p) && (lower(at(3)) || at(3) == b'X') {
            return true;
        }
    }
    false
}
