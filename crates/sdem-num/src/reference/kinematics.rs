//! Forward kinematics and geometric Jacobians of frames.

use nalgebra::{DMatrix, Matrix4, Vector3};

use super::error::{OracleError, Result};
use super::oracle::{check_shape, Oracle};
use super::spatial::Placement;

/// The axes a Jacobian's rows are expressed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Alignment {
    /// World axes: `J q̇ = (ṗ, ω)` with `ṗ` the world velocity of the frame origin and `ω`
    /// the frame's angular velocity, both in world coordinates.
    World,
    /// The frame's own axes: `J q̇ = (Rᵀ ṗ, Rᵀ ω)`, `R` the frame's world rotation; the
    /// angular part equals `vee(Rᵀ Ṙ)`.
    Body,
}

fn to_matrix(x: &Placement) -> Matrix4<f64> {
    let mut m = Matrix4::identity();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.r);
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&x.p);
    m
}

impl Oracle {
    /// The world placement of frame `frame` (index) for the current placements.
    pub(super) fn frame_world(&self, frame: usize) -> Placement {
        let f = &self.frames[frame];
        self.ws.world[f.body].compose(&f.placement)
    }

    /// The 4×4 world transform of body `body` (`p_world = T · p_body`); body 0 is the root.
    pub fn body_pose(&mut self, q: &[f64], body: usize) -> Result<Matrix4<f64>> {
        if body > self.joints.len() {
            return Err(OracleError::UnknownBody(body));
        }
        self.load(q, None, None)?;
        self.update_placements();
        Ok(to_matrix(&self.ws.world[body]))
    }

    /// The 4×4 world transform of the named frame (`p_world = T · p_frame`).
    pub fn frame_pose(&mut self, q: &[f64], frame: &str) -> Result<Matrix4<f64>> {
        let k = self.frame_index(frame)?;
        self.load(q, None, None)?;
        self.update_placements();
        Ok(to_matrix(&self.frame_world(k)))
    }

    /// The world-aligned geometric Jacobian of frame `frame` on the full tree, into `out`
    /// (6 × tree joints). Placements must be current.
    pub(super) fn frame_jacobian_full(&self, frame: usize, out: &mut DMatrix<f64>) {
        out.as_mut_slice().fill(0.0);
        let origin = self.frame_world(frame).p;
        let mut body = self.frames[frame].body;
        while body != 0 {
            let j = body - 1;
            let x = &self.ws.world[body];
            let s = &self.joints[j].s;
            // The joint's motion in world axes (linear part at the world origin), then the
            // velocity of the frame origin.
            let m = x.motion_to_parent(s);
            let w = m.w;
            let v: Vector3<f64> = m.v + w.cross(&origin);
            out.fixed_view_mut::<3, 1>(0, j).copy_from(&v);
            out.fixed_view_mut::<3, 1>(3, j).copy_from(&w);
            body = self.joints[j].parent;
        }
    }

    /// Maps full-tree columns onto independent coordinates: `out = full · G`.
    pub(super) fn project_columns(&self, full: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        out.as_mut_slice().fill(0.0);
        for (j, c) in self.coords.iter().enumerate() {
            for r in 0..full.nrows() {
                out[(r, c.column)] += c.gain * full[(r, j)];
            }
        }
    }

    /// The geometric Jacobian of the named frame, written into `out` (6 × [`Oracle::dof`]).
    /// Allocates nothing. See [`Oracle::frame_jacobian`].
    pub fn frame_jacobian_into(
        &mut self,
        q: &[f64],
        frame: &str,
        alignment: Alignment,
        out: &mut DMatrix<f64>,
    ) -> Result<()> {
        let k = self.frame_index(frame)?;
        check_shape("frame jacobian", out, (6, self.dof))?;
        self.load(q, None, None)?;
        self.update_placements();
        if self.uncoupled {
            self.frame_jacobian_full(k, out);
        } else {
            let mut full = std::mem::take(&mut self.ws.jac_a);
            self.frame_jacobian_full(k, &mut full);
            self.project_columns(&full, out);
            self.ws.jac_a = full;
        }
        if alignment == Alignment::Body {
            let rt = self.frame_world(k).r.transpose();
            for c in 0..out.ncols() {
                let v = rt * out.fixed_view::<3, 1>(0, c);
                let w = rt * out.fixed_view::<3, 1>(3, c);
                out.fixed_view_mut::<3, 1>(0, c).copy_from(&v);
                out.fixed_view_mut::<3, 1>(3, c).copy_from(&w);
            }
        }
        Ok(())
    }

    /// The 6 × [`Oracle::dof`] geometric Jacobian of the named frame: `J(q) q̇` stacks the
    /// linear velocity of the frame origin (rows 0–2) over the frame's angular velocity
    /// (rows 3–5), in world axes ([`Alignment::World`]) or in the frame's own axes
    /// ([`Alignment::Body`]).
    pub fn frame_jacobian(
        &mut self,
        q: &[f64],
        frame: &str,
        alignment: Alignment,
    ) -> Result<DMatrix<f64>> {
        let mut out = DMatrix::zeros(6, self.dof);
        self.frame_jacobian_into(q, frame, alignment, &mut out)?;
        Ok(out)
    }
}
