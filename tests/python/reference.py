"""Plain-numpy reference implementation of the actuator models (docs/conventions.md, paper eq. (3)-(19)).

Written from the paper's vector formulas, not from the C code: torques are cross products of
the attachment point with the force vector (6)-(7), (16)-(19), lever arms are eq. (8), and the
derivatives are obtained by differentiating the vectors (dA/dq = J A with J the rotation by
+90 degrees). The test suite compares the C kernels against it; benchmarks/ times it as the
baseline.
"""
import numpy as np


def _rot(c, s, v):
    return c * v[0] - s * v[1], s * v[0] + c * v[1]


def bsea(k, d, q, theta, qdot=0.0, thetadot=0.0):
    q, theta, qdot, thetadot = np.broadcast_arrays(*(np.asarray(x, float) for x in (q, theta, qdot, thetadot)))
    tau = k * (theta - q) + d * (thetadot - qdot)
    return {"tau_joint": tau, "tau_motor": tau.copy(),
            "dtau_joint_dq": np.full(q.shape, -float(k)),
            "dtau_joint_dtheta": np.full(q.shape, float(k))}


def mono(k, r_m, fixed, attach, q0, q, theta=0.0):
    """Every output of a monoarticular tendon (u-SEA if r_m > 0, passive if r_m == 0)."""
    q, theta = np.broadcast_arrays(np.asarray(q, float), np.asarray(theta, float))
    px, py = fixed
    ax, ay = attach
    c, s = np.cos(q), np.sin(q)
    Ax, Ay = _rot(c, s, (ax, ay))
    lx, ly = px - Ax, py - Ay
    L = np.hypot(lx, ly)
    A0x, A0y = _rot(np.cos(q0), np.sin(q0), (ax, ay))
    L0 = np.hypot(px - A0x, py - A0y)
    dl = L - L0 + np.abs(theta) * r_m
    taut = dl > 0
    f = np.where(taut, k * dl, 0.0)
    Fx, Fy = f * lx / L, f * ly / L
    tau = Ax * Fy - Ay * Fx                      # (6)-(7): (A x F) . e_z
    # Lever arm (8) in the distal frame: l_K = R(-q) l.
    lkx, lky = c * lx + s * ly, -s * lx + c * ly
    t = (ax * lkx + ay * lky) / (lkx**2 + lky**2)
    levx, levy = ax - t * lkx, ay - t * lky
    # Derivatives: dA/dq = J A = (-Ay, Ax); dl/dq (vector) = -J A.
    dlvx, dlvy = Ay, -Ax
    dL = (lx * dlvx + ly * dlvy) / L
    d2L = (Ax**2 + Ay**2 + lx * Ax + ly * Ay - dL**2) / L   # l . (-J J A) = l . A
    sg = np.sign(theta)
    kt = np.where(taut, k, 0.0)
    return {
        "length": L, "elongation": dl, "force": f,
        "lever": np.hypot(levx, levy), "lever_vector": np.stack([levx, levy], axis=-1),
        "moment_arm": (Ax * ly - Ay * lx) / L,
        "tau_joint": tau, "tau_motor": -r_m * f,
        "dtau_joint_dq": -kt * (dL**2 + dl * d2L),
        "dtau_joint_dtheta": -kt * sg * r_m * dL,
        "dtau_motor_dq": -kt * r_m * dL,
        "dtau_motor_dtheta": -kt * r_m**2 * sg,
    }


def biarticular(k, fixed, offset, attach, q0, q1, q2):
    """Every output of a biarticular tendon, eq. (12)-(19) with docs/conventions.md's frames."""
    q1, q2 = np.broadcast_arrays(np.asarray(q1, float), np.asarray(q2, float))

    def geometry(a1, a2):
        Bx, By = _rot(np.cos(a1), np.sin(a1), offset)
        Cx, Cy = _rot(np.cos(a1 + a2), np.sin(a1 + a2), attach)
        return Bx, By, Cx, Cy

    Bx, By, Cx, Cy = geometry(q1, q2)
    Ax, Ay = Bx + Cx, By + Cy
    lx, ly = fixed[0] - Ax, fixed[1] - Ay
    L = np.hypot(lx, ly)
    b0 = geometry(np.asarray(q0[0], float), np.asarray(q0[1], float))
    L0 = np.hypot(fixed[0] - b0[0] - b0[2], fixed[1] - b0[1] - b0[3])
    dl = L - L0
    taut = dl > 0
    f = np.where(taut, k * dl, 0.0)
    Fx, Fy = f * lx / L, f * ly / L
    tau1 = Ax * Fy - Ay * Fx                     # force on the distal point about joint 1
    tau2 = Cx * Fy - Cy * Fx                     # ... about joint 2 (A - B = C)
    # dA/dq1 = J A, dA/dq2 = J C; dl/dq_i (vector) = -dA/dq_i.
    d1 = (Ay, -Ax)
    d2 = (Cy, -Cx)
    L1 = (lx * d1[0] + ly * d1[1]) / L
    L2 = (lx * d2[0] + ly * d2[1]) / L
    # Second derivatives of l: d2l/dq1dq1 = A, d2l/dq1dq2 = C, d2l/dq2dq2 = C (from -J J).
    H11 = (d1[0]**2 + d1[1]**2 + lx * Ax + ly * Ay - L1**2) / L
    H12 = (d1[0] * d2[0] + d1[1] * d2[1] + lx * Cx + ly * Cy - L1 * L2) / L
    H22 = (d2[0]**2 + d2[1]**2 + lx * Cx + ly * Cy - L2**2) / L
    kt = np.where(taut, k, 0.0)
    K11 = -kt * (L1**2 + dl * H11)
    K12 = -kt * (L1 * L2 + dl * H12)
    K22 = -kt * (L2**2 + dl * H22)
    # Lever arms: distance of each joint axis from the tendon line.
    lev1 = np.abs(Ax * ly - Ay * lx) / L
    lev2 = np.abs(Cx * ly - Cy * lx) / L
    return {
        "length": L, "elongation": dl, "force": f,
        "lever": np.stack([lev1, lev2], axis=-1),
        "moment_arm": np.stack([-L1, -L2], axis=-1),
        "tau_joint": np.stack([tau1, tau2], axis=-1),
        "stiffness": np.stack([np.stack([K11, K12], -1), np.stack([K12, K22], -1)], -2),
    }
