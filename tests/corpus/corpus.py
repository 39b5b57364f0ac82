#!/usr/bin/env python3
"""sdem against Pinocchio on the public URDFs of `example-robot-data`.

For every URDF that the package installs and Pinocchio loads, this script runs
`sdem check`, times a default `sdem build --target c`, and compares sdem's
`inverse_dynamics`, `mass_matrix`, `gravity` and the forward kinematics of one
frame (the deepest link) with Pinocchio's `rnea`, `crba`,
`computeGeneralizedGravity` and `framesForwardKinematics` at random states.

Conventions (see shared notes on the corpus):
- Joints are matched by name, never by position.
- Pinocchio is loaded with mimic joints independent; sdem couples a follower
  to its leader (q_f = m q_l + o), so Pinocchio's results are projected onto
  sdem's coordinates with the coupling's Jacobian G: tau = Gᵀ tau_full,
  M = Gᵀ M_full G, g = Gᵀ g_full.
- A continuous joint has nq = 2 in Pinocchio (cos, sin).

Exit status 0 when every robot that Pinocchio loads agrees within the
tolerance, 1 otherwise. `--write FILE` writes the result table as Markdown.
"""

import argparse
import glob
import json
import os
import subprocess
import sys
import sysconfig
import tempfile
import time
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

MOVING = ("revolute", "continuous", "prismatic")


def robots_dir():
    """The folder of example-robot-data's robot descriptions in this environment."""
    purelib = sysconfig.get_paths()["purelib"]
    found = glob.glob(
        os.path.join(purelib, "cmeel.prefix", "share", "example-robot-data", "robots")
    )
    if not found:
        sys.exit("example-robot-data is not installed in this Python environment")
    return found[0]


def urdf_joints(path):
    """Joint name -> (type, parent, child, mimic) from the file; mimic is (leader, m, o)."""
    joints = {}
    for j in ET.parse(path).getroot().iter("joint"):
        name = j.get("name")
        if name is None or j.get("type") is None:
            continue
        mimic = None
        m = j.find("mimic")
        if m is not None and m.get("joint"):
            mimic = (
                m.get("joint"),
                float(m.get("multiplier", "1")),
                float(m.get("offset", "0")),
            )
        parent = j.find("parent")
        child = j.find("child")
        joints[name] = (
            j.get("type"),
            parent.get("link") if parent is not None else None,
            child.get("link") if child is not None else None,
            mimic,
        )
    return joints


def couplings(joints):
    """Follower -> (leader, multiplier, offset), resolved to a leader that is no follower.

    A mimic counts only where both joints move (a mimic on a fixed joint, or
    one whose leader is fixed, does not couple anything)."""
    direct = {}
    for name, (kind, _, _, mimic) in joints.items():
        if mimic is None or kind not in MOVING:
            continue
        leader, m, o = mimic
        if leader in joints and joints[leader][0] in MOVING and leader != name:
            direct[name] = (leader, m, o)
    resolved = {}
    for name in direct:
        leader, m, o = direct[name]
        seen = {name}
        while leader in direct and leader not in seen:
            seen.add(leader)
            l2, m2, o2 = direct[leader]
            leader, m, o = l2, m * m2, m * o2 + o
        resolved[name] = (leader, m, o)
    return resolved


def deepest_link(joints):
    """The child link with the most joints above it (ties: the last in name order)."""
    parent_of = {child: parent for (_, parent, child, _) in joints.values()}

    def depth(link):
        d = 0
        while link in parent_of and d < 10_000:
            link = parent_of[link]
            d += 1
        return d

    links = sorted(parent_of)
    return max(links, key=lambda l: (depth(l), l)) if links else None


def root_link(path):
    """The first link of the file that is no joint's child (for a robot without joints)."""
    root = ET.parse(path).getroot()
    children = {c.get("link") for j in root.iter("joint") for c in j.iter("child")}
    links = [l.get("name") for l in root.iter("link") if l.get("name") not in children]
    return links[0] if links else None


