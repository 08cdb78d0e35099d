"""Force/torque records of the walls: every k-th step plus the exact interval maxima."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrackerRecord:
    """Force and torque exerted BY the particles ON one wall (or part of a mesh).

    Attributes
    ----------
    name : str
    time_s : (n,) array
        Sample times [s] (every ``record_every``-th step).
    force_N : (n, 3) array
        Total force on the wall at the sample step [N].
    torque_N_m : (n, 3) array
        Torque about the wall's reference point (moving with it) [N m].
    max_abs_force_N : (n, 3) array
        Largest |F_x|, |F_y|, |F_z| over the steps of the interval ending at the sample [N].
    max_force_magnitude_N : (n,) array
        Largest |F| over the same interval [N]: no peak is lost to sub-sampling.
    offset_m : (n, 3) array
        Translation of the wall's reference point from where it was added, at the sample
        [m] (zeros for planes and fixed meshes; a coupled body's displacement).
    """

    name: str
    time_s: np.ndarray
    force_N: np.ndarray
    torque_N_m: np.ndarray
    max_abs_force_N: np.ndarray
    max_force_magnitude_N: np.ndarray
    offset_m: np.ndarray | None = None

    def __post_init__(self):
        if self.offset_m is None:
            object.__setattr__(self, "offset_m", np.zeros((self.time_s.size, 3)))

    def peak_force_magnitude_N(self) -> float:
        """Largest |F| over the whole record [N] (every step counted)."""
        return float(self.max_force_magnitude_N.max()) if self.time_s.size else 0.0


class TrackerLog:
    """Accumulates the samples the kernels write, call after call."""

    def __init__(self, n_slots: int):
        self.n_slots = n_slots
        self.steps: list[np.ndarray] = []
        self.f: list[np.ndarray] = []
        self.maxabs: list[np.ndarray] = []
        self.maxmag: list[np.ndarray] = []
        self.offsets: list = []  # (samples, slots, 3) [m] or pose rows to convert, in order
        self._n_offsets = 0
        self.offset_of = None  # pose rows (k, meshes, 21) -> offsets (k, slots, 3) [m]
        self._count = 0

    @property
    def n_samples(self) -> int:
        """Samples appended so far."""
        return self._count

    def steps_since(self, n: int) -> np.ndarray:
        """Global steps of the samples appended after the first ``n`` (to be read: the
        log's own array when they are the last call's samples)."""
        want = self._count - n
        if self.steps and self.steps[-1].size == want:  # the last call's samples
            return self.steps[-1]
        tail, got = [], 0
        for chunk in reversed(self.steps):
            if got >= want:
                break
            tail.append(chunk[-(want - got):] if chunk.size > want - got else chunk)
            got += tail[-1].size
        return np.concatenate(tail[::-1]) if tail else np.zeros(0, np.int64)

    def append_pose_rows(self, rows: np.ndarray) -> None:
        """Pose rows (k, meshes, 21) of the last k samples; turned into offsets by
        ``offset_of`` when they are read (nothing to compute while the run goes on)."""
        gap = self._count - rows.shape[0] - self._n_offsets
        if gap > 0:
            self.offsets.append(np.zeros((gap, max(self.n_slots, 1), 3)))
            self._n_offsets += gap
        if rows.shape[0]:
            self.offsets.append(("rows", rows))
            self._n_offsets += rows.shape[0]

    def append_offsets(self, offsets: np.ndarray) -> None:
        """Offsets (k, slots, 3) [m] of the last k samples (see :meth:`steps_since`);
        earlier samples without offsets get zeros."""
        gap = self._count - offsets.shape[0] - self._n_offsets
        if gap > 0:
            self.offsets.append(np.zeros((gap,) + offsets.shape[1:]))
            self._n_offsets += gap
        if offsets.shape[0]:
            self.offsets.append(np.array(offsets, float))
            self._n_offsets += offsets.shape[0]

    def offset_array(self) -> np.ndarray:
        """Offsets of every sample (n, slots, 3) [m]; zeros where none were given."""
        n = self.n_samples
        ns = max(self.n_slots, 1)
        done, rows = [], []
        for e in self.offsets + [None]:  # consecutive pose rows converted in one go
            if isinstance(e, tuple):
                rows.append(e[1])
                continue
            if rows:
                done.append(self.offset_of(np.concatenate(rows)))
                rows = []
            if e is not None:
                done.append(e)
        have = np.concatenate(done) if done else np.zeros((0, ns, 3))
        if have.shape[0] < n:
            have = np.concatenate([have, np.zeros((n - have.shape[0], ns, 3))])
        self.offsets = [have] if have.shape[0] else []
        self._n_offsets = have.shape[0]
        return have

    def append_raw(self, rec_step, rec_f, rec_maxabs, rec_maxmag, count: int) -> None:
        if count:
            self._count += int(count)
            self.steps.append(rec_step[:count].copy())
            self.f.append(rec_f[:count].copy())
            self.maxabs.append(rec_maxabs[:count].copy())
            self.maxmag.append(rec_maxmag[:count].copy())

    def arrays(self):
        """(steps, f (n, slots, 6), maxabs (n, slots, 3), maxmag (n, slots)) concatenated."""
        ns = max(self.n_slots, 1)
        if not self.steps:
            return (np.zeros(0, np.int64), np.zeros((0, ns, 6)), np.zeros((0, ns, 3)),
                    np.zeros((0, ns)))
        self.steps = [np.concatenate(self.steps)]
        self.f = [np.concatenate(self.f)]
        self.maxabs = [np.concatenate(self.maxabs)]
        self.maxmag = [np.concatenate(self.maxmag)]
        return self.steps[0], self.f[0], self.maxabs[0], self.maxmag[0]

    def record(self, slot: int, name: str, dt_s: float, t0_s: float) -> TrackerRecord:
        steps, f, mab, mmg = self.arrays()
        return TrackerRecord(name=name, time_s=t0_s + steps * dt_s, force_N=f[:, slot, :3],
                             torque_N_m=f[:, slot, 3:], max_abs_force_N=mab[:, slot],
                             max_force_magnitude_N=mmg[:, slot],
                             offset_m=self.offset_array()[:, slot].copy())
