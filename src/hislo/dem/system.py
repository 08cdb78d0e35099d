"""`DemSystem`: configure → initialise → advance (the lifecycle of Chrono DEM-Engine).

The system owns the particle and wall data, builds the flat arrays the backend works on,
checks the time step, runs the backend in chunks of steps (with progress and callbacks),
turns guard trips into :class:`~hislo.errors.SimulationError` messages and keeps the
tracker records. Public arrays are always in the order particles were added.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass, replace

import numpy as np

from hislo.dem import timestep
from hislo.dem.backends import Backend, get_backend
from hislo.dem.backends import layout as L
from hislo.dem.backends.arrays import BY_KEY, ENGINE_GROUPS, EngineArrays
from hislo.dem.coupled import is_coupled
from hislo.dem.config import MeshWall, ParticleBatch, PlaneWall, TrackerSlots, validated_batch
from hislo.dem.geometry import WallMesh, as_vertices_faces, build_wall_mesh
from hislo.dem.materials import PAIR_FIELD_NAMES, HertzMindlinMaterial, LinearMaterial, pair_row
from hislo.dem.motion import Fixed, Motion
from hislo.dem.settings import DemSettings
from hislo.dem.trackers import TrackerLog, TrackerRecord
from hislo.errors import InputError, SimulationError, did_you_mean


# names of the configuration records before they moved to hislo.dem.config: checkpoints
# written then pickled them under these names
_Plane = PlaneWall
_Mesh = MeshWall
_ParticleBatch = ParticleBatch


class DemSystem:
    """A soft-sphere DEM simulation.

    Parameters
    ----------
    settings : DemSettings
        Numerical settings (time step, contact model, guards, threads ...).

    Examples
    --------
    >>> from hislo.dem import DemSystem, DemSettings, LinearMaterial
    >>> sim = DemSystem(DemSettings(dt_s=1e-4, verbose=False))
    >>> _ = sim.add_material(LinearMaterial("rock", 2700.0, 5e7, 3e7, 0.6, damping_ratio=0.2))
    >>> sim.add_particles([[0, 0, 0.1]], [0.1], material="rock")
    >>> sim.add_plane("floor", (0, 0, 0), (0, 0, 1), material="rock")
    >>> sim.initialise(); sim.advance(steps=10); sim.step
    10
    """

    def __init__(self, settings: DemSettings):
        if not isinstance(settings, DemSettings):
            raise InputError("settings", type(settings).__name__, "a DemSettings object")
        self.settings = settings
        self.materials: dict[str, LinearMaterial | HertzMindlinMaterial] = {}
        self._pair_overrides: dict[tuple[str, str], dict[str, float]] = {}
        self._batches: list[ParticleBatch] = []
        self._planes: list[PlaneWall] = []
        self._meshes: list[MeshWall] = []
        self._initialised = False
        self.time_s = 0.0
        self.step = 0
        self.a: EngineArrays | None = None
        self.slots = TrackerSlots()
        self.backend: Backend | None = None
        self.log: TrackerLog | None = None
        self.contact_period_s: float | None = None
        self._coupling_left: dict[int, int] = {}  # coupled mesh -> steps left in its interval

    # ------------------------------------------------------------------ configure
    def add_material(self, material: LinearMaterial | HertzMindlinMaterial) -> str:
        """Register a material; returns its name."""
        self.require_configuring("add_material")
        want = "linear" if self.settings.contact_model == "linear" else "hertz_mindlin"
        if material.model != want:
            raise InputError(f"material {material.name!r}", type(material).__name__,
                             f"a {'LinearMaterial' if want == 'linear' else 'HertzMindlinMaterial'}"
                             f" (DemSettings.contact_model = {self.settings.contact_model!r})")
        if material.name in self.materials:
            raise InputError("material.name", material.name, "a name not used yet")
        self.materials[material.name] = material
        return material.name

    def set_pair(self, material_a: str, material_b: str, **fields: float) -> None:
        """Override mixed pair properties (``friction``, ``kn_N_m``, ``damping_ratio`` ...)."""
        self.require_configuring("set_pair")
        for m in (material_a, material_b):
            self._material_index(m)
        for k in fields:
            if k not in PAIR_FIELD_NAMES:
                raise InputError(f"set_pair({k}=...)", k, did_you_mean(k, PAIR_FIELD_NAMES))
        self._pair_overrides[(material_a, material_b)] = dict(fields)

    def add_particles(self, positions_m, radii_m, material: str, velocities_m_s=None,
                      angular_velocities_rad_s=None) -> None:
        """Add spheres: centres (n,3) [m], radii (n,) or scalar [m], one material.

        Allowed before and after :meth:`initialise`. After it (a second load poured onto a
        settled bed, say), the new spheres start with no contact history; the existing
        spheres keep their state, the forces of the last step and the tangential
        histories of their pair and wall contacts; the neighbour lists are rebuilt at
        once and the new spheres' forces evaluated (weight, contacts among themselves and
        with walls; no time passes). A run with spheres added where they touch nothing
        continues as one built with them from the start (to the summation order of the
        re-sorted lists). Spheres added in contact with existing ones: that contact acts
        on the new sphere from the insertion, on the old one from the next step.
        The time step is checked again (smaller spheres shorten the contact period) and
        the new centres must lie inside the domain. Materials cannot be added after
        ``initialise`` (the pair table is built then): use one registered before.
        """
        self._material_index(material)
        batch = validated_batch(positions_m, radii_m, material, velocities_m_s,
                                 angular_velocities_rad_s)
        if not self._initialised:
            self._batches.append(batch)
            return
        from hislo.dem.build import append_particles

        lo = np.asarray(self.settings.domain_min_m, float)
        hi = np.asarray(self.settings.domain_max_m, float)
        out = np.flatnonzero(np.any((batch.positions < lo) | (batch.positions > hi), axis=1))
        if out.size:
            raise InputError(f"positions_m[{out[0]}]", batch.positions[out[0]].tolist(),
                             f"inside the domain {lo.tolist()} .. {hi.tolist()} m")
        saved, period = replace(self.a), self.contact_period_s  # groups are replaced, not changed
        n_old = self.n_particles
        f_old, tq_old = self.forces_N, self._public(self.a.particles.torque)
        append_particles(self.a, self.settings, self.materials, batch)
        try:
            self.check_time_step()
        except InputError:
            self.a, self.contact_period_s = saved, period  # the system is left as it was
            raise
        self._batches.append(batch)
        self.backend.prepare(self.a, self.settings)  # a device backend re-uploads the arrays
        self._run_kernel(0, setup=True)  # rebuild lists, evaluate forces
        # The existing particles keep the forces of the last step: velocity Verlet
        # evaluated them with the half-step velocities, so re-evaluating them now would
        # change the damping and friction terms and the run would not continue exactly.
        p = self.a.particles
        old = p.public_id < n_old
        p.force[old] = f_old[p.public_id[old]]
        p.torque[old] = tq_old[p.public_id[old]]

    def carry_with_mesh(self, name: str, indices, old_pose_row) -> None:
        """Move spheres rigidly with mesh ``name`` from ``old_pose_row`` to its pose now.

        For a body whose state was advanced outside the DEM (the co-simulation's truck
        carried on with the load at rest on it, :mod:`hislo.vibration.carry`): the spheres
        ``indices`` (in the order added) keep their place on it. With the old pose
        (R_o, T_o, ω_o, c_o, v_o) and the mesh motion's pose at :attr:`time_s`
        (R_n, T_n, ω_n, c_n, v_n): x → R_n R_oᵀ (x − T_o) + T_n; a velocity keeps its part
        relative to the old body's velocity field v_o + ω_o × (x − c_o), rotated, on the
        new field; a spin changes by ω_n − ω_o. Tangential contact histories are kept as
        they are (the rotation between the poses is of the order of 1e-3 rad). The
        meshes are placed at their poses, the neighbour lists rebuilt and the forces
        evaluated; no time passes.

        Parameters
        ----------
        name : str
            A moving mesh.
        indices : array of int
            Spheres to carry (public order).
        old_pose_row : (21,) array
            The mesh's pose row before its state changed (``motion.poses`` layout).
        """
        motion = self.mesh_motion(name)
        if not motion.moving:
            raise InputError("carry_with_mesh", name, "a moving or coupled mesh")
        if not self._initialised:
            raise InputError("carry_with_mesh", "before initialise", "an initialised system")
        old = np.asarray(old_pose_row, float).reshape(L.N_POSE)
        new = np.asarray(motion.poses(np.array([self.time_s])), float).reshape(L.N_POSE)
        Ro, To = old[L.POSE_R:L.POSE_R + 9].reshape(3, 3), old[L.POSE_T:L.POSE_T + 3]
        Rn, Tn = new[L.POSE_R:L.POSE_R + 9].reshape(3, 3), new[L.POSE_T:L.POSE_T + 3]
        p = self.a.particles
        sel = np.isin(p.public_id, np.asarray(indices, int))
        x, v = p.pos[sel], p.vel[sel]
        wo, co, vo = (old[k:k + 3] for k in (L.POSE_OMEGA, L.POSE_C, L.POSE_VC))
        wn, cn, vn = (new[k:k + 3] for k in (L.POSE_OMEGA, L.POSE_C, L.POSE_VC))
        R = Rn @ Ro.T
        x_new = (x - To) @ Ro @ Rn.T + Tn
        v_rel = v - vo - np.cross(wo, x - co)
        p.pos[sel] = x_new
        p.vel[sel] = v_rel @ R.T + vn + np.cross(wn, x_new - cn)
        p.omega[sel] += wn - wo
        if self._meshes:
            self.backend.place_meshes(self.a, self.mesh_poses(np.array([self.time_s]))[0])
        self.backend.prepare(self.a, self.settings)  # a device backend re-uploads the arrays
        self._run_kernel(0, setup=True)  # rebuild lists, evaluate forces

    def add_plane(self, name: str, point_m, normal, material: str, motion=None) -> None:
        """An infinite fixed plane through ``point_m`` whose ``normal`` points to the particles.

        ``motion``: only ``None`` or :class:`~hislo.dem.motion.Fixed`; a moving or
        coupled plane is not built yet (the kernels hold planes still): give the wall
        as a mesh (two triangles) with the motion instead.
        """
        if motion is not None and getattr(motion, "moving", False):
            raise InputError(f"{name}.motion", type(motion).__name__,
                             "None or Fixed for a plane",
                             hint="a moving or coupled wall is a mesh: add_mesh(name, "
                                  "vertices, faces, material=..., motion=...)")
        self.require_configuring("add_plane")
        self._check_wall_name(name)
        self._material_index(material)
        nrm = np.asarray(normal, float)
        if nrm.shape != (3,) or not np.linalg.norm(nrm) > 0:
            raise InputError(f"{name}.normal", normal, "a non-zero 3-vector")
        self._planes.append(PlaneWall(name, np.asarray(point_m, float).reshape(3),
                                   nrm / np.linalg.norm(nrm), material))

    def add_mesh(self, name: str, mesh, faces=None, *, material: str,
                 parts: dict | None = None, motion: Motion | None = None,
                 torque_reference_m=None) -> WallMesh:
        """A rigid triangle-mesh wall.

        Parameters
        ----------
        name : str
            Tracker name of the mesh.
        mesh : trimesh.Trimesh, path, or (nv, 3) vertex array [m]
            The geometry in its reference pose (with ``faces`` when vertices are given).
        faces : (nf, 3) int array, optional
        material : str
        parts : dict of str to face indices, optional
            Named groups of faces (input face numbering) tracked separately
            (``"floor"``, ``"walls"`` ...); a face may belong to one part only.
        motion : Motion, optional
            :class:`~hislo.dem.motion.Fixed` (default), ``Translation`` or ``Rotation``,
            or a :class:`~hislo.dem.coupled.CoupledMotion` (a body the contact loads
            move: :class:`~hislo.dem.coupled.SpringMountedBody` ...; both backends: the
            system runs the coupling loop and gives the backend the poses of each
            interval).
        torque_reference_m : 3 floats, optional
            Point (in the reference pose, it moves with the mesh) about which torques are
            tracked [m]; default the rotation point or the origin.
        """
        self.require_configuring("add_mesh")
        self._check_wall_name(name)
        self._material_index(material)
        verts, fcs = as_vertices_faces(mesh, faces)
        wm = build_wall_mesh(verts, fcs, name=name)
        motion = motion or Fixed()
        if not isinstance(motion, Motion):
            raise InputError(f"{name}.motion", type(motion).__name__,
                             "Fixed, Translation, Rotation or a CoupledMotion")
        if is_coupled(motion) and any(m.motion is motion for m in self._meshes):
            raise InputError(f"{name}.motion", repr(motion),
                             "a coupled body not already moving another mesh")
        part_ids = {}
        seen = np.full(wm.n_faces, "", dtype=object)
        for pname, ids in (parts or {}).items():
            ids = np.asarray(ids, np.int64).reshape(-1)
            if ids.size and (ids.min() < 0 or ids.max() >= len(wm.face_map)):
                raise InputError(f"{name}.parts[{pname!r}]", f"{ids.min()}..{ids.max()}",
                                 f"face indices 0..{len(wm.face_map) - 1}")
            mapped = wm.face_map[ids]
            mapped = mapped[mapped >= 0]
            clash = [s for s in seen[mapped] if s]
            if clash:
                raise InputError(f"{name}.parts[{pname!r}]", "faces also in part " + repr(clash[0]),
                                 "each face in one part at most")
            seen[mapped] = pname
            part_ids[str(pname)] = mapped
        if torque_reference_m is None:
            torque_reference_m = getattr(motion, "point_m", (0.0, 0.0, 0.0))
        self._meshes.append(MeshWall(name, wm, material, motion, part_ids,
                                  np.asarray(torque_reference_m, float).reshape(3)))
        return wm

    def set_motion(self, name: str, motion: Motion) -> None:
        """Replace the prescribed motion of a moving mesh, before or after ``initialise``.

        After it, the mesh is put at once at the new motion's pose for the current time
        (the neighbour lists are rebuilt at the next step, because the mesh moved) and
        follows the new motion from the next step on: a dipper door closed again for the
        next pass, say. A jump of the pose is the caller's responsibility (the mesh
        passes through whatever lies between the two poses). A fixed mesh stays fixed and
        a moving one moving (the kernels treat the two apart).
        """
        names = [m.name for m in self._meshes]
        if name not in names:
            raise InputError("mesh", name, did_you_mean(name, names))
        if not isinstance(motion, Motion):
            raise InputError(f"{name}.motion", type(motion).__name__, "Fixed, Translation or Rotation")
        mesh = self._meshes[names.index(name)]
        if self._initialised and (is_coupled(motion) or is_coupled(mesh.motion)):
            raise InputError(f"{name}.motion", type(motion).__name__,
                             "no change of a coupled motion after initialise")
        if self._initialised and bool(motion.moving) != bool(mesh.motion.moving):
            raise InputError(f"{name}.motion", type(motion).__name__,
                             "a moving motion for a moving mesh, Fixed for a fixed one "
                             "(after initialise)")
        mesh.motion = motion
        if self._initialised:
            self.backend.place_meshes(self.a, self.mesh_poses(np.array([self.time_s]))[0])

    # ------------------------------------------------------------------ initialise
    def initialise(self) -> None:
        """Check the inputs and time step, build the arrays, evaluate the initial forces."""
        self.require_configuring("initialise")
        if not self._batches:
            raise InputError("particles", 0, "at least one particle (call add_particles)")
        self._start_coupled()
        self._start(get_backend(self.settings.backend))
        self._run_kernel(0, setup=True)
        self._couple(self._coupled_meshes())  # the initial load sets the bodies' accelerations

    # ------------------------------------------------------------------ advance
    def advance(self, duration_s: float | None = None, steps: int | None = None, *,
                progress: bool = False, callback=None, callback_every: int | None = None) -> None:
        """Advance by ``steps`` time steps or by ``duration_s`` seconds (rounded to steps).

        ``callback(system)`` is called every ``callback_every`` steps (default: every kernel
        call of ``settings.steps_per_call`` steps); if it returns ``False`` the run stops.
        """
        if not self._initialised:
            raise InputError("advance", "before initialise", "call initialise() first")
        if (duration_s is None) == (steps is None):
            raise InputError("advance", (duration_s, steps), "exactly one of duration_s or steps")
        if steps is None:
            if not duration_s >= 0:
                raise InputError("duration_s", duration_s, ">= 0 s")
            steps = int(round(duration_s / self.settings.dt_s))
        if steps < 0:
            raise InputError("steps", steps, ">= 0")
        chunk = int(callback_every or self.settings.steps_per_call)
        if chunk < 1:
            raise InputError("callback_every", callback_every, ">= 1 step")
        bar = _Progress(progress, steps, self)
        done = 0
        try:
            while done < steps:
                k = min(chunk, steps - done)
                self._run_kernel(k)
                done += k
                bar.update(done)
                if callback is not None and callback(self) is False:
                    break
        finally:
            bar.close()

    def settle(self, max_duration_s: float, kinetic_energy_J: float | None = None,
               check_every_s: float = 0.05) -> float:
        """Advance until the kinetic energy falls below ``kinetic_energy_J`` (default:
        1e-6 × potential-energy scale m g r) or ``max_duration_s`` passes; returns the time run."""
        if kinetic_energy_J is None:
            g = float(np.linalg.norm(self.settings.gravity_m_s2)) or 1.0
            kinetic_energy_J = 1e-6 * float(self.masses_kg.sum()) * g * float(self.radii_m.mean())
        t0 = self.time_s
        every = max(1, int(round(check_every_s / self.settings.dt_s)))
        while self.time_s - t0 < max_duration_s:
            self.advance(steps=every)
            if self.kinetic_energy_J() < kinetic_energy_J:
                break
        return self.time_s - t0

    # ------------------------------------------------------------------ results
    def _public(self, arr: np.ndarray) -> np.ndarray:
        """A per-particle engine array in the order particles were added."""
        out = np.empty_like(arr)
        out[self.a.particles.public_id] = arr
        return out

    @property
    def n_particles(self) -> int:
        return self.a.n_particles if self.a else sum(len(b.radii) for b in self._batches)

    @property
    def positions_m(self) -> np.ndarray:
        """Centres (n,3) [m], in the order particles were added."""
        return self._public(self.a.particles.pos)

    @property
    def velocities_m_s(self) -> np.ndarray:
        return self._public(self.a.particles.vel)

    @property
    def angular_velocities_rad_s(self) -> np.ndarray:
        return self._public(self.a.particles.omega)

    @property
    def radii_m(self) -> np.ndarray:
        return self._public(self.a.particles.radius)

    @property
    def masses_kg(self) -> np.ndarray:
        return self._public(self.a.particles.mass)

    @property
    def forces_N(self) -> np.ndarray:
        """Total force (contacts + gravity) on each particle at the current step [N]."""
        return self._public(self.a.particles.force)

    @property
    def neighbour_rebuilds(self) -> int:
        """Neighbour-list rebuilds so far (initialise and added particles included)."""
        return int(self.a.status.counters[L.IS_NREBUILD])

    def kinetic_energy_J(self, rotational: bool = False) -> float:
        """Translational (and optionally rotational) kinetic energy [J]."""
        p = self.a.particles
        ke = 0.5 * float(np.sum(p.mass * np.einsum("ij,ij->i", p.vel, p.vel)))
        if rotational:
            inertia = 1.0 / p.inv_inertia
            ke += 0.5 * float(np.sum(inertia * np.einsum("ij,ij->i", p.omega, p.omega)))
        return ke

    def count_moving(self, speed_threshold_m_s: float = 0.05) -> tuple[int, int]:
        """(number of particles faster than the threshold, number at rest)."""
        sp = np.linalg.norm(self.a.particles.vel, axis=1)
        moving = int(np.count_nonzero(sp > speed_threshold_m_s))
        return moving, self.n_particles - moving

    def tracker_names(self) -> list[str]:
        """Names of the tracked walls and parts (``mesh/part``)."""
        return list(self.slots.names)

    def tracker(self, name: str, part: str | None = None) -> TrackerRecord:
        """Force/torque record of a wall (or one of its parts): see :class:`TrackerRecord`."""
        key = f"{name}/{part}" if part else name
        if key not in self.slots.names:
            raise InputError("tracker", key, did_you_mean(key, self.slots.names))
        return self.log.record(self.slots.names.index(key), key, self.settings.dt_s,
                               float(self.a.status.t0[0]))

    def current_wall_forces_N(self) -> dict[str, np.ndarray]:
        """Force on every tracked wall/part at the current step [N]."""
        return {n: self.a.trackers.load[s, :3].copy() for s, n in enumerate(self.slots.names)}

    def mesh_names(self) -> list[str]:
        """Names of the meshes, in the order they were added."""
        return [m.name for m in self._meshes]

    def mesh_vertices_m(self, name: str) -> np.ndarray:
        """Current (moved) vertices of a mesh [m]."""
        names = [m.name for m in self._meshes]
        if name not in names:
            raise InputError("mesh", name, did_you_mean(name, names))
        m = names.index(name)
        return self.a.meshes.vert[self.a.meshes.vert_mesh == m].copy()

    def mesh_motion(self, name: str) -> Motion:
        """The motion object of a mesh (a coupled body holds the state and records)."""
        names = [m.name for m in self._meshes]
        if name not in names:
            raise InputError("mesh", name, did_you_mean(name, names))
        return self._meshes[names.index(name)].motion

    def mesh_offset_m(self, name: str) -> np.ndarray:
        """Translation (3,) [m] of a mesh's reference point (``torque_reference_m``) from
        where it was added, at the current step: R x_ref + T − x_ref of its pose (zeros
        for a fixed mesh; for a coupled body its displacement)."""
        names = [m.name for m in self._meshes]
        if name not in names:
            raise InputError("mesh", name, did_you_mean(name, names))
        m = names.index(name)
        if not self._initialised:
            return np.zeros(3)
        return _pose_offsets(self.a.meshes.pose[m:m + 1], self.a.meshes.torque_ref[m:m + 1],
                             self.a.meshes.moving[m:m + 1])[0]

    def coupled_states(self) -> dict[str, np.ndarray]:
        """Mesh name to the state array of its coupled body, and the steps left in its
        coupling interval (what a checkpoint stores)."""
        out = {}
        for m in self._coupled_meshes():
            mesh = self._meshes[m]
            out[mesh.name] = np.concatenate([mesh.motion.state(),
                                             [float(self._coupling_left.get(m, 0))]])
        return out

    def set_coupled_states(self, states: dict[str, np.ndarray]) -> None:
        """Restore :meth:`coupled_states` (before the arrays are restored)."""
        for m in self._coupled_meshes():
            mesh = self._meshes[m]
            if mesh.name not in states:
                raise InputError("checkpoint", f"no state of coupled mesh {mesh.name!r}",
                                 "a checkpoint written with the same coupled meshes")
            vals = np.asarray(states[mesh.name], float)
            mesh.motion.set_state(vals[:-1])
            self._coupling_left[m] = int(vals[-1])

    # ------------------------------------------------------------------ I/O
    def write_forces(self, path) -> None:
        """Tracker records as CSV or Parquet (by suffix); columns name their unit."""
        from hislo.dem.io import write_forces

        write_forces(self, path)

    def write_vtk(self, prefix) -> list:
        """Particles (.vtu) and meshes (.vtu) of the current step for ParaView."""
        from hislo.dem.io import write_vtk

        return write_vtk(self, prefix)

    def save_checkpoint(self, path) -> None:
        """The complete state (with contact histories and tracker records), atomically."""
        from hislo.dem.checkpoint import save_checkpoint

        save_checkpoint(self, path)

    @classmethod
    def load_checkpoint(cls, path, settings: DemSettings | None = None) -> DemSystem:
        """A system resumed from :meth:`save_checkpoint` (optionally with new settings,
        e.g. another thread count)."""
        from hislo.dem.checkpoint import load_checkpoint

        return load_checkpoint(path, settings)

    # ------------------------------------------------------------------ configuration
    def configuration(self) -> DemConfiguration:
        """What the system was configured with (settings, materials, pair overrides,
        planes, meshes): what a checkpoint stores to configure a system again."""
        return DemConfiguration(self.settings, dict(self.materials), dict(self._pair_overrides),
                                list(self._planes), list(self._meshes))

    @classmethod
    def from_configuration(cls, config: DemConfiguration,
                           settings: DemSettings | None = None) -> DemSystem:
        """A system configured as ``config`` (optionally with other settings), no particles."""
        system = cls(settings or config.settings)
        system.materials = dict(config.materials)
        system._pair_overrides = dict(config.pair_overrides)
        system._planes = list(config.planes)
        system._meshes = list(config.meshes)
        return system

    @property
    def is_initialised(self) -> bool:
        return self._initialised

    def require_configuring(self, what: str) -> None:
        """Raise InputError if the system is initialised (configuration calls only before)."""
        if self._initialised:
            raise InputError(what, "after initialise",
                             "configuration calls before initialise() only")

    def pair_table(self) -> np.ndarray:
        """Pair-parameter rows of every material pair (mats, mats, P_* fields), SI."""
        mats = list(self.materials.values())
        nm = len(mats)
        nt = self.settings.no_tension  # a restitution's damping depends on it (issue 11.1)
        tab = np.zeros((nm, nm, pair_row(mats[0], mats[0], no_tension=nt).size))
        for i, a in enumerate(mats):
            for j, b in enumerate(mats):
                tab[i, j] = pair_row(a, b, no_tension=nt)
        for (a, b), fields in self._pair_overrides.items():
            i, j = self._material_index(a), self._material_index(b)
            for k, val in fields.items():
                tab[i, j, PAIR_FIELD_NAMES[k]] = tab[j, i, PAIR_FIELD_NAMES[k]] = float(val)
        return tab

    def mesh_poses(self, times: np.ndarray, skip_coupled: bool = False) -> np.ndarray:
        """Pose rows (len(times), max(n_meshes, 1), 21) of the meshes at ``times`` [s]
        (zeros for fixed meshes, and for coupled ones with ``skip_coupled``;
        layout.POSE_*)."""
        nm = len(self._meshes)
        out = np.zeros((times.size, max(nm, 1), L.N_POSE))
        for m, mesh in enumerate(self._meshes):
            if mesh.motion.moving and times.size and not (skip_coupled
                                                          and is_coupled(mesh.motion)):
                out[:, m] = mesh.motion.poses(times)
        return out

    def check_time_step(self) -> None:
        """Record the shortest contact period; InputError if dt exceeds the allowed
        fraction of it (``DemSettings.max_dt_fraction``, unless ``force_dt``)."""
        period = timestep.shortest_contact_period_s(self)
        self.contact_period_s = period
        dt = self.settings.dt_s
        frac = dt / period
        msg = (f"time step {dt:.3g} s = 1/{1 / frac:.1f} of the shortest contact period "
               f"{period * 1e3:.4g} ms")
        if self.settings.verbose:
            from hislo.console import plain_console, styled

            plain_console(stderr=True).print(styled("hislo.dem: ", msg, "dim"))
        if frac > self.settings.max_dt_fraction and not self.settings.force_dt:
            raise InputError("DemSettings.dt_s", dt,
                             f"<= {self.settings.max_dt_fraction * period:.3g} s "
                             f"({self.settings.max_dt_fraction:g} of the contact period)",
                             hint=f"{msg}; a coarser step makes contacts inaccurate or "
                                  "unstable; pass force_dt=True to run anyway")

    def restore_state(self, saved: dict[str, np.ndarray], step: int, records,
                      coupled: dict[str, np.ndarray] | None = None) -> None:
        """Initialise from saved engine arrays (by checkpoint key) instead of the particles.

        ``saved`` must hold the particle arrays (``x``, ``v``, ``w``, ``rad``, ``pid``) and
        may hold any other engine array; numerical parameters (``ip``, ``fp``) come from
        the settings, and arrays that are not engine state (backend work space of older
        checkpoints) are ignored. ``records`` = (steps, loads, max_abs, max_mag) of the
        tracker log (optionally with the offsets (n, slots, 3) [m] as a fifth entry);
        ``coupled``: :meth:`coupled_states` of the saved system. Used by
        :mod:`hislo.dem.checkpoint`.
        """
        self.require_configuring("restore_checkpoint")
        self._start_coupled()
        self.set_coupled_states(coupled or {})
        # a stand-in particle batch builds the walls and trackers, then the saved arrays
        inv = np.empty_like(saved["pid"])
        inv[saved["pid"]] = np.arange(inv.size)
        first = next(iter(self.materials))
        self._batches = [ParticleBatch(saved["x"][inv], saved["rad"][inv], first,
                                       saved["v"][inv], saved["w"][inv])]
        backend = get_backend(self.settings.backend)
        self._build(backend)
        for k, v in saved.items():
            if k in BY_KEY and BY_KEY[k].group in ENGINE_GROUPS and k not in ("ip", "fp"):
                self.a.replace_by_key(k, v)
        self.a.validate()
        steps, f, mab, mmg = records[:4]
        self.log.append_raw(steps, f, mab, mmg, int(steps.size))
        if len(records) > 4 and records[4] is not None:
            self.log.append_offsets(np.asarray(records[4], float))
        self.step = int(step)
        self.time_s = float(self.a.status.t0[0] + self.step * self.settings.dt_s)
        self.check_time_step()
        self.backend = backend
        backend.prepare(self.a, self.settings)
        self._initialised = True

    # ------------------------------------------------------------------ internals
    def _material_index(self, name: str) -> int:
        names = list(self.materials)
        if name not in names:
            raise InputError("material", name,
                             did_you_mean(name, names) if names else "add_material first")
        return names.index(name)

    def _check_wall_name(self, name: str) -> None:
        used = [p.name for p in self._planes] + [m.name for m in self._meshes]
        if not name or "/" in name or name in used:
            raise InputError("wall name", name, "a new name without '/'")

    def _build(self, backend: Backend) -> None:
        """Engine arrays and tracker log of the configuration; meshes at the pose of
        ``time_s`` (placed by ``backend``)."""
        from hislo.dem.build import build_arrays

        self.a, self.slots = build_arrays(self.settings, self.materials, self.pair_table(),
                                          self._batches, self._planes, self._meshes,
                                          self.time_s)
        if self._meshes:
            backend.place_meshes(self.a, self.mesh_poses(np.array([self.time_s]))[0])
            self.a.meshes.vert_at_rebuild[:] = self.a.meshes.vert
        self.log = TrackerLog(len(self.slots.names))
        self.log.offset_of = self._slot_offsets

    def _start(self, backend: Backend) -> None:
        self._build(backend)
        self.check_time_step()
        self.backend = backend
        backend.prepare(self.a, self.settings)
        self._initialised = True

    def _run_kernel(self, n_steps: int, setup: bool = False) -> None:
        if self._coupling_left and not setup:
            self._run_coupled(n_steps)
            return
        self._run_prescribed(n_steps, setup)

    def _run_prescribed(self, n_steps: int, setup: bool = False, poses=None) -> None:
        if poses is None:
            t_start = np.arange(1, n_steps + 1) * self.settings.dt_s + self.time_s
            poses = self.mesh_poses(t_start)
        n_before = self.log.n_samples
        status, done = self.backend.run(self.a, poses, n_steps, setup, self.log)
        if not setup:
            self.step += done
            self.time_s = float(self.step * self.settings.dt_s + self.a.status.t0[0])
            self._log_offsets(n_before, poses, self.step - done)
        if status == L.STATUS_ERROR:
            raise SimulationError(self._guard_message())

    def _run_coupled(self, n_steps: int) -> None:
        """Serial staggered co-simulation (:mod:`hislo.dem.coupled`): the DEM advances to
        the end of the nearest coupling interval with every mesh on its predicted path,
        then the bodies whose interval ends there take the contact loads."""
        # the prescribed meshes' poses for the whole call at once, at times from the
        # global step index (the same whatever the calls' lengths: resumes bit for bit)
        times = (self.step + np.arange(1, n_steps + 1)) * self.settings.dt_s + \
            float(self.a.status.t0[0])
        base = self.mesh_poses(times, skip_coupled=True)
        coupled = list(self._coupling_left)
        done = 0
        # between the intervals only the trackers and the status are read: a device
        # backend keeps the rest on its device until the call ends (Backend.resident)
        hold = getattr(self.backend, "resident", None)
        with hold(self.a) if hold is not None else nullcontext():
            while done < n_steps:
                k = min(n_steps - done, min(self._coupling_left.values()))
                poses = base[done:done + k].copy()
                for m in coupled:
                    poses[:, m] = self._meshes[m].motion.poses(times[done:done + k])
                self._run_prescribed(k, poses=poses)
                done += k
                due = []
                for m in self._coupling_left:
                    self._coupling_left[m] -= k
                    if self._coupling_left[m] == 0:
                        due.append(m)
                self._couple(due)

    def _couple(self, meshes: list[int]) -> None:
        """Give the coupled bodies of ``meshes`` the current contact load of their mesh
        (force and torque about its reference point); start their next interval."""
        dt = self.settings.dt_s
        for m in meshes:
            mesh = self._meshes[m]
            load = self.a.trackers.load[int(self.a.meshes.slot[m])].copy()
            mesh.motion.update(self.time_s, load[:3], load[3:])
            self._coupling_left[m] = int(mesh.motion.coupling_steps(dt))

    def _coupled_meshes(self) -> list[int]:
        return [m for m, mesh in enumerate(self._meshes) if is_coupled(mesh.motion)]

    def _start_coupled(self) -> None:
        """Bind the coupled bodies (start time, reference point, step)."""
        coupled = self._coupled_meshes()
        t0 = self.time_s
        for m in coupled:
            mesh = self._meshes[m]
            mesh.motion.start(t0, mesh.torque_reference, self.settings.dt_s)
            steps = int(mesh.motion.coupling_steps(self.settings.dt_s))
            if steps < 1:
                raise InputError(f"{mesh.name}.motion.coupling_steps", steps, ">= 1 step")
            self._coupling_left[m] = steps

    def _log_offsets(self, n_before: int, poses: np.ndarray, step0: int) -> None:
        """Offsets of the moving meshes' tracker slots at the samples of the last run."""
        moving = self.a.meshes.moving  # whether a mesh moves: asked once per engine arrays
        known = getattr(self, "_moving_known", None)
        if known is None or known[0] is not moving:
            known = self._moving_known = (moving, bool(moving.any()))
        if self.log.n_samples == n_before or not known[1]:
            return
        steps = self.log.steps_since(n_before)
        last = poses.shape[0] - 1
        if steps.size == 1:  # one sample (a coupling interval's): no index arrays
            j = min(max(int(steps[0]) - step0 - 1, 0), last)
            self.log.append_pose_rows(poses if last == 0 else poses[j:j + 1].copy())
            return
        idx = steps - (step0 + 1)
        if idx[0] < 0 or idx[-1] > last:  # (samples in step order)
            idx = np.clip(idx, 0, last)
        self.log.append_pose_rows(poses[idx])

    def _slot_offsets(self, rows: np.ndarray) -> np.ndarray:
        """Offsets (k, slots, 3) [m] of the tracker slots from pose rows (k, meshes, 21)."""
        me = self.a.meshes
        k, nm = rows.shape[:2]
        off = _pose_offsets(rows.reshape(k * nm, -1), np.tile(me.torque_ref, (k, 1)),
                            np.tile(me.moving, k)).reshape(k, nm, 3)
        slot_mesh = self.a.trackers.mesh
        out = np.zeros((k, slot_mesh.size, 3))
        on_mesh = slot_mesh >= 0
        out[:, on_mesh] = off[:, slot_mesh[on_mesh]]
        return out

    def _guard_message(self) -> str:
        from hislo.dem.guards import guard_message

        return guard_message(self)


