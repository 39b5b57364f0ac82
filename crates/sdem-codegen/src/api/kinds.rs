//! The function kinds of the standard API and their table.
//!
//! [`TABLE`] gives each [`Kind`] its name, inputs, outputs and summary, once, as
//! data; the generated documentation, the selection by name and the
//! [`crate::Builder`] all read it. Which kinds one robot has is the
//! [`super::catalogue::Catalogue`]'s business.

/// One function of the standard API.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// `inverse_dynamics(q, qd, qdd, tau)`.
    InverseDynamics,
    /// `mass_matrix(q, M)`.
    MassMatrix,
    /// `coriolis(q, qd, c)`.
    Coriolis,
    /// `gravity(q, g)`.
    Gravity,
    /// `forward_dynamics(q, qd, tau, qdd)`.
    ForwardDynamics,
    /// `fk_FRAME(q, T)` for frame k.
    Fk(usize),
    /// `jacobian_FRAME(q, J)` for frame k.
    Jacobian(usize),
    /// `regressor(q, qd, qdd, Y)`.
    Regressor,
    /// `potential_energy(q, V)`.
    PotentialEnergy,
    /// `loop_residual(q, phi)`.
    LoopResidual,
    /// `loop_jacobian(q, phi_q)`.
    LoopJacobian,
    /// `loop_gamma(q, qd, gamma)`.
    LoopGamma,
    /// `inverse_dynamics_derivatives(q, qd, qdd, tau, dtau_dq, dtau_dqd)`.
    InverseDynamicsDerivatives,
    /// `jacobian_dot_FRAME(q, qd, Jdot)` for frame k.
    JacobianDot(usize),
    /// `forward_dynamics_derivatives(q, qd, tau, qdd, dqdd_dq, dqdd_dqd, dqdd_dtau)`.
    ForwardDynamicsDerivatives,
    /// `friction(qd, tau_f)`.
    Friction,
    /// `base_regressor(q, qd, qdd, Yb)`.
    BaseRegressor,
    /// A floating-base function, by name ([`crate::floating::FUNCTIONS`]).
    Floating(&'static str),
}

/// A kind's row of the catalogue.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Entry {
    /// The function name; `FRAME` stands for the frame's name.
    pub name: &'static str,
    /// The input arrays, in order (`pi` follows with runtime parameters).
    pub inputs: &'static [&'static str],
    /// The outputs, as text.
    pub outputs: &'static str,
    /// One line for the generated documentation.
    pub summary: &'static str,
    /// Whether the kind belongs to the default selection (the derivative
    /// functions are selected by name only).
    pub default: bool,
}

const fn entry(
    name: &'static str,
    inputs: &'static [&'static str],
    outputs: &'static str,
    summary: &'static str,
    default: bool,
) -> Entry {
    Entry {
        name,
        inputs,
        outputs,
        summary,
        default,
    }
}

