//! Property tests: ring laws hold structurally, evaluation is a homomorphism,
//! the packed product agrees with a term-by-term reference, calculus agrees
//! with finite differences, and the text form round-trips.

use proptest::prelude::*;
use sdem_poly::{Monomial, Point, Poly, Var};

fn var(kind: u8, index: u16) -> Var {
    match kind {
        0 => Var::Cos(index),
        1 => Var::Sin(index),
        _ => Var::Plain(index),
    }
}

/// Monomials over `indices` of each kind, exponents up to `max_exp`.
fn monomial(indices: u16, factors: usize, max_exp: u32) -> impl Strategy<Value = Monomial> {
    prop::collection::vec((0u8..3, 0..indices, 1..=max_exp), 0..=factors)
        .prop_map(|f| Monomial::from_exponents(f.into_iter().map(|(k, i, e)| (var(k, i), e))))
}

/// Small dyadic coefficients: every sum and product below stays exact.
fn dyadic() -> impl Strategy<Value = f64> {
    (-8i32..=8, 0u32..3).prop_map(|(k, j)| k as f64 / (1u32 << j) as f64)
}

fn exact_poly() -> impl Strategy<Value = Poly> {
    prop_oneof![
        prop::collection::vec((dyadic(), monomial(3, 3, 2)), 0..6),
        prop::collection::vec((dyadic(), monomial(40, 6, 3)), 0..6),
    ]
    .prop_map(Poly::from_terms)
}

fn real_poly() -> impl Strategy<Value = Poly> {
    prop::collection::vec((-2.0f64..2.0, monomial(4, 4, 3)), 0..8).prop_map(Poly::from_terms)
}

fn point() -> impl Strategy<Value = Point> {
    (
        prop::collection::vec(-3.2f64..3.2, 4),
        prop::collection::vec(-1.0f64..1.0, 4),
    )
        .prop_map(|(a, x)| Point::new(&a, &x))
}

/// Σ|c|: bounds |p(x)| where every variable lies in [-1, 1].
fn norm1(p: &Poly) -> f64 {
    p.terms().map(|(c, _)| c.abs()).sum()
}

