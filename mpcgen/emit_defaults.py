"""The problem's defaults as C macros of its public header (issue #11, item 4).

The runtime's ``mpc_init`` starts from these (``runtime/mpc_runtime.c``), so a go1 problem
starts with go1's mass and inertia, not the Mini Cheetah's. The values are the spec's own
(:class:`mpcgen.problem.ProblemSpec`: mass, inertia, mu, f_max, weights, alpha, dt,
gravity, standing height), written with ``repr`` so that C reads back the very same
doubles and regenerating gives the same bytes.
"""
from __future__ import annotations

from typing import Iterable

from .problem import ProblemSpec

#: Longest line the block writes (the generated folder stays within 100 columns).
MAX_COLUMNS = 100


def c_double(value: float) -> str:
    """``value`` as a C double literal that parses back to the same double.

    Python's ``repr`` is the shortest string that round-trips (``0.07``, ``4e-05``,
    ``9.0``; always with a point or an exponent), and each such string is also a valid C
    floating constant; negative values
    are parenthesised so that the macro expands safely in any expression.
    """
    text = repr(float(value))
    if text in ("inf", "-inf", "nan"):
        raise ValueError(f"a default must be finite, got {value!r}")
    return f"({text})" if text.startswith("-") else text


def _initialiser(name: str, values: Iterable[float]) -> list[str]:
    """``#define name {v0, v1, ...}``, continued over lines within MAX_COLUMNS."""
    items = [c_double(v) for v in values]
    head = f"#define {name} {{"
    one_line = head + ", ".join(items) + "}"
    if len(one_line) <= MAX_COLUMNS:
        return [one_line]
    lines, current = [head + " \\"], "    "
    for i, item in enumerate(items):
        piece = item + ("," if i + 1 < len(items) else "}")
        if len(current) + len(piece) + 3 > MAX_COLUMNS and current.strip():
            lines.append(current.rstrip() + " \\")
            current = "    "
        current += piece + " "
    lines.append(current.rstrip())
    return lines


def defaults_block(spec: ProblemSpec, prefix_upper: str) -> str:
    """C macro lines ``<prefix_upper>_DEFAULT_*`` with the problem's defaults, each with a
    doc comment, in a fixed order; ends with a newline. ``prefix_upper`` is the problem's
    macro prefix (``spec.name.upper()`` in the generated header)."""
    up = prefix_upper
    inertia = [v for row in spec.inertia for v in row]
    scalars = [
        ("MASS", spec.mass, "body mass [kg]"),
        ("MU", spec.mu, "friction coefficient"),
        ("F_MAX", spec.f_max, "force limit on fz of a stance foot [N]"),
        ("ALPHA", spec.alpha, "input weight (force regularisation)"),
        ("GRAVITY", spec.gravity, "gravity magnitude [m/s^2]"),
        ("DT", spec.dt, "MPC step [s]"),
        ("STANDING_HEIGHT", spec.standing_height, "CoM height when standing [m] (reference)"),
    ]
    lines = [
        "/** 1: this header carries the problem's defaults (mpc_init starts from them). */",
        f"#define {up}_HAS_DEFAULTS 1",
    ]
    for name, value, doc in scalars:
        lines.append(f"/** Default {doc}. */")
        lines.append(f"#define {up}_DEFAULT_{name} {c_double(value)}")
    lines.append("/** Default body inertia about the CoM, body frame, row-major 3 x 3 [kg m^2]. */")
    lines += _initialiser(f"{up}_DEFAULT_INERTIA", inertia)
    lines.append("/** Default state weights (12): roll, pitch, yaw, p (3), w (3), v (3). */")
    lines += _initialiser(f"{up}_DEFAULT_WEIGHTS", spec.weights)
    too_long = [line for line in lines if len(line) > MAX_COLUMNS]
    if too_long:
        raise ValueError(f"defaults block line over {MAX_COLUMNS} columns: {too_long[0]!r}")
    return "\n".join(lines) + "\n"