/// Every kind, in API order (the order of generated functions).
pub const TABLE: [Entry; 21] = [
    entry(
        "inverse_dynamics",
        &["q", "qd", "qdd"],
        "tau = M qdd + c + g",
        "Inverse dynamics: tau = M(q) qdd + c(q, qd) + g(q).",
        true,
    ),
    entry(
        "mass_matrix",
        &["q"],
        "M (n x n, symmetric)",
        "Mass matrix M(q), symmetric positive definite.",
        true,
    ),
    entry(
        "coriolis",
        &["q", "qd"],
        "c = h(q, qd)",
        "Coriolis and centrifugal terms c = h(q, qd).",
        true,
    ),
    entry("gravity", &["q"], "g", "Gravity terms g(q).", true),
    entry(
        "forward_dynamics",
        &["q", "qd", "tau"],
        "qdd = M^-1 (tau - c - g)",
        "Forward dynamics: qdd = M(q)^-1 (tau - c(q, qd) - g(q)), by an unrolled sparse \
         L^T D L factorisation.",
        true,
    ),
    entry(
        "fk_FRAME",
        &["q"],
        "T (4 x 4)",
        "Forward kinematics: the frame's world transform T (4x4 homogeneous).",
        true,
    ),
    entry(
        "jacobian_FRAME",
        &["q"],
        "J (6 x n)",
        "World-aligned Jacobian J (rows 0-2 linear, 3-5 angular velocity).",
        true,
    ),
    entry(
        "regressor",
        &["q", "qd", "qdd"],
        "Y (n x p), tau = Y pi",
        "Identification regressor Y(q, qd, qdd): tau = Y pi.",
        true,
    ),
    entry(
        "base_regressor",
        &["q", "qd", "qdd"],
        "Yb (n x n_b), tau = Yb pi_b",
        "Base regressor Yb(q, qd, qdd): tau = Yb pi_b, with the base parameters",
        true,
    ),
    entry(
        "potential_energy",
        &["q"],
        "V, g = dV/dq",
        "Potential energy of gravity V(q) (g = dV/dq).",
        true,
    ),
    entry(
        "loop_residual",
        &["q"],
        "phi (m)",
        "Loop-closure residual phi(q), zero on assembled configurations.",
        true,
    ),
    entry(
        "loop_jacobian",
        &["q"],
        "phi_q (m x n)",
        "Loop-closure Jacobian phi_q = d phi / dq.",
        true,
    ),
    entry(
        "loop_gamma",
        &["q", "qd"],
        "gam (m), phi_q qdd = gam",
        "Loop acceleration term gam = -(phi_q qd)_q qd, so that phi_q qdd = gam.",
        true,
    ),
    entry(
        "friction",
        &["qd"],
        "tau_f = F_v qd + F_c sign(qd)",
        "Joint friction tau_f = F_v qd + F_c sign(qd) (sign(0) = 0)",
        true,
    ),
    entry(
        "floating_inverse_dynamics",
        &["base_pose", "base_vel", "base_acc", "q", "qd", "qdd"],
        "base_wrench (6), tau (n - 6)",
        "",
        true,
    ),
    entry(
        "floating_mass_matrix",
        &["q"],
        "M (n x n), base body-frame velocity coordinates",
        "",
        true,
    ),
    entry(
        "floating_bias",
        &["base_pose", "base_vel", "q", "qd"],
        "bias (n)",
        "",
        true,
    ),
    entry(
        "floating_forward_dynamics",
        &["base_pose", "base_vel", "base_wrench", "q", "qd", "tau"],
        "base_acc (6), qdd (n - 6)",
        "",
        true,
    ),
    entry(
        "inverse_dynamics_derivatives",
        &["q", "qd", "qdd"],
        "tau, dtau_dq (n x n), dtau_dqd (n x n)",
        "Inverse dynamics and its derivatives: tau, dtau/dq and dtau/dqd (n x n, row i = \
         tau_i, column k = q_k or qd_k; dtau/dqdd = M).",
        false,
    ),
    entry(
        "forward_dynamics_derivatives",
        &["q", "qd", "tau"],
        "qdd, dqdd_dq, dqdd_dqd, dqdd_dtau = M^-1 (n x n each)",
        "Forward dynamics and its derivatives: qdd = M^-1 (tau - c - g), dqdd/dq = -M^-1 \
         dtau/dq and dqdd/dqd = -M^-1 dtau/dqd (taken at the computed qdd), dqdd/dtau = M^-1 \
         (n x n, row i = qdd_i, column k = q_k, qd_k or tau_k), one factorisation of M for \
         all.",
        false,
    ),
    entry(
        "jacobian_dot_FRAME",
        &["q", "qd"],
        "Jdot (6 x n) = dJ/dt",
        "Time derivative of the world-aligned Jacobian, Jdot = sum_k dJ/dq_k qd_k (so that \
         the frame's acceleration is J qdd + Jdot qd).",
        false,
    ),
];

impl Kind {
    /// The kind's row of [`TABLE`].
    pub fn entry(&self) -> &'static Entry {
        let row = match self {
            Kind::InverseDynamics => 0,
            Kind::MassMatrix => 1,
            Kind::Coriolis => 2,
            Kind::Gravity => 3,
            Kind::ForwardDynamics => 4,
            Kind::Fk(_) => 5,
            Kind::Jacobian(_) => 6,
            Kind::Regressor => 7,
            Kind::BaseRegressor => 8,
            Kind::PotentialEnergy => 9,
            Kind::LoopResidual => 10,
            Kind::LoopJacobian => 11,
            Kind::LoopGamma => 12,
            Kind::Friction => 13,
            Kind::Floating(name) => {
                14 + crate::floating::FUNCTIONS
                    .iter()
                    .position(|f| f == name)
                    .unwrap_or(0)
            }
            Kind::InverseDynamicsDerivatives => 18,
            Kind::ForwardDynamicsDerivatives => 19,
            Kind::JacobianDot(_) => 20,
        };
        &TABLE[row]
    }

    /// The frame a per-frame kind is about.
    pub fn frame(&self) -> Option<usize> {
        match self {
            Kind::Fk(f) | Kind::Jacobian(f) | Kind::JacobianDot(f) => Some(*f),
            _ => None,
        }
    }

    /// Whether the recursions over the tree can make this kind (the dynamics
    /// functions and their derivatives).
    pub fn is_dynamics(&self) -> bool {
        matches!(
            self,
            Kind::InverseDynamics
                | Kind::MassMatrix
                | Kind::Coriolis
                | Kind::Gravity
                | Kind::ForwardDynamics
                | Kind::InverseDynamicsDerivatives
                | Kind::ForwardDynamicsDerivatives
        )
    }
}
