"""Time response of a linear multibody model: exact discretisation of the state space.

    M q̈ + C q̇ + K q = Tᵀ f(t),      x = (q, q̇),      ẋ = A x + B f

A is diagonalised once (A = V Λ V⁻¹); each modal coordinate obeys ż = λ z + (V⁻¹B f)
and is advanced *exactly* over a step h for a force that is linear between samples
(first-order hold):

    z_{k+1} = e^{λh} z_k + g₀ b f_k + g₁ b f_{k+1},
    g₁ = (e^{λh} − 1 − λh)/(λ² h),   g₀ = (e^{λh} − 1)/λ − g₁.

|e^{λh}| < 1 for every damped mode whatever λh, so stiff tyres and mounts cost nothing in
stability or step size. The recurrences run in :func:`scipy.signal.lfilter` (C speed), one
per complex-conjugate pair. Accelerations at points are y = C_y x + D_y f with
C_y = T [−M⁻¹K, −M⁻¹C] and D_y = T M⁻¹ Tᵀ.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hislo.errors import InputError, SimulationError


@dataclass(frozen=True)
class StateSpace:
    """ẋ = A x + B f, accelerations y = C_y x + D_y f, displacements of points y_d = C_d x."""

    A: np.ndarray
    B: np.ndarray
    C_acc: np.ndarray
    D_acc: np.ndarray
    C_disp: np.ndarray
    n_dof: int


def state_space(M, K, C, B_force, out_maps) -> StateSpace:
    """Build the state space of M q̈ + C q̇ + K q = B_force f with point maps ``out_maps``
    (stacked 3 × n_dof rows for the output points)."""
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.zeros((2 * n, 2 * n))
    A[:n, n:] = np.eye(n)
    A[n:, :n] = -Minv @ K
    A[n:, n:] = -Minv @ C
    B = np.zeros((2 * n, B_force.shape[1]))
    B[n:] = Minv @ B_force
    T = np.vstack(out_maps) if len(out_maps) else np.zeros((0, n))
    C_acc = T @ A[n:]
    D_acc = T @ B[n:]
    C_disp = np.hstack([T, np.zeros_like(T)])
    return StateSpace(A, B, C_acc, D_acc, C_disp, n)


@dataclass(frozen=True)
class ModalDiscretisation:
    """Eigen-decomposition of A, reduced to one eigenvalue per complex-conjugate pair."""

    lam: np.ndarray        # (m,) eigenvalues kept
    weight: np.ndarray     # (m,) 2 for a pair, 1 for a real eigenvalue
    V: np.ndarray          # (2n, m)
    Vinv_B: np.ndarray     # (m, n_in)
    Vinv: np.ndarray       # (m, 2n)
    C_acc_V: np.ndarray    # (n_out, m)
    C_disp_V: np.ndarray   # (n_out, m)


def modal_discretisation(ss: StateSpace) -> ModalDiscretisation:
    lam, V = np.linalg.eig(ss.A)
    mag = np.abs(lam)
    if np.any(mag < 1e-8 * max(1.0, mag.max())):
        raise SimulationError("the model has a rigid-body (zero-frequency) mode: every degree "
                              "of freedom needs a spring path to the ground")
    if np.any(lam.real > 1e-9 * mag):
        worst = lam[np.argmax(lam.real)]
        raise SimulationError(f"the model is unstable (eigenvalue {worst:.4g} 1/s)")
    cond = np.linalg.cond(V)
    if not np.isfinite(cond) or cond > 1e12:
        raise SimulationError(f"the model's modes are (nearly) defective (cond(V) = {cond:.3g});"
                              " check for repeated critically damped modes")
    Vinv = np.linalg.inv(V)
    scale = np.maximum(np.abs(lam), 1e-12)
    keep = lam.imag > 1e-9 * scale
    real = np.abs(lam.imag) <= 1e-9 * scale
    idx = np.where(keep | real)[0]
    weight = np.where(keep[idx], 2.0, 1.0)
    lam_k = lam[idx].copy()
    lam_k[real[idx]] = lam_k[real[idx]].real
    return ModalDiscretisation(lam_k, weight, V[:, idx], Vinv[idx] @ ss.B, Vinv[idx],
                               ss.C_acc @ V[:, idx], ss.C_disp @ V[:, idx])


def foh_gains(lam: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e^{λh}, g₀ and g₁ of the first-order-hold step (series for tiny |λh|)."""
    lh = lam * h
    E = np.exp(lh)
    small = np.abs(lh) < 1e-4
    lam_s = np.where(small, 1.0, lam)
    g1 = np.where(small, h * (0.5 + lh / 6 + lh**2 / 24), (E - 1 - lh) / (lam_s**2 * h))
    g_int = np.where(small, h * (1 + lh / 2 + lh**2 / 6), (E - 1) / lam_s)
    return E, g_int - g1, g1


