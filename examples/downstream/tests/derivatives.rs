//! The generated Rust derivative functions of the 7-joint arm (recursive route)
//! against central differences of the numeric oracle (step `1e-6 · max(1, |x|)`)
//! at 200 random states: ∂τ/∂q, ∂τ/∂q̇ relative error ≤ 1e-6 of `max(1, |ref|∞)`;
//! q̈ solves τ(q, q̇, q̈) = τ and `M · ∂q̈/∂τ = I`, `M · ∂q̈/∂q = −∂τ/∂q`.
#![allow(clippy::needless_range_loop)] // index formulas read like the maths

use std::path::Path;

use sdem_downstream::arm7_derivatives as arm;
use sdem_num::fixtures::SplitMix64;
use sdem_num::Oracle;

const N: usize = arm::DOF;

fn scale(x: impl IntoIterator<Item = f64>) -> f64 {
    x.into_iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn generated_derivatives_match_differences_of_the_oracle() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../arm7.urdf");
    let mut oracle = Oracle::new(&sdem_dynamics::model::load(path).unwrap()).unwrap();
    let mut rng = SplitMix64::new(3);
    for st in 0..200 {
        let q: [f64; N] = std::array::from_fn(|_| rng.uniform(-3.1, 3.1));
        let qd: [f64; N] = std::array::from_fn(|_| rng.uniform(-2.0, 2.0));
        let qdd: [f64; N] = std::array::from_fn(|_| rng.uniform(-3.0, 3.0));
        let (mut tau, mut dq, mut dqd) = ([0.0; N], [[0.0; N]; N], [[0.0; N]; N]);
        arm::inverse_dynamics_derivatives(&q, &qd, &qdd, &mut tau, &mut dq, &mut dqd);
        for (x, d, name) in [(0, &dq, "dtau_dq"), (1, &dqd, "dtau_dqd")] {
            for k in 0..N {
                let (mut a, mut b) = ([q, qd], [q, qd]);
                let h = 1e-6 * a[x][k].abs().max(1.0);
                a[x][k] += h;
                b[x][k] -= h;
                let p = oracle.inverse_dynamics(&a[0], &a[1], &qdd).unwrap();
                let m = oracle.inverse_dynamics(&b[0], &b[1], &qdd).unwrap();
                let col: Vec<f64> = (0..N).map(|i| (p[i] - m[i]) / (2.0 * h)).collect();
                let s = scale(col.iter().copied());
                for i in 0..N {
                    assert!(
                        (d[i][k] - col[i]).abs() <= 1e-6 * s,
                        "state {st} {name}[{i}][{k}]: {} vs {}",
                        d[i][k],
                        col[i]
                    );
                }
            }
        }
        let torque: [f64; N] = std::array::from_fn(|_| rng.uniform(-10.0, 10.0));
        let (mut acc, mut aq, mut aqd, mut at) =
            ([0.0; N], [[0.0; N]; N], [[0.0; N]; N], [[0.0; N]; N]);
        arm::forward_dynamics_derivatives(&q, &qd, &torque, &mut acc, &mut aq, &mut aqd, &mut at);
        let back = oracle.inverse_dynamics(&q, &qd, &acc).unwrap();
        let m = oracle.mass_matrix(&q).unwrap();
        let s = scale(m.iter().copied()) * scale(at.iter().flatten().copied());
        for i in 0..N {
            assert!(
                (back[i] - torque[i]).abs() <= 1e-8 * scale(acc),
                "state {st}"
            );
            for k in 0..N {
                let mi: f64 = (0..N).map(|j| m[(i, j)] * at[j][k]).sum();
                let want = if i == k { 1.0 } else { 0.0 };
                assert!(
                    (mi - want).abs() <= 1e-9 * s,
                    "state {st}: (M dqdd_dtau)[{i}][{k}] = {mi}"
                );
            }
        }
        let (mut t2, mut tq, mut tqd) = ([0.0; N], [[0.0; N]; N], [[0.0; N]; N]);
        arm::inverse_dynamics_derivatives(&q, &qd, &acc, &mut t2, &mut tq, &mut tqd);
        let s = scale(m.iter().copied()) * scale(aq.iter().flatten().copied());
        for i in 0..N {
            for k in 0..N {
                let mi: f64 = (0..N).map(|j| m[(i, j)] * aq[j][k]).sum();
                assert!(
                    (mi + tq[i][k]).abs() <= 1e-9 * s,
                    "state {st}: M dqdd_dq + dtau_dq"
                );
            }
        }
    }
}
