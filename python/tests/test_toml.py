"""The robot.toml examples (which Pinocchio cannot read) against themselves:
forward dynamics inverts inverse dynamics, M is symmetric positive definite,
τ = M q̈ + c + g, and `verify()` agrees with sdem's numeric reference."""

import numpy as np
import pytest

import sdem
from conftest import EXAMPLES, STATES, close, states

TOMLS = sorted(p.name for p in EXAMPLES.glob("*.toml"))
DYNAMICS = ["inverse_dynamics", "mass_matrix", "coriolis", "gravity", "forward_dynamics"]


@pytest.fixture(scope="module", params=TOMLS)
def toml(request):
    robot = sdem.load(EXAMPLES / request.param)
    # The Lagrange-Euler route of trees of many joints is slow to derive: recursive there.
    method = "auto" if robot.dof <= 12 else "ne"
    return robot, robot.compile(functions=DYNAMICS, method=method)


def test_forward_dynamics_inverts_inverse_dynamics(toml):
    """Judged by the backward error |M (q̈' − q̈)| / (1 + |M q̈| + |M| |q̈'|), which does
    not grow with M's condition number (random Euler angles of a floating base come
    near gimbal lock)."""
    robot, model = toml
    q, qd, qdd, _ = states(robot.dof, STATES, seed=3)
    tau = model.inverse_dynamics(q, qd, qdd)
    got = model.forward_dynamics(q, qd, tau)
    m = model.mass_matrix(q)
    residual = np.einsum("nij,nj->ni", m, got - qdd)
    scale = 1 + np.abs(np.einsum("nij,nj->ni", m, qdd)).max(axis=1)
    scale += np.abs(m).max(axis=(1, 2)) * np.abs(got).max(axis=1)
    worst = (np.abs(residual).max(axis=1) / scale).max()
    assert worst < 1e-13, f"backward error {worst:.2e}"


def test_the_mass_matrix_is_symmetric_positive_definite(toml):
    robot, model = toml
    q, _, _, _ = states(robot.dof, STATES, seed=4)
    m = model.mass_matrix(q)
    assert m.shape == (STATES, robot.dof, robot.dof)
    close(m, np.swapaxes(m, 1, 2), 1e-14, "M − Mᵀ")
    assert np.all(np.linalg.eigvalsh(m) > 0)


def test_tau_is_m_qdd_plus_c_plus_g(toml):
    robot, model = toml
    q, qd, qdd, _ = states(robot.dof, STATES, seed=5)
    tau = model.inverse_dynamics(q, qd, qdd)
    want = np.einsum("nij,nj->ni", model.mass_matrix(q), qdd)
    want += model.coriolis(q, qd) + model.gravity(q)
    close(tau, want, 1e-10, "τ − (M q̈ + c + g)")
    close(model.inverse_dynamics(q, 0 * qd, 0 * qdd), model.gravity(q), 1e-10, "τ(q, 0, 0) − g")


def test_verify_agrees_with_the_reference():
    robot = sdem.load(EXAMPLES / "puma560.toml")
    report = robot.verify(states=50)
    assert report.ok, str(report)
    assert {r["function"] for r in report.rows} >= set(DYNAMICS)
    assert "inverse_dynamics" in str(report)
