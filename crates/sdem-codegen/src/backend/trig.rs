//! Batched sine and cosine for generated code ([`Trig::Inline`]).
//!
//! A generated function needs `sin` and `cos` of a few angles (one pair per
//! revolute joint). With [`Trig::Inline`] it gathers those angles into an array
//! at its top and calls a helper, written once per file, that computes both
//! functions of [`LANES`] angles in one branch-free loop a C or Rust compiler
//! vectorises; the rest of the function then reads the results. The helper, for
//! each angle `x`:
//!
//! 1. `k = round(x·2/π)`: `y = x·(2/π) + (1.5·2⁵² + 2³⁰)` rounds to an integer,
//!    whose low 31 bits are `2³⁰ + k` (so `k mod 4` is in the low two bits);
//! 2. `r = x − k·π/2`, with π/2 = P1 + P2 + P3 in parts of 33, 33 and 53 bits:
//!    `k·P1`, `k·P2` and `x − k·P1` are exact for `|k| < 2²⁰`, the rounding error
//!    of subtracting `k·P2` is kept (TwoSum) and `k·P3` is folded into it, so
//!    `r = h + l` to about 2⁻¹⁰⁰ relative;
//! 3. Taylor polynomials of `sin` (to `r¹⁷`) and `cos` (to `r¹⁶`) on
//!    `|r| ≤ π/4` (truncation below 2⁻⁶⁰), with the rounding of `1 − r²/2` and the
//!    low part `l` compensated;
//! 4. the quadrant `k mod 4` swaps and negates the two by bit operations.
//!
//! Angles with `|x| > LIMIT`, NaN and ±∞ go, after the loop, to `sin` and `cos`
//! of the language's maths library. [`sincos`] is the same algorithm in Rust,
//! operation for operation (the generated Rust computes exactly its values);
//! the tests check it, and the generated C, against the system's `sin`/`cos`:
//! at most 1 ulp apart, at dense samples, next to every multiple of π/4 up to
//! `LIMIT`, and at the edge cases. f32 code and [`Trig::Libm`] call the maths
//! library for every angle, as before.

use crate::ir::{Expr, Handle, Program};

/// How generated code computes `sin` and `cos`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Trig {
    /// f64: all angles of a function at once, by the batched helper of this module
    /// (within 1 ulp of the maths library); f32: the maths library.
    #[default]
    Inline,
    /// Every `sin` and `cos` a call to the language's maths library.
    Libm,
}

impl std::str::FromStr for Trig {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "inline" => Ok(Trig::Inline),
            "libm" => Ok(Trig::Libm),
            other => Err(format!("unknown trig mode {other:?} (inline, libm)")),
        }
    }
}

/// Angles per helper call (the arrays of a function are padded with zeros).
pub const LANES: usize = 8;

/// The largest `|x|` the helper reduces itself; beyond, the maths library.
pub const LIMIT: f64 = 65536.0;

/// 2/π.
pub const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// 1.5·2⁵² + 2³⁰: adding it rounds to an integer and leaves `2³⁰ + k` in the low bits.
pub const ROUND: f64 = 6_755_400_514_797_568.0;
/// 2³⁰, the offset of `k` in those bits.
pub const OFFSET: f64 = 1_073_741_824.0;
/// π/2 to 33 bits.
pub const PIO2_1: f64 = 1.570_796_326_734_125_6;
/// The next 33 bits of π/2.
pub const PIO2_2: f64 = 6.077_100_506_303_966e-11;
/// The 53 bits after those.
pub const PIO2_3: f64 = 2.022_266_248_795_950_6e-21;

/// `(-1)^j / (2j+1)!` for j = 1..=8: the Taylor coefficients of `sin r / r − 1`
/// in powers of `r²`.
pub const SIN: [f64; 8] = taylor(3);
/// `(-1)^j / (2j)!` for j = 2..=8: those of `(cos r − 1 + r²/2) / r⁴`, in `r²`.
pub const COS: [f64; 7] = {
    let c = taylor(4);
    [c[0], c[1], c[2], c[3], c[4], c[5], c[6]]
};

/// `(-1)^⌊n/2⌋ / n!` for n = first, first + 2, …, first + 14.
const fn taylor(first: u64) -> [f64; 8] {
    let mut out = [0.0; 8];
    let mut j = 0;
    while j < 8 {
        let n = first + 2 * j as u64;
        let mut f = 1u64;
        let mut m = 2;
        while m <= n {
            f *= m;
            m += 1;
        }
        // n! < 2^53 for n <= 18: exact, and 1/n! correctly rounded.
        let sign = if (n / 2) % 2 == 1 { -1.0 } else { 1.0 };
        out[j as usize] = sign / f as f64;
        j += 1;
    }
    out
}

