//! The symbolic Lagrange–Euler model (sdem-dynamics) against the independent
//! numeric spatial-algebra reference (sdem-num's `Oracle`: RNEA, CRBA, poses,
//! Jacobians, loop equations), on random robots at many random states.

use sdem_dynamics::{CoriolisMethod, DeriveOptions, Model, Robot};
use sdem_num::fixtures::{
    planar_two_link, random_chain, random_coupled_tree, random_floating_tree, random_tree,
    random_tree_with_loops, SplitMix64,
};
use sdem_num::Oracle;
use sdem_tests::{check_vec, compare_with_oracle, eval};

const STATES: usize = 200;

fn compare(robot: &Robot, seed: u64, states: usize) {
    compare_with_oracle(robot, &robot.name, seed, states);
}

#[test]
fn planar_two_link_matches_the_oracle() {
    compare(&planar_two_link(1.0, 0.8, 2.0, 1.5), 900, STATES);
}

#[test]
fn random_trees_match_the_oracle() {
    for seed in 0..6 {
        compare(&random_tree(seed, 3 + seed as usize), 1000 + seed, STATES);
    }
}

#[test]
fn random_chains_match_the_oracle() {
    for seed in 0..3 {
        compare(
            &random_chain(10 + seed, 4 + seed as usize),
            2000 + seed,
            STATES,
        );
    }
}

#[test]
fn coupled_trees_match_the_oracle() {
    for seed in 0..6 {
        compare(
            &random_coupled_tree(20 + seed, 5 + seed as usize),
            3000 + seed,
            STATES,
        );
    }
}

#[test]
fn trees_with_loops_match_the_oracle() {
    for seed in 0..4 {
        compare(
            &random_tree_with_loops(30 + seed, 4 + seed as usize),
            4000 + seed,
            STATES,
        );
    }
}

#[test]
fn floating_trees_match_the_oracle() {
    for seed in 0..2 {
        compare(
            &random_floating_tree(40 + seed, 3 + seed as usize),
            5000 + seed,
            STATES,
        );
    }
}

#[test]
fn direct_h_matches_the_oracle() {
    let robot = random_coupled_tree(50, 7);
    let opts = DeriveOptions {
        coriolis_method: CoriolisMethod::Direct,
        ..DeriveOptions::dynamics()
    };
    let model = Model::derive(&robot, &opts).unwrap();
    let mut oracle = Oracle::new(&robot).unwrap();
    let mut rng = SplitMix64::new(6000);
    for _ in 0..STATES {
        let q = rng.vector(model.dof(), -3.0, 3.0);
        let qd = rng.vector(model.dof(), -2.0, 2.0);
        let p = model.symbols.point(&q, &qd, &[]).unwrap();
        let h = eval(model.coriolis.as_ref().unwrap(), &p);
        check_vec(
            &h,
            &oracle.coriolis(&q, &qd).unwrap(),
            "direct h",
            &robot.name,
        );
    }
}

/// Eqs. (2)–(4) of DESIGN.md taken literally, from the kinematics' `U_jk` and `U_jkm`
/// evaluated numerically: `D_ik = Σ_j tr(U_jk J_j U_jiᵀ)`, `h_i = Σ_km Σ_j tr(U_jkm J_j U_jiᵀ)
/// q̇_k q̇_m`, `g_i = −Σ_j m_j gᵀ U_ji r̄_j`, against the oracle; and `U_jk` against central
/// differences of the oracle's body poses.
#[test]
fn literal_lagrange_euler_sums_match_the_oracle() {
    use nalgebra::{DMatrix, DVector, Vector4};
    use sdem_dynamics::kinematics::Kinematics;
    use sdem_dynamics::Symbols;

    for (seed, joints) in [(70, 4), (71, 5)] {
        let robot = random_tree(seed, joints);
        let symbols = Symbols::new(&robot).unwrap();
        let kin = Kinematics::new(&robot, &symbols);
        let poses = kin.body_poses(&robot);
        let n = robot.joints.len();
        let nb = robot.bodies.len();
        let u = |b, k| kin.pose_derivative(&symbols, &poses, b, k);
        let uu = |b, k, m| kin.pose_second_derivative(&symbols, &poses, b, k, m);
        let mut oracle = Oracle::new(&robot).unwrap();
        let mut rng = SplitMix64::new(seed);
        for _ in 0..20 {
            let q = rng.vector(n, -3.0, 3.0);
            let qd = rng.vector(n, -2.0, 2.0);
            let p = symbols.point(&q, &qd, &[]).unwrap();
            let ev = |m: Option<sdem_dynamics::PolyMatrix>| {
                m.map_or_else(|| DMatrix::zeros(4, 4), |m| m.eval(&p))
            };
            let mut d = DMatrix::zeros(n, n);
            let mut h = DVector::zeros(n);
            let mut g = DVector::zeros(n);
            let gravity = Vector4::new(robot.gravity.x, robot.gravity.y, robot.gravity.z, 0.0);
            for b in 1..nb {
                let inertia = &robot.bodies[b].inertia;
                let j = DMatrix::from_iterator(4, 4, inertia.pseudo_inertia().iter().copied());
                let r = DVector::from_vec(vec![inertia.com.x, inertia.com.y, inertia.com.z, 1.0]);
                for i in 0..n {
                    let ui = ev(u(b, i));
                    let gi = DVector::from_column_slice(gravity.as_slice()).dot(&(&ui * &r));
                    g[i] -= inertia.mass * gi;
                    for k in 0..n {
                        d[(i, k)] += (ev(u(b, k)) * &j * ui.transpose()).trace();
                        for m in 0..n {
                            let t = (ev(uu(b, k, m)) * &j * ui.transpose()).trace();
                            h[i] += t * qd[k] * qd[m];
                        }
                    }
                }
            }
            let name = &robot.name;
            sdem_tests::check(&d, &oracle.mass_matrix(&q).unwrap(), "eq. (2) D", name);
            check_vec(&h, &oracle.coriolis(&q, &qd).unwrap(), "eq. (3) h", name);
            check_vec(&g, &oracle.gravity(&q).unwrap(), "eq. (4) g", name);
            // U_bk against central differences of the numeric body pose.
            let step = 1e-6;
            for b in 1..nb {
                for k in 0..n {
                    let (mut qp, mut qm) = (q.clone(), q.clone());
                    qp[k] += step;
                    qm[k] -= step;
                    let fd = (oracle.body_pose(&qp, b).unwrap()
                        - oracle.body_pose(&qm, b).unwrap())
                        / (2.0 * step);
                    let fd = DMatrix::from_iterator(4, 4, fd.iter().copied());
                    let err = (ev(u(b, k)) - &fd).amax();
                    assert!(err < 1e-7, "{name}: U[{b},{k}] vs differences: {err:e}");
                }
            }
        }
    }
}
