//! Timings of the hot operations: `cargo bench -p sdem-poly`.
//!
//! Each case runs a fixed number of repetitions after one warm-up run and
//! prints the minimum and the median wall time (std::time::Instant).

use std::hint::black_box;
use std::time::{Duration, Instant};

use sdem_poly::{Monomial, Point, Poly, Var};

/// splitmix64: a small deterministic generator so every run times the same inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn real(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// States `(cos exponent, sin exponent)` of a pair in mass-matrix entries.
const D_STATES: [(u32, u32); 4] = [(1, 0), (0, 1), (2, 0), (1, 1)];
/// States of a pair in products of mass-matrix entries.
const DD_STATES: [(u32, u32); 6] = [(1, 0), (0, 1), (2, 0), (1, 1), (3, 0), (2, 1)];

/// A polynomial with `terms` terms over `pairs` trig pairs: each term
/// multiplies `active` distinct pairs (chosen at random), each in one of
/// `states`.
fn random_trig_poly(
    rng: &mut Rng,
    terms: usize,
    pairs: u16,
    active: usize,
    states: &[(u32, u32)],
) -> Poly {
    let mut p = Poly::zero();
    for _ in 0..100 {
        if p.len() >= terms {
            break;
        }
        let batch: Vec<(f64, Monomial)> = (0..terms - p.len())
            .map(|_| {
                let mut chosen: Vec<u16> = Vec::new();
                while chosen.len() < active {
                    let i = rng.below(pairs as u64) as u16;
                    if !chosen.contains(&i) {
                        chosen.push(i);
                    }
                }
                let factors: Vec<(Var, u32)> = chosen
                    .into_iter()
                    .flat_map(|i| {
                        let (ce, se) = states[rng.below(states.len() as u64) as usize];
                        [(Var::Cos(i), ce), (Var::Sin(i), se)]
                    })
                    .collect();
                (rng.real(), Monomial::from_exponents(factors))
            })
            .collect();
        p += Poly::from_terms(batch);
    }
    assert!(
        p.len() >= terms,
        "the monomial space is too small for {terms} terms"
    );
    Poly::from_terms(p.terms().take(terms))
}

/// The DH transform of a revolute joint with trig pair `i`.
fn dh(i: u16, a: f64, alpha: f64, d: f64) -> [[Poly; 4]; 4] {
    let snap = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
    let (ca, sa) = (snap(alpha.cos()), snap(alpha.sin()));
    let (c, s) = (Poly::cos(i), Poly::sin(i));
    [
        [c.clone(), s.scale(-ca), s.scale(sa), c.scale(a)],
        [s.clone(), c.scale(ca), c.scale(-sa), s.scale(a)],
        [
            Poly::zero(),
            Poly::constant(sa),
            Poly::constant(ca),
            Poly::constant(d),
        ],
        [Poly::zero(), Poly::zero(), Poly::zero(), Poly::one()],
    ]
}

fn mat_mul(x: &[[Poly; 4]; 4], y: &[[Poly; 4]; 4]) -> [[Poly; 4]; 4] {
    std::array::from_fn(|r| {
        std::array::from_fn(|c| {
            let mut acc = Poly::zero();
            for k in 0..4 {
                acc.add_product(&x[r][k], &y[k][c]);
            }
            acc
        })
    })
}

/// A 7-joint arm with offsets and twists of a real-looking manipulator.
fn arm() -> Vec<[[Poly; 4]; 4]> {
    use std::f64::consts::FRAC_PI_2;
    let a = [0.0, 0.4318, 0.0203, 0.0, 0.088, 0.0, 0.05];
    let alpha = [
        -FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, 0.3,
    ];
    let d = [0.333, 0.0, 0.15005, 0.4318, 0.0, 0.107, 0.0];
    (0..7).map(|i| dh(i as u16, a[i], alpha[i], d[i])).collect()
}

/// T_0j for j = 1..7, as the deriver forms them.
fn chain(a: &[[[Poly; 4]; 4]]) -> Vec<[[Poly; 4]; 4]> {
    let mut out: Vec<[[Poly; 4]; 4]> = vec![a[0].clone()];
    for m in &a[1..] {
        let next = mat_mul(out.last().unwrap(), m);
        out.push(next);
    }
    out
}

/// The mass matrix `D_ik = Σ_j tr(U_jk J_j U_jiᵀ)` with `U_jk = ∂T_0j/∂q_k`
/// and constant pseudo-inertias `J_j`: the derivation's hot loop.
fn mass_matrix(t: &[[[Poly; 4]; 4]]) -> Vec<Vec<Poly>> {
    let n = t.len();
    let u: Vec<Vec<[[Poly; 4]; 4]>> = t
        .iter()
        .enumerate()
        .map(|(j, tj)| {
            (0..=j)
                .map(|k| {
                    std::array::from_fn(|r| std::array::from_fn(|c| tj[r][c].diff_trig(k as u16)))
                })
                .collect()
        })
        .collect();
    let inertia = |j: usize| -> [[f64; 4]; 4] {
        let m = 1.0 + j as f64;
        let (x, y, z) = (0.01 * j as f64, -0.02, 0.1);
        [
            [0.3 * m, 0.01, 0.002, m * x],
            [0.01, 0.25 * m, -0.003, m * y],
            [0.002, -0.003, 0.05 * m, m * z],
            [m * x, m * y, m * z, m],
        ]
    };
    let mut d = vec![vec![Poly::zero(); n]; n];
    for (j, uj) in u.iter().enumerate() {
        let jj = inertia(j);
        for (k, ujk) in uj.iter().enumerate() {
            // W = U_jk J_j
            let w: [[Poly; 4]; 4] = std::array::from_fn(|r| {
                std::array::from_fn(|c| {
                    let mut acc = Poly::zero();
                    for (b, row) in jj.iter().enumerate() {
                        acc.add_scaled(&ujk[r][b], row[c]);
                    }
                    acc
                })
            });
            // D_ik += tr(W U_jiᵀ) for i <= k; the bottom rows of U vanish.
            for (i, uji) in uj.iter().enumerate().take(k + 1) {
                for (wr, ur) in w.iter().zip(uji).take(3) {
                    for (wrc, urc) in wr.iter().zip(ur) {
                        d[i][k].add_product(wrc, urc);
                    }
                }
            }
        }
    }
    d
}

