//! Generated WGSL executed through the runner on the default adapter (lavapipe
//! on a machine without a GPU), compared with the numeric oracle: the PUMA 560,
//! the 7-DOF URDF arm and the SCARA, every function, 4,096 random states each.
//!
//! Inputs are drawn in f64, rounded to f32 for the GPU, and the oracle is
//! evaluated at the rounded values, so only the kernel's own arithmetic is
//! measured. The kernels are what `sdem build --target wgsl` writes (the -O2
//! pipeline, then `sum-order`). Tolerance, per output array of one state:
//! `|gpu − oracle|∞ ≤ 1e-5 · max(1, |oracle|∞)`. Why 1e-5: f32's unit
//! roundoff is 6e-8; lavapipe's sin/cos are within 1 ulp and its sqrt and
//! division within 0.5 ulp (shared/NOTES-deps.md); the same programs evaluated
//! in f32 on the CPU err by at most 4e-6 of the output's largest element over
//! every example robot (docs/f32-accuracy.md), and these tests measure at most
//! 2e-6 here. 1e-5 leaves a factor 5, while any layout, stride or indexing
//! mistake gives errors of order 1. Forward dynamics is checked by
//! its residual `|M·q̈ − (τ − bias)|∞ ≤ 1e-5 · (1 + |b|∞ + |M|∞·|q̈|∞)`, as
//! the C backend's f32 test does: the forward error of a solve grows with M's
//! condition number, the backward error does not. The largest error seen is
//! printed.
//!
//! Without an adapter the tests skip with a printed reason, except under
//! `CI=true`, where they fail.

mod common;

use common::{example, generate, gpu_or_skip, outputs, spec};
use nalgebra::{DMatrix, DVector};
use sdem_codegen::backend::wgsl::Options;
use sdem_codegen::robot::Kind;
use sdem_num::fixtures::SplitMix64;
use sdem_num::{Alignment, Oracle};

const STATES: usize = 4096;
const TOL: f64 = 1e-5;

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for r in 0..m.nrows() {
        for c in 0..m.ncols() {
            v.push(m[(r, c)]);
        }
    }
    v
}

fn rounded(rng: &mut SplitMix64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    rng.vector(n, lo, hi)
        .into_iter()
        .map(|x| x as f32 as f64)
        .collect()
}

struct State {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
}

