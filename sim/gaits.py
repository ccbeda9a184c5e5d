"""Per-gait settings of the simulation: each MIT gait's natural and low speed, and the
few controller / MPC settings a gait needs beyond the trot's.

The gait tables themselves are MIT's (``runtime/mpc_gait.c``, ConvexMPCLocomotion:
offsets / durations in segments of 10 per cycle, legs FR FL HR HL):

============  ==============  ==========  ================================================
gait          offsets         durations   support
============  ==============  ==========  ================================================
trotting      0 5 5 0         5 5 5 5     diagonal pairs, no flight
trot_running  0 5 5 0         4 4 4 4     diagonal pairs, 1 segment of flight twice a cycle
bounding      5 5 0 0         4 4 4 4     front pair / hind pair, flight in between
pronking      0 0 0 0         4 4 4 4     all four, 6 segments of flight
pacing        5 0 5 0         5 5 5 5     right pair / left pair (lateral pairs)
galloping     0 2 7 9         4 4 4 4     FR, FL, (flight), HR, HL; single-leg phases
walking       0 3 5 8         5 5 5 5     two or three feet down
============  ==============  ==========  ================================================

:data:`GAIT_PROFILES` gives each one a natural speed (what ``mpcgen sim --gait X``
runs when no velocity is given) and a low speed (the validation's slow row).
"""
from __future__ import annotations

import dataclasses

__all__ = ["GAIT_PROFILES", "GaitProfile", "gait_profile"]


@dataclasses.dataclass(frozen=True)
class GaitProfile:
    """Commands and gait-specific settings of one gait (Mini Cheetah values; the
    ``go1_*`` speeds where they differ)."""

    natural_vx: float  # m/s, the gait's natural forward speed
    low_vx: float  # m/s, a slow forward speed for the gait
    foot_y: float | None = None  # m, nominal |y| of the footholds (None: the standing feet)
    weight_changes: tuple[tuple[int, float], ...] = ()  # (index, value) over the robot's MPC weights
    mu: float | None = None  # MPC friction coefficient (None: the scenario's)
    go1_natural_vx: float | None = None
    go1_alpha: float | None = None  # MPC force weight on go1 (None: SIM_COST's)
    go1_mu: float | None = None  # MPC friction coefficient on go1 (None: ``mu``)
    go1_foot_y: float | None = None  # m, ``foot_y`` on go1 (None: ``foot_y``)
    go1_weight_changes: tuple[tuple[int, float], ...] = ()  # on go1, after ``weight_changes``


# roll weight 2 and roll-rate weight 0.2 (trot: 0.25, 0): pace and gallop stand on one
# side or one leg for 2-5 segments, and the trot's weak roll weight lets roll build up
_ROLL_STIFF = ((0, 2.0), (6, 0.2))
# pace and gallop also take pitch 3, height 100 and yaw-rate 2 (now both robots' SIM_COST
# values, so no change; they were added for go1 while it had MIT's 0.25, 50, 0.3, which
# let the pace's pitch swing +-25 deg at ~1.2 Hz with vx 0 .. 1.1 m/s, and the gallop's
# pitch reach 42 deg and roll run away at 5 s, after the roll inertia fix,
# mpcgen.sim.simulate.MPC_INERTIA_SCALE)
_STIFF_WEIGHTS = _ROLL_STIFF + ((1, 3.0), (5, 100.0), (8, 2.0))
# go1's pace starts on one lateral pair at the standing feet's |y| 0.126 m, 0.255 m below
# the CoM: a force through the CoM needs |f_y| / f_z = 0.49 > MIT's mu 0.4, so the MPC
# can only stop the roll by lifting off (forces 0, roll 8 deg at 0.1 s, fall at 0.46 s);
# it plans with mu 0.5 (the validation floor's friction is 0.9). Its footholds go to
# |y| 0.05 m (the Mini Cheetah's 0.08): pace 0.5 with 0.08 / 0.07 hops (trunk 5-8 cm
# high, f_max on the pair, vx 0.55 / 0.56 m/s, roll to 40 deg); 0.04-0.06 keeps it at
# vx 0.500, roll 11-14 deg, height error 7 mm; with noise 1, only 0.04-0.05 do
_GO1_PACE_MU = 0.5
_GO1_PACE_FOOT_Y = 0.05
# go1's gallop 2 m/s with roll weight 2 rolls up to 48 deg (the fall limit is 57) and
# falls with noise 1 (7.2 s); roll weight 3 / 4 / 6 / 8 / 10: roll max 25 / 20 / 15 / 16 /
# 11 deg; with noise 1, 4 falls at 9.5 s, 6 and 8 hold (roll 21 / 13 deg; 8 also with seed 3)
_GO1_GALLOP_WEIGHTS = ((0, 8.0),)

GAIT_PROFILES: dict[str, GaitProfile] = {
    "standing": GaitProfile(natural_vx=0.0, low_vx=0.0),
    "trotting": GaitProfile(natural_vx=1.0, low_vx=0.3),
    # go1 at 1.5 m/s: SIM_COST's alpha 1e-5 lets roll grow over the flight phases (37 deg
    # at 3 s, a fall at 3.4 s); 4e-5 (the Mini Cheetah's) damps it
    "trot_running": GaitProfile(natural_vx=2.0, low_vx=0.5, go1_natural_vx=1.5, go1_alpha=4e-5),
    "bounding": GaitProfile(natural_vx=1.5, low_vx=0.5, go1_natural_vx=1.0),
    "pronking": GaitProfile(natural_vx=1.0, low_vx=0.3),
    "pacing": GaitProfile(natural_vx=0.5, low_vx=0.2, foot_y=0.08, weight_changes=_STIFF_WEIGHTS,
                          go1_mu=_GO1_PACE_MU, go1_foot_y=_GO1_PACE_FOOT_Y),
    "galloping": GaitProfile(natural_vx=2.0, low_vx=0.5, foot_y=0.04, weight_changes=_STIFF_WEIGHTS,
                             go1_weight_changes=_GO1_GALLOP_WEIGHTS),
    "walking": GaitProfile(natural_vx=0.5, low_vx=0.2),
}


def gait_profile(gait: str) -> GaitProfile:
    """The profile of runtime gait name ``gait`` (a trot's for unknown names)."""
    return GAIT_PROFILES.get(gait, GAIT_PROFILES["trotting"])
