//! The runner itself: errors come back as values (a bad module, a missing entry
//! point, inputs that are not whole states), a batch larger than one grid row
//! (more than 65,535 workgroups) reaches every state, an empty batch is empty,
//! and a batch can be dispatched again with the same result.
//!
//! Without an adapter the tests skip with a printed reason, except under
//! `CI=true`, where they fail.

mod common;

use common::{example, generate, gpu_or_skip, outputs, spec};
use sdem_codegen::backend::wgsl::Options;
use sdem_codegen::robot::Kind;
use sdem_gpu_runner::{Error, KernelSpec};
use sdem_num::Oracle;

#[test]
fn invalid_modules_and_specs_are_errors() {
    let Some(gpu) = gpu_or_skip("errors") else {
        return;
    };
    let bad = "@compute @workgroup_size(64)\nfn main() { let x: f32 = undefined_name; }\n";
    match gpu.compile(bad) {
        Err(Error::Shader(message)) => assert!(message.contains("undefined_name"), "{message}"),
        other => panic!("expected a shader error, got {other:?}"),
    }
    let robot = sdem_dynamics::model::load(example("puma560.toml")).unwrap();
    let outputs = outputs(&robot);
    let (_, source, points) = generate(&outputs, &[Kind::Gravity], &Options::default());
    let module = gpu.compile(&source).unwrap();
    let missing = KernelSpec {
        entry_point: "no_such_function".into(),
        ..spec(&points[0])
    };
    assert!(matches!(
        module.kernel(&missing),
        Err(Error::Pipeline { entry_point, .. }) if entry_point == "no_such_function"
    ));
    let kernel = module.kernel(&spec(&points[0])).unwrap();
    assert!(matches!(
        kernel.run(&[0.0; 7]),
        Err(Error::Stride { len: 7, stride: 6 })
    ));
    assert_eq!(kernel.run(&[]).unwrap(), Vec::<f32>::new());
}

#[test]
fn a_batch_past_one_grid_row_reaches_every_state() {
    let Some(gpu) = gpu_or_skip("grid") else {
        return;
    };
    let robot = sdem_dynamics::model::load(example("puma560.toml")).unwrap();
    let outputs = outputs(&robot);
    // Workgroups of one invocation: 70,000 states need a second row of the grid.
    let options = Options {
        workgroup_size: 1,
        name: None,
    };
    let (_, source, points) = generate(&outputs, &[Kind::Gravity], &options);
    assert_eq!(sdem_gpu_runner::grid(70_000, 1), (65_535, 2));
    let module = gpu.compile(&source).unwrap();
    let kernel = module.kernel(&spec(&points[0])).unwrap();
    let states = 70_000;
    let q: Vec<f32> = (0..states * 6)
        .map(|i| ((i * 7919) % 6283) as f32 * 1e-3 - 3.1)
        .collect();
    let batch = kernel.upload(&q).unwrap();
    assert_eq!(batch.states(), states);
    batch.dispatch().unwrap();
    let g = batch.read().unwrap();
    batch.dispatch().unwrap();
    assert_eq!(batch.read().unwrap(), g, "a second dispatch differs");
    let mut oracle = Oracle::new(&robot).unwrap();
    // States at the start, around the row boundary and at the end.
    for s in [0, 1, 65_534, 65_535, 65_536, states - 1] {
        let qs: Vec<f64> = q[s * 6..s * 6 + 6].iter().map(|&x| x as f64).collect();
        let want = oracle.gravity(&qs).unwrap();
        let scale = want.amax().max(1.0);
        for j in 0..6 {
            let err = (g[s * 6 + j] as f64 - want[j]).abs();
            assert!(
                err <= 1e-4 * scale,
                "state {s}: g[{j}] {} vs {}",
                g[s * 6 + j],
                want[j]
            );
        }
    }
}

/// A batch run in chunks gives exactly the outputs of one dispatch over all of it;
/// `run` chunks by itself what one binding cannot hold.
#[test]
fn a_batch_run_in_chunks_equals_one_dispatch() {
    let Some(gpu) = gpu_or_skip("chunks") else {
        return;
    };
    let robot = sdem_dynamics::model::load(example("puma560.toml")).unwrap();
    let outputs = outputs(&robot);
    let options = Options::default();
    let (_, source, points) = generate(&outputs, &[Kind::Gravity], &options);
    let module = gpu.compile(&source).unwrap();
    let kernel = module.kernel(&spec(&points[0])).unwrap();
    let states = 10_001;
    let q: Vec<f32> = (0..states * 6)
        .map(|i| ((i * 7919) % 6283) as f32 * 1e-3 - 3.1)
        .collect();
    let whole = kernel.run(&q).unwrap();
    assert_eq!(whole.len(), states * 6);
    for chunk in [1_000, 4_096, 9_999] {
        assert_eq!(
            kernel.run_in_chunks(&q, chunk).unwrap(),
            whole,
            "chunks of {chunk}"
        );
    }
    assert!(kernel.max_states() >= states);
    assert!(
        kernel.run_in_chunks(&q[..7], 100).is_err(),
        "a partial state"
    );
}