fn check_robot(file: &str, seed: u64) {
    let Some(gpu) = gpu_or_skip(file) else {
        return;
    };
    let path = example(file);
    let robot = sdem_dynamics::model::load(&path).expect("example loads");
    let outputs = outputs(&robot);
    let kinds = outputs.kinds();
    let (unit, source, points) = generate(&outputs, &kinds, &Options::default());
    let module = gpu.compile(&source).expect("module compiles");
    let mut oracle = Oracle::new(&robot).expect("oracle");
    let n = oracle.dof();
    let mut rng = SplitMix64::new(seed);
    let states: Vec<State> = (0..STATES)
        .map(|_| State {
            q: rounded(&mut rng, n, -3.1, 3.1),
            qd: rounded(&mut rng, n, -2.0, 2.0),
            qdd: rounded(&mut rng, n, -3.0, 3.0),
            tau: rounded(&mut rng, n, -10.0, 10.0),
        })
        .collect();
    for ((kind, point), f) in kinds.iter().zip(&points).zip(&unit.functions) {
        let what = format!("{file} {}", f.program.name);
        let arrays = |st: &State| -> Vec<Vec<f64>> {
            match kind {
                Kind::InverseDynamics | Kind::Regressor => {
                    vec![st.q.clone(), st.qd.clone(), st.qdd.clone()]
                }
                Kind::Coriolis | Kind::LoopGamma => vec![st.q.clone(), st.qd.clone()],
                Kind::ForwardDynamics => vec![st.q.clone(), st.qd.clone(), st.tau.clone()],
                _ => vec![st.q.clone()],
            }
        };
        // The layout the writer reports: the program's input arrays back to back.
        let names: Vec<&str> = point.inputs.iter().map(|i| i.name.as_str()).collect();
        let want_names: &[&str] = match kind {
            Kind::InverseDynamics | Kind::Regressor => &["q", "qd", "qdd"],
            Kind::Coriolis | Kind::LoopGamma => &["q", "qd"],
            Kind::ForwardDynamics => &["q", "qd", "tau"],
            _ => &["q"],
        };
        assert_eq!(names, want_names, "{what}");
        let inputs: Vec<f32> = states
            .iter()
            .flat_map(|st| arrays(st).concat())
            .map(|x| x as f32)
            .collect();
        let kernel = module.kernel(&spec(point)).expect("pipeline");
        let got = kernel.run(&inputs).expect("run");
        assert_eq!(got.len(), STATES * point.output_stride, "{what}");
        let mut worst = 0.0f64;
        for (s, st) in states.iter().enumerate() {
            let g: Vec<f64> = got[s * point.output_stride..(s + 1) * point.output_stride]
                .iter()
                .map(|&x| x as f64)
                .collect();
            if *kind == Kind::ForwardDynamics {
                let m = oracle.mass_matrix(&st.q).unwrap();
                let b = DVector::from_vec(st.tau.clone()) - oracle.bias(&st.q, &st.qd).unwrap();
                let r = &m * DVector::from_vec(g.clone()) - &b;
                let scale =
                    1.0 + b.amax() + m.amax() * g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
                let err = r.amax() / scale;
                worst = worst.max(err);
                assert!(err <= TOL, "{what} state {s}: residual {:e}", r.amax());
                continue;
            }
            let want = match kind {
                Kind::InverseDynamics => oracle
                    .inverse_dynamics(&st.q, &st.qd, &st.qdd)
                    .unwrap()
                    .as_slice()
                    .to_vec(),
                Kind::MassMatrix => row_major(&oracle.mass_matrix(&st.q).unwrap()),
                Kind::Coriolis => oracle.coriolis(&st.q, &st.qd).unwrap().as_slice().to_vec(),
                Kind::Gravity => oracle.gravity(&st.q).unwrap().as_slice().to_vec(),
                Kind::Fk(k) => {
                    let t = oracle.frame_pose(&st.q, &outputs.frames[*k].name).unwrap();
                    row_major(&DMatrix::from_iterator(4, 4, t.iter().copied()))
                }
                Kind::Jacobian(k) => row_major(
                    &oracle
                        .frame_jacobian(&st.q, &outputs.frames[*k].name, Alignment::World)
                        .unwrap(),
                ),
                Kind::Regressor => row_major(&oracle.regressor(&st.q, &st.qd, &st.qdd).unwrap()),
                Kind::PotentialEnergy => vec![oracle.potential_energy(&st.q).unwrap()],
                Kind::Friction => oracle.friction(&st.qd).unwrap().as_slice().to_vec(),
                Kind::LoopResidual => oracle.loop_residual(&st.q).unwrap().as_slice().to_vec(),
                Kind::LoopJacobian => row_major(&oracle.loop_jacobian(&st.q).unwrap()),
                Kind::LoopGamma => oracle
                    .loop_gamma(&st.q, &st.qd)
                    .unwrap()
                    .as_slice()
                    .to_vec(),
                Kind::ForwardDynamics => unreachable!("checked above"),
                Kind::InverseDynamicsDerivatives
                | Kind::ForwardDynamicsDerivatives
                | Kind::JacobianDot(_) => {
                    unreachable!("derivative functions are not in the default selection")
                }
                Kind::BaseRegressor => unreachable!("no base map is given here"),
                Kind::Floating(_) => unreachable!("the robots checked here have fixed bases"),
            };
            assert_eq!(want.len(), g.len(), "{what}");
            let scale = want.iter().fold(1.0f64, |m, x| m.max(x.abs()));
            let err = g
                .iter()
                .zip(&want)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                / scale;
            worst = worst.max(err);
            assert!(
                err <= TOL,
                "{what} state {s}: error {:e} of scale {scale:e}\n gpu    {g:?}\n oracle {want:?}",
                err * scale
            );
        }
        eprintln!("{what}: largest error {worst:.1e} of the output's scale");
    }
}

#[test]
fn puma560_on_the_gpu_matches_the_oracle() {
    check_robot("puma560.toml", 11);
}

#[test]
fn arm7_urdf_on_the_gpu_matches_the_oracle() {
    check_robot("arm7.urdf", 12);
}

#[test]
fn scara_on_the_gpu_matches_the_oracle() {
    check_robot("scara.toml", 13);
}
