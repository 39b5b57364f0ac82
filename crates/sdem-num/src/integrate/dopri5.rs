//! Dormand–Prince 5(4): an adaptive explicit Runge–Kutta pair with error control and
//! dense output.
//!
//! The solution advances with the fifth-order weights (order 5, "local extrapolation");
//! the embedded fourth-order solution estimates the local error, and the step size adapts
//! so that the scaled error norm `‖e_i / (atol + rtol · max(|y_i|, |y_i,new|))‖_RMS ≤ 1`.
//! Seven stages per step, six new evaluations (the last stage is reused, "first same as
//! last"). Between steps the solution is available from a fourth-order continuous
//! extension. Use it for accurate reference trajectories and conservation checks; at
//! fixed step ([`Dopri5::step_fixed`]) it is a plain fifth-order method.
//!
//! Coefficients: J. R. Dormand and P. J. Prince, "A family of embedded Runge–Kutta
//! formulae", J. Comp. Appl. Math. 6 (1980); the dense-output weights are those of
//! E. Hairer, S. P. Nørsett and G. Wanner, *Solving Ordinary Differential Equations I*,
//! 2nd ed., Springer 1993, §II.6.

use super::{SecondOrderSystem, State};
use crate::error::{SolverError, SolverResult};

const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// Fifth-order weights (equal to the last row of `A`).
const B: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// `b − b̂`: fifth- minus fourth-order weights, the local error estimate.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Dense-output weights (Hairer, Nørsett and Wanner).
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

/// A callback receiving `(t, q, q̇)` at output times.
pub type Observer<'a> = dyn FnMut(f64, &[f64], &[f64]) -> SolverResult<()> + 'a;

/// Tolerances and step limits of the adaptive integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step allowed, s.
    pub max_step: f64,
    /// Smallest step allowed before giving up, s.
    pub min_step: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-9,
            atol: 1e-9,
            max_step: f64::INFINITY,
            min_step: 1e-14,
        }
    }
}

/// Counters of an adaptive run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Statistics {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Acceleration evaluations.
    pub evaluations: usize,
}

/// The Dormand–Prince workspace; the state vector is `y = [q; q̇]`.
#[derive(Clone, Debug)]
pub struct Dopri5 {
    n: usize,
    k: [Vec<f64>; 7],
    y: Vec<f64>,
    y_new: Vec<f64>,
    stage: Vec<f64>,
    err: Vec<f64>,
    /// Dense-output coefficients of the last accepted step (5 blocks of `2n`).
    cont: [Vec<f64>; 5],
    /// `k[0]` holds `f(t, y)` for the current state.
    fsal_valid: bool,
    /// The step size to try next.
    h_next: f64,
    stats: Statistics,
}

impl Dopri5 {
    /// A workspace for `dof` coordinates.
    pub fn new(dof: usize) -> Dopri5 {
        let z = || vec![0.0; 2 * dof];
        Dopri5 {
            n: dof,
            k: [z(), z(), z(), z(), z(), z(), z()],
            y: z(),
            y_new: z(),
            stage: z(),
            err: z(),
            cont: [z(), z(), z(), z(), z()],
            fsal_valid: false,
            h_next: 0.0,
            stats: Statistics::default(),
        }
    }

    /// The counters so far.
    pub fn statistics(&self) -> Statistics {
        self.stats
    }

    /// `out = f(t, y)` with `f = (q̇, a(t, q, q̇))`.
    fn rhs(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        t: f64,
        which: usize,
    ) -> SolverResult<()> {
        let n = self.n;
        let (q, qd) = self.stage.split_at(n);
        let k = &mut self.k[which];
        k[..n].copy_from_slice(qd);
        system.acceleration(t, q, qd, &mut k[n..])?;
        self.stats.evaluations += 1;
        Ok(())
    }

    /// Computes stages 1–6 and `y_new` for a step of `h` from `(t, y)`; `k[0]` must hold
    /// `f(t, y)`. Stage 7 is `f(t + h, y_new)`.
    fn attempt(&mut self, system: &mut dyn SecondOrderSystem, t: f64, h: f64) -> SolverResult<()> {
        let m = 2 * self.n;
        for s in 1..7 {
            for i in 0..m {
                let mut acc = self.y[i];
                for (j, a) in A[s].iter().enumerate().take(s) {
                    acc += h * a * self.k[j][i];
                }
                self.stage[i] = acc;
            }
            if s == 6 {
                self.y_new.copy_from_slice(&self.stage);
            }
            self.rhs(system, t + C[s] * h, s)?;
        }
        for i in 0..m {
            let mut e = 0.0;
            for (j, ej) in E.iter().enumerate() {
                e += ej * self.k[j][i];
            }
            self.err[i] = h * e;
        }
        Ok(())
    }

    /// The scaled RMS norm of the error estimate.
    fn error_norm(&self, tol: &Tolerances) -> f64 {
        let m = 2 * self.n;
        if m == 0 {
            return 0.0;
        }
        let sum: f64 = (0..m)
            .map(|i| {
                let sc = tol.atol + tol.rtol * self.y[i].abs().max(self.y_new[i].abs());
                (self.err[i] / sc).powi(2)
            })
            .sum();
        (sum / m as f64).sqrt()
    }

    fn load(&mut self, state: &State) {
        let n = self.n;
        self.y[..n].copy_from_slice(&state.q);
        self.y[n..].copy_from_slice(&state.qd);
    }

    fn store(&self, state: &mut State) {
        let n = self.n;
        state.q.copy_from_slice(&self.y[..n]);
        state.qd.copy_from_slice(&self.y[n..]);
    }

