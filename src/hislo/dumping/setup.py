"""Scenario → DEM setup: materials, time step, domain, and the settled fill of the dipper.

The rock is Table 5.2 of Ali (2016): spheres of radius uniform in [r_min, r_max], density
ρ, linear contact with normal stiffness k_n and shear stiffness k_s, friction μ, normal
damping ratio ζ. The dipper, body and door are steel walls given the same contact
stiffness, friction and damping (PFC3D assigns one linear model to ball–facet contacts).
ζ is ``RockMaterial.damping_ratio`` as given (c_n = 2ζ√(k_n m_eff), PFC's β_n); the
contacts clip the normal force at zero (``DemSettings.no_tension`` default), where the
restitution it gives is ``hislo.dem.restitution_from_damping_ratio(ζ, no_tension=True)``
(ζ = 0.04: e = 0.885; docs/dem.md "Restitution").

Filling. Random sequential placement cannot reach the packed porosity of 0.32–0.33 the
thesis reports, so the pass mass is first placed loosely (porosity
``DumpSettings.fill_porosity``) in a tall column standing on the closed door, packed by
settling without friction (default) and settled again with the rock's friction, with PFC
local damping (used only in this stage, before the door opens). The porosity achieved is
measured in the bulk and reported; the dipper walls of
the passes are raised above ``dipper_height_m`` when the settled load heaps above them
(a real dipper is loaded heaped: 61 m³ rated against 54.3 m³ of the inside box).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hislo.dumping.geometry import dipper_mesh
from hislo.dumping.settings import DumpSettings
from hislo.errors import InputError
from hislo.units import GRAVITY_M_S2


def dem_materials(material, rolling_friction: float = 0.0):
    """The rock and steel materials of ``hislo.dem`` for a RockMaterial (Table 5.2)."""
    from hislo.dem import LinearMaterial

    common = dict(kn_N_m=material.normal_stiffness_N_m, kt_N_m=material.shear_stiffness_N_m,
                  friction=material.friction_coefficient, damping_ratio=material.damping_ratio,
                  rolling_friction=rolling_friction)
    return (LinearMaterial("rock", density_kg_m3=material.density_kg_m3, **common),
            LinearMaterial("steel", density_kg_m3=7850.0, **common))


def sphere_mass_kg(radius_m, density_kg_m3):
    """m = ρ 4/3 π r³ [kg]."""
    return density_kg_m3 * 4.0 / 3.0 * math.pi * np.asarray(radius_m, float) ** 3


def shortest_contact_period_s(material, settings: DumpSettings) -> float:
    """2π √(m_eff / k_n) of two of the smallest spheres, m_eff = m/2 [s]."""
    r_min, _ = settings.scaled_radii_m(material)
    m = float(sphere_mass_kg(r_min, material.density_kg_m3))
    return 2.0 * math.pi * math.sqrt(0.5 * m / material.normal_stiffness_N_m)


def time_step_s(material, settings: DumpSettings) -> float:
    """The run's time step: ``settings.dt_s`` or a fraction of the contact period [s]."""
    if settings.dt_s is not None:
        return settings.dt_s
    return settings.dt_fraction_of_contact_period * shortest_contact_period_s(material, settings)


def pass_mass_kg(scenario, settings: DumpSettings) -> float:
    """Mass simulated per pass, payload × ``mass_scale`` [kg]."""
    return scenario.shovel.payload_per_pass_kg * settings.mass_scale


def expected_particle_count(scenario, settings: DumpSettings) -> int:
    """Pass mass over the mean sphere mass of the uniform radius distribution [-]."""
    lo, hi = settings.scaled_radii_m(scenario.material)
    mean_r3 = (hi ** 4 - lo ** 4) / (4 * (hi - lo)) if hi > lo else lo ** 3
    mean_m = scenario.material.density_kg_m3 * 4 / 3 * math.pi * mean_r3
    return int(round(pass_mass_kg(scenario, settings) / mean_m))


