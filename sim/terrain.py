"""Ground the robot walks on: ``flat``, ``slope:DEG``, ``step:HEIGHT``, ``rough:AMPLITUDE``.

Every non-flat ground is one MuJoCo height field (``hfield`` geom) laid along the
walking direction (+x from the start), sampled every ``CELL_X`` m in x and ``CELL_Y``
m in y, over a plane floor a millimetre below its lowest point:

* ``slope:DEG``: flat for ``FLAT_START`` m, a ramp up at DEG degrees for ``RAMP_LENGTH``
  m (horizontal), a plateau of ``PLATEAU_LENGTH`` m, the same ramp down, flat after.
* ``step:HEIGHT``: flat for ``FLAT_START`` m, a block HEIGHT m high (negative: a pit)
  ``PLATEAU_LENGTH`` m long with vertical edges (one 1 cm cell), flat after: a step up
  and a step down.
* ``rough:AMPLITUDE``: uniform random heights in [-A, +A] on a 10 cm grid
  (``ROUGH_CELL``), interpolated bilinearly, from ``FLAT_START / 2`` m on (the robot
  stands up on flat ground); seed fixed so every run sees the same ground.

The controller is never told the terrain (it walks blind); :meth:`Terrain.height_at`
is used only by the log (ground height under the base, for falls and height error).
"""
from __future__ import annotations

import dataclasses
import enum

import numpy as np

__all__ = ["Terrain", "TerrainKind"]

FLAT_START = 1.0  # m of flat ground before the feature
RAMP_LENGTH = 1.5  # m, horizontal length of each ramp
PLATEAU_LENGTH = 1.5  # m
ROUGH_CELL = 0.1  # m, grid of the random heights
X_RANGE = (-2.0, 14.0)  # m, extent of the height field along x
Y_HALF = 2.0  # m, half width of the height field
CELL_X = 0.01  # m
CELL_Y = 0.05  # m
ROUGH_SEED = 7


class TerrainKind(enum.Enum):
    FLAT = "flat"
    SLOPE = "slope"
    STEP = "step"
    ROUGH = "rough"


@dataclasses.dataclass(frozen=True)
class Terrain:
    """A ground shape: ``kind`` and its one number (degrees, metres of step height or of
    rough amplitude)."""

    kind: TerrainKind = TerrainKind.FLAT
    value: float = 0.0

    @classmethod
    def parse(cls, text: str) -> Terrain:
        """``flat``, ``slope:DEG``, ``step:HEIGHT`` or ``rough:AMPLITUDE`` (metres)."""
        name, _, number = text.partition(":")
        try:
            kind = TerrainKind(name.strip())
        except ValueError as exc:
            raise ValueError(f"terrain must be flat|slope:DEG|step:HEIGHT|rough:AMPLITUDE, got {text!r}") from exc
        if kind is TerrainKind.FLAT:
            if number:
                raise ValueError(f"'flat' takes no value, got {text!r}")
            return cls()
        try:
            value = float(number)
        except ValueError as exc:
            raise ValueError(f"terrain {name!r} needs a number, got {text!r}") from exc
        limits = {TerrainKind.SLOPE: 30.0, TerrainKind.STEP: 0.15, TerrainKind.ROUGH: 0.05}
        if not (np.isfinite(value) and abs(value) <= limits[kind] and value != 0.0):
            raise ValueError(f"terrain {name!r} value must be nonzero and at most {limits[kind]} in size, got {value}")
        if kind is TerrainKind.ROUGH and value < 0.0:
            raise ValueError("rough amplitude must be positive")
        return cls(kind=kind, value=value)

    @property
    def label(self) -> str:
        if self.kind is TerrainKind.FLAT:
            return "flat"
        if self.kind is TerrainKind.SLOPE:
            return f"slope {self.value:g} deg"
        if self.kind is TerrainKind.STEP:
            return f"step {100 * self.value:+g} cm"
        return f"rough +-{100 * self.value:g} cm"

    # ---------------------------------------------------------------------------
    def height_at(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        """Ground height [m] at world (x, y) (the same profile the height field samples)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if self.kind is TerrainKind.FLAT:
            return np.zeros(np.broadcast(x, y).shape)
        if self.kind is TerrainKind.SLOPE:
            rise = RAMP_LENGTH * np.tan(np.radians(self.value))
            up = np.clip((x - FLAT_START) / RAMP_LENGTH, 0.0, 1.0)
            down = np.clip((x - FLAT_START - RAMP_LENGTH - PLATEAU_LENGTH) / RAMP_LENGTH, 0.0, 1.0)
            return rise * (up - down) + 0.0 * y
        if self.kind is TerrainKind.STEP:
            on = (x >= FLAT_START) & (x < FLAT_START + PLATEAU_LENGTH)
            return np.where(on, self.value, 0.0) + 0.0 * y
        return self._rough(x, y)

    def _rough_grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        gx = np.arange(X_RANGE[0], X_RANGE[1] + ROUGH_CELL, ROUGH_CELL)
        gy = np.arange(-Y_HALF, Y_HALF + ROUGH_CELL, ROUGH_CELL)
        rng = np.random.default_rng(ROUGH_SEED)
        z = rng.uniform(-self.value, self.value, size=(gy.size, gx.size))
        z[:, gx < 0.5 * FLAT_START] = 0.0
        return gx, gy, z

    def _rough(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        gx, gy, z = self._rough_grid()
        fx = np.clip((x - gx[0]) / ROUGH_CELL, 0.0, gx.size - 1.000001)
        fy = np.clip((y - gy[0]) / ROUGH_CELL, 0.0, gy.size - 1.000001)
        ix, iy = np.floor(fx).astype(int), np.floor(fy).astype(int)
        ax, ay = fx - ix, fy - iy
        return ((1 - ay) * ((1 - ax) * z[iy, ix] + ax * z[iy, ix + 1])
                + ay * ((1 - ax) * z[iy + 1, ix] + ax * z[iy + 1, ix + 1]))

    def samples(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x (ncol,), y (nrow,), heights (nrow, ncol)) of the height field."""
        x = np.linspace(X_RANGE[0], X_RANGE[1], int(round((X_RANGE[1] - X_RANGE[0]) / CELL_X)) + 1)
        y = np.linspace(-Y_HALF, Y_HALF, int(round(2 * Y_HALF / CELL_Y)) + 1)
        return x, y, self.height_at(x[None, :], y[:, None])

    def add_to_spec(self, spec, *, friction: float, material: str | None = None) -> float:
        """Add the height field to a ``mujoco.MjSpec``; returns the height [m] the plane
        floor must be put at (just below the field's lowest point; 0 for flat)."""
        import mujoco

        if self.kind is TerrainKind.FLAT:
            return 0.0
        x, y, h = self.samples()
        lo, hi = float(h.min()), float(h.max())
        span = max(hi - lo, 1e-3)
        spec.add_hfield(name="terrain", size=[0.5 * (x[-1] - x[0]), 0.5 * (y[-1] - y[0]), span, 0.05],
                        nrow=y.size, ncol=x.size, userdata=((h - lo) / span).ravel().tolist())
        kwargs = {"material": material} if material else {}
        spec.worldbody.add_geom(name="terrain", type=mujoco.mjtGeom.mjGEOM_HFIELD, hfieldname="terrain",
                                pos=[0.5 * (x[0] + x[-1]), 0.5 * (y[0] + y[-1]), lo], contype=1, conaffinity=1,
                                friction=[friction, 0.005, 0.0001], **kwargs)
        return lo - 0.001
