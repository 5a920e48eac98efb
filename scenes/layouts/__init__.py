"""Town layouts: the road network, its geometry and furniture, and the ego route.

Each layout function has the signature
    layout(p, rng, obj_rng, route_rng, mb, min_route_length_m) -> (RoadGraph, Route, info)
where `p` is a resolved preset, `rng` draws the layout (block sizes, curves), `obj_rng` the objects
(buildings, trees, cars) and `route_rng` the route. `info` carries what `surroundings` and
`build_world` need: "extent", "route_length_m", "ids" (the next instance ids), "parked_cars" (one
`scenes.world.ParkedCar` per parked car, by instance id), "params" (for vogen.yaml) and, for the
highway, "hill_band".

- `common`: instance ids, routes, surfaces and curbs, road markings (used by every layout);
- `grid` (town), `curved` (suburb, with `freeform`: helpers of roads that are not a grid), `highway`;
- `surroundings`: terrain, the town's far ring of buildings, hills.
"""
from __future__ import annotations

from scenes.layouts.curved import curved
from scenes.layouts.grid import grid
from scenes.layouts.highway import highway
from scenes.layouts.surroundings import surroundings

__all__ = ["curved", "grid", "highway", "surroundings"]
