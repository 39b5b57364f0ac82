//! The JIT (`sdem-jit`) on every function of every robot description
//! (`examples/`, `tests/in/good/`), made as `sdem verify` makes them (the floating
//! functions for floating robots over the Lagrange–Euler reach), at random states:
//! 1,000 for the PUMA 560 and the 7-joint arm, 100 for the others.
//!
//! - `f64` against the IR evaluator: `|jit − eval|∞ ≤ 1e-12 · max(1, |eval|∞)`
//!   (they differ by the rounding of multiply-adds and the ulp of the inline
//!   `sin`/`cos`); forward dynamics by the backward error, which does not grow with
//!   the mass matrix's condition number;
//! - `f64` against the numeric oracle: 1e-9 relative, as `sdem verify` judges;
//! - `f32` against the `f64` evaluator: 1e-5 normwise, the bound of
//!   docs/f32-accuracy.md (or, for a small difference of large terms such as a
//!   potential energy, twice the evaluator's own `f32` error), forward dynamics
//!   1e-4 backward, as the generated f32 C;
//! - against the generated C, compiled by `cc`: bit for bit, for the JIT with or
//!   without multiply-adds (whichever the C compiler's `FP_FAST_FMA` chose).
//! - two states at a time (`Options::pairs`): a batch of them bit for bit the
//!   states one by one.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use sdem_cli::verify::{compare, evaluate_generated_c, inputs, random_states, State};
use sdem_codegen::api::{generate, Generated, Options as GenerateOptions};
use sdem_codegen::backend::c::{self, Options as COptions};
use sdem_codegen::backend::{write_files, Unit};
use sdem_codegen::ir::eval::Evaluator;
use sdem_codegen::robot::Kind;
use sdem_dynamics::Robot;
use sdem_jit::{compile, Function, Options};
use sdem_num::Oracle;

/// A robot's functions, as `sdem verify` checks them by default.
struct Case {
    name: String,
    robot: Robot,
    generated: Generated,
    unit: Unit,
}

fn case(path: &Path) -> Case {
    let robot = sdem_dynamics::model::load(path).expect("a good description");
    // The functions `sdem build` makes by default, by the one driver.
    let (unit, generated) = generate(&robot, &GenerateOptions::default()).expect("generate");
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    Case {
        name,
        robot,
        generated,
        unit,
    }
}

fn states_for(case: &Case) -> usize {
    if ["arm7.urdf", "puma560.toml"].contains(&case.name.as_str()) {
        1000
    } else {
        100
    }
}

fn jit<T: sdem_jit::Real>(unit: &Unit, options: &Options) -> Vec<Function<T>> {
    let programs: Vec<_> = unit.functions.iter().map(|f| &f.program).collect();
    compile::<T>(&programs, options).expect("the JIT compiles every program")
}

/// Function `f` at state `st`, all outputs concatenated.
fn call<T: sdem_jit::Real>(f: &Function<T>, args: &[&[T]]) -> Vec<T> {
    let mut out: Vec<Vec<T>> = f
        .output_lens()
        .iter()
        .map(|&n| vec![T::default(); n])
        .collect();
    let mut refs: Vec<&mut [T]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    f.eval(args, &mut refs).expect("arrays fit");
    out.concat()
}

/// The evaluator's `f32` arithmetic on the arrays of `f`.
fn eval_f32(e: &mut Evaluator, f: &Function<f32>, args: &[&[f32]]) -> Vec<f64> {
    let mut out: Vec<Vec<f32>> = f.output_lens().iter().map(|&n| vec![0.0; n]).collect();
    let mut refs: Vec<&mut [f32]> = out.iter_mut().map(|v| v.as_mut_slice()).collect();
    e.eval_f32(args, &mut refs).expect("arrays fit");
    out.concat().iter().map(|&x| x as f64).collect()
}

