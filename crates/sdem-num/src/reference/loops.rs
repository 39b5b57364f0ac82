//! Loop-closure equations `Φ(q) = 0` and their Jacobian `Φ_q`; the definitions are in the
//! [module documentation](super#loop-closures).

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use sdem_dynamics::LoopKind;

use super::error::Result;
use super::oracle::{check_len, check_shape, Oracle};

impl Oracle {
    /// The loop-closure residual `Φ(q)` (length [`Oracle::loop_equations`]), written into
    /// `out`. Allocates nothing. The definitions are in
    /// [the module documentation](crate::reference#loop-closures).
    pub fn loop_residual_into(&mut self, q: &[f64], out: &mut [f64]) -> Result<()> {
        check_len("loop residual", out, self.loop_equations())?;
        self.load(q, None, None)?;
        self.update_placements();
        let mut row = 0;
        for l in &self.loops {
            let xa = self.frame_world(l.frame_a);
            let xb = self.frame_world(l.frame_b);
            let dp = xa.p - xb.p;
            out[row..row + 3].copy_from_slice(dp.as_slice());
            match l.kind {
                LoopKind::Point => {}
                LoopKind::Revolute => {
                    let za = xa.r.column(2);
                    out[row + 3] = xb.r.column(0).dot(&za);
                    out[row + 4] = xb.r.column(1).dot(&za);
                }
                LoopKind::Weld => {
                    let r = xa.r.transpose() * xb.r;
                    out[row + 3] = 0.5 * (r[(2, 1)] - r[(1, 2)]);
                    out[row + 4] = 0.5 * (r[(0, 2)] - r[(2, 0)]);
                    out[row + 5] = 0.5 * (r[(1, 0)] - r[(0, 1)]);
                }
            }
            row += l.kind.equations();
        }
        Ok(())
    }

    /// The loop-closure residual `Φ(q)`, all closures stacked in order (see
    /// [the module documentation](crate::reference#loop-closures) for the exact equations).
    pub fn loop_residual(&mut self, q: &[f64]) -> Result<DVector<f64>> {
        let mut out = DVector::zeros(self.loop_equations());
        self.loop_residual_into(q, out.as_mut_slice())?;
        Ok(out)
    }

    /// The loop-closure Jacobian `Φ_q` (loop equations × [`Oracle::dof`]), written into `out`.
    /// Allocates nothing.
    pub fn loop_jacobian_into(&mut self, q: &[f64], out: &mut DMatrix<f64>) -> Result<()> {
        check_shape("loop jacobian", out, (self.loop_equations(), self.dof))?;
        self.load(q, None, None)?;
        self.update_placements();
        let mut ja = std::mem::take(&mut self.ws.jac_a);
        let mut jb = std::mem::take(&mut self.ws.jac_b);
        out.as_mut_slice().fill(0.0);
        let mut row = 0;
        for l in &self.loops {
            self.frame_jacobian_full(l.frame_a, &mut ja);
            self.frame_jacobian_full(l.frame_b, &mut jb);
            let xa = self.frame_world(l.frame_a);
            let xb = self.frame_world(l.frame_b);
            // Angular rows as 3-vectors applied to (J_ω,b − J_ω,a).
            let angular: Option<Matrix3<f64>> = match l.kind {
                LoopKind::Point => None,
                LoopKind::Revolute => {
                    let za: Vector3<f64> = xa.r.column(2).into();
                    let xb_axis: Vector3<f64> = xb.r.column(0).into();
                    let yb_axis: Vector3<f64> = xb.r.column(1).into();
                    let mut m = Matrix3::zeros();
                    m.set_row(0, &xb_axis.cross(&za).transpose());
                    m.set_row(1, &yb_axis.cross(&za).transpose());
                    Some(m)
                }
                LoopKind::Weld => {
                    let r = xa.r.transpose() * xb.r;
                    Some((Matrix3::identity() * r.trace() - r) * xa.r.transpose() * 0.5)
                }
            };
            let angular_rows = l.kind.equations() - 3;
            for (j, c) in self.coords.iter().enumerate() {
                let dv = ja.fixed_view::<3, 1>(0, j) - jb.fixed_view::<3, 1>(0, j);
                for k in 0..3 {
                    out[(row + k, c.column)] += c.gain * dv[k];
                }
                if let Some(m) = &angular {
                    let dw = jb.fixed_view::<3, 1>(3, j) - ja.fixed_view::<3, 1>(3, j);
                    let rows = m * dw;
                    for k in 0..angular_rows {
                        out[(row + 3 + k, c.column)] += c.gain * rows[k];
                    }
                }
            }
            row += l.kind.equations();
        }
        self.ws.jac_a = ja;
        self.ws.jac_b = jb;
        Ok(())
    }

    /// The loop-closure Jacobian `Φ_q = ∂Φ/∂q` in the independent coordinates.
    pub fn loop_jacobian(&mut self, q: &[f64]) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(self.loop_equations(), self.dof);
        self.loop_jacobian_into(q, &mut out)?;
        Ok(out)
    }
}
