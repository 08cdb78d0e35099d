"""Modal analysis of a multibody model: natural frequencies, damping ratios, mode shapes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh


@dataclass(frozen=True)
class Modes:
    """Modes sorted by frequency.

    Attributes
    ----------
    undamped_hz : (m,)
        Natural frequencies of the undamped system, K φ = ω² M φ [Hz].
    damped_hz : (m,)
        Damped natural frequencies |Im λ|/2π of the full state space [Hz] (0 for an
        overdamped mode).
    damping_ratio : (m,)
        ζ = −Re λ/|λ| of the state-space eigenvalue nearest each undamped mode [-].
    shapes : (n_dof, m)
        Undamped mode shapes, mass-normalised (φᵀ M φ = 1).
    dof_labels : tuple of str
    """

    undamped_hz: np.ndarray
    damped_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    dof_labels: tuple[str, ...]
    energy_share: np.ndarray | None = None   # (n_dof, m) φ_i (M φ)_i, columns sum to 1

    def dominant_dofs(self, i: int, k: int = 3) -> list[tuple[str, float]]:
        """The ``k`` degrees of freedom with the largest share of mode ``i``'s kinetic energy."""
        share = self._share(i)
        order = np.argsort(share)[::-1][:k]
        return [(self.dof_labels[j], float(share[j])) for j in order]

    def _share(self, i: int) -> np.ndarray:
        if self.energy_share is not None:
            return self.energy_share[:, i]
        phi = self.shapes[:, i]
        return phi**2 / np.sum(phi**2)

    def table(self, n: int | None = None) -> list[dict]:
        """Rows: mode number, f_undamped_Hz, f_damped_Hz, zeta, dominant DOFs."""
        n = len(self.undamped_hz) if n is None else min(n, len(self.undamped_hz))
        return [{"mode": i + 1, "f_undamped_Hz": float(self.undamped_hz[i]),
                 "f_damped_Hz": float(self.damped_hz[i]),
                 "damping_ratio": float(self.damping_ratio[i]),
                 "dominant": ", ".join(f"{d} {s:.0%}" for d, s in self.dominant_dofs(i))}
                for i in range(n)]

    def plot(self, path=None, n: int = 12):
        """Bar chart of the first ``n`` mode shapes (energy share per DOF); PNG if ``path``."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        n = min(n, len(self.undamped_hz))
        fig, axes = plt.subplots(n, 1, figsize=(10, 1.3 * n + 1), sharex=True)
        axes = np.atleast_1d(axes)
        x = np.arange(len(self.dof_labels))
        for i, ax in enumerate(axes):
            ax.bar(x, self._share(i), color="tab:blue")
            ax.set_ylabel(f"{self.undamped_hz[i]:.2f} Hz", rotation=0, ha="right", fontsize=8)
            ax.set_ylim(0, 1)
        axes[-1].set_xticks(x)
        axes[-1].set_xticklabels(self.dof_labels, rotation=90, fontsize=7)
        fig.suptitle("Mode shapes: share of modal kinetic energy per degree of freedom")
        fig.tight_layout()
        if path is not None:
            from hislo.io import write_png_atomic

            return write_png_atomic(path, fig, dpi=120)
        return fig


def modal_analysis(model, payload_kg: float = 0.0) -> Modes:
    """Undamped modes (generalised symmetric eigenproblem) and the damping of each.

    Each undamped mode is matched to the state-space eigenvalue whose eigenvector's
    displacement part projects most on it (for light, non-proportional damping this is
    the same mode).
    """
    M = model.mass_matrix(payload_kg)
    K = model.stiffness_matrix()
    C = model.damping_matrix()
    w2, phi = eigh(K, M)
    w = np.sqrt(np.clip(w2, 0, None))
    n = M.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam, V = np.linalg.eig(A)
    pos = lam.imag >= 0
    lam, Vq = lam[pos], V[:n, pos]
    proj = np.abs(phi.T @ M @ Vq) / (np.linalg.norm(Vq, axis=0) + 1e-300)
    zeta = np.zeros(n)
    damped = np.zeros(n)
    for i in range(n):
        j = int(np.argmax(proj[i]))
        zeta[i] = -lam[j].real / max(abs(lam[j]), 1e-300)
        damped[i] = abs(lam[j].imag) / (2 * np.pi)
    share = phi * (M @ phi)
    share = np.abs(share) / np.sum(np.abs(share), axis=0)
    return Modes(w / (2 * np.pi), damped, zeta, phi, model.dof_labels, share)