fn amax(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// The forward-dynamics system `(M, τ − bias)` of `kind` at `st`, or `None`.
fn system(oracle: &mut Oracle, kind: &Kind, st: &State) -> Option<(DMatrix<f64>, DVector<f64>)> {
    match kind {
        Kind::ForwardDynamics => {
            let m = oracle.mass_matrix(&st.q).unwrap();
            let b = DVector::from_column_slice(&st.tau) - oracle.bias(&st.q, &st.qd).unwrap();
            Some((m, b))
        }
        Kind::Floating("floating_forward_dynamics") => {
            Some(sdem_cli::verify::floating_system(oracle, st).unwrap())
        }
        _ => None,
    }
}

/// `|M x − b|∞ / (1 + |b|∞ + |M|∞ |x|∞)`.
fn backward_error((m, b): &(DMatrix<f64>, DVector<f64>), x: &[f64]) -> f64 {
    let x = DVector::from_column_slice(x);
    (m * &x - b).amax() / (1.0 + b.amax() + m.amax() * x.amax())
}

#[test]
fn every_function_of_every_robot_matches_the_evaluator_and_the_oracle() {
    for path in sdem_tests::description_paths() {
        let c = case(&path);
        let mut oracle = Oracle::new(&c.robot).unwrap();
        let states = random_states(c.robot.dof(), states_for(&c), 20);
        let functions = jit::<f64>(&c.unit, &Options::default());
        let functions32 = jit::<f32>(&c.unit, &Options::default());
        let mut evaluators: Vec<Evaluator> = c
            .unit
            .functions
            .iter()
            .map(|f| Evaluator::new(&f.program).unwrap())
            .collect();
        let mut values = Vec::with_capacity(states.len());
        let (mut worst, mut worst32) = (0.0f64, 0.0f64);
        for (si, st) in states.iter().enumerate() {
            let mut row = Vec::with_capacity(functions.len());
            for (k, (f, f32_)) in functions.iter().zip(&functions32).enumerate() {
                let args = inputs(&c.unit, k, st).unwrap();
                let got = call(f, &args);
                let want = evaluators[k].eval_to_vecs(&args).unwrap().concat();
                let what = format!("{} {} state {si}", c.name, f.name());
                let args32: Vec<Vec<f32>> = args
                    .iter()
                    .map(|a| a.iter().map(|&x| x as f32).collect())
                    .collect();
                let refs32: Vec<&[f32]> = args32.iter().map(Vec::as_slice).collect();
                let got32: Vec<f64> = call(f32_, &refs32).iter().map(|&x| x as f64).collect();
                match system(&mut oracle, &c.generated.kinds[k], st) {
                    Some(sys) => {
                        let (e, e32) = (backward_error(&sys, &got), backward_error(&sys, &got32));
                        assert!(e <= 1e-12, "{what}: backward error {e:e}");
                        assert!(e32 <= 1e-4, "{what}: f32 backward error {e32:e}");
                    }
                    None => {
                        let scale = amax(&want).max(1.0);
                        let diff: Vec<f64> = got.iter().zip(&want).map(|(a, b)| a - b).collect();
                        let e = amax(&diff) / scale;
                        worst = worst.max(e);
                        assert!(e <= 1e-12, "{what}: {e:e} from the evaluator");
                        let normwise = |y: &[f64]| {
                            let diff: Vec<f64> = y.iter().zip(&want).map(|(a, b)| a - b).collect();
                            amax(&diff) / amax(&want).max(f64::MIN_POSITIVE)
                        };
                        let e32 = normwise(&got32);
                        worst32 = worst32.max(e32);
                        // A small difference of large terms (a potential energy) keeps
                        // the terms' error: then no worse than twice the evaluator's f32.
                        let interp32 = normwise(&eval_f32(&mut evaluators[k], f32_, &refs32));
                        assert!(
                            e32 <= 1e-5f64.max(2.0 * interp32),
                            "{what}: f32 {e32:e} normwise (evaluator in f32 {interp32:e})"
                        );
                    }
                }
                row.push(got);
            }
            values.push(row);
        }
        let rows = compare(&mut oracle, &c.generated, &c.unit, &states, |si, k| {
            Ok(values[si][k].clone())
        })
        .unwrap();
        for r in rows {
            assert!(r.max_rel <= 1e-9, "{}: {r:?} against the oracle", c.name);
        }
        eprintln!(
            "{}: {} functions, {} states; largest difference from the evaluator {worst:.1e} (f64), {worst32:.1e} (f32)",
            c.name,
            functions.len(),
            states.len()
        );
    }
}

#[test]
fn the_jit_computes_what_the_generated_c_computes_bit_for_bit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    for file in ["puma560.toml", "arm7.urdf"] {
        let c = case(&root.join(file));
        let dir = std::env::temp_dir().join(format!("sdem-jit-c-{file}-{}", std::process::id()));
        let options = COptions::default();
        write_files(&dir, &c::write(&c.unit, &options).unwrap()).unwrap();
        let states = random_states(c.robot.dof(), states_for(&c), 21);
        let generated = evaluate_generated_c(&dir, &c.unit, &options, "cc", &states).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let variants = [true, false].map(|fma| {
            jit::<f64>(
                &c.unit,
                &Options {
                    fma,
                    ..Options::default()
                },
            )
        });
        let equal = |functions: &[Function<f64>]| {
            states.iter().zip(&generated).all(|(st, want)| {
                functions.iter().enumerate().all(|(k, f)| {
                    let got = call(f, &inputs(&c.unit, k, st).unwrap());
                    got.iter()
                        .zip(&want[k])
                        .all(|(a, b)| a.to_bits() == b.to_bits())
                })
            })
        };
        assert!(
            variants.iter().any(|v| equal(v)),
            "{file}: the generated C differs from the JIT"
        );
    }
}

#[test]
fn two_states_at_a_time_are_every_function_of_every_robot_bit_for_bit() {
    for path in sdem_tests::description_paths() {
        let c = case(&path);
        // An odd count: the last state goes to the one-state code.
        let states = random_states(c.robot.dof(), states_for(&c) + 1, 22);
        let pairs = Options {
            pairs: true,
            ..Options::default()
        };
        let one = jit::<f64>(&c.unit, &Options::default());
        for (k, (f, g)) in jit::<f64>(&c.unit, &pairs).iter().zip(&one).enumerate() {
            let args: Vec<Vec<&[f64]>> = states
                .iter()
                .map(|st| inputs(&c.unit, k, st).unwrap())
                .collect();
            let batch_inputs: Vec<Vec<f64>> = (0..args[0].len())
                .map(|a| args.iter().flat_map(|s| s[a].iter().copied()).collect())
                .collect();
            let ins: Vec<&[f64]> = batch_inputs.iter().map(Vec::as_slice).collect();
            let mut outs: Vec<Vec<f64>> = f
                .output_lens()
                .iter()
                .map(|&n| vec![f64::NAN; n * states.len()])
                .collect();
            let mut refs: Vec<&mut [f64]> = outs.iter_mut().map(Vec::as_mut_slice).collect();
            f.eval_batch(states.len(), &ins, &mut refs).unwrap();
            for (s, a) in args.iter().enumerate() {
                let want = call(g, a);
                let got: Vec<f64> = outs
                    .iter()
                    .zip(f.output_lens())
                    .flat_map(|(o, &n)| o[s * n..(s + 1) * n].iter().copied())
                    .collect();
                assert!(
                    got.iter()
                        .zip(&want)
                        .all(|(x, y)| x.to_bits() == y.to_bits()),
                    "{} {} state {s}: {got:?} vs {want:?}",
                    c.name,
                    f.name()
                );
            }
        }
    }
}