/// `sin x` and `cos x` exactly as the generated helper computes them: within
/// 1 ulp of the maths library for `|x| <= LIMIT`, the maths library beyond (and
/// for NaN and ±∞).
///
/// ```
/// use sdem_codegen::backend::trig::sincos;
/// let (s, c) = sincos(1.0);
/// assert!((s - 1f64.sin()).abs() <= f64::EPSILON);
/// assert!((c - 1f64.cos()).abs() <= f64::EPSILON);
/// ```
pub fn sincos(x: f64) -> (f64, f64) {
    if !(-LIMIT..=LIMIT).contains(&x) {
        return (x.sin(), x.cos());
    }
    let y = x * TWO_OVER_PI + ROUND;
    let b = y.to_bits();
    let k = f64::from((b & 0x7fff_ffff) as i32) - OFFSET;
    let t = x - k * PIO2_1;
    let a = k * PIO2_2;
    let h = t - a;
    let e = h - t;
    let l = ((t - (h - e)) + (-a - e)) - k * PIO2_3;
    let z = h * h;
    let z2 = z * z;
    let z4 = z2 * z2;
    let (s0, s1) = (SIN[0] + z * SIN[1], SIN[2] + z * SIN[3]);
    let (s2, s3) = (SIN[4] + z * SIN[5], SIN[6] + z * SIN[7]);
    let ps = (s0 + z2 * s1) + z4 * (s2 + z2 * s3);
    let ps = h + (l + h * z * ps);
    let (c0, c1, c2) = (
        COS[0] + z * COS[1],
        COS[2] + z * COS[3],
        COS[4] + z * COS[5],
    );
    let pc = (c0 + z2 * c1) + z4 * (c2 + z2 * COS[6]);
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let pc = w + (((1.0 - w) - hz) + (z2 * pc - h * l));
    let (bs, bc) = (ps.to_bits(), pc.to_bits());
    let odd = 0u64.wrapping_sub(b & 1);
    let s = ((bs & !odd) | (bc & odd)) ^ ((b & 2) << 62);
    let c = ((bc & !odd) | (bs & odd)) ^ ((b.wrapping_add(1) & 2) << 62);
    (f64::from_bits(s), f64::from_bits(c))
}

/// The polynomial steps shared by the C and Rust helpers, as `name = value` pairs in
/// order (Estrin's scheme: a shorter dependency chain than Horner's), each constant
/// through `lit`; the reference [`sincos`] does the same operations. With `fma`
/// (the name of a multiply-add `fma(a, b, c) = a·b + c`), products and sums go
/// through it.
fn polynomial_steps(
    lit: &impl Fn(f64) -> String,
    fma: Option<&str>,
) -> Vec<(&'static str, String)> {
    let madd = |a: &str, b: &str, c: &str| match fma {
        Some(m) => format!("{m}({a}, {b}, {c})"),
        None => format!("{c} + {a} * {b}"),
    };
    let pair = |c: &[f64], i: usize| madd("z", &lit(c[i + 1]), &lit(c[i]));
    let (ps, pc, tail) = match fma {
        Some(m) => (
            format!("{m}(z4, {m}(z2, s3, s2), {m}(z2, s1, s0))"),
            format!("{m}(z4, {m}(z2, {}, c2), {m}(z2, c1, c0))", lit(COS[6])),
            (
                format!("h + {m}(h * z, ps, l)"),
                format!("w + (((1.0 - w) - hz) + {m}(z2, pc, -(h * l)))"),
            ),
        ),
        None => (
            "(s0 + z2 * s1) + z4 * (s2 + z2 * s3)".to_string(),
            format!("(c0 + z2 * c1) + z4 * (c2 + z2 * {})", lit(COS[6])),
            (
                "h + (l + h * z * ps)".to_string(),
                "w + (((1.0 - w) - hz) + (z2 * pc - h * l))".to_string(),
            ),
        ),
    };
    vec![
        ("z2", "z * z".into()),
        ("z4", "z2 * z2".into()),
        ("s0", pair(&SIN, 0)),
        ("s1", pair(&SIN, 2)),
        ("s2", pair(&SIN, 4)),
        ("s3", pair(&SIN, 6)),
        ("ps", ps),
        ("ps", tail.0),
        ("c0", pair(&COS, 0)),
        ("c1", pair(&COS, 2)),
        ("c2", pair(&COS, 4)),
        ("pc", pc),
        ("hz", "0.5 * z".into()),
        ("w", "1.0 - hz".into()),
        ("pc", tail.1),
    ]
}