def run(cmd, timeout):
    """Runs a command; (exit status, stdout, stderr, seconds). Status None on timeout."""
    start = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, p.stderr, time.perf_counter() - start
    except subprocess.TimeoutExpired:
        return None, "", f"timed out after {timeout} s", time.perf_counter() - start


class Reference:
    """Pinocchio's model of a URDF, evaluated in sdem's coordinates."""

    def __init__(self, path, joints):
        self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        self.coupled = couplings(joints)
        self.pin_joints = [
            (self.model.names[i], self.model.joints[i]) for i in range(1, self.model.njoints)
        ]

    def coordinates(self):
        """sdem's expected coordinates: Pinocchio's joints that follow no other."""
        return [n for (n, _) in self.pin_joints if n not in self.coupled]

    def full_state(self, coords, q, qd, qdd):
        """Pinocchio's (q, v, a) and G from values of sdem's coordinates."""
        col = {n: i for i, n in enumerate(coords)}
        Q = pin.neutral(self.model)
        V = np.zeros(self.model.nv)
        A = np.zeros(self.model.nv)
        G = np.zeros((self.model.nv, len(coords)))
        for name, jm in self.pin_joints:
            if jm.nv != 1:
                raise ValueError(f"joint `{name}` has {jm.nv} velocity coordinates")
            if name in self.coupled:
                leader, m, o = self.coupled[name]
                k = col[leader]
                theta, dtheta, ddtheta = m * q[k] + o, m * qd[k], m * qdd[k]
                G[jm.idx_v, k] = m
            else:
                k = col[name]
                theta, dtheta, ddtheta = q[k], qd[k], qdd[k]
                G[jm.idx_v, k] = 1.0
            if jm.nq == 2:
                Q[jm.idx_q : jm.idx_q + 2] = [np.cos(theta), np.sin(theta)]
            else:
                Q[jm.idx_q] = theta
            V[jm.idx_v] = dtheta
            A[jm.idx_v] = ddtheta
        return Q, V, A, G

    def evaluate(self, coords, q, qd, qdd, frame):
        Q, V, A, G = self.full_state(coords, q, qd, qdd)
        tau = G.T @ pin.rnea(self.model, self.data, Q, V, A)
        M = pin.crba(self.model, self.data, Q)
        M = np.triu(M) + np.triu(M, 1).T
        M = G.T @ M @ G
        g = G.T @ pin.computeGeneralizedGravity(self.model, self.data, Q)
        pin.framesForwardKinematics(self.model, self.data, Q)
        fid = self.model.getFrameId(frame, pin.BODY)
        T = self.data.oMf[fid].homogeneous[:3, :].reshape(-1)
        return {"tau": tau, "M": M.reshape(-1), "g": g, "fk": T}


def write_states(path, coords, states):
    """The states as CSV; a first column `state` (ignored by sdem) numbers them, so
    that a robot without coordinates still has one non-blank line per state."""
    with open(path, "w") as f:
        cols = ["state"] + [f"{p}_{n}" for p in ("q", "qd", "qdd") for n in coords]
        f.write(",".join(cols) + "\n")
        for i, (q, qd, qdd) in enumerate(states):
            values = [str(i)] + [repr(float(x)) for x in np.concatenate([q, qd, qdd])]
            f.write(",".join(values) + "\n")


def sdem_eval(sdem, urdf, function, states_csv, timeout):
    rc, out, err, secs = run(
        [sdem, "eval", urdf, "--function", function, "--states", states_csv, "--format", "json"],
        timeout,
    )
    if rc != 0:
        raise RuntimeError(f"sdem eval --function {function}: {first_line(err)}")
    return json.loads(out), secs


def matching_order(theirs, ours):
    """Indices that put our coordinate values in sdem's joint order (same names required)."""
    if sorted(theirs) != sorted(ours):
        missing = sorted(set(ours) - set(theirs))
        extra = sorted(set(theirs) - set(ours))
        raise RuntimeError(f"sdem's coordinates differ from the file's: missing {missing}, "
                           f"unexpected {extra}")
    index = {n: i for i, n in enumerate(ours)}
    return np.array([index[n] for n in theirs], dtype=int)


