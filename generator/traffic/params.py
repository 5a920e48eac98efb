"""The traffic model's numbers (density, vehicle mix, IDM, junctions, signals) and its one error type.
Every other module of the package imports from here; this one imports nothing of the package."""
from __future__ import annotations

from generator.errors import UserError


# Density: actors at --traffic 100 per preset (scaled linearly); clamped by what the graph holds.
PRESET_DEFAULT_TRAFFIC = {"town": 40.0, "suburb": 25.0, "highway": 30.0}
FULL_DENSITY = {"vehicles": 70, "pedestrians": 60}
VEHICLE_MIX = (("car", 0.76), ("van", 0.12), ("truck", 0.07), ("bicycle", 0.05))
BICYCLE_MAX_LIMIT_MPS = 20.0   # no cyclists on roads faster than this (highways)

IDM = {"a_max": 1.4, "b_comf": 2.0, "T": 1.3, "s0": 2.5, "delta": 4.0, "b_max": 8.0}
A_LAT = 2.2                  # m/s^2 in connectors
COMMIT_EXTRA_M = 6.0         # an actor commits to a zone entry within its braking distance + this
ZONE_EXTRA_M = 4.7           # zone radius = centre-to-curb + this (stop line before the crosswalk)
CONFLICT_VEH_M = 3.0         # two vehicle movements conflict when their paths come closer than this
CONFLICT_PED_M = 2.2
SIGNAL = {"green_s": 18.0, "all_red_s": 2.5, "share": 0.4}   # share of 4-way junctions with lights
PED_SPEED = (1.1, 1.6)


class TrafficInputError(UserError, ValueError):
    """Traffic cannot be made for this world (one line; a UserError, so `vogen` exits with status 2)."""