/// Where the angles of one function go: which `Sin`/`Cos` operands take which
/// lane, and which expressions must be computed before the helper runs.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Plan {
    /// The angles, one per lane, in arena order.
    pub angles: Vec<Handle<Expr>>,
    /// For each expression, its lane if it is one of `angles`.
    pub lane: Vec<Option<usize>>,
    /// For each expression, whether an angle depends on it (it is emitted first).
    pub early: Vec<bool>,
}

impl Plan {
    /// The lanes of `p` (its live `Sin`/`Cos` whose operand depends on no other
    /// `Sin`/`Cos`), or `None` when it has none.
    pub fn of(p: &Program, live: &[bool]) -> Option<Plan> {
        let n = p.exprs.len();
        let mut trig_below = vec![false; n];
        let mut lane = vec![None; n];
        let mut angles = Vec::new();
        for (h, e) in p.exprs.iter() {
            let i = h.index();
            trig_below[i] = e.operands().any(|o| trig_below[o.index()])
                || matches!(e, Expr::Sin(_) | Expr::Cos(_));
            if let (true, Expr::Sin(x) | Expr::Cos(x)) = (live[i], e) {
                let x = *x;
                if !trig_below[x.index()] && lane[x.index()].is_none() {
                    lane[x.index()] = Some(angles.len());
                    angles.push(x);
                }
            }
        }
        if angles.is_empty() {
            return None;
        }
        let mut early = vec![false; n];
        for &a in &angles {
            early[a.index()] = true;
        }
        for i in (0..n).rev() {
            if early[i] {
                for o in p.exprs[Handle::new(i)].operands() {
                    early[o.index()] = true;
                }
            }
        }
        Some(Plan {
            angles,
            lane,
            early,
        })
    }

    /// The padded length of the angle arrays.
    pub fn len(&self) -> usize {
        self.angles.len().div_ceil(LANES) * LANES
    }

    /// The lane holding `sin`/`cos` of `e`'s operand, for `e` a batched `Sin`/`Cos`.
    pub fn lane_of(&self, e: &Expr) -> Option<usize> {
        match e {
            Expr::Sin(x) | Expr::Cos(x) => self.lane[x.index()],
            _ => None,
        }
    }
}

/// The C helper `static void NAME(const double *x, double *s, double *c)` for
/// [`LANES`] angles (needs `<math.h>`, `<stdint.h>` and `<string.h>`).
/// Products and sums go through the multiply-add macro `fma` (`fma` or `a*b + c`).
pub(crate) fn c_helper(name: &str, fma: &str) -> String {
    let lit = |c: f64| {
        let t = format!("{c:?}");
        if t.starts_with('-') {
            format!("({t})")
        } else {
            t
        }
    };
    let mut s = String::new();
    s.push_str(&format!(
        "/* sin and cos of the {LANES} angles x, into s and c: k = round(x * 2/pi), r = x - k*pi/2\n\
         \x20* with pi/2 in three parts, Taylor polynomials on [-pi/4, pi/4], the quadrant k mod 4\n\
         \x20* chosen by bit operations (a loop compilers vectorise); within 1 ulp of sin and cos for\n\
         \x20* |x| <= {LIMIT:?}, and sin and cos of <math.h> for the others (and NaN, inf). */\n"
    ));
    s.push_str(&format!(
        "static void {name}(const double *restrict x, double *restrict s, double *restrict c)\n{{\n"
    ));
    s.push_str("    int i;\n");
    s.push_str(&format!("    for (i = 0; i < {LANES}; i++) {{\n"));
    let mut body = vec![
        "const double v = x[i];".to_string(),
        format!("const double y = {fma}(v, {TWO_OVER_PI:?}, {ROUND:?});"),
        "uint64_t b, bs, bc, os, oc;".into(),
        "double ps, pc;".into(),
        "memcpy(&b, &y, sizeof b);".into(),
        format!("const double k = (double)(int32_t)(b & 0x7fffffffu) - {OFFSET:?};"),
        format!("const double t = {fma}(-k, {PIO2_1:?}, v);"),
        format!("const double a = k * {PIO2_2:?};"),
        "const double h = t - a;".into(),
        "const double e = h - t;".into(),
        format!("const double l = {fma}(-k, {PIO2_3:?}, (t - (h - e)) + (-a - e));"),
        "const double z = h * h;".into(),
    ];
    for (name, value) in polynomial_steps(&lit, Some(fma)) {
        if name == "ps" || name == "pc" {
            body.push(format!("{name} = {value};"));
        } else {
            body.push(format!("const double {name} = {value};"));
        }
    }
    body.extend([
        "memcpy(&bs, &ps, sizeof bs);".into(),
        "memcpy(&bc, &pc, sizeof bc);".into(),
        "const uint64_t odd = (uint64_t)0 - (b & 1u);".into(),
        "os = ((bs & ~odd) | (bc & odd)) ^ ((b & 2u) << 62);".into(),
        "oc = ((bc & ~odd) | (bs & odd)) ^ (((b + 1u) & 2u) << 62);".into(),
        "memcpy(&s[i], &os, sizeof os);".into(),
        "memcpy(&c[i], &oc, sizeof oc);".into(),
    ]);
    for line in body {
        s.push_str(&format!("        {line}\n"));
    }
    s.push_str("    }\n");
    s.push_str(&format!("    for (i = 0; i < {LANES}; i++) {{\n"));
    s.push_str(&format!("        if (!(fabs(x[i]) <= {LIMIT:?})) {{\n"));
    s.push_str(
        "            s[i] = sin(x[i]);\n            c[i] = cos(x[i]);\n        }\n    }\n}\n",
    );
    s
}

