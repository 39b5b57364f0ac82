//! Frame velocities and accelerations, and the loop-closure acceleration term `γ`.

use nalgebra::{Matrix3, Vector3, Vector6};
use sdem_dynamics::LoopKind;

use super::error::Result;
use super::kinematics::Alignment;
use super::oracle::{check_len, Oracle};

/// The world-axis motion of a frame: origin velocity and acceleration, angular velocity and
/// acceleration (classical, not spatial, accelerations).
#[derive(Clone, Copy, Debug)]
struct FrameMotion {
    rotation: Matrix3<f64>,
    v: Vector3<f64>,
    w: Vector3<f64>,
    a: Vector3<f64>,
    alpha: Vector3<f64>,
}

fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5
}

fn aligned(
    m: &FrameMotion,
    alignment: Alignment,
    lin: Vector3<f64>,
    ang: Vector3<f64>,
) -> Vector6<f64> {
    let (lin, ang) = match alignment {
        Alignment::World => (lin, ang),
        Alignment::Body => (m.rotation.transpose() * lin, m.rotation.transpose() * ang),
    };
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

impl Oracle {
    /// Loads a state and runs the velocity and acceleration passes, gravity off.
    fn motion_pass(&mut self, q: &[f64], qd: &[f64], qdd: Option<&[f64]>) -> Result<()> {
        self.load(q, Some(qd), qdd)?;
        self.update_placements();
        self.forward_motion(true, false);
        Ok(())
    }

    /// The motion of frame `k` from the current passes.
    fn frame_motion(&self, k: usize) -> FrameMotion {
        let f = &self.frames[k];
        let x = &self.ws.world[f.body];
        let vel = &self.ws.vel[f.body];
        let acc = &self.ws.acc[f.body];
        let r = f.placement.p;
        // Body-frame components: the velocity of the point at r, then its classical
        // acceleration a + α × r + ω × v_r.
        let v_r = vel.v + vel.w.cross(&r);
        let a_r = acc.v + acc.w.cross(&r) + vel.w.cross(&v_r);
        FrameMotion {
            rotation: x.r * f.placement.r,
            v: x.r * v_r,
            w: x.r * vel.w,
            a: x.r * a_r,
            alpha: x.r * acc.w,
        }
    }

    /// The velocity of the named frame, `(ṗ, ω)` stacked (origin velocity over angular
    /// velocity), in world or frame axes: equals `J(q) q̇` of [`Oracle::frame_jacobian`].
    pub fn frame_velocity(
        &mut self,
        q: &[f64],
        qd: &[f64],
        frame: &str,
        alignment: Alignment,
    ) -> Result<Vector6<f64>> {
        let k = self.frame_index(frame)?;
        self.load(q, Some(qd), None)?;
        self.update_placements();
        self.forward_motion(false, false);
        let m = self.frame_motion(k);
        Ok(aligned(&m, alignment, m.v, m.w))
    }

    /// The acceleration of the named frame, `(p̈, ω̇)` stacked (the classical acceleration of
    /// the origin over the angular acceleration, gravity not included), in world axes or
    /// with both world vectors resolved in the frame's axes: equals `J q̈ + J̇ q̇` (world), so
    /// `qdd = 0` gives `J̇ q̇`.
    pub fn frame_acceleration(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        frame: &str,
        alignment: Alignment,
    ) -> Result<Vector6<f64>> {
        let k = self.frame_index(frame)?;
        self.motion_pass(q, qd, Some(qdd))?;
        let m = self.frame_motion(k);
        Ok(aligned(&m, alignment, m.a, m.alpha))
    }

    /// The loop-closure acceleration term `γ(q, q̇) = −(Φ_q q̇)_q q̇`, so that
    /// `Φ_q q̈ = γ` along motions that keep `Φ = 0`; written into `out` (length
    /// [`Oracle::loop_equations`]). Allocates nothing. It is `−Φ̈` evaluated with `q̈ = 0`.
    pub fn loop_gamma_into(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("loop gamma", out, self.loop_equations())?;
        self.motion_pass(q, qd, None)?;
        let mut row = 0;
        for l in &self.loops {
            let a = self.frame_motion(l.frame_a);
            let b = self.frame_motion(l.frame_b);
            let dp = b.a - a.a;
            out[row..row + 3].copy_from_slice(dp.as_slice());
            let dw = b.w - a.w;
            let dalpha = b.alpha - a.alpha;
            match l.kind {
                LoopKind::Point => {}
                LoopKind::Revolute => {
                    // φ = u·z_a with u = x_b or y_b: φ̇ = Δω·(u × z_a), and
                    // φ̈ = Δω̇·(u × z_a) + Δω·(u̇ × z_a + u × ż_a).
                    let za: Vector3<f64> = a.rotation.column(2).into();
                    let za_dot = a.w.cross(&za);
                    for c in 0..2 {
                        let u: Vector3<f64> = b.rotation.column(c).into();
                        let u_dot = b.w.cross(&u);
                        let ddphi = dalpha.dot(&u.cross(&za))
                            + dw.dot(&(u_dot.cross(&za) + u.cross(&za_dot)));
                        out[row + 3 + c] = -ddphi;
                    }
                }
                LoopKind::Weld => {
                    // R = R_aᵀR_b: Ṙ = [w]× R with w = R_aᵀ Δω, and
                    // R̈ = ([ẇ]× + [w]×[w]×) R with ẇ = R_aᵀ (Δω̇ − ω_a × Δω).
                    let rat = a.rotation.transpose();
                    let r = rat * b.rotation;
                    let w = rat * dw;
                    let w_dot = rat * (dalpha - a.w.cross(&dw));
                    let wx = w.cross_matrix();
                    let r_dd = (w_dot.cross_matrix() + wx * wx) * r;
                    let e_dd = vee(&r_dd);
                    for c in 0..3 {
                        out[row + 3 + c] = -e_dd[c];
                    }
                }
            }
            row += l.kind.equations();
        }
        Ok(())
    }

    /// The loop-closure acceleration term `γ(q, q̇) = −(Φ_q q̇)_q q̇` (see
    /// [`Oracle::loop_gamma_into`]).
    pub fn loop_gamma(&mut self, q: &[f64], qd: &[f64]) -> Result<nalgebra::DVector<f64>> {
        let mut out = nalgebra::DVector::zeros(self.loop_equations());
        self.loop_gamma_into(q, qd, out.as_mut_slice())?;
        Ok(out)
    }
}
