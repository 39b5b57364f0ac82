"""Pinocchio evaluated in sdem's coordinates and layouts (the tests' reference).

Joints are matched by name, never by position (Pinocchio orders a URDF's joints
depth-first). A continuous joint has two configuration entries in Pinocchio
(cos, sin)."""

import numpy as np
import pinocchio as pin

# Pinocchio's dynamic parameters of a body are (m, mc, Ixx, Ixy, Iyy, Ixz, Iyz, Izz);
# sdem's are (m, mc, Ixx, Ixy, Ixz, Iyy, Iyz, Izz): sdem's column i is Pinocchio's PERM[i].
PERM = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]


class Pin:
    """Pinocchio's model of a URDF, answering in sdem's joint order."""

    def __init__(self, path, joint_names):
        self.model = pin.buildModelFromUrdf(path)
        self.data = self.model.createData()
        assert self.model.nv == len(joint_names), "every Pinocchio joint must be a coordinate"
        self.joints = []
        for name in joint_names:
            jid = self.model.getJointId(name)
            assert jid < self.model.njoints, f"Pinocchio has no joint {name}"
            self.joints.append(self.model.joints[jid])
        self.iv = np.array([j.idx_v for j in self.joints])
        self.jids = [self.model.getJointId(n) for n in joint_names]

    def config(self, q):
        Q = pin.neutral(self.model)
        for j, x in zip(self.joints, q):
            if j.nq == 2:
                Q[j.idx_q : j.idx_q + 2] = [np.cos(x), np.sin(x)]
            else:
                Q[j.idx_q] = x
        return Q

    def tangent(self, x):
        v = np.zeros(self.model.nv)
        v[self.iv] = x
        return v

    def vec(self, v):
        return np.asarray(v)[self.iv]

    def mat(self, m):
        return np.asarray(m)[np.ix_(self.iv, self.iv)]

    def inverse_dynamics(self, q, qd, qdd):
        tau = pin.rnea(self.model, self.data, self.config(q), self.tangent(qd), self.tangent(qdd))
        return self.vec(tau)

    def friction(self, qd):
        """Viscous and Coulomb joint friction as the URDF's <dynamics> gives it."""
        return self.vec(self.model.damping) * qd + self.vec(self.model.friction) * np.sign(qd)

    def mass_matrix(self, q):
        m = pin.crba(self.model, self.data, self.config(q))
        return self.mat(np.triu(m) + np.triu(m, 1).T)

    def gravity(self, q):
        return self.vec(pin.computeGeneralizedGravity(self.model, self.data, self.config(q)))

    def coriolis(self, q, qd):
        Q = self.config(q)
        nle = pin.nonLinearEffects(self.model, self.data, Q, self.tangent(qd))
        return self.vec(nle) - self.gravity(q)

    def forward_dynamics(self, q, qd, tau):
        a = pin.aba(self.model, self.data, self.config(q), self.tangent(qd), self.tangent(tau))
        return self.vec(a)

    def potential_energy(self, q):
        return pin.computePotentialEnergy(self.model, self.data, self.config(q))

    def frame(self, name):
        """The frame of a link (a URDF can give a joint and a link one name)."""
        fid = self.model.getFrameId(name, pin.BODY)
        return fid if fid < self.model.nframes else None

    def fk(self, fid, q):
        pin.framesForwardKinematics(self.model, self.data, self.config(q))
        return self.data.oMf[fid].homogeneous.copy()

    def jacobian(self, fid, q):
        Q = self.config(q)
        pin.computeJointJacobians(self.model, self.data, Q)
        pin.updateFramePlacements(self.model, self.data)
        J = pin.getFrameJacobian(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED)
        return J[:, self.iv]

    def jacobian_dot(self, fid, q, qd):
        Q = self.config(q)
        pin.computeJointJacobiansTimeVariation(self.model, self.data, Q, self.tangent(qd))
        pin.updateFramePlacements(self.model, self.data)
        Jd = pin.getFrameJacobianTimeVariation(self.model, self.data, fid, pin.LOCAL_WORLD_ALIGNED)
        return Jd[:, self.iv]

    def regressor(self, q, qd, qdd):
        """Pinocchio's joint-torque regressor with sdem's columns: the body carried by
        each coordinate's joint in sdem's order, parameters in sdem's order."""
        Y = pin.computeJointTorqueRegressor(
            self.model, self.data, self.config(q), self.tangent(qd), self.tangent(qdd)
        )
        cols = [10 * (jid - 1) + p for jid in self.jids for p in PERM]
        return Y[np.ix_(self.iv, cols)]

    def inverse_dynamics_derivatives(self, q, qd, qdd):
        dq, dv, _ = pin.computeRNEADerivatives(
            self.model, self.data, self.config(q), self.tangent(qd), self.tangent(qdd)
        )
        return self.inverse_dynamics(q, qd, qdd), self.mat(dq), self.mat(dv)

    def forward_dynamics_derivatives(self, q, qd, tau):
        Q = self.config(q)
        pin.computeABADerivatives(self.model, self.data, Q, self.tangent(qd), self.tangent(tau))
        minv = np.triu(self.data.Minv) + np.triu(self.data.Minv, 1).T
        return (
            self.forward_dynamics(q, qd, tau),
            self.mat(self.data.ddq_dq),
            self.mat(self.data.ddq_dv),
            self.mat(minv),
        )
