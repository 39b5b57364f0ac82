//! Shared helpers for the codegen tests: a deterministic random generator and
//! random functions built from `Poly`s.
#![allow(dead_code)]

pub mod cc;

use sdem_codegen::function::{Function, Input, Output, Source, VarMap};
use sdem_poly::{Monomial, Point, Poly, Var};

/// SplitMix64: small, deterministic, good enough for test data.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    pub fn coin(&mut self, p: f64) -> bool {
        (self.unit() + 1.0) / 2.0 < p
    }
}

/// A random test robot-like function: `n` joints (the last prismatic, the others
/// revolute), a coupled angle `2·q0 + 0.3`, inputs q (n) and qd (n, outer);
/// outputs a vector `tau` and a symmetric matrix `M`.
pub struct Case {
    pub f: Function,
    pub vars: VarMap,
    pub n: usize,
}

pub fn random_case(seed: u64, n: usize, terms: usize) -> Case {
    let mut rng = Rng(seed);
    let mut vars = VarMap::new();
    for i in 0..n - 1 {
        vars.insert(Var::Cos(i as u16), Source::cos("q", i));
        vars.insert(Var::Sin(i as u16), Source::sin("q", i));
    }
    let coupled = Source::Cos {
        array: "q".into(),
        index: 0,
        scale: 2.0,
        offset: 0.3,
    };
    vars.insert(Var::Cos(n as u16), coupled);
    vars.insert(
        Var::Sin(n as u16),
        Source::Sin {
            array: "q".into(),
            index: 0,
            scale: 2.0,
            offset: 0.3,
        },
    );
    vars.insert(Var::Plain((n - 1) as u16), Source::value("q", n - 1));
    for i in 0..n {
        vars.insert(Var::Plain((n + i) as u16), Source::value("qd", i));
    }
    let tau: Vec<Poly> = (0..n).map(|_| random_poly(&mut rng, n, terms)).collect();
    let mut m = vec![Poly::zero(); n * n];
    for i in 0..n {
        for j in i..n {
            let p = random_poly(&mut rng, n, terms / 2 + 1);
            m[i * n + j] = p.clone();
            m[j * n + i] = p;
        }
    }
    let f = Function {
        name: format!("case{seed}"),
        inputs: vec![Input::new("q", n), Input::outer("qd", n)],
        outputs: vec![
            Output::vector("tau", tau),
            Output::matrix("M", n, n, m).symmetric(),
        ],
        solve: None,
    };
    Case { f, vars, n }
}

fn trig_factor(rng: &mut Rng, n: usize) -> (Var, Var, u16) {
    // joint angles 0..n-1 (revolute) or the coupled angle n
    let i = if rng.coin(0.15) {
        n as u16
    } else {
        rng.below(n - 1) as u16
    };
    (Var::Cos(i), Var::Sin(i), i)
}

pub fn random_poly(rng: &mut Rng, n: usize, terms: usize) -> Poly {
    const COEFS: [f64; 6] = [0.5, -0.5, 1.0, -1.0, 2.0, 0.3];
    let mut p = Poly::zero();
    for _ in 0..terms {
        let coef = if rng.coin(0.6) {
            COEFS[rng.below(COEFS.len())]
        } else {
            rng.unit() * 3.0
        };
        let mut powers: Vec<(Var, u32)> = Vec::new();
        let mut used: Vec<u16> = Vec::new();
        for _ in 0..rng.below(4) {
            let (c, s, i) = trig_factor(rng, n);
            if used.contains(&i) {
                continue;
            }
            used.push(i);
            powers.push((if rng.coin(0.5) { c } else { s }, 1 + rng.below(2) as u32));
        }
        if rng.coin(0.2) {
            powers.push((Var::Plain((n - 1) as u16), 1));
        }
        for _ in 0..rng.below(3) {
            powers.push((Var::Plain((n + rng.below(n)) as u16), 1));
        }
        let mono = Monomial::from_exponents(powers.clone());
        p.add_scaled(&Poly::term(1.0, mono), coef);
        // Sometimes the partner of an angle sum: k·c_a·c_b·M − k·s_a·s_b·M.
        if rng.coin(0.3) && n >= 3 {
            let a = rng.below(n - 1) as u16;
            let b = (a + 1 + rng.below(n - 2) as u16) % (n as u16 - 1);
            if a != b {
                let m = Monomial::from_exponents(powers.into_iter().filter(
                    |(v, _)| !matches!(v, Var::Cos(i) | Var::Sin(i) if *i == a || *i == b),
                ));
                let rest = Poly::term(coef, m);
                let cc = Poly::cos(a) * Poly::cos(b) - Poly::sin(a) * Poly::sin(b);
                let sc = Poly::sin(a) * Poly::cos(b) + Poly::cos(a) * Poly::sin(b);
                p.add_product(&rest, if rng.coin(0.5) { &cc } else { &sc });
            }
        }
    }
    p
}

/// Random inputs for a case: q in [-π, π], qd in [-2, 2].
pub fn random_inputs(rng: &mut Rng, n: usize) -> Vec<Vec<f64>> {
    vec![
        (0..n).map(|_| rng.unit() * std::f64::consts::PI).collect(),
        (0..n).map(|_| rng.unit() * 2.0).collect(),
    ]
}

/// The outputs of a case by `Poly::eval` (independent of the code generator).
pub fn reference(case: &Case, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = case.n;
    let q = &inputs[0];
    let mut angles = q.clone();
    angles.push(2.0 * q[0] + 0.3);
    let mut plain = vec![0.0; 2 * n];
    plain[n - 1] = q[n - 1];
    plain[n..2 * n].copy_from_slice(&inputs[1]);
    let at = Point::new(&angles, &plain);
    case.f
        .outputs
        .iter()
        .map(|o| o.polys.iter().map(|p| p.eval(&at)).collect())
        .collect()
}

pub fn assert_close(got: &[Vec<f64>], want: &[Vec<f64>], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: output count");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len(), "{what}: output {k} length");
        for (i, (a, b)) in g.iter().zip(w).enumerate() {
            assert!(
                (a - b).abs() <= tol * (1.0 + b.abs()),
                "{what}: output {k}[{i}]: {a} vs {b}"
            );
        }
    }
}
