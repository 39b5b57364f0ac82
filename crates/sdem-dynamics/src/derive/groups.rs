//! The output groups of one derivation, each a step of
//! [`super::Model::derive_with_progress`]: the dynamics (`D`, `h`, `g`, `τ` and
//! the potential energy), the frames' kinematics and the loop equations. Each
//! step adds its line to the report and ticks the progress.

use std::time::{Duration, Instant};

use sdem_poly::Poly;

use super::mass::Composite;
use super::{
    coriolis, frames, gravity, loops, mass, sum_tree, within, Christoffel, CoriolisMethod,
    DeriveOptions, FrameKinematics, LoopEquations, Reducer, Result,
};
use crate::kinematics::{Kinematics, PolyTransform};
use crate::poly_matrix::PolyMatrix;
use crate::report::{DeriveReport, OutputGroup};
use crate::robot::{BodyId, Robot, Transform};
use crate::symbols::Symbols;

/// Progress of one group: `(group, done, total)`.
pub(super) type Tick<'t> = dyn FnMut(OutputGroup, usize, usize) + 't;

/// What every group of one derivation reads.
pub(super) struct Context<'a> {
    pub robot: &'a Robot,
    pub options: &'a DeriveOptions,
    pub symbols: &'a Symbols,
    pub kin: &'a Kinematics,
    pub reducer: &'a Reducer<'a>,
}

/// Which of `D`, `h`, `g` a derivation needs, for its own outputs or for `τ`.
#[derive(Clone, Copy)]
pub(super) struct Needs {
    pub d: bool,
    pub h: bool,
    pub g: bool,
}

impl Needs {
    /// What `options` asks for.
    pub fn of(options: &DeriveOptions) -> Needs {
        Needs {
            d: options.mass_matrix
                || options.coriolis
                || options.inverse_dynamics
                || options.christoffel_tensor,
            h: options.coriolis || options.inverse_dynamics || options.christoffel_tensor,
            g: options.gravity || options.inverse_dynamics,
        }
    }
}

/// The dynamics outputs, reduced, as [`super::Model`] holds them.
#[derive(Default)]
pub(super) struct Dynamics {
    pub mass_matrix: Option<PolyMatrix>,
    pub coriolis: Option<Vec<Poly>>,
    pub christoffel: Option<Christoffel>,
    pub gravity: Option<Vec<Poly>>,
    pub potential_energy: Option<Poly>,
    pub inverse_dynamics: Option<Vec<Poly>>,
}

