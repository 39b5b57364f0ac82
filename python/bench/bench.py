#!/usr/bin/env python3
"""sdem's batched evaluation from Python against Pinocchio, side by side in one run.

For the 7-joint arm (examples/arm7.urdf) and each of inverse dynamics, the mass
matrix and forward dynamics, over N states (default 10,000):

- sdem batch: one call on (N, n) arrays;
- the Python loop: `pin.rnea` / `pin.crba` / `pin.aba` called N times from Python;
- Pinocchio's C++ cost for the same N states: a loop over `pinocchio::rnea` /
  `crba` / `aba` in a C++ program that `pinocchio_cxx.py` writes and compiles
  against the installed wheel's headers (timed in the program);
  its results are compared with sdem's, so the rebuilt model is checked to be the
  benchmark's robot. Without a compiler or the Eigen headers the column says why;
- the single-state call: sdem called on one state (arrays made beforehand, a
  different state each call), per call, and its overhead over the time per state of
  a batch on one thread (a single call runs on one), also with the result written
  into an array made beforehand (`out=`, as a control loop would); and, for scale, the same loop
  with no call in it, and with `np.add` of two of those arrays (a NumPy call that
  makes one small array, as sdem's does).

Every figure is the fastest of R rounds (the one least disturbed by other work on a
shared machine); each round times every column once, in turn, so the ratios compare
runs made in the same minutes. Each timed run follows an untimed one of the same
column, as in a loop of such runs, so that its data and its result's memory are warm
(the C++ program keeps the fastest of 3 loops).

The goals (issue "A Python package"): batch ≥ 20× the Python loop, ≥ 5× the C++
cost, single-state overhead ≤ 1 µs. Usage: bench.py [--states N] [--engine E]
[--threads T] [--repeats R] (T: the most threads a JIT batch uses; default the
machine's; Pinocchio runs on one).
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import sdem

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pinocchio_cxx  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
# Where the C++ program is compiled and reused (compiling it takes minutes).
WORKDIR = REPO / "target" / "pinocchio-cxx"
# Pinocchio's algorithm for each sdem function.
ALGORITHM = {"inverse_dynamics": "rnea", "mass_matrix": "crba", "forward_dynamics": "aba"}
# Calls timed for the single-state column.
SINGLE_CALLS = 2000


def timed(f):
    """The wall time of one call of `f`, in seconds."""
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def cxx_program(pmodel):
    """The compiled C++ program for `pmodel`, or None and the reason why not."""
    try:
        exe, _ = pinocchio_cxx.build(pmodel, WORKDIR)
        return exe, None
    except pinocchio_cxx.Unavailable as e:
        return None, str(e)


def agreement(sdem_values, cxx_values, perm):
    """The largest difference between sdem's results and the C++ program's, each
    relative to the largest magnitude of its function (Pinocchio's CRBA fills the
    upper triangle of M only, so that is what is compared)."""
    tau, m, ddq = cxx_values
    inv = np.argsort(perm)
    ours = [
        sdem_values["inverse_dynamics"][:, inv],
        np.triu(sdem_values["mass_matrix"][:, inv][:, :, inv]),
        sdem_values["forward_dynamics"][:, inv],
    ]
    theirs = [tau, np.triu(m), ddq]
    return max(float(np.abs(a - b).max() / np.abs(b).max()) for a, b in zip(ours, theirs))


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
        functions=list(ALGORITHM), engine=args.engine, threads=args.threads
    )
    compile_s = time.perf_counter() - t
    # A single call runs on one thread: its overhead is over the batch's time per
    # state on one thread.
    one = robot.compile(functions=list(ALGORITHM), engine=args.engine, threads=1)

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
    rows = [tuple(a[i % n_states].copy() for a in (q, qd, qdd, tau)) for i in range(SINGLE_CALLS)]

    cases = {
        "inverse_dynamics": (
            lambda m: m.inverse_dynamics(q, qd, qdd),
            lambda: [model.inverse_dynamics(a, b, c) for a, b, c, _ in rows],
            lambda out: [model.inverse_dynamics(a, b, c, out=out) for a, b, c, _ in rows],
            lambda: [pin.rnea(pmodel, pdata, pq[i], pqd[i], pqdd[i]) for i in range(n_states)],
        ),
        "mass_matrix": (
            lambda m: m.mass_matrix(q),
            lambda: [model.mass_matrix(a) for a, _, _, _ in rows],
            lambda out: [model.mass_matrix(a, out=out) for a, _, _, _ in rows],
            lambda: [pin.crba(pmodel, pdata, pq[i]) for i in range(n_states)],
        ),
        "forward_dynamics": (
            lambda m: m.forward_dynamics(q, qd, tau),
            lambda: [model.forward_dynamics(a, b, t) for a, b, _, t in rows],
            lambda out: [model.forward_dynamics(a, b, t, out=out) for a, b, _, t in rows],
            lambda: [pin.aba(pmodel, pdata, pq[i], pqd[i], ptau[i]) for i in range(n_states)],
        ),
    }

    exe, why_not = cxx_program(pmodel)
    cxx_ns, cxx_values = {}, None
    best = {}

    def keep(key, f, calls=1):
        # An untimed run first, as in a loop of such runs: the data it walks is then
        # in the caches, and the allocator hands a batch's result the pages the last
        # one had, not fresh ones that the kernel must fault in (0.3-0.4 ms for the
        # mass matrices).
        f()
        seconds = timed(f) / calls
        best[key] = min(best.get(key, seconds), seconds)

    for _ in range(args.repeats):
        if exe is not None:
            try:
                ns, cxx_values = pinocchio_cxx.run(exe, pq, pqd, pqdd, ptau, 3, WORKDIR)
            except pinocchio_cxx.Unavailable as e:
                exe, why_not = None, str(e)
            else:
                for algorithm, t in ns.items():
                    cxx_ns[algorithm] = min(cxx_ns.get(algorithm, t), t)
        for name, (batch, single, single_out, loop) in cases.items():
            keep((name, "batch"), lambda: batch(model))
            keep((name, "one thread"), lambda: batch(one))
            keep((name, "single"), single, SINGLE_CALLS)
            result = np.empty(batch(one).shape[1:])
            keep((name, "single out"), lambda: single_out(result), SINGLE_CALLS)
            keep((name, "loop"), loop)
        keep("numpy", lambda: [np.add(a, b) for a, b, _, _ in rows], SINGLE_CALLS)
        keep("empty", lambda: [None for _, _, _, _ in rows], SINGLE_CALLS)
    cxx = None if exe is None else (cxx_ns, cxx_values)

    print(
        f"sdem {sdem.__version__}, engine {model.engine} (threads "
        f"{'auto' if args.threads is None else args.threads}), Pinocchio {pin.__version__}; "
        f"{robot.name} ({n} joints), {n_states} states; compile {compile_s:.2f} s; "
        f"fastest of {args.repeats} rounds"
    )
    print(
        f"{'function':<18} {'sdem batch':>11} {'per state':>10} {'py loop':>10} {'ratio':>7} "
        f"{'C++ loop':>10} {'ratio':>7} {'1 call':>8} {'overhead':>9} {'with out=':>9}"
    )
    print(f"{'':<18} {'ms':>11} {'µs':>10} {'ms':>10} {'(≥20)':>7} {'ms':>10} {'(≥5)':>7} "
          f"{'µs':>8} {'µs (≤1)':>9} {'µs (≤1)':>9}")
    for name in cases:
        t_batch, t_one, t_single, t_out, t_loop = (
            best[name, k] for k in ("batch", "one thread", "single", "single out", "loop")
        )
        per_state = t_batch / n_states
        if cxx is None:
            cxx_cols = f"{'-':>10} {'-':>7}"
        else:
            t_cxx = cxx[0][ALGORITHM[name]] * 1e-9 * n_states
            cxx_cols = f"{t_cxx * 1e3:>10.2f} {t_cxx / t_batch:>7.2f}"
        print(
            f"{name:<18} {t_batch * 1e3:>11.2f} {per_state * 1e6:>10.3f} {t_loop * 1e3:>10.1f} "
            f"{t_loop / t_batch:>7.2f} {cxx_cols} "
            f"{t_single * 1e6:>8.2f} {(t_single - t_one / n_states) * 1e6:>9.2f} "
            f"{(t_out - t_one / n_states) * 1e6:>9.2f}"
        )
    if cxx is None:
        print(f"C++ loop: not measured: {why_not}")
    else:
        values = {name: batch(model) for name, (batch, *_) in cases.items()}
        print(
            "C++ loop: Pinocchio's rnea/crba/aba over the same states in one C++ program "
            f"(g++ -O3 -march=native, one thread); its results agree with sdem's to "
            f"{agreement(values, cxx[1], perm):.1e} (relative)."
        )
    # For scale on a shared machine: a NumPy call on one state's arrays, in the same loop.
    print(
        f"For scale, the same loop: with no call {best['empty'] * 1e6:.2f} µs per row; "
        f"with np.add of two of the row's arrays {best['numpy'] * 1e6:.2f} µs."
    )
    print("Ratios > 1 mean sdem is faster; '1 call' includes the Python loop around it.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
