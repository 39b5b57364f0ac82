//! Hand-written checks of the canonical form, calculus, evaluation and text form.

use sdem_poly::{tree_sdem_columns, Monomial, Names, ParseError, Point, Poly, Var};

fn p(text: &str) -> Poly {
    text.parse().unwrap()
}

#[test]
fn pythagoras_is_structurally_one() {
    for i in [0u16, 5, 63, 200] {
        let (c, s) = (Poly::cos(i), Poly::sin(i));
        assert_eq!(&c * &c + &s * &s, Poly::one());
    }
    assert_eq!(p("s1^2"), p("1 - c1^2"));
    assert_eq!(p("s1^3"), p("s1 - c1^2*s1"));
    assert_eq!(p("s1^4*c1"), p("c1 - 2*c1^3 + c1^5"));
}

#[test]
fn constants_and_zero() {
    assert!(Poly::zero().is_zero());
    assert_eq!(Poly::zero().as_constant(), Some(0.0));
    assert_eq!(Poly::constant(2.5).as_constant(), Some(2.5));
    assert_eq!(Poly::constant(0.0), Poly::zero());
    assert_eq!(Poly::cos(1).as_constant(), None);
    assert_eq!(&Poly::cos(1) - &Poly::cos(1), Poly::zero());
    assert_eq!(Poly::cos(1).scale(0.0), Poly::zero());
    assert_eq!(p("c1 + 2*s1").len(), 2);
}

#[test]
fn cancellation_residue_vanishes_but_small_coefficients_survive() {
    let a = Poly::constant(0.1 * 3.0) * Poly::cos(0);
    let b = Poly::constant(0.3) * Poly::cos(0);
    assert_ne!(0.1 * 3.0, 0.3);
    assert!((&a - &b).is_zero());
    let tiny = Poly::constant(1e-20) * Poly::cos(0);
    assert_eq!((&tiny + &Poly::sin(0)).len(), 2);
    let near = &Poly::cos(0) - &Poly::cos(0).scale(0.999_999_999);
    assert_eq!(near.len(), 1);
}

#[test]
fn display_is_readable_and_ordered() {
    let q = p("-1.2*x3^2 + 0.4318*s3*c2");
    assert_eq!(q.to_string(), "0.4318*c2*s3 - 1.2*x3^2");
    assert_eq!(p("3 - c0").to_string(), "-c0 + 3");
    assert_eq!(Poly::zero().to_string(), "0");
    assert_eq!(p("1e-3*x0").to_string(), "0.001*x0");
    let mut names = Names::new();
    names.set_trig(0, "1");
    names.set_plain(7, "qd1");
    let r = names.parse("c1*qd1 - 2*s1").unwrap();
    assert_eq!(r.display_with(&names).to_string(), "c1*qd1 - 2*s1");
    assert_eq!(r, p("c0*x7 - 2*s0"));
}

#[test]
fn parser_handles_parentheses_powers_and_exponents() {
    assert_eq!(p("(c1 + s1)^2"), p("1 + 2*c1*s1"));
    assert_eq!(p("-(x0 - 1)*2"), p("2 - 2*x0"));
    assert_eq!(p("2.5E+2*x1"), p("250*x1"));
    assert_eq!(p("x1^0"), Poly::one());
}

#[test]
fn parser_errors_are_typed_with_positions() {
    let err = |t: &str| t.parse::<Poly>().unwrap_err();
    assert!(
        matches!(err("c1 + y2"), ParseError::UnknownVariable { ref name, pos: 5 } if name == "y2")
    );
    assert!(matches!(
        err("x1^99999999999"),
        ParseError::ExponentOutOfRange { pos: 3, .. }
    ));
    assert!(matches!(
        err("x1^70000"),
        ParseError::ExponentOutOfRange { pos: 3, .. }
    ));
    assert!(matches!(
        err("c1 + "),
        ParseError::UnexpectedEnd { pos: 5, .. }
    ));
    assert!(matches!(
        err("c1 $ 2"),
        ParseError::Unexpected {
            found: '$',
            pos: 3,
            ..
        }
    ));
    assert!(matches!(
        err("(c1 + 2"),
        ParseError::UnexpectedEnd { pos: 7, .. }
    ));
    assert!(matches!(
        err("1e+ * c1"),
        ParseError::BadNumber { pos: 0, .. }
    ));
    assert!(matches!(err("2c1"), ParseError::Unexpected { pos: 1, .. }));
    assert!(matches!(
        err("x1^-2"),
        ParseError::Unexpected { pos: 3, .. }
    ));
    assert!(matches!(
        err("c70000"),
        ParseError::UnknownVariable { pos: 0, .. }
    ));
    assert_eq!(err("x1 ** 2").pos(), 4);
    assert!(matches!(
        err("x1^40000 * x1^40000"),
        ParseError::ProductOutOfRange { pos: 9 }
    ));
    assert!(matches!(
        err("(x1^300)^300"),
        ParseError::ExponentOutOfRange { pos: 9, .. }
    ));
    assert!(matches!(
        err("s1^40000 * s1^30000"),
        ParseError::ProductOutOfRange { .. }
    ));
    let deep = format!("{}x1{}", "(".repeat(100_000), ")".repeat(100_000));
    assert!(matches!(err(&deep), ParseError::TooDeep { .. }));
    assert!(matches!(
        err(&"-".repeat(100_000)),
        ParseError::TooDeep { .. }
    ));
    let fine = format!("{}x1{}", "(".repeat(200), ")".repeat(200));
    assert_eq!(p(&fine), Poly::plain(1));
    assert_eq!(p("x1^30000 * x1^30000").to_string(), "x1^60000");
    assert_eq!(
        p("(x1*x2*x3*x4)^20000").to_string(),
        "x1^20000*x2^20000*x3^20000*x4^20000"
    );
    assert!(err("").to_string().contains("byte 0"));
}

