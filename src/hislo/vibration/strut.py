"""Nonlinear oil-pneumatic strut: polytropic gas spring with orifice damping.

For an element of kind ``strut`` with compression δ (sprung end moving down relative to the
axle end) [m] and compression rate v [m/s]:

    F_gas(δ) = F_0 [ (h_0 / (h_0 − δ))^n − 1 ],      h_0 = n F_0 / k_z
    F_damp(v) = c_z v + c_o v |v|

F_0 is the static strut load at the linearisation point (the empty truck) [N], n the
polytropic index of the nitrogen charge, h_0 the equivalent gas-column height, so that
dF_gas/dδ = k_z at δ = 0 and the linear model is this law's tangent; c_z is the element's
linear (bleed) damping and c_o the orifice's quadratic coefficient [N s²/m²]. The strut
bottoms out as δ → h_0 (hislo stops with a :class:`~hislo.errors.SimulationError` beyond
0.9 h_0).

Time integration: the linear system (struts at their tangent) is advanced exactly as in
:mod:`hislo.vibration.solve`; the difference between the nonlinear and the tangent strut
forces enters as an extra input, evaluated from the state at the start of each step (the
strut modes are slow, ~1-3 Hz, against a 0.5 ms step, so this explicit coupling is stable).
"""

from __future__ import annotations

import numpy as np

from hislo.errors import InputError, SimulationError

MAX_COMPRESSION_FRACTION = 0.9


def gas_force_N(delta_m, static_force_N: float, index: float, stiffness_N_m: float):
    """Incremental gas-spring force F_gas(δ) [N] (compression positive)."""
    h0 = index * static_force_N / stiffness_N_m
    d = np.asarray(delta_m, float)
    return static_force_N * ((h0 / (h0 - d)) ** index - 1.0)


def strut_parameters(model):
    """(elements, F_0, n, k_z, c_o, h_0) of the model's struts."""
    els = [e for e in model.elements if e.kind == "strut"]
    if not els:
        raise InputError("model", model.name, "at least one element of kind 'strut' for the "
                         "nonlinear strut model")
    out = []
    for e in els:
        try:
            F0, n = e.strut["static_force_N"], e.strut["polytropic_index"]
            co = e.strut.get("orifice_coefficient_N_s2_m2", 0.0)
        except KeyError as exc:
            raise InputError(f"elements.{e.name}.strut", sorted(e.strut),
                             "static_force_N, polytropic_index (and "
                             "orifice_coefficient_N_s2_m2)") from exc
        k = e.stiffness_N_m[2]
        if not (F0 > 0 and 1.0 <= n <= 1.7 and k > 0):
            raise InputError(f"elements.{e.name}.strut", (F0, n, k),
                             "static_force_N > 0, 1 <= polytropic_index <= 1.7, k_z > 0")
        out.append((e, F0, n, k, co, n * F0 / k))
    return out


def _kernel():
    import numba

    @numba.njit(cache=True)
    def run(E, g0, g1, BF, Bres, z0, Cacc, Cs, Dres, F0, nidx, kz, co, h0, frac):
        m, n = BF.shape
        ns = F0.size
        n_out = Cacc.shape[0]
        out = np.zeros((n, n_out))
        z = z0.copy()
        ures = np.zeros(ns)
        for k in range(n):
            # strut compression and rate from the current state
            for s in range(ns):
                d = 0.0
                v = 0.0
                for i in range(m):
                    d += (Cs[s, i] * z[i]).real
                    v += (Cs[ns + s, i] * z[i]).real
                delta = -d
                rate = -v
                if delta >= frac * h0[s]:
                    return out, z, k
                fgas = F0[s] * ((h0[s] / (h0[s] - delta)) ** nidx[s] - 1.0)
                # residual compression force beyond the tangent spring, plus the orifice
                ures[s] = (fgas - kz[s] * delta) + co[s] * rate * abs(rate)
            for j in range(n_out):
                acc = 0.0
                for i in range(m):
                    acc += (Cacc[j, i] * z[i]).real
                for s in range(ns):
                    acc += Dres[j, s] * ures[s]
                out[k, j] = acc
            if k < n - 1:
                for i in range(m):
                    r = 0.0 + 0.0j
                    for s in range(ns):
                        r += Bres[i, s] * ures[s]
                    z[i] = E[i] * z[i] + g0[i] * BF[i, k] + g1[i] * BF[i, k + 1] \
                        + (g0[i] + g1[i]) * r
        return out, z, -1

    return run


_RUN = None


def nonlinear_response(model, points, load_vec: np.ndarray, dt_s: float,
                       load_point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Accelerations (n, 3·len(points)) with nonlinear struts (no pass mass scheduling:
    the material's weight, in the ``total`` load, compresses the gas springs instead)."""
    global _RUN
    from hislo.vibration.solve import foh_gains, modal_discretisation, state_space

    struts = strut_parameters(model)
    Gz = np.array([model.element_map(e)[2] for e, *_ in struts])       # (ns, n_dof)
    maps = [model.point_matrix(model.point(p).body, model.point(p).position_m) for p in points]
    M, K, C = model.mass_matrix(), model.stiffness_matrix(), model.damping_matrix()
    # extra inputs: a compression force f on a strut gives Q = +Gzᵀ f (pushes the ends apart)
    B_all = np.hstack([model.load_matrix(load_point), Gz.T])
    ss = state_space(M, K, C, B_all, maps)
    md = modal_discretisation(ss)
    n_dof = model.n_dof
    Cs_state = np.vstack([np.hstack([Gz, np.zeros_like(Gz)]), np.hstack([np.zeros_like(Gz), Gz])])
    w = md.weight
    E, g0, g1 = foh_gains(md.lam, dt_s)
    BF = md.Vinv_B[:, :3] @ load_vec.T
    Bres = md.Vinv_B[:, 3:]
    Cacc = md.C_acc_V * w
    Cs = (Cs_state @ md.V) * w
    Dres = ss.D_acc[:, 3:]
    pars = np.array([[F0, n, k, co, h0] for _, F0, n, k, co, h0 in struts]).T
    if _RUN is None:
        _RUN = _kernel()
    c = lambda a: np.ascontiguousarray(a, np.complex128)
    f = lambda a: np.ascontiguousarray(a, np.float64)
    out, _, stop = _RUN(c(E), c(g0), c(g1), c(BF), c(Bres), np.zeros(md.lam.size, complex),
                        c(Cacc), c(Cs), f(Dres), f(pars[0]), f(pars[1]), f(pars[2]),
                        f(pars[3]), f(pars[4]), MAX_COMPRESSION_FRACTION)
    if stop >= 0:
        raise SimulationError(f"a strut bottomed out (compression beyond "
                              f"{MAX_COMPRESSION_FRACTION:.0%} of its gas column) at sample "
                              f"{stop}, t = {stop * dt_s:.3f} s")
    acc = out + load_vec @ ss.D_acc[:, :3].T
    if not np.all(np.isfinite(acc)):
        raise SimulationError("the nonlinear strut response became non-finite")
    del n_dof
    return acc
