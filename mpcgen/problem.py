"""The MPC problem a generated solver is specialised to: generation-time choices and the
runtime parameter layout.

A :class:`ProblemSpec` fixes what code generation bakes in (horizon, discretization, how
foot positions enter, scalar type, solver). Everything else (state, feet, reference,
contacts, robot and cost parameters) is a runtime parameter, packed into one flat vector
whose layout :class:`ParamLayout` describes (row-major arrays, in the order below).
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
import re
from typing import Iterator

import numpy as np

from ._version import __version__

NX = 13  #: state size [roll, pitch, yaw, p(3), w_world(3), v_world(3), g]
NU_STEP = 12  #: inputs per step: 4 feet x 3 force components, leg-major
N_LEGS = 4
LEG_NAMES = ("FR", "FL", "HR", "HL")
ROWS_PER_FOOT = 5  #: friction pyramid (4) and the fz bound (1)

#: MIT ConvexMPCLocomotion defaults (Mini Cheetah).
MIT_WEIGHTS = (0.25, 0.25, 10.0, 2.0, 2.0, 50.0, 0.0, 0.0, 0.3, 0.2, 0.2, 0.1)
MIT_ALPHA = 4e-5
MIT_MASS = 9.0
MIT_INERTIA = ((0.07, 0.0, 0.0), (0.0, 0.26, 0.0), (0.0, 0.0, 0.242))
MIT_MU = 0.4
MIT_F_MAX = 120.0
MIT_DT = 0.026
MIT_HORIZON = 10
#: The robot of a ProblemSpec, ``mpcgen generate`` / ``demo`` and a simulation when none is named.
DEFAULT_ROBOT = "mini_cheetah"


class Discretization(str, enum.Enum):
    """How the continuous single-rigid-body model is discretized."""

    ZOH = "zoh"  #: exact zero-order hold (closed form of expm, MIT)
    EULER = "euler"  #: forward Euler


class FeetMode(str, enum.Enum):
    """How foot positions enter the dynamics over the horizon."""

    FIXED = "fixed"  #: one r (4 x 3) for the whole horizon (MIT)
    PER_STEP = "per_step"  #: r given per step (N x 4 x 3): predicted footholds


class Scalar(str, enum.Enum):
    """Floating-point type of the generated C."""

    DOUBLE = "double"
    FLOAT = "float"


class SolverKind(str, enum.Enum):
    """Embedded QP solver emitted with the problem."""

    EXACT = "exact"  #: dual active set on the reduced condensed QP
    ADMM = "admm"  #: OSQP-style ADMM on the reduced condensed QP


class Factorization(str, enum.Enum):
    """How the exact solver factorises the reduced QP's Hessian H."""

    RICCATI = "riccati"  #: stage-wise Riccati recursion, O(N); H is never formed
    DENSE = "dense"  #: dense Cholesky of the condensed H, O(N^3) (ADMM always uses this)
    AUTO = "auto"  #: the faster of the two at the spec's horizon (:func:`auto_factorization`)


#: The exact solver's factorisation unless a spec asks otherwise.
DEFAULT_FACTORIZATION = Factorization.AUTO

#: Longest horizon at which ``auto`` picks the dense factorisation. Measured side by side
#: (bench harness, whole update, -O2, this repository's trot recording and the random and
#: random-hard sets, warm and cold; docs/FORMULATION.md, "Which factorisation"): dense is
#: 12-29 % faster at N = 4-5, 7-18 % faster on the binding sets and within 5 % on the trot
#: set at N = 6, and stage-wise wins from N = 8 (trot 1.33x).
DENSE_MAX_HORIZON = 6
#: Exact solver, stage-wise builds: the active-set size (guessed or active rows plus rows
#: violated at the unconstrained minimiser) from which a solve switches to the primal-dual
#: active-set phase (``MPCG_EXACT_PDAS_AT`` in the generated config; mpcg_exact.h).
DEFAULT_PDAS_AT = 36
#: Exact solver, PDAS phase: the most unknowns (free force directions) an iteration's
#: restricted problem may have to be solved with a dense factor instead of a Riccati one
#: (``MPCG_EXACT_PDAS_DENSE_NY``; mpcg_exact.h). Measured (callgrind, the bench's sets,
#: whole update): 16 against 20, 24 and 32, which cost more on the go1 trot's worst ticks,
#: where the dense factor of 17-32 unknowns costs more than the Riccati one.
DEFAULT_PDAS_DENSE = 16


