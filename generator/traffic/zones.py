"""Junction zones: a disk around a node of degree >= 3. Every movement through it (a connector, a
pedestrian crossing, the ego's own path) is reserved before an actor enters and released when it has
left; a reservation is granted only if no movement reserved by another actor conflicts with it
geometrically. A zone with traffic lights gives green to one approach group (axis) at a time."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from generator.traffic.geometry import min_dist
from generator.traffic.params import CONFLICT_PED_M, CONFLICT_VEH_M, SIGNAL


@dataclass
class Zone:
    node: int
    centre: np.ndarray
    radius: float
    signal: bool
    movements: list = field(default_factory=list)   # (polyline, origin lane, is_ped, group)
    conflict: np.ndarray | None = None
    held: dict = field(default_factory=dict)        # movement -> set of agent ids
    offset_s: float = 0.0
    approach_group: dict = field(default_factory=dict)  # incoming lane/edge key -> 0/1

    def add_movement(self, poly, origin, is_ped, group) -> int:
        self.movements.append((poly, origin, is_ped, group))
        self.conflict = None
        return len(self.movements) - 1

    def build_conflicts(self) -> None:
        n = len(self.movements)
        c = np.zeros((n, n), bool)
        for i in range(n):
            pi, oi, ped_i, _ = self.movements[i]
            for j in range(i + 1, n):
                pj, oj, ped_j, _ = self.movements[j]
                if ped_i and ped_j:
                    continue
                if oi >= 0 and oi == oj and not (ped_i or ped_j):
                    continue            # same incoming lane: car following keeps them apart
                thr = CONFLICT_PED_M if (ped_i or ped_j) else CONFLICT_VEH_M
                if min_dist(pi[::2], pj[::2]) < thr:
                    c[i, j] = c[j, i] = True
        self.conflict = c

    def green(self, group: int, t: float) -> bool:
        if not self.signal or group < 0:
            return True
        cyc = 2 * (SIGNAL["green_s"] + SIGNAL["all_red_s"])
        ph = (t + self.offset_s) % cyc
        half = SIGNAL["green_s"] + SIGNAL["all_red_s"]
        g = 0 if ph < half else 1
        return g == group and (ph % half) < SIGNAL["green_s"]

    def can_reserve(self, m: int, agent: int) -> bool:
        if self.conflict is None:
            self.build_conflicts()
        for h, who in self.held.items():
            if who and (who - {agent}) and self.conflict[m, h]:
                return False
        return True

    def reserve(self, m: int, agent: int) -> None:
        self.held.setdefault(m, set()).add(agent)

    def release(self, m: int, agent: int) -> None:
        s = self.held.get(m)
        if s:
            s.discard(agent)
