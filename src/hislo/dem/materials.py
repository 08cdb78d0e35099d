"""Materials and the pair-parameter table of the contact laws.

Two families, one per contact model of :class:`~hislo.dem.settings.DemSettings`:

* :class:`LinearMaterial` — PFC linear model (Itasca PFC 7, "Linear Contact Model"):
  normal and shear stiffness, normal damping as a damping ratio, a restitution
  coefficient or a mass-proportional rate (the LAMMPS ``gran/hooke/history`` form),
  Coulomb friction, optional rolling friction.
* :class:`HertzMindlinMaterial` — Young's modulus, Poisson ratio, restitution, friction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hislo.dem.backends._contact import (
    N_PAIR_FIELDS,
    P_BETA,
    P_ESTAR,
    P_GAMMA,
    P_GAMMAT,
    P_GSTAR,
    P_KN,
    P_KT,
    P_MU,
    P_MUR,
    P_ZETA,
)
from hislo.errors import InputError

PAIR_FIELD_NAMES = {"kn_N_m": P_KN, "kt_N_m": P_KT, "damping_ratio": P_ZETA,
                    "gamma_n_per_s": P_GAMMA, "friction": P_MU, "rolling_friction": P_MUR,
                    "gamma_t_per_s": P_GAMMAT}


def damping_ratio_from_restitution(restitution: float) -> float:
    """Damping ratio ζ of a linear spring–dashpot giving restitution e.

    ζ = −ln e / √(π² + ln² e) (Itasca PFC 7, "Linear Contact Model: Calibrating the Normal
    Critical Damping Ratio"; exact when the contact ends as the overlap returns to zero).
    """
    if not 0.0 < restitution <= 1.0:
        raise InputError("restitution", restitution, "0 < e <= 1")
    if restitution == 1.0:
        return 0.0
    le = math.log(restitution)
    return -le / math.sqrt(math.pi ** 2 + le ** 2)


def restitution_from_damping_ratio(damping_ratio: float) -> float:
    """Restitution e = exp(−πζ/√(1−ζ²)) of a linear spring–dashpot (same source)."""
    if not 0.0 <= damping_ratio < 1.0:
        raise InputError("damping_ratio", damping_ratio, "0 <= zeta < 1")
    return math.exp(-math.pi * damping_ratio / math.sqrt(1.0 - damping_ratio ** 2))


def _check_range(name: str, value: float, lo: float, hi: float, lo_open: bool = False):
    bad = value < lo or value > hi or (lo_open and value == lo) or not np.isfinite(value)
    if bad:
        allowed = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]"
        raise InputError(name, value, allowed)


@dataclass(frozen=True)
class LinearMaterial:
    """Material of the PFC linear contact model.

    Parameters
    ----------
    name : str
        Name used in ``add_particles``/``add_plane``/``add_mesh``.
    density_kg_m3 : float
        Density [kg/m³] (for walls it is ignored).
    kn_N_m, kt_N_m : float
        Normal and tangential contact stiffness [N/m] (thesis Table 5.2: 5e7, 3e7).
    friction : float
        Coulomb coefficient μ [-].
    damping_ratio : float, optional
        Normal critical-damping ratio ζ [-]: c_n = 2ζ√(k_n m_eff).
    restitution : float, optional
        Alternative to ``damping_ratio``: ζ from e (see
        :func:`damping_ratio_from_restitution`).
    gamma_n_per_s : float, optional
        Mass-proportional damping γ_n [1/s]: c_n = γ_n m_eff (LAMMPS ``gran/hooke``).
    gamma_t_per_s : float
        Mass-proportional tangential damping [1/s] (default 0).
    rolling_friction : float
        Rolling-resistance coefficient μ_r [-] (used when ``DemSettings.rolling``).
    """

    name: str
    density_kg_m3: float
    kn_N_m: float
    kt_N_m: float
    friction: float
    damping_ratio: float | None = None
    restitution: float | None = None
    gamma_n_per_s: float | None = None
    gamma_t_per_s: float = 0.0
    rolling_friction: float = 0.0
    model: str = field(default="linear", init=False)

    def __post_init__(self):
        _check_range(f"{self.name}.density_kg_m3", self.density_kg_m3, 0.0, 1e6, True)
        _check_range(f"{self.name}.kn_N_m", self.kn_N_m, 0.0, 1e15, True)
        _check_range(f"{self.name}.kt_N_m", self.kt_N_m, 0.0, 1e15)
        _check_range(f"{self.name}.friction", self.friction, 0.0, 10.0)
        _check_range(f"{self.name}.rolling_friction", self.rolling_friction, 0.0, 10.0)
        given = [k for k in ("damping_ratio", "restitution", "gamma_n_per_s")
                 if getattr(self, k) is not None]
        if len(given) > 1:
            raise InputError(f"{self.name}.damping", given,
                             "one of damping_ratio, restitution, gamma_n_per_s")
        if self.damping_ratio is not None:
            _check_range(f"{self.name}.damping_ratio", self.damping_ratio, 0.0, 0.999)
        if self.restitution is not None:
            _check_range(f"{self.name}.restitution", self.restitution, 0.0, 1.0, True)
        if self.gamma_n_per_s is not None:
            _check_range(f"{self.name}.gamma_n_per_s", self.gamma_n_per_s, 0.0, 1e9)

    @property
    def zeta(self) -> float:
        """Normal damping ratio [-] (0 when damping is given as ``gamma_n_per_s``)."""
        if self.damping_ratio is not None:
            return float(self.damping_ratio)
        if self.restitution is not None:
            return damping_ratio_from_restitution(self.restitution)
        return 0.0


@dataclass(frozen=True)
class HertzMindlinMaterial:
    """Material of the Hertz–Mindlin (no-slip) model (Di Renzo & Di Maio 2004).

    Parameters
    ----------
    name : str
    density_kg_m3 : float
    youngs_modulus_Pa : float
    poisson_ratio : float
    friction : float
    restitution : float
        Coefficient of restitution e (damping β = ln e/√(ln² e + π²); 1 = elastic).
    rolling_friction : float
    """

    name: str
    density_kg_m3: float
    youngs_modulus_Pa: float
    poisson_ratio: float
    friction: float
    restitution: float = 1.0
    rolling_friction: float = 0.0
    model: str = field(default="hertz_mindlin", init=False)

    def __post_init__(self):
        _check_range(f"{self.name}.density_kg_m3", self.density_kg_m3, 0.0, 1e6, True)
        _check_range(f"{self.name}.youngs_modulus_Pa", self.youngs_modulus_Pa, 0.0, 1e16, True)
        _check_range(f"{self.name}.poisson_ratio", self.poisson_ratio, -0.99, 0.499)
        _check_range(f"{self.name}.friction", self.friction, 0.0, 10.0)
        _check_range(f"{self.name}.restitution", self.restitution, 0.0, 1.0, True)
        _check_range(f"{self.name}.rolling_friction", self.rolling_friction, 0.0, 10.0)


Material = LinearMaterial | HertzMindlinMaterial


def _harmonic(a: float, b: float) -> float:
    return 2.0 * a * b / (a + b) if a + b > 0 else 0.0


def pair_row(a: Material, b: Material) -> np.ndarray:
    """Pair-parameter row of two materials (mixing rules of docs/dem.md)."""
    row = np.zeros(N_PAIR_FIELDS)
    row[P_MU] = min(a.friction, b.friction)
    row[P_MUR] = min(a.rolling_friction, b.rolling_friction)
    if isinstance(a, LinearMaterial) and isinstance(b, LinearMaterial):
        row[P_KN] = _harmonic(a.kn_N_m, b.kn_N_m)
        row[P_KT] = _harmonic(a.kt_N_m, b.kt_N_m)
        row[P_ZETA] = 0.5 * (a.zeta + b.zeta)
        row[P_GAMMA] = 0.5 * ((a.gamma_n_per_s or 0.0) + (b.gamma_n_per_s or 0.0))
        row[P_GAMMAT] = 0.5 * (a.gamma_t_per_s + b.gamma_t_per_s)
    elif isinstance(a, HertzMindlinMaterial) and isinstance(b, HertzMindlinMaterial):
        ea, eb, na, nb = a.youngs_modulus_Pa, b.youngs_modulus_Pa, a.poisson_ratio, b.poisson_ratio
        row[P_ESTAR] = 1.0 / ((1 - na ** 2) / ea + (1 - nb ** 2) / eb)
        row[P_GSTAR] = 1.0 / (2 * (2 - na) * (1 + na) / ea + 2 * (2 - nb) * (1 + nb) / eb)
        e = min(a.restitution, b.restitution)
        beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2) if e < 1 else 0.0
        row[P_BETA] = -2.0 * math.sqrt(5.0 / 6.0) * beta
    else:
        raise InputError("material", f"{a.name}/{b.name}",
                         "materials of one contact model (all linear or all Hertz-Mindlin)")
    return row
