//! Compact spatial algebra (Featherstone's notation) for the reference implementation.
//!
//! Every spatial quantity is expressed in some body frame and refers to that frame's origin:
//!
//! - a motion vector is `(ω, v)`: the angular velocity and the linear velocity of the body
//!   point that currently passes through the origin;
//! - a force vector is `(n, f)`: the moment about the origin and the force;
//! - a rigid-body inertia is `(m, h, I)`: mass, first moment `h = m·c` and the rotational
//!   inertia about the origin, so that the momentum of a body moving with `(ω, v)` is
//!   `(I ω + h × v, m v − h × ω)`.
//!
//! Transforms are stored as rigid placements rather than 6×6 matrices, which keeps every
//! operation at a few 3×3 products.

use nalgebra::{Matrix3, Vector3};

/// A spatial motion vector: angular part `w`, linear part `v` (at the frame origin).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Motion {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

/// A spatial force vector: moment `n` about the frame origin, force `f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Force {
    pub n: Vector3<f64>,
    pub f: Vector3<f64>,
}

/// A rigid-body spatial inertia about the frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RigidInertia {
    /// Mass.
    pub m: f64,
    /// First moment of mass `m·c`.
    pub h: Vector3<f64>,
    /// Rotational inertia about the frame origin.
    pub i: Matrix3<f64>,
}