#[test]
fn derivatives_of_the_pair() {
    assert_eq!(Poly::cos(2).diff_trig(2), -Poly::sin(2));
    assert_eq!(Poly::sin(2).diff_trig(2), Poly::cos(2));
    assert_eq!(Poly::sin(2).diff(Var::Cos(2)), Poly::cos(2));
    // d(c s) = c² - s² = 2c² - 1
    assert_eq!(p("c1*s1").diff_trig(1), p("2*c1^2 - 1"));
    assert_eq!(p("c1*s1").diff_trig(0), Poly::zero());
    assert_eq!(p("3*x2^3*c0 + x1").diff_plain(2), p("9*x2^2*c0"));
    assert_eq!(p("x2").diff(Var::Plain(2)), Poly::one());
}

#[test]
fn evaluation_uses_angles_and_plain_values() {
    let at = Point::new(&[0.3, -1.1], &[2.0, -0.5]);
    let q = p("2*c0*s1 - x1^2 + 3");
    let expect = 2.0 * 0.3f64.cos() * (-1.1f64).sin() - 0.25 + 3.0;
    assert!((q.eval(&at) - expect).abs() < 1e-15);
    let cs = Point::from_cos_sin(&[(0.6, 0.8)], &[]);
    assert_eq!(p("c0*s0").eval(&cs), 0.6 * 0.8);
    assert!(p("x5").eval(&cs).is_nan());
}

#[test]
fn substitution() {
    // angle sum: c0 -> c1 c2 - s1 s2, s0 -> s1 c2 + c1 s2 keeps c0² + s0² = 1
    let q = p("c0^2 + 2*c0*s0");
    let r = q
        .subs(Var::Cos(0), &p("c1*c2 - s1*s2"))
        .subs(Var::Sin(0), &p("s1*c2 + c1*s2"));
    let at = Point::new(&[0.0, 0.4, 0.9], &[]);
    let direct = Point::new(&[1.3], &[]);
    assert!((r.eval(&at) - q.eval(&direct)).abs() < 1e-14);
    assert_eq!(
        p("x0^2*x1 + x0").subs(Var::Plain(0), &p("x2 + 1")),
        p("x2^2*x1 + 2*x2*x1 + x1 + x2 + 1")
    );
    assert_eq!(p("x0*x1").subs(Var::Plain(3), &p("c1")), p("x0*x1"));
}

#[test]
fn terms_vars_and_term_matrix() {
    let q = p("0.5*c1*s1 + 2*x0^3 - 1");
    let terms: Vec<(f64, Monomial)> = q.terms().collect();
    assert_eq!(terms.len(), 3);
    assert_eq!(terms[0].0, 0.5);
    assert_eq!(terms[0].1.exponent(Var::Sin(1)), 1);
    assert_eq!(
        terms[1].1.exponents().collect::<Vec<_>>(),
        vec![(Var::Plain(0), 3)]
    );
    assert!(terms[2].1.is_one());
    assert_eq!(q.vars(), vec![Var::Cos(1), Var::Sin(1), Var::Plain(0)]);
    let tm = q.term_matrix(&tree_sdem_columns(2, 1)).unwrap();
    assert_eq!(tm.rows[0], vec![0.5, 0.0, 0.0, 1.0, 1.0, 0.0]);
    assert_eq!(tm.rows[1], vec![2.0, 0.0, 0.0, 0.0, 0.0, 3.0]);
    assert_eq!(tm.rows[2], vec![-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert!(q.term_matrix(&tree_sdem_columns(1, 1)).is_err());
    assert_eq!(Poly::from_terms(q.terms()), q);
}

#[test]
fn fused_forms_agree_with_plain_arithmetic() {
    let (a, b, c) = (p("c1 + 2*s1*x0"), p("s1 - 3*c2"), p("x0^2 + 0.5"));
    let mut acc = c.clone();
    acc.add_product(&a, &b);
    assert_eq!(acc, &c + &a * &b);
    let mut acc2 = c.clone();
    acc2.add_scaled(&a, -2.0);
    assert_eq!(acc2, &c - &a.scale(2.0));
    assert_eq!(a.pow(3), &a * &(&a * &a));
    assert_eq!(a.pow(0), Poly::one());
    assert_eq!(-&a + &a, Poly::zero());
    assert_eq!(&a * 2.0, a.scale(2.0));
}

#[test]
fn poly_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Poly>();
    check::<Names>();
    check::<Point>();
}
