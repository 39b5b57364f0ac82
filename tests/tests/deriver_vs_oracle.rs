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
