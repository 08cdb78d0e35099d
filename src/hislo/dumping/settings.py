"""Settings of a DEM dumping run that are not physics of the case.

The physics (shovel, truck, rock, plan) comes from :class:`hislo.scenario.Scenario`; how
the simulation is carried out (time step, output interval, particle-count scaling for fast
tests, seed, threads, thresholds of the analysis) lives here, in one validated object that
travels explicitly (no global state).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator


class DumpSettings(BaseModel):
    """How a dumping simulation is run and analysed (SI units, names carry them)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # -- integration -----------------------------------------------------------------
    dt_s: float | None = Field(None, gt=0, le=1e-2,
        description="Time step [s]; None: 1/12 of the shortest contact period.")
    dt_fraction_of_contact_period: float = Field(1 / 12, gt=0, le=0.1,
        description="dt as a fraction of the shortest contact period when dt_s is None [-].")
    record_interval_s: float = Field(1e-3, gt=0, le=0.1,
        description="Interval of the stored force samples (with the exact max of each "
                    "interval) [s].")
    analysis_interval_s: float = Field(0.01, gt=0, le=0.5,
        description="Interval at which particle states are scanned for the discharge "
                    "history, the material at rest and the progress display [s].")
    skin_fraction: float = Field(0.6, gt=0, le=3,
        description="Verlet skin of the neighbour lists as a fraction of the smallest "
                    "radius (larger: fewer rebuilds while the stream falls fast) [-].")
    n_threads: int | None = Field(None, ge=1, le=256, description="Threads (None: all).")
    backend: str = Field("numba", description="hislo.dem backend name ('numba', or 'warp': "
                         "NVIDIA Warp, pip install 'hislo[gpu]'; docs/dem.md \"Backends\").")
    device: Literal["cpu", "cuda"] = Field("cpu",
        description="Device of the warp backend: 'cpu' (Warp's CPU device) or 'cuda' (the "
                    "first NVIDIA GPU); the numba backend runs on the CPU only. Passed to "
                    "hislo.dem.DemSettings.device.")
    seed: int = Field(1, ge=0, description="Seed of the particle placement.")

    rolling_friction: float = Field(0.15, ge=0, le=1,
        description="Rolling resistance μ_r of the spheres (constant-torque model). Not in "
                    "Table 5.2: it stands in for the angularity of blasted rock, without "
                    "which spheres roll down the 8° floor for ever and never settle; 0.15 "
                    "exceeds tan 8° = 0.14 [-].")

    # -- scaling for fast tests ------------------------------------------------------
    mass_scale: float = Field(1.0, gt=0, le=1.0,
        description="Fraction of the pass mass simulated (fast tests) [-].")
    radius_scale: float = Field(1.0, gt=0, le=5.0,
        description="Factor on the rock radii (larger spheres: fewer particles) [-].")
    geometry_scale: float = Field(1.0, gt=0, le=1.0,
        description="Factor on the dipper's plan dimensions (fast tests) [-].")

    # -- placement and phases ----------------------------------------------------------
    dipper_x_from_front_fraction: float = Field(0.45, ge=0.15, le=0.85,
        description="Dipper centre behind the front wall, as a fraction of the body's "
                    "floor length (first passes go to the front half) [-].")
    dipper_y_m: float | None = Field(None, ge=-3, le=3,
        description="Dipper centre, lateral [m]. None: aimed so that the landed load is "
                    "centred on the body (hislo.dumping.passes.aimed_dipper_y_m): the open "
                    "door chutes the load towards the lip side (-y), so the open tip is "
                    "placed 0.3 dipper lengths + stream_drift_m_s x fall time left (+y) of "
                    "the centreline.")
    stream_drift_m_s: float = Field(1.0, ge=0, le=5,
        description="Horizontal speed (towards the lip side) with which the stream leaves "
                    "the open door, for aiming the dipper [m/s]; 1.0 m/s is what the "
                    "full-size runs of 2026-12-13 gave (pass-1 load centre 0.78 / 0.44 m "
                    "towards -y at H_t = 7.33 / 4.90 m with the tip at 0.3 dipper "
                    "lengths).")
    dipper_overhang_m: float = Field(1.0, ge=0, le=3,
        description="Largest distance the back of the dipper may stand beyond the body "
                    "side when it is aimed [m] (the door's hinge end, from which little "
                    "falls; 0.5 m left the H_t = 7.33 m load 0.4 m off centre and 4.8 t "
                    "spilled, 1.0 m centred it and 1.9 t spilled).")
    fill_porosity: float = Field(0.66, ge=0.45, le=0.85,
        description="Porosity of the loose random placement that is settled in the "
                    "dipper (random placement cannot reach the packed 0.33) [-].")
    fill_method: Literal["frictionless", "gravity"] = Field("frictionless",
        description="How the loose fill is packed in the closed dipper: 'frictionless' "
                    "(settled without friction and rolling resistance into a dense random "
                    "packing, then the rock's friction restored and settled again) or "
                    "'gravity' (settled with the rock's friction: a loose pour).")
    fill_pack_local_damping: float = Field(0.0, ge=0, lt=1,
        description="PFC local damping of the frictionless packing stage [-]; 0: the "
                    "spheres keep moving long enough to slide into a dense packing (0.2 "
                    "left the bulk at porosity 0.362, 0.7 at 0.40 in 4 s; 0: 0.357).")
    fill_settle_max_s: float = Field(6.0, gt=0, le=60,
        description="Longest settling of the fill in the closed dipper [s] (the "
                    "frictionless packing stage for fill_method='frictionless').")
    fill_friction_settle_s: float = Field(1.0, gt=0, le=30,
        description="Longest settling after the friction is restored "
                    "(fill_method='frictionless') [s].")
    fill_local_damping: float = Field(0.7, ge=0, lt=1,
        description="PFC local damping used ONLY while the fill settles in the closed "
                    "dipper with friction (before the door opens; not during the impact) "
                    "[-].")
    door_law: Literal["cosine", "linear"] = Field("cosine",
        description="Door angle against time: 'cosine' (smooth start and stop) or "
                    "'linear' (constant angular speed).")
    door_delay_s: float = Field(0.2, ge=0, le=10,
        description="Time from the start of a pass (fill at rest) to the door starting "
                    "to open [s].")
    bed_relax_s: float = Field(0.5, ge=0, le=10,
        description="Extra time before the door opens on a pass after the first that "
                    "could not be added to the previous pass's system (spheres left in "
                    "the dipper): the fresh system's bed re-mobilises the tangential "
                    "contact forces it did not carry over [s]. Not used when the bed "
                    "keeps its contact histories (the normal case).")
    hoist: Literal["pile", "none"] = Field("pile",
        description="'pile': while the dipper dumps, it is hoisted whenever the open door's "
                    "tip comes closer than shovel.clearance_margin_m to the crest of the "
                    "load under it (an operator keeps the door clear of the pile); 'none': "
                    "the dipper stays at the dumping height (the door may open into the "
                    "pile and choke the stream at low heights).")
    hoist_clearance_m: float | None = Field(None, ge=0, le=5,
        description="Clearance kept between the open door's tip and the pile crest by the "
                    "hoist [m]; None: shovel.clearance_margin_m (0.15 m), the margin of the "
                    "clearance check.")
    hoist_speed_m_s: float = Field(1.0, gt=0, le=5,
        description="Largest hoisting speed of the dipper while it dumps [m/s] (hislo "
                    "assumption, no source: a gentle lift, slower than a full-speed hoist).")
    pass_max_s: float = Field(20.0, gt=0, le=300,
        description="Longest simulated time of one pass from the door opening [s].")
    settled_speed_m_s: float = Field(0.1, gt=0, le=2,
        description="A particle slower than this counts as at rest [m/s].")
    settled_fraction: float = Field(0.97, gt=0.5, le=1.0,
        description="A pass is settled once this fraction of the particles is at rest "
                    "and the force on the body is within settled_force_tolerance of "
                    "the weight [-].")
    settled_force_tolerance: float = Field(0.01, gt=0, le=0.2,
        description="Relative band around the weight of the material for 'settled' [-].")
    settled_hold_s: float = Field(0.3, ge=0, le=10,
        description="How long the settled condition must hold [s].")
    peak_window_s: float = Field(0.1, ge=0, le=1.0,
        description="Moving-average window applied before taking peaks (0: raw) [s]; "
                    "0.1 s is short against a 1-3 s discharge and long against the "
                    "millisecond rattle of single-sphere impacts.")

    # -- coupling with the truck (docs/cosimulation.md) ---------------------------------
    coupling: Literal["one-way", "two-way"] = Field("one-way",
        description="'one-way' (the thesis's chain): the body is fixed, its force history "
                    "goes to the truck model afterwards (material at rest added to the "
                    "body mass per pass); 'two-way': the body moves on the truck's "
                    "suspension while the rock lands (hislo.vibration.coupled.TruckBody), "
                    "the rock's mass reaches the truck through the contacts only.")
    coupling_dt_s: float | None = Field(None, gt=0, le=0.01,
        description="Coupling interval of the two-way run [s], rounded down to whole DEM "
                    "steps; None: the stability rule of "
                    "hislo.vibration.coupled.coupling_interval_s.")

    # -- output ------------------------------------------------------------------------
    checkpoint_interval_s: float = Field(1.0, gt=0, le=60,
        description="Simulated time between checkpoints [s].")
    vtk_interval_s: float | None = Field(None, gt=0, le=60,
        description="Simulated time between VTK snapshots [s] (None: key instants only).")
    write_vtk: bool = Field(True, description="Write VTK snapshots at the key instants.")
    write_pngs: bool = Field(True, description="Write PNG side views at the key instants.")

    @model_validator(mode="after")
    def _device_needs_warp(self):
        """``device='cuda'`` is a warp backend's device (as in hislo.dem.DemSettings)."""
        if self.device != "cpu" and self.backend != "warp":
            raise ValueError(f"device={self.device!r} needs backend='warp' (backend is "
                             f"{self.backend!r}, which runs on the CPU only)")
        return self

    @model_serializer(mode="wrap")
    def _dump(self, handler):
        """The fields as a dict; ``device`` only where it is not the default 'cpu', so that
        the keys hashed from the settings (resumed runs, ensemble members, fill caches)
        of the runs made before the field existed stay what they were."""
        out = handler(self)
        if isinstance(out, dict) and out.get("device") == "cpu":
            del out["device"]
        return out

    def scaled_radii_m(self, material) -> tuple[float, float]:
        """Particle radius range after ``radius_scale`` [m]."""
        return (material.radius_min_m * self.radius_scale,
                material.radius_max_m * self.radius_scale)
