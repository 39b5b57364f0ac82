"""Arguments and results: shapes, dtypes, memory layouts, and the errors for
arrays that do not fit."""

import numpy as np
import pytest

import sdem
from conftest import EXAMPLES, close, states


@pytest.fixture(scope="module")
def arm():
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    functions = ["inverse_dynamics", "mass_matrix", "forward_dynamics", "potential_energy"]
    functions.append(f"fk_{robot.frames[-1]}")
    return robot, robot.compile(functions=functions)


def test_result_shapes(arm):
    robot, model = arm
    n = robot.dof
    q, qd, qdd, _ = states(n, 5, seed=1)
    assert model.inverse_dynamics(q[0], qd[0], qdd[0]).shape == (n,)
    assert model.inverse_dynamics(q, qd, qdd).shape == (5, n)
    assert model.mass_matrix(q[0]).shape == (n, n)
    assert model.mass_matrix(q).shape == (5, n, n)
    fk = getattr(model, f"fk_{robot.frames[-1]}")
    assert fk(q[0]).shape == (4, 4)
    assert fk(q).shape == (5, 4, 4)
    assert isinstance(model.potential_energy(q[0]), float)
    assert model.potential_energy(q).shape == (5,)
    assert model.inverse_dynamics(q[:0], qd[:0], qdd[:0]).shape == (0, n)
    for r in (model.inverse_dynamics(q, qd, qdd), model.mass_matrix(q)):
        assert r.dtype == np.float64 and r.flags.c_contiguous


def test_any_memory_layout_gives_the_same_values(arm):
    robot, model = arm
    q, qd, qdd, _ = states(robot.dof, 600, seed=2)
    want = model.inverse_dynamics(q, qd, qdd)
    fq, fqd, fqdd = (np.asfortranarray(a) for a in (q, qd, qdd))
    assert fq.flags.f_contiguous and not fq.flags.c_contiguous
    close(model.inverse_dynamics(fq, fqd, fqdd), want, 0, "Fortran order")
    close(model.inverse_dynamics(fq, qd, fqdd), want, 0, "mixed order")
    wide = np.zeros((600, 2 * robot.dof))
    wide[:, ::2] = q
    close(model.inverse_dynamics(wide[:, ::2], qd, qdd), want, 0, "strided columns")
    close(model.inverse_dynamics(q[::-1], qd[::-1], qdd[::-1]), want[::-1], 0, "reversed rows")
    close(model.inverse_dynamics(q[3].tolist(), list(qd[3]), tuple(qdd[3])), want[3], 0, "lists")


def test_wrong_dtypes_name_the_argument(arm):
    robot, model = arm
    n = robot.dof
    ok = np.zeros(n)
    with pytest.raises(ValueError, match=r"qd: expected a float64 array, got dtype int64"):
        model.inverse_dynamics(ok, np.zeros(n, dtype=np.int64), ok)
    with pytest.raises(ValueError, match=r"q: expected a float64 array, got dtype float32"):
        model.mass_matrix(np.zeros(n, dtype=np.float32))
    with pytest.raises(ValueError, match=r"^q: expected a float64 array or a sequence"):
        model.mass_matrix("not numbers")


def test_wrong_shapes_name_the_argument(arm):
    robot, model = arm
    n = robot.dof
    ok = np.zeros(n)
    with pytest.raises(ValueError, match=rf"qdd: expected shape \({n},\) or \(N, {n}\), got \({n + 1},\)"):
        model.inverse_dynamics(ok, ok, np.zeros(n + 1))
    with pytest.raises(ValueError, match=rf"q: expected shape .* got \(3, {n - 1}\)"):
        model.mass_matrix(np.zeros((3, n - 1)))
    with pytest.raises(ValueError, match=rf"q: expected shape .* got \(2, 3, {n}\)"):
        model.mass_matrix(np.zeros((2, 3, n)))
    with pytest.raises(ValueError, match=r"qd: holds 4 states but `q` holds 3 states"):
        model.inverse_dynamics(np.zeros((3, n)), np.zeros((4, n)), np.zeros((3, n)))
    with pytest.raises(ValueError, match=r"tau: holds one state but `q` holds 2 states"):
        model.forward_dynamics(np.zeros((2, n)), np.zeros((2, n)), ok)


def test_missing_functions_and_arguments(arm):
    _, model = arm
    with pytest.raises(AttributeError, match=r"no function `gravity`; it has inverse_dynamics"):
        model.gravity(np.zeros(model.dof))
    with pytest.raises(AttributeError, match=r"no function `fk_nowhere`"):
        model.fk_nowhere
    with pytest.raises(TypeError, match=r"takes 1 arrays \(q\), got 2"):
        model.function("mass_matrix")(np.zeros(model.dof), np.zeros(model.dof))


def test_function_objects_describe_themselves(arm):
    robot, model = arm
    f = model.function("mass_matrix")
    assert f.name == "mass_matrix"
    assert f.inputs == [("q", robot.dof)]
    assert f.outputs == [("M", [robot.dof, robot.dof])]
    assert "mass_matrix" in dir(model)
    assert model.engine in ("jit", "interp")
