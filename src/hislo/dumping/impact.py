"""``dem``: the force on the truck body from the DEM dumping simulation.

The model lives here, with the simulation it runs, and registers itself in the impact
registry when imported; :mod:`hislo.impact` finds it through the entry point
``hislo.impact_models: dem = hislo.dumping.impact`` declared in ``pyproject.toml``, so the
impact package never imports this layer.

Runs :func:`hislo.dumping.runner.run_dumping` for the scenario (every pass of its plan)
and returns the DEM's :class:`~hislo.signals.ForceHistory` resampled at the requested
sample rate over the DEM's own time axis (the DEM decides when the stream arrives; the
swing between passes is a flat stretch, see :mod:`hislo.dumping.passes`). Slow: minutes
at full size; pass ``settings={"mass_scale": 0.1}`` (a :class:`DumpSettings` or a dict)
for a quick look, and ``out_dir`` to keep (and resume) the run.

``coupling="two-way"`` (or ``settings`` with ``coupling = "two-way"``) runs the body on the
truck's suspension (docs/cosimulation.md). That run needs the truck's model, which this
layer does not import, and returns the truck's response with the force: the study layer
runs it (:func:`dem_run` with a ``coupled_body``, :mod:`hislo.study.coupling`; ``hislo run
--impact dem --impact-options '{"coupling": "two-way"}'``), never :func:`compute_force`.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field

from hislo.impact.base import ImpactOptions, register_impact_model
from hislo.signals import ForceHistory


@register_impact_model
class DemImpact:
    """Force history from the DEM simulation of the passes."""

    name = "dem"
    cost = "slow"  # minutes at full size: not used for the loading-plan search by default

    class Options(ImpactOptions):
        settings: Any = Field(None, description="DumpSettings, or a dict of its fields "
                              "(None: the defaults).")
        out_dir: Any = Field(None, description="Folder for results and checkpoints "
                             "(resumes); None: nothing kept.")
        progress: bool = Field(False, description="Show the rich progress display.")
        fill_cache_dir: Any = Field(None, description="Folder of the settled dipper fill "
                                    "shared between runs (None: out_dir/work).")
        coupling: Literal["one-way", "two-way"] = Field("one-way", description="'one-way': "
                              "the fixed body of the thesis's chain; 'two-way': the body "
                              "moves on the truck's suspension while the rock lands, the "
                              "response recorded in the run (docs/cosimulation.md).")

    def seeds(self, options: dict) -> str:
        """The random seeds of a run with ``options``, in words (provenance)."""
        dem = options.get("settings") or {}
        seed = dem.get("seed", 1) if isinstance(dem, dict) else getattr(dem, "seed", "?")
        return f"DEM particle placement seed {seed}; every other stage is deterministic"

    def force_history(self, scenario, time_s: np.ndarray, *, settings=None, out_dir=None,
                      progress: bool = False, coupling: str = "one-way",
                      fill_cache_dir=None) -> ForceHistory:
        """Options: ``settings`` (DumpSettings or dict of its fields), ``out_dir`` (results
        and checkpoints; resumes), ``progress`` (rich display), ``fill_cache_dir`` (the
        settled fill shared between runs); ``coupling`` two-way is
        refused here (an :class:`~hislo.errors.InputError`: it needs the study layer)."""
        from hislo.errors import InputError

        if coupling == "two-way" or dump_settings(settings).coupling == "two-way":
            raise InputError("dem option coupling", "two-way", "'one-way' in compute_force",
                             "the two-way run returns the truck's response with the force "
                             "and needs the truck's model: run it as a case (hislo run "
                             "--impact dem --impact-options '{\"coupling\": \"two-way\"}', "
                             "hislo.study.case.run_case)")
        history, _, _ = dem_run(scenario, time_s, settings=settings, out_dir=out_dir,
                                progress=progress, fill_cache_dir=fill_cache_dir)
        return history


def dump_settings(settings=None, coupling: str | None = None):
    """``settings`` (None, a DumpSettings or a dict of its fields) as DumpSettings, with
    ``coupling`` when given (an InputError names a bad field)."""
    from hislo.dumping.settings import DumpSettings
    from hislo.errors import InputError

    if settings is None:
        settings = DumpSettings()
    elif isinstance(settings, dict):
        try:
            settings = DumpSettings(**settings)
        except Exception as exc:  # pydantic ValidationError
            raise InputError("dem option settings", settings, "DumpSettings fields",
                             str(exc).splitlines()[0]) from exc
    return settings if coupling is None else settings.model_copy(update={"coupling": coupling})


def dem_run(scenario, time_s: np.ndarray, *, settings=None, out_dir=None,
            progress: bool = False, coupled_body=None, fill_cache_dir=None):
    """The DEM run of the ``dem`` model: (force history, recorded response, body motion).

    The force history is resampled at the rate of ``time_s``, at most one sample per
    ``record_interval_s``. With ``coupled_body`` (a :class:`~hislo.dem.coupled.CoupledMotion`
    of the body, e.g. :func:`hislo.vibration.coupled.truck_body_for`) the run is two-way:
    the response is ``DumpResult.response`` (on the DEM's record grid; no mass schedule:
    the rock reaches the truck through the contacts) and the third value (the coupled
    body as it ended the run, the rock at rest on it as a
    :class:`~hislo.dem.coupled.RestingLoad`) carries the truck on after the run
    (:class:`hislo.vibration.carry.CarriedTail`). One-way: (history, None, None).
    """
    from hislo.dumping.runner import run_dumping

    settings = dump_settings(settings, None if coupled_body is None else "two-way")
    res = run_dumping(scenario, settings, out_dir, progress=progress, coupled_body=coupled_body,
                      fill_cache_dir=fill_cache_dir)
    rate = (len(time_s) - 1) / (time_s[-1] - time_s[0]) if len(time_s) > 1 else 1000.0
    history = res.history.resample(min(rate, 1.0 / settings.record_interval_s))
    final = (res.geometry.body_motion, res.resting_load) if coupled_body is not None else None
    return history, res.response, final
