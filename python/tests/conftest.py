"""Shared fixtures: the robots under test, Pinocchio as the reference, random states.

Corpus URDFs are read from the installed `example-robot-data` package at test
time (never copied into the repository)."""

import glob
import os
import sysconfig
from pathlib import Path

import numpy as np
import pytest

import sdem

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples"
STATES = 1000


def corpus_urdf(relative):
    """A URDF of example-robot-data's robots folder in this environment, or skip."""
    purelib = sysconfig.get_paths()["purelib"]
    found = glob.glob(
        os.path.join(purelib, "cmeel.prefix", "share", "example-robot-data", "robots", relative)
    )
    if not found:
        pytest.skip(f"example-robot-data does not provide {relative}")
    return found[0]


# The URDF robots compared with Pinocchio: our example and two public arms.
URDFS = {
    "arm7": lambda: str(EXAMPLES / "arm7.urdf"),
    "ur5": lambda: corpus_urdf("ur_description/urdf/ur5_robot.urdf"),
    "z1": lambda: corpus_urdf("z1_description/urdf/z1.urdf"),
}


def states(dof, count, seed):
    """`count` random (q, qd, qdd, tau), each (count, dof)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-3.1, 3.1, (count, dof))
    qd = rng.uniform(-2.0, 2.0, (count, dof))
    qdd = rng.uniform(-3.0, 3.0, (count, dof))
    tau = rng.uniform(-10.0, 10.0, (count, dof))
    return q, qd, qdd, tau


def close(got, want, rtol, what=""):
    """|got − want|∞ ≤ rtol · max(1, |want|∞), with the worst entry in the message."""
    got = np.asarray(got)
    want = np.asarray(want)
    assert got.shape == want.shape, f"{what}: shape {got.shape}, expected {want.shape}"
    err = np.max(np.abs(got - want)) if got.size else 0.0
    scale = max(1.0, float(np.max(np.abs(want)))) if want.size else 1.0
    assert err <= rtol * scale, f"{what}: error {err:.3e} over {rtol:.0e} × {scale:.3e}"


@pytest.fixture(scope="session", params=sorted(URDFS))
def urdf(request):
    """(name, path) of each URDF robot."""
    return request.param, URDFS[request.param]()
