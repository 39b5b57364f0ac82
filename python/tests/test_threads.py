"""Two threads evaluating at once (the GIL released in batches) get the values
one thread gets."""

import threading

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
