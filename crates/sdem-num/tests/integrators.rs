//! The integrators against exact solutions: convergence orders by step halving, dense
//! output, step-size control and stiff stability.

use sdem_num::integrate::dopri5::{Dopri5, Tolerances};
use sdem_num::integrate::euler::SemiImplicitEuler;
use sdem_num::integrate::implicit::BackwardEuler;
use sdem_num::integrate::rk4::Rk4;
use sdem_num::integrate::{FixedStep, SecondOrderSystem, State};
use sdem_num::SolverResult;

/// The damped oscillator `q̈ = −ω² q − 2ζω q̇` (exact solution known).
struct Oscillator {
    omega: f64,
    zeta: f64,
}

impl SecondOrderSystem for Oscillator {
    fn dof(&self) -> usize {
        1
    }
    fn acceleration(
        &mut self,
        _t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> SolverResult<()> {
        qdd[0] = -self.omega * self.omega * q[0] - 2.0 * self.zeta * self.omega * qd[0];
        Ok(())
    }
}

impl Oscillator {
    /// Exact `q(t)` for `q(0) = 1`, `q̇(0) = 0`, underdamped.
    fn exact(&self, t: f64) -> (f64, f64) {
        let wd = self.omega * (1.0 - self.zeta * self.zeta).sqrt();
        let s = self.zeta * self.omega;
        let e = (-s * t).exp();
        let q = e * ((wd * t).cos() + s / wd * (wd * t).sin());
        let qd = -e * (self.omega * self.omega / wd) * (wd * t).sin();
        (q, qd)
    }
}

/// The error at t = 1 after integrating with `steps` fixed steps.
fn error(stepper: &mut dyn FnMut(&mut Oscillator, &mut State, f64), steps: usize) -> f64 {
    let mut sys = Oscillator {
        omega: 2.0,
        zeta: 0.1,
    };
    let mut state = State::new(0.0, vec![1.0], vec![0.0]);
    let h = 1.0 / steps as f64;
    for _ in 0..steps {
        stepper(&mut sys, &mut state, h);
    }
    let (q, qd) = sys.exact(1.0);
    (state.q[0] - q).abs().max((state.qd[0] - qd).abs())
}

/// Observed order from errors at steps h, h/2, h/4 (the mean of both ratios).
fn observed_order(stepper: &mut dyn FnMut(&mut Oscillator, &mut State, f64), steps: usize) -> f64 {
    let e1 = error(stepper, steps);
    let e2 = error(stepper, 2 * steps);
    let e3 = error(stepper, 4 * steps);
    0.5 * ((e1 / e2).log2() + (e2 / e3).log2())
}

fn fixed(mut method: impl FixedStep) -> impl FnMut(&mut Oscillator, &mut State, f64) {
    move |sys, state, h| method.step(sys, state, h).unwrap()
}

#[test]
fn rk4_is_fourth_order() {
    let p = observed_order(&mut fixed(Rk4::new(1)), 20);
    assert!((p - 4.0).abs() < 0.15, "order {p}");
    assert_eq!(Rk4::new(1).order(), 4);
}

#[test]
fn semi_implicit_euler_is_first_order() {
    let p = observed_order(&mut fixed(SemiImplicitEuler::new(1)), 200);
    assert!((p - 1.0).abs() < 0.1, "order {p}");
}

#[test]
fn backward_euler_is_first_order() {
    let p = observed_order(&mut fixed(BackwardEuler::new(1)), 200);
    assert!((p - 1.0).abs() < 0.1, "order {p}");
}

#[test]
fn dopri5_is_fifth_order_at_fixed_step() {
    let mut dopri = Dopri5::new(1);
    let p = observed_order(
        &mut |sys, state, h| dopri.step_fixed(sys, state, h).unwrap(),
        20,
    );
    assert!((p - 5.0).abs() < 0.2, "order {p}");
}

#[test]
fn dopri5_adaptive_meets_its_tolerance_and_dense_output_is_accurate() {
    let mut sys = Oscillator {
        omega: 3.0,
        zeta: 0.05,
    };
    let mut dopri = Dopri5::new(1);
    let mut state = State::new(0.0, vec![1.0], vec![0.0]);
    let tol = Tolerances {
        rtol: 1e-10,
        atol: 1e-10,
        ..Tolerances::default()
    };
    let mut worst = 0.0f64;
    let mut outputs = 0;
    let stats = dopri
        .integrate(&mut sys, &mut state, 5.0, 0.01, &tol, &mut |t, q, qd| {
            let (eq, eqd) = Oscillator {
                omega: 3.0,
                zeta: 0.05,
            }
            .exact(t);
            worst = worst.max((q[0] - eq).abs()).max((qd[0] - eqd).abs());
            outputs += 1;
            Ok(())
        })
        .unwrap();
    assert_eq!(outputs, 500);
    assert!(worst < 1e-8, "dense output error {worst}");
    // Far fewer steps than outputs: the dense output, not tiny steps, gives the grid.
    assert!(stats.accepted < 400 && stats.rejected < 20, "{stats:?}");
    assert!((state.t - 5.0).abs() < 1e-12);
    // A looser tolerance gives a larger error: the control is doing something.
    let mut loose = Dopri5::new(1);
    let mut state = State::new(0.0, vec![1.0], vec![0.0]);
    let tol = Tolerances {
        rtol: 1e-5,
        atol: 1e-5,
        ..Tolerances::default()
    };
    let mut worst_loose = 0.0f64;
    loose
        .integrate(&mut sys, &mut state, 5.0, 0.01, &tol, &mut |t, q, _| {
            let (eq, _) = Oscillator {
                omega: 3.0,
                zeta: 0.05,
            }
            .exact(t);
            worst_loose = worst_loose.max((q[0] - eq).abs());
            Ok(())
        })
        .unwrap();
    assert!(
        worst_loose > 10.0 * worst && worst_loose < 1e-3,
        "{worst_loose} vs {worst}"
    );
}

/// A stiff, heavily damped spring (eigenvalues about −1 and −10⁶): backward Euler is stable
/// at a step 100× beyond RK4's stability limit, RK4 is not.
#[test]
fn backward_euler_is_stable_on_a_stiff_system_where_rk4_blows_up() {
    let omega = 1000.0;
    let zeta = 500.0;
    let h = 1e-3;
    let mut stiff = Oscillator { omega, zeta };
    let mut implicit = BackwardEuler::new(1);
    let mut state = State::new(0.0, vec![1.0], vec![0.0]);
    for _ in 0..1000 {
        implicit.step(&mut stiff, &mut state, h).unwrap();
    }
    // Slow mode: λ ≈ −ω/(2ζ) = −1; after 1 s q ≈ e^{−1}.
    assert!((state.q[0] - (-1.0f64).exp()).abs() < 0.01, "{:?}", state.q);
    let mut rk4 = Rk4::new(1);
    let mut state = State::new(0.0, vec![1.0], vec![0.0]);
    for _ in 0..100 {
        rk4.step(&mut stiff, &mut state, h).unwrap();
    }
    assert!(
        state.q[0].is_nan() || state.q[0].abs() >= 1e3,
        "RK4 should be unstable here: {:?}",
        state.q
    );
}