def first_line(text):
    """The error line of a message (the first `×`/`error` line), else its first line."""
    lines = [l.strip() for l in text.splitlines() if l.strip()]
    for line in lines:
        if line.startswith("×") or line.lower().startswith("error"):
            return line[:200]
    for line in lines:
        line = line.strip()
        if line:
            return line[:200]
    return "(no message)"


def relative_error(ours, theirs):
    """max |ours - theirs| over max(|theirs|), both flattened; joint order already matched."""
    ours = np.asarray(ours, dtype=float)
    theirs = np.asarray(theirs, dtype=float)
    if ours.shape != theirs.shape:
        raise ValueError(f"{ours.size} values where Pinocchio has {theirs.size}")
    if theirs.size == 0:
        return 0.0
    scale = max(np.max(np.abs(theirs)), 1e-300)
    return float(np.max(np.abs(ours - theirs)) / scale)


def compare_robot(sdem, urdf, args, rng):
    """One robot's row of the table."""
    name = os.path.relpath(urdf, args.robots)
    row = {"robot": name, "dof": None, "loads": "no", "agreement": None, "build_s": None,
           "warnings": 0, "note": ""}
    joints = urdf_joints(urdf)
    try:
        ref = Reference(urdf, joints)
    except Exception as e:  # Pinocchio's own failure: not sdem's to pass
        row["loads"] = "not by Pinocchio"
        row["note"] = first_line(str(e))
        return row
    coords = ref.coordinates()
    row["dof"] = len(coords)

    rc, out, err, _ = run([sdem, "check", urdf], args.timeout)
    row["warnings"] = sum(
        1 for l in (out + err).splitlines() if l.lstrip().startswith(("warning", "⚠"))
    )
    if rc != 0:
        row["note"] = "check: " + first_line(err)
        return row
    row["loads"] = "yes"

    with tempfile.TemporaryDirectory() as tmp:
        rc, _, err, secs = run(
            [sdem, "build", urdf, "--target", "c", "-o", os.path.join(tmp, "out")], args.timeout
        )
        row["build_s"] = secs if rc == 0 else None
        if rc != 0:
            row["note"] = "build: " + first_line(err)
            return row

        states = [
            (rng.uniform(-1.5, 1.5, len(coords)), rng.uniform(-1, 1, len(coords)),
             rng.uniform(-1, 1, len(coords)))
            for _ in range(args.states)
        ]
        csv_path = os.path.join(tmp, "states.csv")
        write_states(csv_path, coords, states)
        frame = deepest_link(joints) or root_link(urdf)
        worst = 0.0
        per_function = {}
        try:
            order = None
            # Without coordinates sdem generates only the frames' poses (constants).
            dynamics = (("g", "gravity"), ("tau", "inverse-dynamics"),
                        ("M", "mass-matrix")) if coords else ()
            for key, function in dynamics + (("fk", f"fk:{frame}"),):
                result, _ = sdem_eval(sdem, urdf, function, csv_path, args.timeout)
                if order is None:
                    order = matching_order(result["joints"], coords)
                if len(result["values"]) != len(states):
                    raise RuntimeError(f"{function}: {len(result['values'])} rows for "
                                       f"{len(states)} states")
                for (q, qd, qdd), values in zip(states, result["values"]):
                    theirs = ref.evaluate(result["joints"], q[order], qd[order], qdd[order],
                                          frame)[key]
                    err = relative_error(values, theirs)
                    per_function[key] = max(per_function.get(key, 0.0), err)
                    worst = max(worst, err)
        except (RuntimeError, ValueError, KeyError) as e:
            row["note"] = first_line(str(e))
            return row
        row["agreement"] = worst
        if worst > args.tolerance:
            row["note"] = ", ".join(f"{k} {v:.1e}" for k, v in per_function.items())
    return row


