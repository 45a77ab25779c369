"""Compiled inner loops of the PUMA 560 model (standard DH, revolute joints).

These are the hot paths of a 1 kHz control loop: forward kinematics, the geometric
Jacobian, recursive Newton-Euler and its by-products. They take plain float64 arrays
(the DH table and the inertial data) so that numba compiles them once; the public,
validated API is in :mod:`verification.robot.kinematics` and
:mod:`verification.robot.dynamics`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Every kernel is cached on disk: the first import compiles them (a few seconds), later
# processes load the machine code.
_jit = njit(cache=True, nogil=True)


@_jit
def _link_rotations(a, d, alpha, offset, q, rot, pstar):
    """Fill rot[j] = R(j-1, j) and pstar[j] = origin of {j} seen from {j-1}, in {j}."""
    for j in range(q.shape[0]):
        th = q[j] + offset[j]
        ct = np.cos(th)
        st = np.sin(th)
        ca = np.cos(alpha[j])
        sa = np.sin(alpha[j])
        rot[j, 0, 0] = ct
        rot[j, 0, 1] = -st * ca
        rot[j, 0, 2] = st * sa
        rot[j, 1, 0] = st
        rot[j, 1, 1] = ct * ca
        rot[j, 1, 2] = -ct * sa
        rot[j, 2, 0] = 0.0
        rot[j, 2, 1] = sa
        rot[j, 2, 2] = ca
        pstar[j, 0] = a[j]
        pstar[j, 1] = d[j] * sa
        pstar[j, 2] = d[j] * ca


@_jit
def _cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


@_jit
def _add(u, v):
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


@_jit
def _add3(u, v, w):
    return (u[0] + v[0] + w[0], u[1] + v[1] + w[1], u[2] + v[2] + w[2])


@_jit
def _scale(c, u):
    return (c * u[0], c * u[1], c * u[2])


@_jit
def _mv(R, v):
    """R @ v for a 3x3 array R and a 3-tuple v (3-tuple out: no heap allocation)."""
    return (R[0, 0] * v[0] + R[0, 1] * v[1] + R[0, 2] * v[2],
            R[1, 0] * v[0] + R[1, 1] * v[1] + R[1, 2] * v[2],
            R[2, 0] * v[0] + R[2, 1] * v[1] + R[2, 2] * v[2])


@_jit
def _mtv(R, v):
    """R.T @ v."""
    return (R[0, 0] * v[0] + R[1, 0] * v[1] + R[2, 0] * v[2],
            R[0, 1] * v[0] + R[1, 1] * v[1] + R[2, 1] * v[2],
            R[0, 2] * v[0] + R[1, 2] * v[1] + R[2, 2] * v[2])


@_jit
def _row(a, j):
    return (a[j, 0], a[j, 1], a[j, 2])


@_jit
def fk_all(a, d, alpha, offset, base, q):
    """Poses of frames {0}..{n} in the world: shape (n+1, 4, 4); frame {0} is ``base``."""
    n = q.shape[0]
    out = np.empty((n + 1, 4, 4))
    out[0] = base
    for j in range(n):
        th = q[j] + offset[j]
        ct = np.cos(th)
        st = np.sin(th)
        ca = np.cos(alpha[j])
        sa = np.sin(alpha[j])
        # A = Rz(th) Tz(d) Tx(a) Rx(alpha), multiplied in place: out[j+1] = out[j] A
        for i in range(4):
            p0 = out[j, i, 0]
            p1 = out[j, i, 1]
            p2 = out[j, i, 2]
            out[j + 1, i, 0] = p0 * ct + p1 * st
            out[j + 1, i, 1] = -p0 * st * ca + p1 * ct * ca + p2 * sa
            out[j + 1, i, 2] = p0 * st * sa - p1 * ct * sa + p2 * ca
            out[j + 1, i, 3] = p0 * a[j] * ct + p1 * a[j] * st + p2 * d[j] + out[j, i, 3]
    return out


@_jit
def jacobian(frames, point):
    """Geometric Jacobian (6, n) of a point (world coordinates) moving with the last frame.

    Column j is [z_{j} x (point - o_{j}); z_{j}] with z_j, o_j the axis and origin of
    frame {j} (the axis of joint j+1).
    """
    n = frames.shape[0] - 1
    J = np.zeros((6, n))
    for j in range(n):
        z = (frames[j, 0, 2], frames[j, 1, 2], frames[j, 2, 2])
        rel = (point[0] - frames[j, 0, 3], point[1] - frames[j, 1, 3], point[2] - frames[j, 2, 3])
        c = _cross(z, rel)
        J[0, j] = c[0]
        J[1, j] = c[1]
        J[2, j] = c[2]
        J[3, j] = z[0]
        J[4, j] = z[1]
        J[5, j] = z[2]
    return J


@_jit
def tool_frame_jacobian(a, d, alpha, offset, base, tool, q):
    """The tool pose ``base T0n tool`` (4, 4) and its geometric Jacobian (6, n), world frame."""
    frames = fk_all(a, d, alpha, offset, base, q)
    T = frames[-1] @ tool
    return T, jacobian(frames, T[:3, 3].copy())


@_jit
def tool_state(a, d, alpha, offset, base, tool, q, qd):
    """:func:`tool_frame_jacobian` and the tool's twist ``J qd`` (6,) [v; omega]."""
    T, J = tool_frame_jacobian(a, d, alpha, offset, base, tool, q)
    return T, J, J @ qd