def _pose_offsets(pose: np.ndarray, ref: np.ndarray, moving: np.ndarray) -> np.ndarray:
    """R ref + T − ref of pose rows (n, 21) and reference points (n, 3) [m]; zeros where
    not ``moving``."""
    R = pose[:, L.POSE_R:L.POSE_R + 9].reshape(-1, 3, 3)
    off = np.einsum("nij,nj->ni", R, ref) + pose[:, L.POSE_T:L.POSE_T + 3] - ref
    off[np.asarray(moving) == 0] = 0.0
    return off


@dataclass(frozen=True)
class DemConfiguration:
    """The configuration of a system, without particles (see ``DemSystem.configuration``)."""

    settings: DemSettings
    materials: dict
    pair_overrides: dict
    planes: list
    meshes: list


class _Progress:
    """A rich progress bar in words an engineer reads (simulated seconds)."""

    def __init__(self, enabled: bool, total_steps: int, system: DemSystem):
        self.bar = None
        if not enabled or total_steps == 0:
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        self.dt = system.settings.dt_s
        self.t0 = system.time_s
        self.bar = Progress(TextColumn("DEM: simulated {task.fields[t]:.3f} s of "
                                       "{task.fields[total_t]:.3f} s"), BarColumn(),
                            TimeRemainingColumn(), transient=True)
        self.task = self.bar.add_task("dem", total=total_steps, t=0.0,
                                      total_t=total_steps * self.dt)
        self.bar.start()

    def update(self, done: int) -> None:
        if self.bar:
            self.bar.update(self.task, completed=done, t=done * self.dt)

    def close(self) -> None:
        if self.bar:
            self.bar.stop()