/// The Rust helper `fn NAME(x: &[f64; LANES], s: &mut [f64; LANES], c: &mut [f64; LANES])`,
/// laid out as rustfmt lays it out; `math` is the path of `sin`/`cos` (`f64::` or `libm::`),
/// applied as `{math}sin(v)`.
pub(crate) fn rust_helper(name: &str, math: &str) -> String {
    let lit = |c: f64| format!("{c:?}");
    let mut lines = vec![
        format!(
            "/// `sin` and `cos` of the {LANES} angles `x`, into `s` and `c`: k = round(x * 2/pi),"
        ),
        "/// r = x - k*pi/2 with pi/2 in three parts, Taylor polynomials on [-pi/4, pi/4], the"
            .to_string(),
        "/// quadrant k mod 4 chosen by bit operations (a loop compilers vectorise); within 1 ulp"
            .into(),
        format!(
            "/// of `sin` and `cos` for |x| <= {LIMIT:?}, which compute the others (and NaN, inf)."
        ),
        format!("fn {name}(x: &[f64; {LANES}], s: &mut [f64; {LANES}], c: &mut [f64; {LANES}]) {{"),
        "    for ((&v, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {".into(),
    ];
    let mut body = vec![
        format!("let y = v * core::f64::consts::FRAC_2_PI + {ROUND:?};"),
        "let b = y.to_bits();".to_string(),
        format!("let k = f64::from((b & 0x7fff_ffff) as i32) - {OFFSET:?};"),
        format!("let t = v - k * {PIO2_1:?};"),
        format!("let a = k * {PIO2_2:?};"),
        "let h = t - a;".into(),
        "let e = h - t;".into(),
        format!("let l = ((t - (h - e)) + (-a - e)) - k * {PIO2_3:?};"),
        "let z = h * h;".into(),
    ];
    body.extend(
        polynomial_steps(&lit, None)
            .into_iter()
            .map(|(name, value)| format!("let {name} = {value};")),
    );
    body.extend([
        "let (bs, bc) = (ps.to_bits(), pc.to_bits());".into(),
        "let odd = 0u64.wrapping_sub(b & 1);".into(),
        "*s = f64::from_bits(((bs & !odd) | (bc & odd)) ^ ((b & 2) << 62));".into(),
        "*c = f64::from_bits(((bc & !odd) | (bs & odd)) ^ ((b.wrapping_add(1) & 2) << 62));".into(),
    ]);
    lines.extend(body.into_iter().map(|l| format!("        {l}")));
    lines.extend([
        "    }".to_string(),
        "    for ((&v, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {".into(),
        format!("        if !(-{LIMIT:?}..={LIMIT:?}).contains(&v) {{"),
        format!("            *s = {math}sin(v);"),
        format!("            *c = {math}cos(v);"),
        "        }".into(),
        "    }".into(),
        "}".into(),
    ]);
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coefficients_are_the_taylor_series() {
        assert_eq!(SIN[0], -1.0 / 6.0);
        assert_eq!(SIN[1], 1.0 / 120.0);
        assert_eq!(SIN[7], 1.0 / 355_687_428_096_000.0);
        assert_eq!(COS[0], 1.0 / 24.0);
        assert_eq!(COS[1], -1.0 / 720.0);
        assert_eq!(COS[6], 1.0 / 20_922_789_888_000.0);
    }

    #[test]
    fn the_parts_of_pi_over_2_are_short_enough_for_exact_products() {
        // k·P1 and k·P2 are exact for |k| < 2^20 when P1 and P2 have 33 bits.
        for p in [PIO2_1, PIO2_2] {
            assert!(p.to_bits().trailing_zeros() >= 52 - 32, "{p:e}");
        }
        assert_eq!(PIO2_1 + PIO2_2, std::f64::consts::FRAC_PI_2);
        assert!(LIMIT * TWO_OVER_PI < (1 << 20) as f64);
        assert_eq!(ROUND, 1.5 * 2f64.powi(52) + OFFSET);
    }
}
