"""Problem sets of the bench: parameter vectors of one set at one horizon, with their
QPs in every form (:mod:`.qps`) built on demand, and the generated folders of ours."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from mpcgen import build, codegen
from mpcgen.problem import ProblemSpec

from .qps import QP, QPBuilder


def problem_folder(spec: ProblemSpec) -> Path:
    """The generated folder of ``spec`` in the build cache (generated once)."""
    folder = build.cache_dir() / f"{spec.name}-{codegen.problem_hash(spec)}"
    if not (folder / "manifest.json").exists():
        codegen.generate(spec, folder)
    return folder


class ProblemSet:
    """Parameter vectors of one set at one horizon, with their QPs built on demand."""

    def __init__(self, name: str, spec: ProblemSpec, params: np.ndarray, label: str) -> None:
        self.name = name
        self.spec = spec
        self.params = np.ascontiguousarray(params, dtype=np.float64)  # (M, NP)
        self.label = label
        self.builder = QPBuilder(spec)
        self._cache: dict[tuple[str, int], QP] = {}

    def __len__(self) -> int:
        return self.params.shape[0]

    def qp(self, form: str, i: int) -> QP:
        key = (form, i)
        if key not in self._cache:
            p = self.params[i]
            if form == "full":
                q = self.builder.full(p)
            elif form == "reduced":
                q = self.builder.reduced(p, self.qp("full", i))
            elif form == "sparse":
                q = self.builder.sparse(p)
            elif form == "sparse_reduced":
                q = self.builder.sparse_reduced(p, self.qp("sparse", i))
            else:
                raise ValueError(form)
            self._cache[key] = q
        return self._cache[key]

    def drop_qps(self) -> None:
        self._cache.clear()


def error_stats(u: np.ndarray, u_ref: np.ndarray) -> dict:
    """Max |U - U_ref| (N) over problems and entries, the relative error
    max |dU| / max(1, |U_ref|_inf) and the worst problem with both solutions."""
    u = np.atleast_2d(np.asarray(u, dtype=float))
    u_ref = np.atleast_2d(np.asarray(u_ref, dtype=float))[: u.shape[0]]
    diff = np.abs(u - u_ref).max(axis=1)
    rel = diff / np.maximum(1.0, np.abs(u_ref).max(axis=1))
    worst = int(np.argmax(diff))
    return {"err_max_N": float(diff.max()), "err_median_N": float(np.median(diff)), "err_rel_max": float(rel.max()),
            "worst": {"problem": worst, "u": u[worst].tolist(), "u_ref": u_ref[worst].tolist()}}


def time_stats(t: np.ndarray) -> dict:
    t = np.asarray(t, dtype=float)
    return {"median_us": float(np.median(t)), "p99_us": float(np.percentile(t, 99)), "max_us": float(t.max()),
            "mean_us": float(t.mean())}