def auto_factorization(horizon: int) -> Factorization:
    """The exact solver's faster factorisation at ``horizon``: dense up to
    :data:`DENSE_MAX_HORIZON`, stage-wise (Riccati) beyond."""
    return Factorization.DENSE if horizon <= DENSE_MAX_HORIZON else Factorization.RICCATI


@dataclasses.dataclass(frozen=True)
class ParamLayout:
    """Ordered (name, shape) entries of the flat runtime parameter vector."""

    entries: tuple[tuple[str, tuple[int, ...]], ...]

    def __iter__(self) -> Iterator[tuple[str, tuple[int, ...]]]:
        return iter(self.entries)

    @property
    def size(self) -> int:
        return sum(int(np.prod(shape)) for _, shape in self.entries)

    def offsets(self) -> dict[str, tuple[int, tuple[int, ...]]]:
        """Map each name to (offset, shape)."""
        out: dict[str, tuple[int, tuple[int, ...]]] = {}
        off = 0
        for name, shape in self.entries:
            out[name] = (off, shape)
            off += int(np.prod(shape))
        return out

    def pack(self, values: dict[str, object]) -> np.ndarray:
        """Flatten named arrays (row-major) into one parameter vector."""
        p = np.empty(self.size)
        for name, (off, shape) in self.offsets().items():
            if name not in values:
                raise KeyError(f"missing parameter '{name}'")
            a = np.asarray(values[name], dtype=float)
            if a.shape != shape:
                raise ValueError(f"parameter '{name}' has shape {a.shape}, expected {shape}")
            p[off : off + a.size] = a.ravel()
        return p

    def unpack(self, p: np.ndarray) -> dict[str, np.ndarray]:
        """Split a parameter vector into named arrays."""
        p = np.asarray(p, dtype=float).ravel()
        if p.size != self.size:
            raise ValueError(f"parameter vector has {p.size} entries, expected {self.size}")
        return {
            name: p[off : off + int(np.prod(shape))].reshape(shape)
            for name, (off, shape) in self.offsets().items()
        }


_IDENT = re.compile(r"^[a-z][a-z0-9_]*$")
#: Longest problem name: every C symbol of the folder is the name plus a suffix of up to
#: ~30 characters, and 64 keeps those within what any C toolchain treats as significant.
MAX_NAME_LENGTH = 64
#: Prefixes a problem name may not take: the runtime's symbols (``mpc_*``), CasADi's
#: helpers in the generated code (``casadi_*``) and the solver templates' (``mpcg_*``).
RESERVED_PREFIXES = ("mpc", "mpcg", "casadi")


def check_name(name: object) -> str:
    """``name`` if it can prefix a problem's C symbols; ValueError saying why not."""
    if not isinstance(name, str) or not _IDENT.match(name):
        raise ValueError(f"problem name {name!r} must be a lower-case C identifier ([a-z][a-z0-9_]*)")
    if len(name) > MAX_NAME_LENGTH:
        raise ValueError(f"problem name is {len(name)} characters long, at most {MAX_NAME_LENGTH} allowed")
    for pre in RESERVED_PREFIXES:
        if name == pre or name.startswith(pre + "_"):
            raise ValueError(f"problem name '{name}' is reserved: '{pre}' and '{pre}_*' are the "
                             + {"mpc": "C runtime's", "mpcg": "solver templates'", "casadi": "CasADi code's"}[pre]
                             + " symbols (choose another name, e.g. 'my_" + name + "')")
    return name


#: Longest horizon the generator accepts. The emitted code's memory is static and sized for
#: the worst case, so it grows as N^2: the exact solver's workspace is about 1.5 (12 N)^2
#: reals (its W rows and R), 280 MB in double at N = 400 (measured), 430 MB at 500 and
#: 1.7 GB at 1000, near the 2 GB a static object can take without a large code model. MPC
#: horizons are 5-50 steps.
MAX_HORIZON = 500


def check_horizon(horizon: object) -> int:
    """``horizon`` if it is an integer 1..:data:`MAX_HORIZON` (not a bool); ValueError otherwise."""
    if isinstance(horizon, bool) or not isinstance(horizon, int) or horizon < 1:
        raise ValueError(f"horizon must be a positive integer, got {horizon!r}")
    if horizon > MAX_HORIZON:
        raise ValueError(f"horizon must be at most {MAX_HORIZON} (the generated workspace grows as N^2: "
                         f"about {1.5 * (12 * horizon) ** 2 * 8 / 1e9:.1f} GB at {horizon}), got {horizon}")
    return horizon


