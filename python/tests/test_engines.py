"""The engines: the JIT (native code compiled in process) against the IR
interpreter at 1,000 states, one at a time and batched, for every function of
the PUMA 560; the engine names; batches release the GIL. (The JIT against
Pinocchio: test_pinocchio.py, whose models are compiled with the default engine.)"""

import platform
import sys
import threading
import time

import numpy as np
import pytest

import sdem
from conftest import EXAMPLES, STATES, close, states

FUNCTIONS = [
    "inverse_dynamics",
    "mass_matrix",
    "coriolis",
    "gravity",
    "forward_dynamics",
    "regressor",
    "potential_energy",
    "inverse_dynamics_derivatives",
    "forward_dynamics_derivatives",
    "fk",
    "jacobian",
    "jacobian_dot",
]
# Where Cranelift has a backend, "auto" is the JIT.
NATIVE = platform.machine().lower() in {"x86_64", "amd64", "aarch64", "arm64", "riscv64", "s390x"}


ROBOT = EXAMPLES / "puma560.toml"


def load():
    """The PUMA 560 (its massless link 1 warns)."""
    with pytest.warns(sdem.DescriptionWarning):
        return sdem.load(ROBOT)


@pytest.fixture(scope="module")
def arm():
    robot = load()
    return robot, robot.compile(functions=FUNCTIONS, engine="jit"), robot.compile(
        functions=FUNCTIONS, engine="interp"
    )


def arguments(function, q, qd, qdd, tau):
    inputs = function.inputs
    by_name = {"q": q, "qd": qd, "qdd": qdd, "tau": tau}
    return [by_name[name] for name, _ in inputs]


def test_engine_names(arm):
    robot, jit, interp = arm
    assert jit.engine == "jit"
    assert interp.engine == "interp"
    auto = robot.compile(functions=["gravity"])
    assert auto.engine == ("jit" if NATIVE else "interp")
    with pytest.raises(ValueError, match=r"engine: unknown engine \"gpu\" \(auto, jit, interp\)"):
        robot.compile(functions=["gravity"], engine="gpu")
    with pytest.raises(ValueError, match=r"threads: must be at least 1"):
        robot.compile(functions=["gravity"], threads=0)


def test_jit_matches_the_interpreter_single_and_batched(arm):
    """Every function at 1,000 states. The two differ only by the JIT's fused
    multiply-adds and inline sin/cos (a few ulps), amplified by the conditioning of
    forward dynamics."""
    robot, jit, interp = arm
    q, qd, qdd, tau = states(robot.dof, STATES, seed=21)
    assert set(jit.functions) == set(interp.functions)
    for name in jit.functions:
        fj, fi = jit.function(name), interp.function(name)
        args = arguments(fj, q, qd, qdd, tau)
        rtol = 1e-9 if name.startswith("forward_dynamics") else 1e-12
        want = fi(*args)
        batch = fj(*args)
        single = [fj(*(a[i] for a in args)) for i in range(STATES)]
        if isinstance(want, tuple):
            for k in range(len(want)):
                close(batch[k], want[k], rtol, f"{name}[{k}] batched")
                close(np.array([s[k] for s in single]), want[k], rtol, f"{name}[{k}] single")
        else:
            close(batch, want, rtol, f"{name} batched")
            close(np.array(single), want, rtol, f"{name} single")


def test_jit_batches_split_over_threads_give_one_threads_values(arm):
    robot, jit, _ = arm
    q, qd, qdd, _ = states(robot.dof, 50_000, seed=22)
    one = robot.compile(functions=["inverse_dynamics", "mass_matrix"], threads=1)
    two = robot.compile(functions=["inverse_dynamics", "mass_matrix"], threads=2)
    assert np.array_equal(one.inverse_dynamics(q, qd, qdd), two.inverse_dynamics(q, qd, qdd))
    assert np.array_equal(one.mass_matrix(q), two.mass_matrix(q))
    assert np.array_equal(one.mass_matrix(q), jit.mass_matrix(q))


@pytest.mark.parametrize("engine", ["jit", "interp"])
def test_a_batch_releases_the_gil(engine):
    """A Python thread runs while a batch is evaluated. It stamps the time in a loop.
    Had the batch held the GIL, the thread could run only around the call: before it
    starts and after it returns (until this thread takes the GIL back, one switch
    interval), so no stamp could fall in the middle half of a call of 100 ms or more."""
    robot = load()
    model = robot.compile(functions=["gravity"], engine=engine, threads=1)
    count = 20_000
    q = states(robot.dof, count, seed=23)[0]
    while True:
        t = time.perf_counter()
        model.gravity(q)
        if time.perf_counter() - t > 0.1:
            break
        count *= 2
        q = states(robot.dof, count, seed=23)[0]
    stamps = []
    stop = threading.Event()

    def stamp():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    interval = sys.getswitchinterval()
    sys.setswitchinterval(0.001)
    try:
        thread = threading.Thread(target=stamp)
        thread.start()
        while not stamps:
            time.sleep(0.001)
        start = time.perf_counter()
        model.gravity(q)
        end = time.perf_counter()
        stop.set()
        thread.join()
    finally:
        sys.setswitchinterval(interval)
    quarter = (end - start) / 4
    during = [s for s in stamps if start + quarter < s < end - quarter]
    assert during, "no Python code ran during the batch"
