"""Scenario → DEM setup: materials, time step, domain, and the settled fill of the dipper.

The rock is Table 5.2 of Ali (2016): spheres of radius uniform in [r_min, r_max], density
ρ, linear contact with normal stiffness k_n and shear stiffness k_s, friction μ, normal
damping ratio ζ. The dipper, body and door are steel walls given the same contact
stiffness, friction and damping (PFC3D assigns one linear model to ball–facet contacts).

Filling. Random sequential placement cannot reach the packed porosity of 0.32–0.33 the
thesis reports, so the pass mass is first placed loosely (porosity
``DumpSettings.fill_porosity``) in a tall column standing on the closed door and allowed
to settle under gravity with PFC local damping (used only in this stage, before the door
opens). The porosity achieved after settling is measured and reported; the dipper walls of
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
from hislo.scenario.models import GRAVITY_M_S2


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
    """

    positions_m: np.ndarray
    radii_m: np.ndarray
    mass_kg: float
    porosity: float
    surface_height_m: float
    settle_time_s: float
    kinetic_energy_J: float

    @property
    def n(self) -> int:
        return len(self.radii_m)

    def save(self, path: Path) -> None:
        from hislo.io import write_bytes_atomic
        import io

        buf = io.BytesIO()
        np.savez(buf, positions_m=self.positions_m, radii_m=self.radii_m,
                 scalars=np.array([self.mass_kg, self.porosity, self.surface_height_m,
                                   self.settle_time_s, self.kinetic_energy_J]))
        write_bytes_atomic(path, buf.getvalue())

    @classmethod
    def load(cls, path: Path) -> "DipperFill":
        with np.load(path) as z:
            s = z["scalars"]
            return cls(z["positions_m"], z["radii_m"], float(s[0]), float(s[1]), float(s[2]),
                       float(s[3]), float(s[4]))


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


def settle_fill_in_dipper(scenario, settings: DumpSettings, progress=None) -> DipperFill:
    """Place the pass mass loosely in a tall closed dipper and let it settle.

    The loose column is generated by :func:`hislo.dem.fill_box` (porosity
    ``settings.fill_porosity``) above the closed door and settled under gravity with PFC
    local damping ``settings.fill_local_damping`` until its kinetic energy is below
    1e-4 J per particle or ``settings.fill_settle_max_s`` has passed.
    """
    from hislo.dem import DemSettings, DemSystem, Fixed, fill_box

    sh, mat = scenario.shovel, scenario.material
    mass = pass_mass_kg(scenario, settings)
    r_lo, r_hi = settings.scaled_radii_m(mat)
    w = sh.dipper_width_m * settings.geometry_scale
    ln = sh.dipper_length_m * settings.geometry_scale
    pad = 1.0001 * r_hi
    for porosity in np.arange(settings.fill_porosity, 0.86, 0.04):  # looser if jammed
        v_bulk = mass / (mat.density_kg_m3 * (1 - porosity))
        col_h = 1.1 * v_bulk / ((w - 2 * pad) * (ln - 2 * pad)) + 2 * r_hi
        geo = dipper_mesh(sh, dump_height_m=0.0, wall_height_m=col_h + 1.0,
                          plan_scale=settings.geometry_scale)
        lo, hi = geo.inside_lo_m, geo.inside_hi_m
        try:
            pos, rad = fill_box(lo_m=(lo[0] + pad, lo[1] + pad, lo[2] + pad),
                                hi_m=(hi[0] - pad, hi[1] - pad, lo[2] + col_h),
                                target_mass_kg=mass, porosity=float(porosity),
                                radius_range_m=(r_lo, r_hi), density_kg_m3=mat.density_kg_m3,
                                seed=settings.seed)
            break
        except InputError:
            continue
    else:
        raise InputError("fill_porosity", settings.fill_porosity, "a loose fill that random "
                         "placement reaches (tried up to 0.85)")
    rock, steel = dem_materials(mat, settings.rolling_friction)
    dt = time_step_s(mat, settings)
    sim = DemSystem(DemSettings(
        dt_s=dt, gravity_m_s2=(0.0, 0.0, -GRAVITY_M_S2), contact_model="linear",
        skin_m=settings.skin_fraction * r_lo, domain_min_m=tuple(lo - 1.0), domain_max_m=tuple(hi + 1.0),
        record_every=100, local_damping=settings.fill_local_damping,
        rolling=settings.rolling_friction > 0,
        n_threads=settings.n_threads, backend=settings.backend, verbose=False))
    sim.add_material(rock)
    sim.add_material(steel)
    sim.add_particles(pos, rad, material="rock")
    sim.add_mesh("dipper", geo.shell.vertices_m, geo.shell.faces, material="steel", motion=Fixed())
    sim.add_mesh("door", geo.door.vertices_m, geo.door.faces, material="steel", motion=Fixed())
    sim.initialise()
    ke_target = 1e-4 * len(rad)
    chunk = max(1, int(round(0.1 / dt)))
    while sim.time_s < settings.fill_settle_max_s:
        sim.advance(steps=chunk)
        if progress is not None:
            progress(sim.time_s, settings.fill_settle_max_s, sim.kinetic_energy_J())
        if sim.time_s > 0.5 and sim.kinetic_energy_J() < ke_target:
            break
    p = np.asarray(sim.positions_m) - geo.door_tip_closed_m
    r = np.asarray(sim.radii_m)
    n_por, h = fill_porosity(p, r, lo[:2] - geo.door_tip_closed_m[:2],
                             hi[:2] - geo.door_tip_closed_m[:2], 0.0, 2 * r_hi)
    return DipperFill(p, r, float(np.sum(sim.masses_kg)), n_por, h, float(sim.time_s),
                      float(sim.kinetic_energy_J()))


def check_scaling(scenario, settings: DumpSettings) -> None:
    """Refuse a run whose particle count is far outside what the engine handles here."""
    n = expected_particle_count(scenario, settings)
    if n < 50 or n > 200_000:
        raise InputError("mass_scale / radius_scale", (settings.mass_scale, settings.radius_scale),
                         "values giving 50 to 200,000 spheres a pass",
                         f"these give about {n} spheres")
