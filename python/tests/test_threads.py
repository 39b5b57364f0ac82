"""Two threads evaluating at once (the GIL released in batches) get the values
one thread gets."""

import os
import signal
import threading
import warnings

import numpy as np
import pytest

import sdem
from conftest import EXAMPLES, states


@pytest.mark.parametrize("engine", ["jit", "interp"])
def test_two_threads_evaluate_at_once(engine):
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    model = robot.compile(functions=["inverse_dynamics", "mass_matrix"], engine=engine)
    inputs = [states(robot.dof, 2000, seed=s) for s in (11, 12)]
    want = [
        (model.inverse_dynamics(q, qd, qdd), model.mass_matrix(q)) for q, qd, qdd, _ in inputs
    ]
    got = [[], []]
    start = threading.Barrier(2)

    def work(k):
        q, qd, qdd, _ = inputs[k]
        start.wait()
        for _ in range(10):
            got[k].append((model.inverse_dynamics(q, qd, qdd), model.mass_matrix(q)))
            got[k].append((model.inverse_dynamics(q[7], qd[7], qdd[7]), model.mass_matrix(q[7])))

    threads = [threading.Thread(target=work, args=(k,)) for k in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for k in (0, 1):
        assert len(got[k]) == 20
        for i, (tau, m) in enumerate(got[k]):
            if i % 2 == 0:
                assert np.array_equal(tau, want[k][0]) and np.array_equal(m, want[k][1])
            else:
                assert np.array_equal(tau, want[k][0][7]) and np.array_equal(m, want[k][1][7])


def test_out_arrays_while_another_thread_writes_its_own():
    """A batch writing its `out=` with the GIL released, beside single calls writing
    theirs (which then take the checked path): each gets its own values."""
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    model = robot.compile(functions=["mass_matrix"], threads=1)
    q, _, _, _ = states(robot.dof, 20000, seed=13)
    want = model.mass_matrix(q)
    big = np.empty_like(want)
    done = threading.Event()
    errors = []

    def batches():
        for _ in range(20):
            model.mass_matrix(q, out=big)
        done.set()

    def singles():
        small = np.empty((robot.dof, robot.dof))
        k = 0
        while not done.is_set():
            i = k % len(q)
            model.mass_matrix(q[i], out=small)
            if not np.array_equal(small, want[i]):
                errors.append(i)
            k += 1

    threads = [threading.Thread(target=batches), threading.Thread(target=singles)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert np.array_equal(big, want)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork() here")
def test_a_forked_child_evaluates_batches():
    """The batch workers are threads of the parent: a child made by fork() has none
    and evaluates its batches on its own thread."""
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    model = robot.compile(functions=["mass_matrix"], threads=2)
    q, _, _, _ = states(robot.dof, 3000, seed=14)
    want = model.mass_matrix(q)  # starts the parent's workers
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # fork with threads
        pid = os.fork()
    if pid == 0:
        ok = np.array_equal(model.mass_matrix(q), want)
        os._exit(0 if ok else 1)
    # A child that blocks is killed after 30 s, and the test fails.
    previous = signal.signal(signal.SIGALRM, lambda *_: os.kill(pid, signal.SIGKILL))
    signal.alarm(30)
    try:
        _, status = os.waitpid(pid, 0)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert os.waitstatus_to_exitcode(status) == 0, "the forked child failed or blocked"