/// CPU time of this thread, where Linux reports it (`/proc/thread-self/schedstat`).
fn cpu_time() -> Option<Duration> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(Duration::from_nanos(
        s.split_whitespace().next()?.parse().ok()?,
    ))
}

fn time<T>(name: &str, reps: usize, mut f: impl FnMut() -> T) {
    black_box(f());
    let mut times: Vec<Duration> = Vec::with_capacity(reps);
    let mut cpu: Vec<Duration> = Vec::with_capacity(reps);
    for _ in 0..reps {
        let c = cpu_time();
        let t = Instant::now();
        black_box(f());
        times.push(t.elapsed());
        if let (Some(before), Some(after)) = (c, cpu_time()) {
            cpu.push(after - before);
        }
    }
    times.sort();
    cpu.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let cpu_min = match cpu.first() {
        Some(&d) if d > Duration::ZERO => format!("{:.1}", ms(d)),
        _ => "-".to_string(),
    };
    println!(
        "| {name:<46} | {reps:>4} | {:>10.3} | {:>10.3} | {cpu_min:>10} |",
        ms(times[0]),
        ms(times[reps / 2])
    );
}

fn main() {
    let mut rng = Rng(0x005d_3e11);
    let a = random_trig_poly(&mut rng, 2000, 14, 2, &DD_STATES);
    let b = random_trig_poly(&mut rng, 2000, 14, 2, &DD_STATES);
    let ab = &a * &b;
    let c = random_trig_poly(&mut rng, 2000, 14, 3, &D_STATES);
    let d = random_trig_poly(&mut rng, 2000, 14, 3, &D_STATES);
    let cd = &c * &d;
    let e = random_trig_poly(&mut rng, 10_000, 14, 6, &D_STATES);
    let f = random_trig_poly(&mut rng, 10_000, 14, 6, &D_STATES);
    let links = arm();
    let t0 = chain(&links);
    let chain_terms: usize = t0[6].iter().flatten().map(Poly::len).sum();
    let dm = mass_matrix(&t0);
    let d_terms: usize = dm.iter().flatten().map(Poly::len).sum();
    // Merge-heavy products like the derivation's: the sum of D's entries and
    // its derivative along q_2, both over the arm's pairs.
    let s_d: Poly = dm.iter().flatten().cloned().sum();
    let s_d2 = s_d.diff_trig(2);
    let s_prod = &s_d * &s_d2;
    let angles: Vec<f64> = (0..14).map(|_| rng.real() * 3.0).collect();
    let at = Point::new(&angles, &[]);

    println!("inputs (random coefficients in [-1, 1), fixed seed):");
    println!("  A, B: 2000 terms over 14 pairs, 2 pairs per term (c, s, c^2, cs, c^3, c^2 s); A*B has {} terms", ab.len());
    println!(
        "  C, D: 2000 terms over 14 pairs, 3 pairs per term (c, s, c^2, cs); C*D has {} terms",
        cd.len()
    );
    println!("  E, F: 10000 terms over 14 pairs, 6 pairs per term");
    println!("  7-joint arm: T_07 has {chain_terms} terms in its 16 entries, D (upper triangle) {d_terms}");
    println!(
        "  S = Σ D_ik: {} terms, S' = dS/dq_2: {} terms; S*S' has {} terms",
        s_d.len(),
        s_d2.len(),
        s_prod.len()
    );
    println!();
    println!("| case                                           | reps |   min (ms) |   med (ms) |   cpu (ms) |");
    println!("|------------------------------------------------|------|------------|------------|------------|");
    time("A * B (2000 x 2000 terms)", 5, || &a * &b);
    time("C * D (2000 x 2000 terms)", 5, || &c * &d);
    time("S * S' (7-joint mass-matrix terms)", 11, || &s_d * &s_d2);
    time("T_01 .. T_07 of a 7-joint arm (4x4 products)", 51, || {
        chain(&links)
    });
    time("mass matrix D of the 7-joint arm from T_0j", 11, || {
        mass_matrix(&t0)
    });
    time("d/dq_3 of E (10000 terms)", 51, || e.diff_trig(3));
    time("d/dq_i of E for all 14 pairs", 11, || {
        (0..14).map(|i| e.diff_trig(i).len()).sum::<usize>()
    });
    time("E + F (10000 + 10000 terms)", 51, || &e + &f);
    time("eval of E at a point", 51, || e.eval(&at));
    let mut acc = Poly::zero();
    time("acc += A * B (fused add_product)", 5, || {
        acc.add_product(&a, &b);
        acc.len()
    });
    println!();
    println!("cpu: least on-CPU time of the thread (Linux /proc/thread-self/schedstat, which");
    println!("     advances at scheduler ticks: '-' for cases shorter than a tick)");
}