@_jit
def rne(a, d, alpha, offset, m, r, inertia, jm_g2, q, qd, qdd, grav, fext):
    """Recursive Newton-Euler inverse dynamics, standard DH (Luh, Walker & Paul 1980).

    ``grav`` is the gravitational acceleration in frame {0} (m/s^2); ``fext`` the wrench
    [f; n] that the last link exerts on the environment, in frame {n}; ``jm_g2`` the
    reflected motor inertia added on the diagonal. Returns the joint torques (n,).
    """
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pstar = np.empty((n, 3))
    _link_rotations(a, d, alpha, offset, q, rot, pstar)
    tau = np.empty(n)
    _rne_at(rot, pstar, m, r, inertia, jm_g2, qd, qdd, grav, fext, tau, np.empty((n, 6)))
    return tau


@_jit
def _rne_at(rot, pstar, m, r, inertia, jm_g2, qd, qdd, grav, fext, tau, work):
    """:func:`rne` at the link rotations of :func:`_link_rotations`, into ``tau`` (n,).

    A configuration's rotations are the same for every RNE pass at it (the mass matrix's
    columns, the bias torque): the callers compute them once. ``work`` (n, 6) is scratch
    for the links' forces and moments.
    """
    n = qd.shape[0]
    F = work[:, :3]
    N = work[:, 3:]
    w = (0.0, 0.0, 0.0)
    wd = (0.0, 0.0, 0.0)
    vd = (-grav[0], -grav[1], -grav[2])
    for j in range(n):
        R = rot[j]
        ps = _row(pstar, j)
        wd = _mtv(R, (wd[0] + w[1] * qd[j], wd[1] - w[0] * qd[j], wd[2] + qdd[j]))
        w = _mtv(R, (w[0], w[1], w[2] + qd[j]))
        vd = _add3(_cross(wd, ps), _cross(w, _cross(w, ps)), _mtv(R, vd))
        rj = _row(r, j)
        vhat = _add3(_cross(wd, rj), _cross(w, _cross(w, rj)), vd)
        Ij = inertia[j]
        Fj = _scale(m[j], vhat)
        Nj = _add(_mv(Ij, wd), _cross(w, _mv(Ij, w)))
        for i in range(3):
            F[j, i] = Fj[i]
            N[j, i] = Nj[i]
    f = (fext[0], fext[1], fext[2])
    nn = (fext[3], fext[4], fext[5])
    for j in range(n - 1, -1, -1):
        ps = _row(pstar, j)
        Fj = _row(F, j)
        arm = _add(ps, _row(r, j))
        if j == n - 1:
            nn = _add3(_add(nn, _cross(ps, f)), _cross(arm, Fj), _row(N, j))
            f = _add(f, Fj)
        else:
            R = rot[j + 1]
            nn = _add3(_mv(R, _add(nn, _cross(_mtv(R, ps), f))), _cross(arm, Fj), _row(N, j))
            f = _add(_mv(R, f), Fj)
        # joint axis z_{j-1} expressed in frame {j} is the last row of R(j-1, j)
        Rj = rot[j]
        tau[j] = nn[0] * Rj[2, 0] + nn[1] * Rj[2, 1] + nn[2] * Rj[2, 2] + jm_g2[j] * qdd[j]


@_jit
def mass_matrix(a, d, alpha, offset, m, r, inertia, jm_g2, q):
    """Joint-space inertia matrix (n, n): column k is rne(q, 0, e_k) without gravity."""
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pstar = np.empty((n, 3))
    _link_rotations(a, d, alpha, offset, q, rot, pstar)
    return _mass_matrix_at(rot, pstar, m, r, inertia, jm_g2)


@_jit
def _mass_matrix_at(rot, pstar, m, r, inertia, jm_g2):
    """:func:`mass_matrix` at the link rotations of :func:`_link_rotations`."""
    n = rot.shape[0]
    M = np.empty((n, n))
    zero = np.zeros(n)
    g0 = np.zeros(3)
    w0 = np.zeros(6)
    e = np.zeros(n)
    column = np.empty(n)
    work = np.empty((n, 6))
    for k in range(n):
        e[k] = 1.0
        _rne_at(rot, pstar, m, r, inertia, jm_g2, zero, e, g0, w0, column, work)
        e[k] = 0.0
        for i in range(n):
            M[i, k] = column[i]
    # symmetric by construction up to rounding; make it exactly so
    for i in range(n):
        for k in range(i + 1, n):
            s = 0.5 * (M[i, k] + M[k, i])
            M[i, k] = s
            M[k, i] = s
    return M


