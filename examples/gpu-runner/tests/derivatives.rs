//! `inverse_dynamics_derivatives` as a WGSL kernel, executed through the runner on
//! the default adapter (lavapipe on a machine without a GPU) and compared with the
//! numeric oracle's derivatives: the PUMA 560 by the Lagrange–Euler route (the
//! polynomials differentiated in the ring) and the 7-joint URDF arm by the
//! recursive route (forward-mode tangents of the Newton–Euler program), 4,096
//! random states each. Largest errors seen on lavapipe: about 1e-6 of the scale
//! for every output.
//!
//! The reference is τ of the oracle and its central differences along q and q̇
//! (step `h = 1e-6 · max(1, |x|)`, error about 1e-9 of the scale, far below f32's),
//! at the f32-rounded inputs, so only the kernel's own arithmetic is measured.
//! Tolerance, per output array (`tau`, `dtau_dq`, `dtau_dqd`) of one state:
//! `|gpu − reference|∞ ≤ 1e-4 · max(1, |reference|∞)`, as for the other kernels
//! (`tests/oracle.rs`): the derivatives are straight-line sums of products like τ,
//! a few times longer (each tangent is the product rule over τ's operations), so
//! their rounding error is of the same order, 1e-6 to 1e-5 of the scale, while a
//! layout or indexing mistake gives errors of order 1. The largest error seen is
//! printed.
//!
//! Without an adapter the tests skip with a printed reason, except under
//! `CI=true`, where they fail.

mod common;

use common::{example, gpu_or_skip, spec};
use sdem_codegen::backend::wgsl::{self, Options};
use sdem_codegen::passes::{Pipeline, Route};
use sdem_codegen::robot::{Kind, Method, RobotOutputs};
use sdem_dynamics::Model;
use sdem_num::fixtures::SplitMix64;
use sdem_num::Oracle;

const STATES: usize = 4096;
const TOL: f64 = 1e-4;
const STEP: f64 = 1e-6;

fn rounded(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    rng.vector(n, lo, hi)
        .into_iter()
        .map(|x| x as f32 as f64)
        .collect()
}

/// `∂f/∂x` by central differences, row-major (row: output, column: element of x).
fn differences(x: &[f64], mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let mut cols = Vec::new();
    let mut y = x.to_vec();
    for k in 0..x.len() {
        let h = STEP * x[k].abs().max(1.0);
        y[k] = x[k] + h;
        let p = f(&y);
        y[k] = x[k] - h;
        let m = f(&y);
        y[k] = x[k];
        cols.push(
            p.iter()
                .zip(&m)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect::<Vec<_>>(),
        );
    }
    (0..cols[0].len())
        .flat_map(|i| cols.iter().map(move |c| c[i]))
        .collect()
}

fn check_robot(file: &str, method: Method, route: Route, seed: u64) {
    let Some(gpu) = gpu_or_skip(file) else {
        return;
    };
    let robot = sdem_dynamics::model::load(example(file)).expect("example loads");
    let names = ["inverse_dynamics_derivatives".to_string()];
    let options =
        sdem_codegen::builder::derive_options_for(&names, method, &robot).expect("known functions");
    let model = Model::derive(&robot, &options).expect("derive");
    let outputs = RobotOutputs::from_model(&model)
        .expect("outputs")
        .with_robot(&robot)
        .with_method(method);
    let (unit, reports) = outputs
        .compile(&[Kind::InverseDynamicsDerivatives], &Pipeline::default())
        .expect("compile");
    assert_eq!(reports[0].route, route, "{file}");
    let files = wgsl::write(&unit, &Options::default()).expect("write");
    let points = wgsl::entry_points(&unit, &Options::default());
    let point = &points[0];
    let layout: Vec<(&str, usize, Vec<usize>)> = point
        .outputs
        .iter()
        .map(|f| (f.name.as_str(), f.offset, f.shape.clone()))
        .collect();
    let n = robot.dof();
    assert_eq!(
        layout,
        [
            ("tau", 0, vec![n]),
            ("dtau_dq", n, vec![n, n]),
            ("dtau_dqd", n + n * n, vec![n, n])
        ],
        "{file}"
    );
    let ins: Vec<&str> = point.inputs.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(ins, ["q", "qd", "qdd"], "{file}");
    let module = gpu.compile(&files[0].content).expect("module compiles");
    let kernel = module.kernel(&spec(point)).expect("pipeline");
    let mut rng = SplitMix64::new(seed);
    let states: Vec<[Vec<f64>; 3]> = (0..STATES)
        .map(|_| {
            [
                rounded(&mut rng, n, -3.1, 3.1),
                rounded(&mut rng, n, -2.0, 2.0),
                rounded(&mut rng, n, -3.0, 3.0),
            ]
        })
        .collect();
    let inputs: Vec<f32> = states
        .iter()
        .flat_map(|s| s.concat())
        .map(|x| x as f32)
        .collect();
    let got = kernel.run(&inputs).expect("run");
    assert_eq!(got.len(), STATES * point.output_stride, "{file}");
    let mut oracle = Oracle::new(&robot).expect("oracle");
    let mut worst = [0.0f64; 3];
    for (s, [q, qd, qdd]) in states.iter().enumerate() {
        let mut tau = |q: &[f64], qd: &[f64]| {
            oracle
                .inverse_dynamics(q, qd, qdd)
                .unwrap()
                .as_slice()
                .to_vec()
        };
        let want = [
            tau(q, qd),
            differences(q, |x| tau(x, qd)),
            differences(qd, |x| tau(q, x)),
        ];
        let g = &got[s * point.output_stride..(s + 1) * point.output_stride];
        for (k, (f, w)) in point.outputs.iter().zip(&want).enumerate() {
            let scale = w.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let err = g[f.offset..f.offset + f.len()]
                .iter()
                .zip(w)
                .fold(0.0f64, |m, (a, b)| m.max((*a as f64 - b).abs()))
                / scale;
            worst[k] = worst[k].max(err);
            assert!(
                err <= TOL,
                "{file} state {s}: {} error {:e} of scale {scale:e}",
                f.name,
                err * scale
            );
        }
    }
    eprintln!(
        "{file} inverse_dynamics_derivatives ({route:?}): largest error of the scale: \
         tau {:.1e}, dtau_dq {:.1e}, dtau_dqd {:.1e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn puma560_derivatives_on_the_gpu_match_the_oracle() {
    check_robot(
        "puma560.toml",
        Method::LagrangeEuler,
        Route::LagrangeEuler,
        21,
    );
}

#[test]
fn arm7_recursive_derivatives_on_the_gpu_match_the_oracle() {
    check_robot("arm7.urdf", Method::Recursive, Route::Recursive, 22);
}