    /// One step of fixed size `h` with the fifth-order weights, no error control.
    pub fn step_fixed(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        h: f64,
    ) -> SolverResult<()> {
        self.load(state);
        self.stage.copy_from_slice(&self.y);
        self.rhs(system, state.t, 0)?;
        self.attempt(system, state.t, h)?;
        let m = 2 * self.n;
        for i in 0..m {
            let mut acc = self.y[i];
            for (j, b) in B.iter().enumerate() {
                acc += h * b * self.k[j][i];
            }
            self.y[i] = acc;
        }
        self.store(state);
        state.t += h;
        self.fsal_valid = false;
        Ok(())
    }

    /// Forgets the cached derivative and step size (call after changing the state from
    /// outside, e.g. after projecting it onto the constraint manifold).
    pub fn reset(&mut self) {
        self.fsal_valid = false;
    }

    /// Takes one accepted adaptive step from `state`, never past `t_end`; returns the step
    /// size taken. Afterwards [`Dopri5::dense`] interpolates within the step.
    pub fn step_adaptive(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        t_end: f64,
        tol: &Tolerances,
    ) -> SolverResult<f64> {
        let m = 2 * self.n;
        let t = state.t;
        if !self.fsal_valid {
            self.load(state);
            self.stage.copy_from_slice(&self.y);
            self.rhs(system, t, 0)?;
            self.fsal_valid = true;
            if self.h_next <= 0.0 {
                self.h_next = self.initial_step(tol, t_end - t);
            }
        }
        let mut h = self.h_next.min(tol.max_step).min(t_end - t);
        loop {
            if h < tol.min_step || !h.is_finite() {
                return Err(SolverError::StepSizeTooSmall { t, h });
            }
            self.attempt(system, t, h)?;
            let err = self.error_norm(tol);
            // Standard controller: factor 0.9 · err^(−1/5), limited to [0.2, 10].
            let factor = if err == 0.0 {
                10.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 10.0)
            };
            if err.is_finite() && err <= 1.0 {
                // Dense output before overwriting y.
                for i in 0..m {
                    let dy = self.y_new[i] - self.y[i];
                    let bspl = h * self.k[0][i] - dy;
                    self.cont[0][i] = self.y[i];
                    self.cont[1][i] = dy;
                    self.cont[2][i] = bspl;
                    self.cont[3][i] = dy - h * self.k[6][i] - bspl;
                    let mut d = 0.0;
                    for (j, dj) in D.iter().enumerate() {
                        d += dj * self.k[j][i];
                    }
                    self.cont[4][i] = h * d;
                }
                self.y.copy_from_slice(&self.y_new);
                let (first, rest) = self.k.split_at_mut(1);
                first[0].copy_from_slice(&rest[5]);
                self.store(state);
                state.t = if t_end - (t + h) <= 1e-15 * t_end.abs().max(1.0) {
                    t_end
                } else {
                    t + h
                };
                if !self.y.iter().all(|v| v.is_finite()) {
                    return Err(SolverError::NonFinite(state.t));
                }
                self.stats.accepted += 1;
                self.h_next = h * factor;
                return Ok(h);
            }
            self.stats.rejected += 1;
            h *= if err.is_finite() {
                factor.min(1.0)
            } else {
                0.2
            };
        }
    }

    /// A first step size from the initial derivative (Hairer's heuristic, simplified).
    fn initial_step(&self, tol: &Tolerances, span: f64) -> f64 {
        let m = 2 * self.n;
        if m == 0 {
            return span;
        }
        let mut d0 = 0.0;
        let mut d1 = 0.0;
        for i in 0..m {
            let sc = tol.atol + tol.rtol * self.y[i].abs();
            d0 += (self.y[i] / sc).powi(2);
            d1 += (self.k[0][i] / sc).powi(2);
        }
        let (d0, d1) = ((d0 / m as f64).sqrt(), (d1 / m as f64).sqrt());
        let h = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h.min(span).min(tol.max_step).max(tol.min_step * 10.0)
    }

    /// The solution at `theta ∈ [0, 1]` of the last accepted step (fourth-order dense
    /// output), as `q` and `q̇`.
    pub fn dense(&self, theta: f64, q: &mut [f64], qd: &mut [f64]) {
        let n = self.n;
        let th1 = 1.0 - theta;
        for i in 0..2 * n {
            let v = self.cont[0][i]
                + theta
                    * (self.cont[1][i]
                        + th1
                            * (self.cont[2][i]
                                + theta * (self.cont[3][i] + th1 * self.cont[4][i])));
            if i < n {
                q[i] = v;
            } else {
                qd[i - n] = v;
            }
        }
    }

    /// Integrates from `state` to `t_end`, calling `observe(t, q, q̇)` at every output time
    /// `t0 + k·dt_out` (including `t_end` if it falls on the grid) from the dense output.
    pub fn integrate(
        &mut self,
        system: &mut dyn SecondOrderSystem,
        state: &mut State,
        t_end: f64,
        dt_out: f64,
        tol: &Tolerances,
        observe: &mut Observer<'_>,
    ) -> SolverResult<Statistics> {
        let n = self.n;
        let t0 = state.t;
        let mut k_out = 1usize;
        let mut q = vec![0.0; n];
        let mut qd = vec![0.0; n];
        while state.t < t_end {
            let t_start = state.t;
            let h = self.step_adaptive(system, state, t_end, tol)?;
            loop {
                let t_out = t0 + k_out as f64 * dt_out;
                if t_out > state.t + 1e-12 * dt_out || t_out > t_end + 1e-12 * dt_out {
                    break;
                }
                let theta = ((t_out - t_start) / h).clamp(0.0, 1.0);
                self.dense(theta, &mut q, &mut qd);
                observe(t_out, &q, &qd)?;
                k_out += 1;
            }
        }
        Ok(self.stats)
    }
}
