"""MIT OffsetDurationGait contact tables (FORMULATION.md), for building cases in Python.

The C runtime has its own scheduler; tests check the two agree.
"""
from __future__ import annotations

import dataclasses

import numpy as np


@dataclasses.dataclass(frozen=True)
class Gait:
    """A periodic gait: ``segments`` per cycle, per-leg offsets and stance durations."""

    name: str
    segments: int
    offsets: tuple[int, int, int, int]  # FR, FL, HR, HL
    durations: tuple[int, int, int, int]

    def table(self, horizon: int, segment: int = 0) -> np.ndarray:
        """Contact table (horizon x 4, 1 = stance) starting at the current segment."""
        out = np.zeros((horizon, 4), dtype=int)
        for i in range(horizon):
            for leg in range(4):
                k = ((segment + i + 1) % self.segments - self.offsets[leg]) % self.segments
                out[i, leg] = int(k < self.durations[leg])
        return out


GAITS: dict[str, Gait] = {
    g.name: g
    for g in (
        Gait("trotting", 10, (0, 5, 5, 0), (5, 5, 5, 5)),
        Gait("trot_running", 10, (0, 5, 5, 0), (4, 4, 4, 4)),
        Gait("bounding", 10, (5, 5, 0, 0), (4, 4, 4, 4)),
        Gait("pronking", 10, (0, 0, 0, 0), (4, 4, 4, 4)),
        Gait("pacing", 10, (5, 0, 5, 0), (5, 5, 5, 5)),
        Gait("galloping", 10, (0, 2, 7, 9), (4, 4, 4, 4)),
        Gait("walking", 10, (0, 3, 5, 8), (5, 5, 5, 5)),
        Gait("standing", 10, (0, 0, 0, 0), (10, 10, 10, 10)),
    )
}
