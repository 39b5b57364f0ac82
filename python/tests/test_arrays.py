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


def test_out_receives_the_results_and_is_returned(arm):
    robot, model = arm
    n = robot.dof
    q, qd, qdd, _ = states(n, 300, seed=5)
    tau = np.full(n, np.nan)
    assert model.inverse_dynamics(q[0], qd[0], qdd[0], out=tau) is tau
    close(tau, model.inverse_dynamics(q[0], qd[0], qdd[0]), 0, "one state into out")
    m = np.full((300, n, n), np.nan)
    assert model.mass_matrix(q, out=m) is m
    close(m, model.mass_matrix(q), 0, "a batch into out")
    # A view into a larger array, C-contiguous: written in place.
    rows = np.zeros((400, n))
    model.inverse_dynamics(q, qd, qdd, out=rows[100:])
    close(rows[100:], model.inverse_dynamics(q, qd, qdd), 0, "a view")
    assert not rows[:100].any()
    fk = getattr(model, f"fk_{robot.frames[-1]}")
    pose = np.empty((4, 4))
    assert fk(q[1], out=pose) is pose
    close(pose, fk(q[1]), 0, "fk into out")
    energies = np.empty(300)
    assert model.potential_energy(q, out=energies) is energies
    close(energies, model.potential_energy(q), 0, "energies into out")


def test_out_with_several_results_is_a_tuple():
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    model = robot.compile(functions=["inverse_dynamics_derivatives"])
    n = robot.dof
    q, qd, qdd, _ = states(n, 20, seed=6)
    want = model.inverse_dynamics_derivatives(q, qd, qdd)
    out = (np.empty((20, n)), np.empty((20, n, n)), np.empty((20, n, n)))
    assert model.inverse_dynamics_derivatives(q, qd, qdd, out=out) is out
    for got, w in zip(out, want):
        close(got, w, 0, "derivatives into out")
    with pytest.raises(ValueError, match=r"out: inverse_dynamics_derivatives\(\) has 3 results: a tuple"):
        model.inverse_dynamics_derivatives(q, qd, qdd, out=out[0])
    with pytest.raises(ValueError, match=r"out: .* has 3 results, the tuple holds 2 arrays"):
        model.inverse_dynamics_derivatives(q, qd, qdd, out=out[:2])


def test_unfit_out_arrays_are_refused(arm):
    robot, model = arm
    n = robot.dof
    q, qd, qdd, _ = states(n, 10, seed=7)
    with pytest.raises(ValueError, match=r"out: `tau`: expected shape \(10, 7\), got \(10, 6\)"):
        model.inverse_dynamics(q, qd, qdd, out=np.empty((10, n - 1)))
    with pytest.raises(ValueError, match=r"out: `tau`: expected shape \(7,\), got \(10, 7\)"):
        model.inverse_dynamics(q[0], qd[0], qdd[0], out=np.empty((10, n)))
    with pytest.raises(ValueError, match=r"out: `tau`: expected a float64 array, got dtype float32"):
        model.inverse_dynamics(q, qd, qdd, out=np.empty((10, n), dtype=np.float32))
    with pytest.raises(ValueError, match=r"out: `tau`: expected a float64 array, got list"):
        model.inverse_dynamics(q[0], qd[0], qdd[0], out=[0.0] * n)
    with pytest.raises(ValueError, match=r"out: `M`: the array must be C-contiguous"):
        model.mass_matrix(q, out=np.empty((10, n, n), order="F"))
    frozen = np.empty((10, n))
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match=r"out: cannot be written"):
        model.inverse_dynamics(q, qd, qdd, out=frozen)
    one = np.empty(n)
    one.flags.writeable = False
    with pytest.raises(ValueError, match=r"out: cannot be written"):
        model.inverse_dynamics(q[0], qd[0], qdd[0], out=one)
    with pytest.raises(ValueError, match=r"out: `V` of one state is a float"):
        model.potential_energy(q[0], out=np.empty(1))
    both = q.copy()
    with pytest.raises(ValueError, match=r"out: `tau` shares memory with the input `q`"):
        model.inverse_dynamics(both, qd, qdd, out=both)
    with pytest.raises(ValueError, match=r"out: `tau` shares memory with the input `qdd`"):
        model.inverse_dynamics(q[0], qd[0], both[0], out=both[0])
    # Nothing was written by the refused calls.
    close(both, q, 0, "an input refused as out is unchanged")


def test_strided_batches_spread_over_threads_give_the_same_values():
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    model = robot.compile(functions=["inverse_dynamics"], threads=3)
    q, qd, qdd, _ = states(robot.dof, 5003, seed=8)
    want = model.inverse_dynamics(q, qd, qdd)
    fq = np.asfortranarray(q)
    wide = np.zeros((5003, 2 * robot.dof))
    wide[:, 1::2] = qd
    close(model.inverse_dynamics(fq, wide[:, 1::2], qdd), want, 0, "strided, 3 threads")
    out = np.empty_like(want)
    model.inverse_dynamics(fq, qd, qdd[::-1][::-1], out=out)
    close(out, want, 0, "strided into out")