def _modal_output_numpy(E, g0, g1, BF, z0, Cw):
    """Re(Cw @ Z) with z[:, k+1] = E z[:, k] + g0 BF[:, k] + g1 BF[:, k+1] (scipy lfilter)."""
    from scipy.signal import lfilter

    W = g0[:, None] * BF[:, :-1] + g1[:, None] * BF[:, 1:]
    m, n1 = W.shape
    Z = np.empty((m, n1 + 1), complex)
    Z[:, 0] = z0
    for i in range(m):
        Z[i, 1:] = lfilter([1.0], [1.0, -E[i]], W[i], zi=[E[i] * z0[i]])[0]
    return (Cw @ Z).real.T.copy(), Z[:, -1].copy()


_NUMBA_KERNEL = None


def _numba_kernel():
    """Compiled (numba, cached on disk) modal recurrence with the output sum fused in."""
    import numba

    @numba.njit(cache=True)
    def kernel(E, g0, g1, BF, z0, Cr, Ci):  # pragma: no cover - compiled
        m, n = BF.shape
        n_out = Cr.shape[0]
        out = np.zeros((n, n_out))
        z_end = np.empty(m, np.complex128)
        for i in range(m):
            z = z0[i]
            e, a, b = E[i], g0[i], g1[i]
            for k in range(n):
                if k > 0:
                    z = e * z + a * BF[i, k - 1] + b * BF[i, k]
                zr, zi = z.real, z.imag
                for j in range(n_out):
                    out[k, j] += Cr[j, i] * zr - Ci[j, i] * zi
            z_end[i] = z
        return out, z_end

    return kernel


def modal_output(E, g0, g1, BF, z0, Cw):
    """Outputs Re(Cw z_k) of the modal recurrence, shape (n, n_out), and the last z."""
    global _NUMBA_KERNEL
    if _NUMBA_KERNEL is None:
        try:
            _NUMBA_KERNEL = _numba_kernel()
        except Exception:  # numba missing or unusable: scipy fallback
            _NUMBA_KERNEL = False
    if _NUMBA_KERNEL is False:
        return _modal_output_numpy(E, g0, g1, BF, z0, Cw)
    c = lambda a: np.ascontiguousarray(a, np.complex128)
    return _NUMBA_KERNEL(c(E), c(g0), c(g1), c(BF), c(z0),
                         np.ascontiguousarray(Cw.real), np.ascontiguousarray(Cw.imag))


def simulate(md: ModalDiscretisation, ss: StateSpace, force: np.ndarray, dt_s: float,
             x0: np.ndarray | None = None, want_state: bool = False):
    """Response to ``force`` (n, n_in) sampled every ``dt_s`` [s] from state ``x0``.

    Returns
    -------
    acc : ndarray (n, n_out)
        Accelerations at the output points [m/s²].
    disp : ndarray (n, n_out) or None
        Displacements of the output points [m] (when ``want_state``).
    x_end : ndarray (2 n_dof,)
        State at the last sample (to continue a simulation).
    states : ndarray (n, 2 n_dof) or None
        The full state history (when ``want_state``).
    """
    f = np.asarray(force, float)
    if f.ndim != 2 or f.shape[1] != md.Vinv_B.shape[1]:
        raise InputError("force", f.shape, f"shape (n, {md.Vinv_B.shape[1]})")
    if not np.all(np.isfinite(f)):
        raise InputError("force", "non-finite samples", "finite forces in N")
    E, g0, g1 = foh_gains(md.lam, dt_s)
    BF = md.Vinv_B @ f.T                          # (m, n) modal forces
    z0 = np.zeros(md.lam.size, complex) if x0 is None else md.Vinv @ np.asarray(x0, complex)
    w = md.weight
    n_acc = md.C_acc_V.shape[0]
    Cw = md.C_acc_V * w
    if want_state:
        Cw = np.vstack([Cw, md.C_disp_V * w, md.V * w])
    out, z_end = modal_output(E, g0, g1, BF, z0, Cw)
    acc = out[:, :n_acc] + f @ ss.D_acc.T
    x_end = (md.V @ (w * z_end)).real
    disp = states = None
    if want_state:
        disp = out[:, n_acc:2 * n_acc]
        states = out[:, 2 * n_acc:]
    if not np.all(np.isfinite(acc)):
        raise SimulationError("the response became non-finite")
    return acc, disp, x_end, states