/// The placement of a child frame in a parent frame: `x_parent = r · x_child + p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Placement {
    pub r: Matrix3<f64>,
    pub p: Vector3<f64>,
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Motion {
    pub const ZERO: Motion = Motion {
        w: Vector3::new(0.0, 0.0, 0.0),
        v: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self · s` for a scalar.
    pub fn scaled(&self, s: f64) -> Motion {
        Motion {
            w: self.w * s,
            v: self.v * s,
        }
    }

    /// The motion cross product `self × m`.
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// The force cross product `self ×* f`.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The scalar pairing `self · f` (power).
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, o: Motion) -> Motion {
        Motion {
            w: self.w + o.w,
            v: self.v + o.v,
        }
    }
}

impl Force {
    pub const ZERO: Force = Force {
        n: Vector3::new(0.0, 0.0, 0.0),
        f: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl std::ops::AddAssign for Force {
    fn add_assign(&mut self, o: Force) {
        self.n += o.n;
        self.f += o.f;
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, o: Force) -> Force {
        Force {
            n: self.n + o.n,
            f: self.f + o.f,
        }
    }
}

impl RigidInertia {
    pub const ZERO: RigidInertia = RigidInertia {
        m: 0.0,
        h: Vector3::new(0.0, 0.0, 0.0),
        i: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, centre of mass and the inertia about the centre of mass.
    pub fn from_com(m: f64, c: &Vector3<f64>, i_com: &Matrix3<f64>) -> RigidInertia {
        let h = c * m;
        let cx = skew(c);
        RigidInertia {
            m,
            h,
            i: i_com - cx * cx * m,
        }
    }

    /// The momentum `I · v`.
    pub fn apply(&self, v: &Motion) -> Force {
        Force {
            n: self.i * v.w + self.h.cross(&v.v),
            f: v.v * self.m - self.h.cross(&v.w),
        }
    }
}

impl std::ops::AddAssign for RigidInertia {
    fn add_assign(&mut self, o: RigidInertia) {
        self.m += o.m;
        self.h += o.h;
        self.i += o.i;
    }
}

impl Placement {
    pub const IDENTITY: Placement = Placement {
        r: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        p: Vector3::new(0.0, 0.0, 0.0),
    };

    /// `self · other`: the placement of `other`'s child in `self`'s parent.
    pub fn compose(&self, other: &Placement) -> Placement {
        Placement {
            r: self.r * other.r,
            p: self.r * other.p + self.p,
        }
    }

    /// A parent-frame motion vector re-expressed in the child frame.
    pub fn motion_to_child(&self, m: &Motion) -> Motion {
        let rt = self.r.transpose();
        Motion {
            w: rt * m.w,
            v: rt * (m.v + m.w.cross(&self.p)),
        }
    }

    /// A child-frame motion vector re-expressed in the parent frame.
    pub fn motion_to_parent(&self, m: &Motion) -> Motion {
        let w = self.r * m.w;
        Motion {
            w,
            v: self.r * m.v + self.p.cross(&w),
        }
    }

    /// A child-frame force vector re-expressed in the parent frame.
    pub fn force_to_parent(&self, f: &Force) -> Force {
        let fp = self.r * f.f;
        Force {
            n: self.r * f.n + self.p.cross(&fp),
            f: fp,
        }
    }

    /// A child-frame inertia re-expressed in the parent frame (about the parent origin).
    pub fn inertia_to_parent(&self, a: &RigidInertia) -> RigidInertia {
        // I' = R I Rᵀ − [y]×[p]× − [p]×[y]× − m [p]×² with y = R h; expanded with
        // [a]×[b]× = b aᵀ − (a·b) 1.
        let y = self.r * a.h;
        let p = &self.p;
        let cross_terms = p * y.transpose() + y * p.transpose();
        let shift = p * p.transpose() * a.m;
        let diag = 2.0 * y.dot(p) + a.m * p.norm_squared();
        let mut i = self.r * a.i * self.r.transpose() - cross_terms - shift;
        for k in 0..3 {
            i[(k, k)] += diag;
        }
        RigidInertia {
            m: a.m,
            h: y + p * a.m,
            i,
        }
    }
}

/// The rotation by `angle` about the unit vector `axis` (Rodrigues' formula).
pub(crate) fn rotation(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let (x, y, z) = (axis.x, axis.y, axis.z);
    let t = 1.0 - c;
    Matrix3::new(
        c + x * x * t,
        x * y * t - z * s,
        x * z * t + y * s,
        y * x * t + z * s,
        c + y * y * t,
        y * z * t - x * s,
        z * x * t - y * s,
        z * y * t + x * s,
        c + z * z * t,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_inertia() -> RigidInertia {
        RigidInertia::from_com(
            1.7,
            &Vector3::new(0.1, -0.3, 0.2),
            &Matrix3::new(0.2, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
        )
    }

    fn sample_placement() -> Placement {
        Placement {
            r: rotation(&Vector3::new(0.48, 0.6, 0.64), 0.9),
            p: Vector3::new(0.3, -0.4, 0.5),
        }
    }

    #[test]
    fn inertia_transform_preserves_kinetic_energy() {
        // The same motion expressed in two frames must carry the same kinetic energy.
        let x = sample_placement();
        let a = sample_inertia();
        let v_child = Motion {
            w: Vector3::new(0.3, -1.2, 0.7),
            v: Vector3::new(-0.4, 0.5, 2.0),
        };
        let v_parent = x.motion_to_parent(&v_child);
        let e_child = v_child.dot(&a.apply(&v_child));
        let ap = x.inertia_to_parent(&a);
        let e_parent = v_parent.dot(&ap.apply(&v_parent));
        assert!((e_child - e_parent).abs() < 1e-12 * e_child.abs());
    }

    #[test]
    fn motion_round_trip_and_power_invariance() {
        let x = sample_placement();
        let m = Motion {
            w: Vector3::new(1.0, 2.0, -0.5),
            v: Vector3::new(0.1, 0.0, 0.3),
        };
        let back = x.motion_to_child(&x.motion_to_parent(&m));
        assert!((back.w - m.w).norm() + (back.v - m.v).norm() < 1e-12);
        let f = Force {
            n: Vector3::new(0.2, -0.1, 0.4),
            f: Vector3::new(3.0, 1.0, -2.0),
        };
        let p_child = m.dot(&f);
        let p_parent = x.motion_to_parent(&m).dot(&x.force_to_parent(&f));
        assert!((p_child - p_parent).abs() < 1e-12);
    }

    #[test]
    fn rodrigues_is_orthonormal_and_fixes_axis() {
        let axis = Vector3::new(0.48, 0.6, 0.64);
        let r = rotation(&axis, 1.3);
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        assert!((r * axis - axis).norm() < 1e-12);
    }
}