@dataclass(frozen=True)
class DipperFill:
    """A pass load settled in the closed dipper, in the dipper's local frame.

    Positions are relative to the closed door tip's mid point (x along the dipper width,
    y along its length, z up), so the same fill is placed at any dumping height.
    ``porosity`` is measured in a box inside the bulk (:func:`bulk_porosity`);
    ``mean_porosity`` over the whole fill up to its mean surface (:func:`fill_porosity`).
    """

    positions_m: np.ndarray
    radii_m: np.ndarray
    mass_kg: float
    porosity: float
    surface_height_m: float
    settle_time_s: float
    kinetic_energy_J: float
    mean_porosity: float = float("nan")
    method: str = "gravity"

    @property
    def n(self) -> int:
        return len(self.radii_m)

    def save(self, path: Path) -> None:
        from hislo.io import write_bytes_atomic
        import io

        buf = io.BytesIO()
        np.savez(buf, positions_m=self.positions_m, radii_m=self.radii_m,
                 scalars=np.array([self.mass_kg, self.porosity, self.surface_height_m,
                                   self.settle_time_s, self.kinetic_energy_J,
                                   self.mean_porosity]), method=np.array(self.method))
        write_bytes_atomic(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> "DipperFill":
        with np.load(path) as z:
            s = z["scalars"]
            extra = (float(s[5]), str(z["method"])) if s.size > 5 else ()
            return cls(z["positions_m"], z["radii_m"], float(s[0]), float(s[1]), float(s[2]),
                       float(s[3]), float(s[4]), *extra)


def fill_porosity(positions_m, radii_m, lo_xy_m, hi_xy_m, floor_z_m: float,
                  column_m: float) -> tuple[float, float]:
    """Porosity of a settled bed and the height of its surface.

    The surface height is the mean, over square columns of side ``column_m`` covering the
    plan area, of the highest sphere top in each column; porosity = 1 − V_solid/(A h).

    Returns
    -------
    porosity [-], surface height above ``floor_z_m`` [m]
    """
    p, r = np.asarray(positions_m), np.asarray(radii_m)
    lo, hi = np.asarray(lo_xy_m, float), np.asarray(hi_xy_m, float)
    nx = max(1, int((hi[0] - lo[0]) // column_m))
    ny = max(1, int((hi[1] - lo[1]) // column_m))
    ix = np.clip(((p[:, 0] - lo[0]) / (hi[0] - lo[0]) * nx).astype(int), 0, nx - 1)
    iy = np.clip(((p[:, 1] - lo[1]) / (hi[1] - lo[1]) * ny).astype(int), 0, ny - 1)
    top = np.full(nx * ny, floor_z_m)
    np.maximum.at(top, ix * ny + iy, p[:, 2] + r)
    h = float(np.mean(top) - floor_z_m)
    area = float(np.prod(hi - lo))
    v_solid = float(np.sum(4 / 3 * math.pi * r ** 3))
    return 1.0 - v_solid / (area * h), h


def bulk_porosity(positions_m, radii_m, lo_m, hi_m, spacing_m: float = 0.02) -> float:
    """Porosity of the box [lo_m, hi_m] by point sampling: 1 − (points inside a sphere) /
    (points), on a regular grid of ``spacing_m`` (cell-centred) [-].

    Spheres cut by the box count with their part inside it, overlaps once: the measure
    of a sampling volume inside the bulk (away from walls and the free surface, where
    the packing is looser) that PFC's measurement spheres also give.
    """
    from scipy.spatial import cKDTree

    lo, hi = np.asarray(lo_m, float), np.asarray(hi_m, float)
    if np.any(hi - lo < 2 * spacing_m):
        raise InputError("sampling box", (lo.tolist(), hi.tolist()),
                         f"a box larger than 2 x {spacing_m} m on every axis")
    axes = [np.arange(lo[d] + 0.5 * spacing_m, hi[d], spacing_m) for d in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    p, r = np.asarray(positions_m, float), np.asarray(radii_m, float)
    tree = cKDTree(p)
    inside = np.zeros(len(grid), bool)
    dist, idx = tree.query(grid, k=8, distance_upper_bound=float(r.max()))
    ok = np.isfinite(dist)
    rr = np.where(ok, r[np.minimum(idx, len(r) - 1)], 0.0)
    inside = np.any(ok & (dist < rr), axis=1)
    return 1.0 - float(inside.mean())


def fill_sampling_box(lo_xy_m, hi_xy_m, floor_z_m: float, surface_z_m: float,
                      r_max_m: float) -> tuple[np.ndarray, np.ndarray]:
    """The box inside a settled fill where :func:`bulk_porosity` is measured: two largest
    diameters (4 r_max) in from the walls, the door and the mean surface, or a quarter
    of the extent where the fill is smaller than 16 r_max (small test fills) [m]."""
    lo = np.array([lo_xy_m[0], lo_xy_m[1], floor_z_m], float)
    hi = np.array([hi_xy_m[0], hi_xy_m[1], surface_z_m], float)
    m = np.minimum(4.0 * r_max_m, 0.25 * (hi - lo))
    return lo + m, hi - m


def rock_dem_settings(scenario, settings: DumpSettings, domain_min_m, domain_max_m, *,
                      record_every: int, rolling: bool, local_damping: float = 0.0):
    """The ``hislo.dem`` settings of a run of the scenario's rock: the time step of
    :func:`time_step_s`, gravity, the linear contact model, the skin, the threads and
    backend and device of ``settings``, no console output; domain [m], tracker sampling, rolling
    resistance on/off and PFC local damping as given."""
    from hislo.dem import DemSettings

    mat = scenario.material
    return DemSettings(
        dt_s=time_step_s(mat, settings), gravity_m_s2=(0.0, 0.0, -GRAVITY_M_S2),
        contact_model="linear", skin_m=settings.skin_fraction * settings.scaled_radii_m(mat)[0],
        domain_min_m=tuple(domain_min_m), domain_max_m=tuple(domain_max_m),
        record_every=record_every, local_damping=local_damping, rolling=rolling,
        n_threads=settings.n_threads, backend=settings.backend, device=settings.device,
        verbose=False)


def dipper_fill_system(scenario, settings: DumpSettings, pos, rad, geo, *, friction: float,
                       rolling: float, local_damping: float, record_every: int = 100,
                       headroom_m: float = 1.0):
    """A DEM system (not yet initialised) of spheres in the closed dipper ``geo``: the
    rock's contact law with the given friction and rolling resistance (walls alike),
    PFC local damping, the domain ``headroom_m`` above the dipper's inside box (1 m on the
    other sides); dipper shell and door fixed."""
    from dataclasses import replace

    from hislo.dem import DemSystem, Fixed

    rock, steel = dem_materials(scenario.material, rolling)
    rock, steel = replace(rock, friction=friction), replace(steel, friction=friction)
    lo, hi = geo.inside_lo_m, geo.inside_hi_m
    sim = DemSystem(rock_dem_settings(
        scenario, settings, tuple(lo - 1.0), tuple(hi + np.array([1.0, 1.0, headroom_m])),
        record_every=record_every, rolling=rolling > 0, local_damping=local_damping))
    sim.add_material(rock)
    sim.add_material(steel)
    sim.add_particles(pos, rad, material="rock")
    sim.add_mesh("dipper", geo.shell.vertices_m, geo.shell.faces, material="steel", motion=Fixed())
    sim.add_mesh("door", geo.door.vertices_m, geo.door.faces, material="steel", motion=Fixed())
    return sim


def _settle_in_dipper(scenario, settings: DumpSettings, pos, rad, geo, *, friction: float,
                      rolling: float, max_s: float, local_damping: float, progress=None,
                      t0_s: float = 0.0):
    """Settle spheres in the closed dipper ``geo`` with the rock's contact law but the
    given friction, rolling resistance (walls alike) and PFC local damping; returns the
    system once the kinetic energy is below 1e-4 J a sphere or after ``max_s``."""
    sim = dipper_fill_system(scenario, settings, pos, rad, geo, friction=friction,
                             rolling=rolling, local_damping=local_damping)
    sim.initialise()
    dt = sim.settings.dt_s
    ke_target = 1e-4 * len(rad)
    chunk = max(1, int(round(0.1 / dt)))
    while sim.time_s < max_s:
        sim.advance(steps=chunk)
        if progress is not None:
            progress(t0_s + sim.time_s, t0_s + max_s, sim.kinetic_energy_J())
        if sim.time_s > 0.5 and sim.kinetic_energy_J() < ke_target:
            break
    return sim


def _narrow_plan_fraction(scenario, settings: DumpSettings) -> float:
    """Fraction of the dipper's inside plan (each side) on which the loose column of a
    small pass stands so that it is three largest diameters (6 r_max) tall at
    ``settings.fill_porosity``: used only where the full plan holds less than one layer
    (tiny mass scales in a large dipper), which random placement cannot fill [-]."""
    sh, mat = scenario.shovel, scenario.material
    r_hi = settings.scaled_radii_m(mat)[1]
    v_bulk = pass_mass_kg(scenario, settings) / (mat.density_kg_m3 * (1 - settings.fill_porosity))
    pad = 1.0001 * r_hi
    full = ((sh.dipper_width_m * settings.geometry_scale - 2 * pad)
            * (sh.dipper_length_m * settings.geometry_scale - 2 * pad))
    return min(1.0, math.sqrt(v_bulk / (6.0 * r_hi) / full))


def _loose_fill(scenario, settings: DumpSettings, plan_fraction: float):
    """Loose random placement of the pass mass in a column on the closed door, over the
    dipper's inside plan less a radius at each wall (``plan_fraction`` 1) or over the
    central ``plan_fraction`` of it; porosity from ``settings.fill_porosity`` up to 0.85
    in steps of 0.04 until placement succeeds. Returns (positions, radii, the tall dipper)
    or None when no porosity could be placed."""
    from hislo.dem import fill_box

    sh, mat = scenario.shovel, scenario.material
    mass = pass_mass_kg(scenario, settings)
    r_lo, r_hi = settings.scaled_radii_m(mat)
    w = sh.dipper_width_m * settings.geometry_scale
    ln = sh.dipper_length_m * settings.geometry_scale
    pad = 1.0001 * r_hi
    area = (w - 2 * pad) * (ln - 2 * pad) * plan_fraction ** 2
    for porosity in np.arange(settings.fill_porosity, 0.86, 0.04):  # looser if jammed
        v_bulk = mass / (mat.density_kg_m3 * (1 - porosity))
        col_h = 1.1 * v_bulk / area + 2 * r_hi
        geo = dipper_mesh(sh, dump_height_m=0.0, wall_height_m=col_h + 1.0,
                          plan_scale=settings.geometry_scale)
        lo, hi = geo.inside_lo_m, geo.inside_hi_m
        if plan_fraction == 1.0:
            box_lo, box_hi = (lo[0] + pad, lo[1] + pad), (hi[0] - pad, hi[1] - pad)
        else:
            mid, half = 0.5 * (lo[:2] + hi[:2]), 0.5 * (hi[:2] - lo[:2] - 2 * pad) * plan_fraction
            box_lo, box_hi = tuple(mid - half), tuple(mid + half)
        try:
            pos, rad = fill_box(lo_m=(box_lo[0], box_lo[1], lo[2] + pad),
                                hi_m=(box_hi[0], box_hi[1], lo[2] + col_h),
                                target_mass_kg=mass, porosity=float(porosity),
                                radius_range_m=(r_lo, r_hi), density_kg_m3=mat.density_kg_m3,
                                seed=settings.seed)
            return pos, rad, geo
        except InputError:
            continue
    return None


def settle_fill_in_dipper(scenario, settings: DumpSettings, progress=None) -> DipperFill:
    """Place the pass mass loosely in a tall closed dipper, pack it and let it settle.

    1. A loose column is generated by :func:`hislo.dem.fill_box` (porosity
       ``settings.fill_porosity``) above the closed door, over the whole inside plan; a
       pass too small to make one layer there (tiny mass scales in a large dipper)
       stands on the central part of the plan instead (:func:`_narrow_plan_fraction`)
       and spreads as it settles.
    2. ``fill_method = "frictionless"`` (default): it settles under gravity with friction
       and rolling resistance switched off (spheres and walls) and PFC local damping
       ``settings.fill_pack_local_damping`` (0): frictionless spheres slide into a dense
       random packing (random close packing, porosity ≈ 0.36 for this narrow size range)
       instead of arching at the loose packing frictional spheres jam in (≈ 0.45).
       ``"gravity"``: it settles with the rock's friction (the loose pour).
    3. The rock's friction (Table 5.2, 0.65) and rolling resistance are restored and the
       load settles again from the same positions (``fill_friction_settle_s``, local
       damping ``fill_local_damping``): the fill that the pass starts from carries its
       friction.

    The porosity is measured in a sampling box inside the bulk (:func:`bulk_porosity`,
    :func:`fill_sampling_box`); the mean porosity of the whole fill (sphere volume over
    plan area × mean surface height, :func:`fill_porosity`, looser: wall layer and rough
    surface included) is reported too.
    """
    mat = scenario.material
    r_hi = settings.scaled_radii_m(mat)[1]
    pos_rad_geo = _loose_fill(scenario, settings, 1.0)
    if pos_rad_geo is None:  # less than a layer on the door: a narrower, taller column
        pos_rad_geo = _loose_fill(scenario, settings, _narrow_plan_fraction(scenario, settings))
    if pos_rad_geo is None:
        raise InputError("fill_porosity", settings.fill_porosity, "a loose fill that random "
                         "placement reaches (tried up to 0.85)")
    pos, rad, geo = pos_rad_geo
    lo, hi = geo.inside_lo_m, geo.inside_hi_m
    t_settle = 0.0
    if settings.fill_method == "frictionless":
        sim = _settle_in_dipper(scenario, settings, pos, rad, geo, friction=0.0, rolling=0.0,
                                max_s=settings.fill_settle_max_s, progress=progress,
                                local_damping=settings.fill_pack_local_damping)
        pos, t_settle = np.asarray(sim.positions_m), float(sim.time_s)
        max_s = settings.fill_friction_settle_s
    else:
        max_s = settings.fill_settle_max_s
    sim = _settle_in_dipper(scenario, settings, pos, rad, geo,
                            friction=mat.friction_coefficient,
                            rolling=settings.rolling_friction, max_s=max_s,
                            local_damping=settings.fill_local_damping, progress=progress,
                            t0_s=t_settle)
    t_settle += float(sim.time_s)
    p = np.asarray(sim.positions_m) - geo.door_tip_closed_m
    r = np.asarray(sim.radii_m)
    lo_xy = lo[:2] - geo.door_tip_closed_m[:2]
    hi_xy = hi[:2] - geo.door_tip_closed_m[:2]
    mean_por, h = fill_porosity(p, r, lo_xy, hi_xy, 0.0, 2 * r_hi)
    b_lo, b_hi = fill_sampling_box(lo_xy, hi_xy, 0.0, h, r_hi)
    bulk = bulk_porosity(p, r, b_lo, b_hi)
    return DipperFill(p, r, float(np.sum(sim.masses_kg)), bulk, h, t_settle,
                      float(sim.kinetic_energy_J()), mean_por, settings.fill_method)


def check_scaling(scenario, settings: DumpSettings) -> None:
    """Refuse a run whose particle count is far outside what the engine handles here."""
    n = expected_particle_count(scenario, settings)
    if n < 50 or n > 200_000:
        raise InputError("mass_scale / radius_scale", (settings.mass_scale, settings.radius_scale),
                         "values giving 50 to 200,000 spheres a pass",
                         f"these give about {n} spheres")
