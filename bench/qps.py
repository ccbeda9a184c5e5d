"""The QP of one MPC parameter vector in every form the bench's solvers take.

All forms come from the CasADi functions compiled into the problem's own library
(``<name>_qp`` and ``<name>_sparse_qp``, the same functions ``mpcgen.condense`` builds),
so every solver sees identical data:

- ``full``: the condensed QP, 12 N forces, 20 N friction rows (swing feet bounded to 0).
- ``reduced``: MIT's reduced QP, the forces of stance feet only (rows 5 k .. 5 k + 4 of
  each stance foot k), :func:`mpcgen.reference.reduce_swing`.
- ``sparse``: states kept as variables, stage-ordered as HPIPM wants it:
  w = [u_0, x_1, u_1, x_2, ..., u_{N-1}, x_N], rows [dyn_0, fric_0, dyn_1, fric_1, ...]
  with dyn_k: A_d x_k + B_d u_k - x_{k+1} = 0 (x_0 moved to the bounds).
  ``sparse_reduced`` drops the swing-foot forces and their rows from it.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from mpcgen.binding_casadi import CasadiFunctions  # noqa: F401  (re-exported below if present)
