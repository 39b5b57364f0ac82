"""Every function of the URDF robots against Pinocchio at 1,000 random states,
evaluated one state at a time and as one batch."""

import numpy as np
import pytest

import sdem
from conftest import STATES, close, states
from reference import Pin

DERIVATIVES = ["inverse_dynamics_derivatives", "forward_dynamics_derivatives"]


@pytest.fixture(scope="module")
def setup(urdf):
    name, path = urdf
    robot = sdem.load(path)
    model = robot.compile()
    last = robot.frames[-1]
    derivatives = robot.compile(functions=DERIVATIVES + [f"jacobian_dot_{last}"])
    ref = Pin(path, robot.joint_names)
    q, qd, qdd, tau = states(robot.dof, STATES, seed=len(name))
    return robot, model, derivatives, ref, (q, qd, qdd, tau)


def against(fn, expect, args, rtol, what):
    """fn batched and fn per state, both against expect per state."""
    want = [expect(*(a[i] for a in args)) for i in range(len(args[0]))]
    batch = fn(*args)
    single = [fn(*(a[i] for a in args)) for i in range(len(args[0]))]
    if isinstance(batch, tuple):
        for k in range(len(batch)):
            close(batch[k], np.array([w[k] for w in want]), rtol, f"{what}[{k}] batched")
            close(
                np.array([s[k] for s in single]),
                np.array([w[k] for w in want]),
                rtol,
                f"{what}[{k}] single",
            )
    else:
        close(batch, np.array(want), rtol, f"{what} batched")
        close(np.array(single), np.array(want), rtol, f"{what} single")


def test_the_functions_are_the_default_set(setup):
    robot, model, _, _, _ = setup
    assert model.dof == robot.dof
    assert model.joint_names == robot.joint_names
    for f in ["inverse_dynamics", "mass_matrix", "coriolis", "gravity", "forward_dynamics",
              "regressor", "potential_energy"]:
        assert f in model.functions
    for frame in robot.frames:
        assert f"fk_{frame}" in model.functions
        assert f"jacobian_{frame}" in model.functions


@pytest.mark.parametrize(
    "function, arrays, rtol",
    [
        ("inverse_dynamics", "q qd qdd", 1e-10),
        ("mass_matrix", "q", 1e-10),
        ("coriolis", "q qd", 1e-10),
        ("gravity", "q", 1e-10),
        ("forward_dynamics", "q qd tau", 1e-7),
        ("regressor", "q qd qdd", 1e-10),
        ("potential_energy", "q", 1e-10),
    ],
)
def test_dynamics_agree_with_pinocchio(setup, function, arrays, rtol):
    _, model, _, ref, (q, qd, qdd, tau) = setup
    by_name = {"q": q, "qd": qd, "qdd": qdd, "tau": tau}
    args = [by_name[a] for a in arrays.split()]
    expect = getattr(ref, function)
    if function == "potential_energy":
        # Bodies welded to the world add a constant that the two sides count differently.
        zero = np.zeros(model.dof)
        offset = model.potential_energy(zero) - ref.potential_energy(zero)
        expect = lambda x: ref.potential_energy(x) + offset  # noqa: E731
    against(getattr(model, function), expect, args, rtol, function)


def test_every_frame_agrees_with_pinocchio(setup):
    robot, model, _, ref, (q, _, _, _) = setup
    checked = 0
    for frame in robot.frames:
        fid = ref.frame(frame)
        if fid is None:
            continue
        against(getattr(model, f"fk_{frame}"), lambda x: ref.fk(fid, x), [q], 1e-10, f"fk_{frame}")
        against(
            getattr(model, f"jacobian_{frame}"),
            lambda x: ref.jacobian(fid, x),
            [q],
            1e-10,
            f"jacobian_{frame}",
        )
        checked += 1
    assert checked > 0


def test_derivatives_agree_with_pinocchio(setup):
    robot, _, derivatives, ref, (q, qd, qdd, tau) = setup
    against(
        derivatives.inverse_dynamics_derivatives,
        ref.inverse_dynamics_derivatives,
        [q, qd, qdd],
        1e-9,
        "inverse_dynamics_derivatives",
    )
    against(
        derivatives.forward_dynamics_derivatives,
        ref.forward_dynamics_derivatives,
        [q, qd, tau],
        1e-6,
        "forward_dynamics_derivatives",
    )
    last = robot.frames[-1]
    fid = ref.frame(last)
    against(
        getattr(derivatives, f"jacobian_dot_{last}"),
        lambda x, v: ref.jacobian_dot(fid, x, v),
        [q, qd],
        1e-9,
        f"jacobian_dot_{last}",
    )


def test_friction_enters_the_dynamics_when_asked():
    from conftest import URDFS

    path = URDFS["z1"]()
    robot = sdem.load(path, friction=True)
    model = robot.compile(functions=["inverse_dynamics", "forward_dynamics", "friction"])
    ref = Pin(path, robot.joint_names)
    q, qd, qdd, _ = states(robot.dof, 200, seed=7)
    want = np.array([ref.inverse_dynamics(*s) + ref.friction(s[1]) for s in zip(q, qd, qdd)])
    close(model.inverse_dynamics(q, qd, qdd), want, 1e-10, "tau with friction")
    close(model.friction(qd), np.array([ref.friction(v) for v in qd]), 1e-12, "friction")
    close(model.forward_dynamics(q, qd, want), qdd, 1e-7, "forward dynamics inverts tau")
