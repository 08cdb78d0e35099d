"""Settings of a DEM run: one explicit, validated object (no global state)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from hislo.errors import InputError


class DemSettings(BaseModel):
    """Numerical settings of a :class:`~hislo.dem.system.DemSystem`.

    Unknown keywords are rejected (pydantic ``extra="forbid"``).
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    dt_s: float = Field(gt=0.0, le=1.0, description="time step [s]")
    gravity_m_s2: tuple[float, float, float] = (0.0, 0.0, -9.81)
    contact_model: Literal["linear", "hertz_mindlin"] = "linear"
    skin_m: float | None = Field(None, gt=0.0,
                                 description="Verlet skin [m]; default 0.25 x smallest radius")
    domain_min_m: tuple[float, float, float] = (-1e9, -1e9, -1e9)
    domain_max_m: tuple[float, float, float] = (1e9, 1e9, 1e9)
    record_every: int = Field(1, ge=1, description="tracker sample every k-th step")
    no_tension: bool = Field(True, description="normal contact force clipped at >= 0")
    rolling: bool = Field(False, description="rolling resistance (materials' rolling_friction)")
    local_damping: float = Field(0.0, ge=0.0, lt=1.0, description="PFC local damping alpha")
    max_speed_m_s: float = Field(200.0, gt=0.0, description="runaway-speed guard [m/s]")
    max_overlap_fraction: float = Field(0.25, gt=0.0, le=1.0,
                                        description="overlap guard / smaller radius [-]")
    force_dt: bool = Field(False, description="accept dt above 1/10 of the contact period")
    max_dt_fraction: float = Field(0.1, gt=0.0, le=1.0)
    reference_speed_m_s: float = Field(10.0, gt=0.0,
                                       description="impact speed for the Hertz time-step check")
    n_threads: int | None = Field(None, ge=1,
                                  description="numba threads; default: chosen before every "
                                              "kernel call from the cores other processes "
                                              "leave free (hislo.dem.backends.threads)")
    n_chunks: int = Field(16, ge=1, le=4096,
                          description="fixed particle chunks: results independent of threads")
    max_wall_contacts: int = Field(6, ge=1, le=30,
                                   description="simultaneous wall contacts per particle")
    max_touching_triangles: int = Field(32, ge=1, le=1024)
    wall_match_fraction: float = Field(0.5, gt=0.0,
                                       description="a wall contact continues (keeps its "
                                                   "history) if its point moved < f x radius")
    steps_per_call: int = Field(1000, ge=1, description="steps per kernel call")
    thread_wait: Literal["bounded", "passive", "active"] = Field(
        "bounded", description="OpenMP wait of idle worker threads (set before the first "
                               "parallel run of the process; OMP_WAIT_POLICY / "
                               "GOMP_SPINCOUNT in the environment win): 'bounded' spins "
                               "~30,000 iterations then sleeps, 'passive' sleeps at once "
                               "(1.6x slower on free cores), 'active' spins for ever "
                               "(collapses when another process wants the cores)")
    backend: str = "numba"
    device: Literal["cpu", "cuda"] = Field(
        "cpu", description="where the backend runs: 'cpu', or 'cuda' (an NVIDIA GPU; "
                           "backend='warp' only)")
    precision: Literal["float64", "float32"] = Field(
        "float64", description="float type of the engine's kernels: 'float64', or "
                               "'float32' (backend='warp' only: every float array on the "
                               "device in float32; docs/dem.md, 'Warp backend')")
    verbose: bool = True

    @model_validator(mode="after")
    def _device_of_backend(self):
        if self.device != "cpu" and self.backend != "warp":
            raise ValueError(f"DemSettings.device = {self.device!r} needs backend='warp' "
                             f"(backend {self.backend!r} runs on the CPU only)")
        if self.precision != "float64" and self.backend != "warp":
            raise InputError("DemSettings.precision", self.precision,
                             f"'float64' with backend {self.backend!r}",
                             hint="precision='float32' needs backend='warp'")
        return self
