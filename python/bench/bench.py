#!/usr/bin/env python3
"""sdem's batched evaluation from Python against Pinocchio, side by side in one run.

For the 7-joint arm (examples/arm7.urdf) and each of inverse dynamics, the mass
matrix and forward dynamics, over N states (default 10,000):

- sdem batch: one call on (N, n) arrays (median of repeats);
- the Python loop: `pin.rnea` / `pin.crba` / `pin.aba` called N times from Python;
- Pinocchio's C++ cost for N calls. Pinocchio's Python bindings have no C++-side
  batch, so this is N times the per-call time of Pinocchio 4.1 compiled with
  g++ -O3 -march=native on this kind of machine for the 7-joint Panda arm
  (shared notes on dependencies: RNEA 828 ns, CRBA 378 ns, ABA 1720 ns), an
  estimate from another 7R arm, not a measurement of this one;
- the single-state call: sdem called on one state, per call, and its overhead
  over the batch's time per state.

The goals (issue "A Python package"): batch ≥ 20× the Python loop, ≥ 5× the C++
cost, single-state overhead ≤ 1 µs. Usage: bench.py [--states N] [--engine E]
[--threads T] (T: the most threads a JIT batch uses; default the machine's).
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import sdem

REPO = Path(__file__).resolve().parents[2]
# Pinocchio 4.1 C++ per call, ns (7R Panda, fingers locked): the shared notes' table.
CXX_NS = {"inverse_dynamics": 828.0, "mass_matrix": 378.0, "forward_dynamics": 1720.0}


def median_time(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=10_000)
    ap.add_argument("--engine", default="auto")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    n_states = args.states

    path = str(REPO / "examples" / "arm7.urdf")
    robot = sdem.load(path)
    t = time.perf_counter()
    model = robot.compile(
        functions=["inverse_dynamics", "mass_matrix", "forward_dynamics"],
        engine=args.engine,
        threads=args.threads,
    )
    compile_s = time.perf_counter() - t

    pmodel = pin.buildModelFromUrdf(path)
    pdata = pmodel.createData()
    assert pmodel.nq == pmodel.nv == robot.dof, "the bench assumes one coordinate per joint"
    # sdem's coordinate k is Pinocchio's velocity index perm[k] (joints matched by name).
    perm = np.array([pmodel.joints[pmodel.getJointId(j)].idx_v for j in robot.joint_names])

    rng = np.random.default_rng(1)
    n = robot.dof
    q = rng.uniform(-3.1, 3.1, (n_states, n))
    qd = rng.uniform(-2, 2, (n_states, n))
    qdd = rng.uniform(-3, 3, (n_states, n))
    tau = model.inverse_dynamics(q, qd, qdd)
    inv = np.argsort(perm)
    pq, pqd, pqdd, ptau = (np.ascontiguousarray(a[:, inv]) for a in (q, qd, qdd, tau))

    cases = [
        (
            "inverse_dynamics",
            lambda: model.inverse_dynamics(q, qd, qdd),
            lambda i: model.inverse_dynamics(q[i], qd[i], qdd[i]),
            lambda: [pin.rnea(pmodel, pdata, pq[i], pqd[i], pqdd[i]) for i in range(n_states)],
        ),
        (
            "mass_matrix",
            lambda: model.mass_matrix(q),
            lambda i: model.mass_matrix(q[i]),
            lambda: [pin.crba(pmodel, pdata, pq[i]) for i in range(n_states)],
        ),
        (
            "forward_dynamics",
            lambda: model.forward_dynamics(q, qd, tau),
            lambda i: model.forward_dynamics(q[i], qd[i], tau[i]),
            lambda: [pin.aba(pmodel, pdata, pq[i], pqd[i], ptau[i]) for i in range(n_states)],
        ),
    ]

    print(
        f"sdem {sdem.__version__}, engine {model.engine} (threads "
        f"{'auto' if args.threads is None else args.threads}), Pinocchio {pin.__version__}; "
        f"{robot.name} ({n} joints), {n_states} states; compile {compile_s:.2f} s"
    )
    header = (
        f"{'function':<18} {'sdem batch':>11} {'per state':>10} {'py loop':>10} {'ratio':>7} "
        f"{'C++ est.':>10} {'ratio':>7} {'1 call':>8} {'overhead':>9}"
    )
    print(header)
    print(f"{'':<18} {'ms':>11} {'µs':>10} {'ms':>10} {'(≥20)':>7} {'ms':>10} {'(≥5)':>7} "
          f"{'µs':>8} {'µs (≤1)':>9}")
    single_calls = min(2000, n_states)
    for name, batch, single, loop in cases:
        t_batch = median_time(batch, args.repeats)
        t_loop = median_time(loop, max(1, args.repeats // 2))
        t_single = median_time(lambda: [single(i) for i in range(single_calls)], args.repeats)
        t_single /= single_calls
        per_state = t_batch / n_states
        cxx = CXX_NS[name] * 1e-9 * n_states
        print(
            f"{name:<18} {t_batch * 1e3:>11.2f} {per_state * 1e6:>10.3f} {t_loop * 1e3:>10.1f} "
            f"{t_loop / t_batch:>7.2f} {cxx * 1e3:>10.2f} {cxx / t_batch:>7.2f} "
            f"{t_single * 1e6:>8.2f} {(t_single - per_state) * 1e6:>9.2f}"
        )
    print(
        "C++ est.: Pinocchio 4.1 per-call time of the 7R Panda (shared notes) × states; "
        "ratios > 1 mean sdem is faster."
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
