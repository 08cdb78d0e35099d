"""Minimum safe clearance between the opening dipper door and the truck body.

The bottom door, hinged at the back of the dipper, swings down when it opens; its tip sweeps
an arc of radius ``door_length_m`` about the hinge. For the door not to strike the body, the
lowest point of that swept envelope must stay at least ``clearance_margin_m`` above the rim:

    D_min = L·sin(min(θ_open, π/2)) − L·sin(θ_closed) + margin       (clearance, m)
    H_t,min = D_min + C                                               (dumping height, m)

With the catalogue's (estimated, unverified) P&H 4100XPC door this gives D_min ≈ 2.56 m,
i.e. H_t ≈ 4.89 m into a CAT 793D, against the thesis's 2.57 m / 4.90 m.
"""

from __future__ import annotations

from hislo.errors import ClearanceError


def minimum_clearance_m(shovel) -> float:
    """D_min: smallest safe door-tip height above the body rim [m] for ``shovel``."""
    return shovel.door_drop_m() + shovel.clearance_margin_m


def minimum_dump_height_m(shovel, truck) -> float:
    """H_t,min = D_min + C: smallest safe dumping height above the body floor [m]."""
    return minimum_clearance_m(shovel) + truck.body_depth_m


def check_clearance(scenario) -> None:
    """Raise :class:`ClearanceError` if the plan's clearance D is below D_min."""
    d_min = minimum_clearance_m(scenario.shovel)
    d = scenario.clearance_m
    if d < d_min - 1e-9:
        ht_min = d_min + scenario.truck.body_depth_m
        raise ClearanceError(
            f"plan.dump_height_m = {scenario.dump_height_m:.3f} m puts the dipper door tip "
            f"{d:.3f} m above the rim of the {scenario.truck.name} (clearance D); the opening "
            f"door of the {scenario.shovel.name} sweeps {scenario.shovel.door_drop_m():.3f} m "
            f"below its closed tip and needs {scenario.shovel.clearance_margin_m:.3f} m margin, "
            f"so D must be >= {d_min:.3f} m (dump_height_m >= {ht_min:.3f} m): raise the dipper "
            f"by {d_min - d:.3f} m, or set plan.check_clearance = false to study it anyway")