/// Term-by-term product, reduced by `Poly::from_terms` (not the packed kernel).
fn reference_product(a: &Poly, b: &Poly) -> Poly {
    let mut terms = Vec::new();
    for (ca, ma) in a.terms() {
        for (cb, mb) in b.terms() {
            terms.push((ca * cb, ma.mul(&mb)));
        }
    }
    Poly::from_terms(terms)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn addition_laws(a in exact_poly(), b in exact_poly(), c in exact_poly()) {
        prop_assert_eq!(&a + &b, &b + &a);
        prop_assert_eq!(&(&a + &b) + &c, &a + &(&b + &c));
        prop_assert_eq!(&a + &Poly::zero(), a.clone());
        prop_assert_eq!(&a - &a, Poly::zero());
        prop_assert_eq!(&(-&a) + &a, Poly::zero());
        prop_assert_eq!(&a - &b, &a + &(-&b));
    }

    #[test]
    fn multiplication_laws(a in exact_poly(), b in exact_poly(), c in exact_poly()) {
        prop_assert_eq!(&a * &b, &b * &a);
        prop_assert_eq!(&(&a * &b) * &c, &a * &(&b * &c));
        prop_assert_eq!(&a * &(&b + &c), &(&a * &b) + &(&a * &c));
        prop_assert_eq!(&a * &Poly::one(), a.clone());
        prop_assert_eq!(&a * &Poly::zero(), Poly::zero());
        prop_assert_eq!(a.pow(2), &a * &a);
    }

    #[test]
    fn packed_product_matches_reference(a in exact_poly(), b in exact_poly()) {
        prop_assert_eq!(&a * &b, reference_product(&a, &b));
    }

    #[test]
    fn fused_forms(a in exact_poly(), b in exact_poly(), c in exact_poly()) {
        let mut acc = c.clone();
        acc.add_product(&a, &b);
        prop_assert_eq!(acc, &c + &(&a * &b));
        let mut acc = c.clone();
        acc.add_scaled(&a, -0.5);
        prop_assert_eq!(acc, &c - &a.scale(0.5));
    }

    #[test]
    fn pythagoras_is_one(i in 0u16..200, a in exact_poly()) {
        let (c, s) = (Poly::cos(i), Poly::sin(i));
        let one = &(&c * &c) + &(&s * &s);
        prop_assert_eq!(&one, &Poly::one());
        prop_assert_eq!(&a * &one, a);
    }

    #[test]
    fn product_rule(a in exact_poly(), b in exact_poly(), k in 0u8..3, i in 0u16..3) {
        let v = var(k, i);
        let ab = &a * &b;
        let d = ab.diff(v);
        // The derivative is canonical: rebuilding it from its terms changes nothing.
        prop_assert_eq!(Poly::from_terms(d.terms()), d.clone());
        prop_assert_eq!(d, &(&a.diff(v) * &b) + &(&a * &b.diff(v)));
    }

    #[test]
    fn evaluation_is_a_homomorphism(a in real_poly(), b in real_poly(), p in point()) {
        let (ea, eb) = (a.eval(&p), b.eval(&p));
        let scale = 1.0 + norm1(&a) * norm1(&b);
        prop_assert!(((&a * &b).eval(&p) - ea * eb).abs() <= 1e-12 * scale);
        prop_assert!(((&a + &b).eval(&p) - (ea + eb)).abs() <= 1e-12 * (1.0 + norm1(&a) + norm1(&b)));
    }

    #[test]
    fn derivative_matches_finite_difference(a in real_poly(), q in prop::collection::vec(-3.0f64..3.0, 4),
                                            x in prop::collection::vec(-1.0f64..1.0, 4), i in 0usize..4) {
        let h = 1e-5;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[i] += h;
        qm[i] -= h;
        let fd = (a.eval(&Point::new(&qp, &x)) - a.eval(&Point::new(&qm, &x))) / (2.0 * h);
        let exact = a.diff_trig(i as u16).eval(&Point::new(&q, &x));
        prop_assert!((fd - exact).abs() <= 1e-6 * (1.0 + 30.0 * norm1(&a)), "fd {} exact {}", fd, exact);
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[i] += h;
        xm[i] -= h;
        let fd = (a.eval(&Point::new(&q, &xp)) - a.eval(&Point::new(&q, &xm))) / (2.0 * h);
        let exact = a.diff_plain(i as u16).eval(&Point::new(&q, &x));
        prop_assert!((fd - exact).abs() <= 1e-6 * (1.0 + 30.0 * norm1(&a)), "fd {} exact {}", fd, exact);
    }

    #[test]
    fn substitution_commutes_with_evaluation(a in real_poly(), b in real_poly(), i in 0u16..4,
                                            q in prop::collection::vec(-3.0f64..3.0, 4),
                                            x in prop::collection::vec(-1.0f64..1.0, 4)) {
        let p = Point::new(&q, &x);
        let mut x2 = x.clone();
        x2[i as usize] = b.eval(&p);
        let direct = a.eval(&Point::new(&q, &x2));
        let subst = a.subs(Var::Plain(i), &b).eval(&p);
        let bound = 1.0 + norm1(&a) * (1.0 + norm1(&b)).powi(3);
        prop_assert!((direct - subst).abs() <= 1e-12 * bound);
    }

    #[test]
    fn display_parse_round_trip(terms in prop::collection::vec(
        (prop_oneof![-1e3f64..1e3, -1e-12f64..1e-12, -1e300f64..1e300], monomial(70, 5, 4)), 0..8)) {
        let a = Poly::from_terms(terms);
        let text = a.to_string();
        let back: Poly = text.parse().unwrap();
        prop_assert_eq!(back, a);
    }

    #[test]
    fn parser_never_panics(text in "[cxs0-9+*^() .e-]{0,24}") {
        let _ = text.parse::<Poly>();
    }
}