impl Context<'_> {
    /// `D`, `h`, `g`, `τ` and the potential energy from the composite inertias
    /// (`comp_time` to make them is charged to `D`, or to `g` without it);
    /// `stop()` between groups ends the derivation early when the regressor beside
    /// it has failed.
    pub fn dynamics(
        &self,
        needs: Needs,
        comps: Option<&[Composite]>,
        comp_time: Duration,
        report: &mut DeriveReport,
        tick: &mut Tick<'_>,
        stop: &mut dyn FnMut() -> Result<()>,
    ) -> Result<Dynamics> {
        let Some(comps) = comps else {
            return Ok(Dynamics::default());
        };
        let options = self.options;
        let mut comp_time = Some(comp_time);
        let mut d_full = None;
        if needs.d {
            let start = Instant::now();
            let d = mass::mass_matrix(self.robot, self.kin, comps, options.max_terms, |a, b| {
                tick(OutputGroup::MassMatrix, a, b)
            })?;
            let time = start.elapsed() + comp_time.take().unwrap_or_default();
            report.push_matrix(OutputGroup::MassMatrix, &d, time);
            d_full = Some(d);
        }
        stop()?;
        let (h_full, christoffel) = match (needs.h, d_full.as_ref()) {
            (true, Some(d)) => {
                let (h, christoffel) = self.coriolis(d, comps, report, tick)?;
                (Some(h), christoffel)
            }
            _ => (None, None),
        };
        stop()?;
        let g_full = if needs.g {
            let start = Instant::now();
            tick(OutputGroup::Gravity, 0, 1);
            let g = gravity::gravity(self.robot, self.kin, comps);
            self.within_limit(OutputGroup::Gravity, "g", &g)?;
            tick(OutputGroup::Gravity, 1, 1);
            let terms = g.iter().map(Poly::len).sum::<usize>();
            let time = start.elapsed() + comp_time.take().unwrap_or_default();
            report.push(OutputGroup::Gravity, g.len(), terms, time);
            Some(g)
        } else {
            None
        };
        stop()?;
        let inverse_dynamics = match (
            options.inverse_dynamics,
            d_full.as_ref(),
            h_full.as_ref(),
            g_full.as_ref(),
        ) {
            (true, Some(d), Some(h), Some(g)) => Some(self.tau(d, h, g, report, tick)?),
            _ => None,
        };
        let reducer = self.reducer;
        Ok(Dynamics {
            mass_matrix: d_full
                .as_ref()
                .filter(|_| options.mass_matrix)
                .map(|d| reducer.matrix_both(d)),
            coriolis: h_full
                .as_ref()
                .filter(|_| options.coriolis)
                .map(|h| reducer.vector(h)),
            christoffel,
            gravity: g_full
                .as_ref()
                .filter(|_| options.gravity)
                .map(|g| reducer.vector(g)),
            potential_energy: options
                .gravity
                .then(|| reducer.poly(&gravity::potential_energy(self.robot, comps))),
            inverse_dynamics,
        })
    }

    /// Fails with the term limit at the first entry `name[i]` of `v` over it.
    fn within_limit(&self, group: OutputGroup, name: &str, v: &[Poly]) -> Result<()> {
        for (i, p) in v.iter().enumerate() {
            within(self.options.max_terms, group, || format!("{name}[{i}]"), p)?;
        }
        Ok(())
    }

    /// `h` (and the reduced Christoffel tensor where asked) from `D`.
    fn coriolis(
        &self,
        d: &PolyMatrix,
        comps: &[Composite],
        report: &mut DeriveReport,
        tick: &mut Tick<'_>,
    ) -> Result<(Vec<Poly>, Option<Christoffel>)> {
        let start = Instant::now();
        let mut tick_h = |a, b| tick(OutputGroup::Coriolis, a, b);
        let tensor = match self.options.coriolis_method {
            CoriolisMethod::Christoffel => coriolis::christoffel(self.symbols, d, &mut tick_h),
            CoriolisMethod::Direct => coriolis::direct(self.robot, self.kin, comps, &mut tick_h),
        };
        let h = coriolis::velocity_vector(self.symbols, &tensor);
        self.within_limit(OutputGroup::Coriolis, "h", &h)?;
        let terms = h.iter().map(Poly::len).sum::<usize>();
        report.push(OutputGroup::Coriolis, h.len(), terms, start.elapsed());
        let christoffel = self
            .options
            .christoffel_tensor
            .then(|| self.reducer.tensor(&tensor));
        Ok((h, christoffel))
    }

    /// `τ = D q̈ + h + g`, reduced.
    fn tau(
        &self,
        d: &PolyMatrix,
        h: &[Poly],
        g: &[Poly],
        report: &mut DeriveReport,
        tick: &mut Tick<'_>,
    ) -> Result<Vec<Poly>> {
        let start = Instant::now();
        let n = self.robot.joints.len();
        let tau_full: Vec<Poly> = (0..n)
            .map(|i| {
                let mut parts = vec![h[i].clone(), g[i].clone()];
                for k in 0..n {
                    if !d.get(i, k).is_zero() {
                        parts.push(d.get(i, k) * &Poly::var(self.symbols.qdd(k)));
                    }
                }
                sum_tree(parts)
            })
            .collect();
        self.within_limit(OutputGroup::InverseDynamics, "tau", &tau_full)?;
        tick(OutputGroup::InverseDynamics, 1, 1);
        let tau = self.reducer.vector(&tau_full);
        let terms = tau.iter().map(Poly::len).sum::<usize>();
        report.push(
            OutputGroup::InverseDynamics,
            tau.len(),
            terms,
            start.elapsed(),
        );
        Ok(tau)
    }

    /// The selected frames' poses and Jacobians from the bodies' world `poses`
    /// (`pose_time` to make them is charged here).
    pub fn frames(
        &self,
        poses: &[PolyTransform],
        wanted: &[(String, BodyId, Transform)],
        pose_time: Duration,
        report: &mut DeriveReport,
        tick: &mut Tick<'_>,
    ) -> Vec<FrameKinematics> {
        let (robot, kin, reducer) = (self.robot, self.kin, self.reducer);
        let start = Instant::now();
        let jacobians = self.options.jacobians;
        let world = jacobians.then(|| frames::world_twists(robot, kin, poses));
        let n = robot.joints.len();
        let mut out = Vec::with_capacity(wanted.len());
        for (idx, (name, body, local)) in wanted.iter().enumerate() {
            let pose = frames::frame_pose(poses, *body, local);
            let jacobian_world = world.as_ref().map(|w| {
                let j = frames::jacobian_world(n, kin, w, *body, &pose);
                reducer.matrix_cols(&j.map(|p| super::chop(p.clone())))
            });
            let jacobian_body = jacobians
                .then(|| reducer.matrix_cols(&frames::jacobian_body(n, kin, *body, local)));
            out.push(FrameKinematics {
                name: name.clone(),
                body: *body,
                pose: pose.to_matrix().map(|p| reducer.poly(p)),
                jacobian_world,
                jacobian_body,
            });
            tick(OutputGroup::Frames, idx + 1, wanted.len());
        }
        let (mut outputs, mut terms) = (0, 0);
        for f in &out {
            for m in [
                Some(&f.pose),
                f.jacobian_world.as_ref(),
                f.jacobian_body.as_ref(),
            ]
            .into_iter()
            .flatten()
            {
                outputs += m.rows() * m.cols();
                terms += m.term_count();
            }
        }
        report.push(
            OutputGroup::Frames,
            outputs,
            terms,
            start.elapsed() + pose_time,
        );
        out
    }

    /// Every loop closure's residual, Jacobian and `γ` from the bodies' world
    /// `poses` (`pose_time` to make them is charged here).
    pub fn loops(
        &self,
        poses: &[PolyTransform],
        pose_time: Duration,
        report: &mut DeriveReport,
        tick: &mut Tick<'_>,
    ) -> Vec<LoopEquations> {
        let (robot, reducer) = (self.robot, self.reducer);
        let start = Instant::now();
        let mut out = Vec::with_capacity(robot.loops.len());
        for (idx, lc) in robot.loops.iter().enumerate() {
            let (fa, fb) = (&robot.frames[lc.frame_a], &robot.frames[lc.frame_b]);
            let ta = frames::frame_pose(poses, fa.body, &fa.transform);
            let tb = frames::frame_pose(poses, fb.body, &fb.transform);
            let phi = loops::residual(lc.kind, &ta, &tb);
            let phi_q = loops::jacobian(self.symbols, &phi);
            let gamma = loops::gamma(self.symbols, &phi_q);
            out.push(LoopEquations {
                name: lc.name.clone(),
                kind: lc.kind,
                residual: reducer.vector_plain(&phi),
                jacobian: reducer.matrix_cols(&phi_q),
                gamma: reducer.vector_plain(&gamma),
            });
            tick(OutputGroup::Loops, idx + 1, robot.loops.len());
        }
        let (mut outputs, mut terms) = (0, 0);
        for l in &out {
            outputs += l.residual.len() + l.gamma.len() + l.jacobian.rows() * l.jacobian.cols();
            terms += l
                .residual
                .iter()
                .chain(&l.gamma)
                .map(Poly::len)
                .sum::<usize>()
                + l.jacobian.term_count();
        }
        report.push(
            OutputGroup::Loops,
            outputs,
            terms,
            start.elapsed() + pose_time,
        );
        out
    }
}