def _check_positive(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a finite positive number, got {value!r}")


@dataclasses.dataclass(frozen=True)
class ProblemSpec:
    """Generation-time description of one MPC problem.

    ``dt`` and the robot/cost values are only defaults written into the manifest and
    used by the CLI; the generated code takes them as runtime parameters.
    """

    name: str  #: C prefix and folder name, e.g. "mini_cheetah_n10"
    horizon: int = MIT_HORIZON
    discretization: Discretization = Discretization.ZOH
    feet: FeetMode = FeetMode.FIXED
    scalar: Scalar = Scalar.DOUBLE
    solver: SolverKind = SolverKind.EXACT
    #: exact solver only; None or AUTO: by horizon (:func:`auto_factorization`), resolved
    #: here, so a built spec holds RICCATI or DENSE. ADMM is always dense.
    factorization: Factorization | None = None
    robot: str = DEFAULT_ROBOT
    dt: float = MIT_DT
    mass: float = MIT_MASS
    inertia: tuple[tuple[float, float, float], ...] = MIT_INERTIA
    mu: float = MIT_MU
    f_max: float = MIT_F_MAX
    gravity: float = 9.81
    weights: tuple[float, ...] = MIT_WEIGHTS
    alpha: float = MIT_ALPHA
    standing_height: float = 0.29
    #: also emit ``*_qp_data.c``: the full condensed and sparse QP as CasADi C functions
    #: (for users' own solvers and for tests; the MPC update never calls them)
    export_full_qp: bool = False
    #: exact solver: rows of W = H^-1 N_A its workspace keeps (the first active rows; products
    #: with the others cost one more solve with H each). None: every row (the fastest);
    #: 0: none (the least RAM, as the Cortex-M builds use).
    exact_w_rows: int | None = None
    #: exact solver, stage-wise builds: active-set size that switches a solve to the
    #: primal-dual active-set phase (one Riccati or small dense factorisation per iteration, no
    #: H^-1 row per active row). None: DEFAULT_PDAS_AT; 0: never (its workspace, 65.0 KB in
    #: double at N = 10, is left out: the Cortex-M builds).
    exact_pdas_at: int | None = None
    #: exact solver, PDAS phase: iterations whose restricted problem has at most this many
    #: unknowns factor it densely (O(ny^3), no 12-state Riccati sweep). None:
    #: DEFAULT_PDAS_DENSE; 0: never (and no workspace for it).
    exact_pdas_dense: int | None = None

    def __post_init__(self) -> None:
        check_horizon(self.horizon)
        check_name(self.name)
        for field in ("dt", "mass", "mu", "f_max", "gravity", "alpha", "standing_height"):
            _check_positive(field, getattr(self, field))
        if len(self.weights) != 12:
            raise ValueError("weights must have 12 entries")
        if not all(math.isfinite(float(w)) and float(w) >= 0 for w in self.weights):
            raise ValueError(f"weights must be finite and non-negative, got {self.weights!r}")
        if not all(math.isfinite(float(v)) for row in self.inertia for v in row):
            raise ValueError(f"inertia must be finite, got {self.inertia!r}")
        object.__setattr__(self, "discretization", Discretization(self.discretization))
        object.__setattr__(self, "feet", FeetMode(self.feet))
        object.__setattr__(self, "scalar", Scalar(self.scalar))
        object.__setattr__(self, "solver", SolverKind(self.solver))
        # ADMM always factorises H + sigma I + rho A'A densely (so dataclasses.replace of an
        # exact spec with solver="admm" stays valid); the CLI rejects asking for both.
        fact = Factorization(DEFAULT_FACTORIZATION if self.factorization is None else self.factorization)
        if self.solver is SolverKind.ADMM:
            fact = Factorization.DENSE
        elif fact is Factorization.AUTO:
            fact = auto_factorization(self.horizon)
        object.__setattr__(self, "factorization", fact)
        if self.exact_w_rows is not None:
            w = self.exact_w_rows
            if isinstance(w, bool) or not isinstance(w, int) or not 0 <= w <= self.nu:
                raise ValueError(f"exact_w_rows must be an integer in 0..{self.nu} (12 N), got {w!r}")
        if self.exact_pdas_at is not None:
            a = self.exact_pdas_at
            if isinstance(a, bool) or not isinstance(a, int) or a < 0:
                raise ValueError(f"exact_pdas_at must be a non-negative integer, got {a!r}")
        if self.exact_pdas_dense is not None:
            d = self.exact_pdas_dense
            if isinstance(d, bool) or not isinstance(d, int) or not 0 <= d <= self.nu:
                raise ValueError(f"exact_pdas_dense must be an integer in 0..{self.nu} (12 N), got {d!r}")
        object.__setattr__(self, "inertia", tuple(tuple(float(v) for v in row) for row in self.inertia))
        object.__setattr__(self, "weights", tuple(float(w) for w in self.weights))

    # Dimensions ---------------------------------------------------------------
    @property
    def w_rows(self) -> int | None:
        """Rows of W the exact solver keeps (``exact_w_rows``, None meaning all: 12 N);
        None for ADMM."""
        if self.solver is not SolverKind.EXACT:
            return None
        return self.nu if self.exact_w_rows is None else self.exact_w_rows

    @property
    def pdas_at(self) -> int | None:
        """When the exact stage-wise solver switches to its PDAS phase (``exact_pdas_at``,
        None meaning DEFAULT_PDAS_AT; 0: never); None where there is no such phase (ADMM,
        dense factorisation)."""
        if self.solver is not SolverKind.EXACT or self.factorization is not Factorization.RICCATI:
            return None
        return DEFAULT_PDAS_AT if self.exact_pdas_at is None else self.exact_pdas_at

    @property
    def pdas_dense(self) -> int | None:
        """The PDAS phase's dense limit (``exact_pdas_dense``, None meaning
        DEFAULT_PDAS_DENSE; 0: never); None where there is no PDAS phase."""
        if not self.pdas_at:
            return None
        return DEFAULT_PDAS_DENSE if self.exact_pdas_dense is None else self.exact_pdas_dense

    @property
    def nu(self) -> int:
        """Number of condensed QP variables (12 N)."""
        return NU_STEP * self.horizon

    @property
    def nc(self) -> int:
        """Number of constraint rows (20 N)."""
        return ROWS_PER_FOOT * N_LEGS * self.horizon

    @property
    def n_feet_sets(self) -> int:
        """How many foot-position sets the parameters hold (1 or N)."""
        return self.horizon if self.feet is FeetMode.PER_STEP else 1

    @property
    def layout(self) -> ParamLayout:
        n = self.horizon
        feet_shape = (n, N_LEGS, 3) if self.feet is FeetMode.PER_STEP else (N_LEGS, 3)
        return ParamLayout(
            (
                ("position", (3,)),  # CoM position, world [m]
                ("velocity", (3,)),  # CoM velocity, world [m/s]
                ("quaternion", (4,)),  # body orientation w, x, y, z (body to world)
                ("angular_velocity", (3,)),  # world frame [rad/s]
                ("feet", feet_shape),  # foot minus CoM, world, [step][leg][axis]
                ("reference", (n, 12)),  # target states of steps 1..N
                ("contacts", (n, N_LEGS)),  # 1 = stance, steps 0..N-1
                ("mass", (1,)),
                ("inertia", (3, 3)),  # body frame, about the CoM
                ("mu", (1,)),
                ("f_max", (1,)),
                ("weights", (12,)),
                ("alpha", (1,)),
                ("gravity", (1,)),  # |g| [m/s^2]; the state's g entry is -gravity
                ("dt", (1,)),
            )
        )

    def default_values(self) -> dict[str, object]:
        """Robot and cost defaults of this problem (no state, feet, reference or gait)."""
        return {
            "mass": [self.mass],
            "inertia": self.inertia,
            "mu": [self.mu],
            "f_max": [self.f_max],
            "weights": self.weights,
            "alpha": [self.alpha],
            "gravity": [self.gravity],
            "dt": [self.dt],
        }

    def options(self) -> dict[str, object]:
        """The generation-time options, as written into the manifest."""
        return {
            "horizon": self.horizon,
            "discretization": self.discretization.value,
            "feet": self.feet.value,
            "scalar": self.scalar.value,
            "solver": self.solver.value,
            "factorization": self.factorization.value,
            "export_full_qp": bool(self.export_full_qp),
            "exact_w_rows": self.w_rows,
            "exact_pdas_at": self.pdas_at,
            "exact_pdas_dense": self.pdas_dense,
        }

    def options_hash(self) -> str:
        """Hash of the name and generation-time options (codegen.problem_hash adds the sources)."""
        blob = json.dumps(
            {"mpcgen": __version__, "name": self.name, "options": self.options()},
            sort_keys=True,
        )
        return hashlib.sha256(blob.encode()).hexdigest()[:16]