def read_known_failures(path):
    """Robot paths listed in `path` (the first word of each line; `#` starts a comment)."""
    if path is None:
        return set()
    known = set()
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                known.add(line.split()[0])
    return known


def markdown(rows, tol):
    lines = [
        "# sdem on the public corpus",
        "",
        "Every URDF that PyPI's `example-robot-data` installs, loaded by `sdem check`, built",
        "with the defaults (`sdem build FILE --target c`), and compared with Pinocchio (PyPI `pin`)",
        "at random states: `inverse_dynamics` against `rnea`, `mass_matrix` against `crba`,",
        "`gravity` against `computeGeneralizedGravity`, and the forward kinematics of the deepest",
        "link against `framesForwardKinematics`. *Agreement* is the largest difference over the",
        f"states relative to the largest magnitude of Pinocchio's value; it passes at {tol:g}.",
        "",
        "Made by `tests/corpus/corpus.py --write docs/corpus.md` (see its header); the test",
        "`corpus` runs the same comparison in CI. Build times are wall-clock seconds on the",
        "2-core build machine.",
        "",
        "| robot | DOF | loads | agreement | build s | warnings | note |",
        "| --- | ---: | --- | ---: | ---: | ---: | --- |",
    ]
    for r in rows:
        agree = "" if r["agreement"] is None else f"{r['agreement']:.1e}"
        build = "" if r["build_s"] is None else f"{r['build_s']:.2f}"
        dof = "" if r["dof"] is None else str(r["dof"])
        note = r["note"].replace("|", "\\|")
        lines.append(f"| {r['robot']} | {dof} | {r['loads']} | {agree} | {build} | "
                     f"{r['warnings']} | {note} |")
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sdem", required=True, help="path of the sdem binary")
    p.add_argument("--robots", default=None, help="folder of URDFs (default: the package's)")
    p.add_argument("--states", type=int, default=20, help="random states per robot")
    p.add_argument("--tolerance", type=float, default=1e-12)
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per sdem command")
    p.add_argument("--only", action="append", default=[], help="substring of a robot's path")
    p.add_argument("--write", default=None, help="write the table as Markdown to this file")
    p.add_argument("--json", default=None, help="write the rows as JSON to this file")
    p.add_argument("--known-failures", default=None,
                   help="file of robots (paths as printed, one a line, `#` comments) that "
                        "are known to fail; only other failures fail the run")
    args = p.parse_args()
    args.robots = args.robots or robots_dir()
    files = sorted(glob.glob(os.path.join(args.robots, "**", "*.urdf"), recursive=True))
    if args.only:
        files = [f for f in files if any(s in f for s in args.only)]
    known = read_known_failures(args.known_failures)
    rng = np.random.default_rng(20261218)
    rows = []
    failed = 0
    agreeing = 0
    known_failing = 0
    for urdf in files:
        row = compare_robot(args.sdem, urdf, args, rng)
        ok = row["loads"] == "not by Pinocchio" or (
            row["agreement"] is not None and row["agreement"] <= args.tolerance)
        expected = row["robot"] in known
        failed += 0 if ok or expected else 1
        agreeing += 1 if ok else 0
        known_failing += 1 if expected and not ok else 0
        if ok and expected:
            print(f"note {row['robot']} passes now: remove it from the known failures")
        agree = "-" if row["agreement"] is None else f"{row['agreement']:.1e}"
        status = "ok  " if ok else ("known" if expected else "FAIL")
        print(f"{status} {row['robot']}: dof {row['dof']}, loads {row['loads']}, "
              f"agreement {agree}, build {row['build_s']}, warnings {row['warnings']}"
              f"{', ' + row['note'] if row['note'] else ''}", flush=True)
        rows.append(row)
    if args.write:
        with open(args.write, "w") as f:
            f.write(markdown(rows, args.tolerance))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    print(f"corpus: {agreeing} agree, {known_failing} known to fail, "
          f"{failed} fail unexpectedly")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