@_jit
def coriolis_matrix(a, d, alpha, offset, m, r, inertia, jm_g2, q, qd):
    """Christoffel-symbol Coriolis matrix C(q, qd) (n, n), so that C qd = h(q, qd).

    h(q, qd) = rne(q, qd, 0) without gravity is a quadratic form qd^T Gamma_i qd with
    Gamma_i symmetric; polarisation recovers Gamma_i from n(n+1)/2 RNE calls, and
    C_ij = sum_k Gamma_ijk qd_k is then the Christoffel form (dM/dt - 2C skew-symmetric).
    """
    n = q.shape[0]
    zero = np.zeros(n)
    g0 = np.zeros(3)
    w0 = np.zeros(6)
    diag = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = 1.0
        diag[:, j] = rne(a, d, alpha, offset, m, r, inertia, jm_g2, q, e, zero, g0, w0)
    C = np.zeros((n, n))
    for j in range(n):
        for i in range(n):
            C[i, j] += diag[i, j] * qd[j]
    for j in range(n):
        for k in range(j + 1, n):
            e = np.zeros(n)
            e[j] = 1.0
            e[k] = 1.0
            t = rne(a, d, alpha, offset, m, r, inertia, jm_g2, q, e, zero, g0, w0)
            for i in range(n):
                gjk = 0.5 * (t[i] - diag[i, j] - diag[i, k])
                C[i, j] += gjk * qd[k]
                C[i, k] += gjk * qd[j]
    return C


@_jit
def bias_acceleration(a, d, alpha, offset, q, qd, tool_p):
    """Spatial acceleration [a; alpha] of a point fixed in frame {n} when qdd = 0.

    This is Jdot(q, qd) qd of the geometric Jacobian of that point, in frame {n}
    coordinates; ``tool_p`` is the point in frame {n} (m).
    """
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pstar = np.empty((n, 3))
    _link_rotations(a, d, alpha, offset, q, rot, pstar)
    w = (0.0, 0.0, 0.0)
    wd = (0.0, 0.0, 0.0)
    vd = (0.0, 0.0, 0.0)
    for j in range(n):
        R = rot[j]
        ps = _row(pstar, j)
        wd = _mtv(R, (wd[0] + w[1] * qd[j], wd[1] - w[0] * qd[j], wd[2]))
        w = _mtv(R, (w[0], w[1], w[2] + qd[j]))
        vd = _add3(_cross(wd, ps), _cross(w, _cross(w, ps)), _mtv(R, vd))
    tp = (tool_p[0], tool_p[1], tool_p[2])
    acc = _add3(vd, _cross(wd, tp), _cross(w, _cross(w, tp)))
    out = np.empty(6)
    for i in range(3):
        out[i] = acc[i]
        out[3 + i] = wd[i]
    return out


@_jit
def rigid_link_torque(a, d, alpha, offset, m, r, inertia, q, qd, tau, rotor, tau_ext, grav):
    """``tau - D qdd*`` with ``qdd* = (M + D)^-1 (tau - h + tau_ext)``, D = diag(rotor).

    The torque that makes a rigid-link simulation (no rotor inertia in M) accelerate like
    the arm with reflected rotor inertia D; M and h are the rigid links' (the inertial
    arguments must exclude the rotors).
    """
    n = q.shape[0]
    rot = np.empty((n, 3, 3))
    pstar = np.empty((n, 3))
    _link_rotations(a, d, alpha, offset, q, rot, pstar)
    zero = np.zeros(n)
    h = np.empty(n)
    _rne_at(rot, pstar, m, r, inertia, zero, qd, zero, grav, np.zeros(6), h, np.empty((n, 6)))
    M = _mass_matrix_at(rot, pstar, m, r, inertia, zero)
    rhs = np.empty(n)
    for i in range(n):
        M[i, i] += rotor[i]
        rhs[i] = tau[i] - h[i] + tau_ext[i]
    qdd = np.linalg.solve(M, rhs)
    out = np.empty(n)
    for i in range(n):
        out[i] = tau[i] - rotor[i] * qdd[i]
    return out


@_jit
def saturated_rigid_link_torque(a, d, alpha, offset, m, r, inertia, grav, rotor, tau_max, q, qd,
                                tau_cmd, tau_ext):
    """``tau_cmd`` clipped to ``[-tau_max, tau_max]`` and :func:`rigid_link_torque` of it.

    Returns ``(applied, links, finite)``; ``finite`` is False (and the arrays unset) when a
    command is not finite. With every ``rotor`` zero the links' torque is the applied one.
    """
    n = q.shape[0]
    applied = np.empty(n)
    for i in range(n):
        t = tau_cmd[i]
        if not np.isfinite(t):
            return applied, applied, False
        applied[i] = min(max(t, -tau_max[i]), tau_max[i])
    if not np.any(rotor):
        return applied, applied.copy(), True
    return applied, rigid_link_torque(a, d, alpha, offset, m, r, inertia, q, qd, applied, rotor,
                                      tau_ext, grav), True
