"""Seated-human biodynamic model: Boileau & Rakheja (1998), 4 masses in a vertical chain.

seat → m1 (thighs, pelvis) → m2 (lower torso) → m3 (upper torso) → m4 (head, neck), each
joined to the one below by a spring k_i and a damper c_i. Parameters as recalled in
/work/shared/reference/iso2631/evaluation-notes.md §6.2 (marked [M] there), and in the CAT
793D model file. The functions here read the chain from a model (so what is tested is what
is shipped) and compute, for a rigid seat moving vertically:

* the apparent mass M(f) = F_seat / a_seat [kg] (primary resonance 4-5 Hz expected);
* the seat-to-mass transmissibilities T_i(f) = a_i / a_seat [-].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hislo.errors import InputError

CHAIN = ("human_m1", "human_m2", "human_m3", "human_m4")
SPRINGS = ("human_k1", "human_k2", "human_k3", "human_k4")


@dataclass(frozen=True)
class SeatedHuman:
    """Vertical chain: masses [kg], stiffnesses [N/m] and dampers [N s/m] from the seat up."""

    mass_kg: tuple[float, ...]
    stiffness_N_m: tuple[float, ...]
    damping_N_s_m: tuple[float, ...]

    @classmethod
    def boileau_rakheja_1998(cls) -> "SeatedHuman":
        """The published (recalled) set: m 12.78/8.62/28.49/5.31 kg, k 90/162.8/183/310 kN/m,
        c 2064/4585/4750/400 N s/m (evaluation-notes §6.2)."""
        return cls((12.78, 8.62, 28.49, 5.31), (90000.0, 162800.0, 183000.0, 310000.0),
                   (2064.0, 4585.0, 4750.0, 400.0))

    @classmethod
    def from_model(cls, model, axis: int = 2) -> "SeatedHuman":
        """The chain of a multibody model (bodies human_m1..m4, elements human_k1..k4)."""
        try:
            m = tuple(model.body(b).mass_kg for b in CHAIN)
            k = tuple(model.element(e).stiffness_N_m[axis] for e in SPRINGS)
            c = tuple(model.element(e).damping_N_s_m[axis] for e in SPRINGS)
        except InputError as exc:
            raise InputError("model", model.name, "a model with bodies human_m1..m4 and "
                             "elements human_k1..k4") from exc
        return cls(m, k, c)

    def _dynamic_stiffness(self, w: float) -> tuple[np.ndarray, np.ndarray]:
        n = len(self.mass_kg)
        Z = np.zeros((n, n), complex)
        b = np.zeros(n, complex)
        for i in range(n):
            kc = self.stiffness_N_m[i] + 1j * w * self.damping_N_s_m[i]
            Z[i, i] += kc
            if i == 0:
                b[0] = kc
            else:
                Z[i - 1, i - 1] += kc
                Z[i - 1, i] -= kc
                Z[i, i - 1] -= kc
        Z -= w * w * np.diag(self.mass_kg)
        return Z, b

    def transmissibility(self, f_hz) -> np.ndarray:
        """|a_i / a_seat| for each mass, shape (len(f), 4)."""
        out = []
        for f in np.atleast_1d(f_hz):
            Z, b = self._dynamic_stiffness(2 * np.pi * f)
            out.append(np.abs(np.linalg.solve(Z, b)))
        return np.array(out)

    def apparent_mass_kg(self, f_hz) -> np.ndarray:
        """|F_seat / a_seat| [kg]: Σ m_i a_i / a_seat (the seat pushes every mass)."""
        out = []
        for f in np.atleast_1d(f_hz):
            Z, b = self._dynamic_stiffness(2 * np.pi * f)
            x = np.linalg.solve(Z, b)
            out.append(abs(np.sum(np.asarray(self.mass_kg) * x)))
        return np.array(out)

    def primary_resonance_hz(self, f_lo: float = 0.5, f_hi: float = 20.0) -> float:
        """Frequency of the apparent-mass peak [Hz] (0.005 Hz grid)."""
        f = np.arange(f_lo, f_hi, 0.005)
        return float(f[np.argmax(self.apparent_mass_kg(f))])
