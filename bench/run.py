"""``mpcgen bench``: ours against general QP solvers on recorded and random MPC problems.

    python -m mpcgen.bench.run [--quick] [--out DIR] [--horizons 5 10 ...]

writes ``DIR/results.json``, ``DIR/README.md`` (tables generated from the JSON) and
``DIR/time_vs_horizon.png``; DIR defaults to the ``bench/`` folder of the source tree.

Problem sets (parameter vectors, :mod:`.record`):
- ``trot``: consecutive MPC problems of the closed-loop 1 m/s Mini Cheetah trot (the
  MuJoCo recording in ``bench/data``, or the single-rigid-body stand-in, labelled),
  recorded at N = 10 and re-horizoned for the other N;
- ``random``: ``mpcgen.cases.random_case`` across gaits (MIT robot and cost numbers).

Ours is timed in C (``bench_update.c``); the others through their Python APIs with
their own internal timers (:mod:`.others`). Accuracy is max |U - U_ref| over the
problems, U_ref from DAQP on the reduced QP, itself cross-checked against ProxQP at
eps_abs 1e-12 on the full QP.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import re
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from mpcgen import __version__, build
from mpcgen.cases import RANDOM_KINDS, random_case
from mpcgen.problem import ProblemSpec

from . import hard, harness, others, record
from .args import HORIZONS, add_arguments
from .sets import ProblemSet, error_stats, problem_folder, time_stats
OURS_VARIANTS = (("exact", "cold"), ("exact", "warm"), ("admm", "cold"), ("admm", "warm"),
                 ("exact_dense", "cold"))
#: ours: solver key -> (spec solver, name suffix, factorization); "exact" is the default
#: (stage-wise Riccati), "exact_dense" the same active set on a dense Cholesky of H
OURS_SPECS = {"exact": ("exact", "", None), "admm": ("admm", "_admm", None),
              "exact_dense": ("exact", "_dense", "dense")}
HEADLINE = "exact/warm/O2"


@dataclasses.dataclass(frozen=True)
class Config:
    """Sizes and budgets of one bench run."""

    name: str
    horizons: tuple[int, ...]
    n_trot: dict[int, int]  # problems of the trot set per N (a prefix of the recording)
    reps: dict[int, int]  # timed repetitions per problem for ours
    random_per_kind: int  # random cases per kind per N
    repeats_cold: int  # fresh solves per problem for the others' cold runs
    budget_s: dict[int, float]  # wall budget of one other-solver variant on the trot set
    budget_random_s: float
    callgrind_cases: int
    opts: tuple[str, ...] = ("O2", "O3native")
    dense_exact: bool = True  # also time the exact solver on a dense Cholesky of H
    callgrind_horizons: tuple[int, ...] = HORIZONS
    min_problems: int = 3  # an other-solver variant solves at least this many before its budget stops it
    hard: hard.HardConfig = hard.HARD_FULL  # the hard-problem section (issue #12)

    def n_for(self, n: int) -> int:
        return self.n_trot.get(n, min(self.n_trot.values()))

    def reps_for(self, n: int) -> int:
        return self.reps.get(n, min(self.reps.values()))

    def budget_for(self, n: int) -> float:
        return self.budget_s.get(n, min(self.budget_s.values()))


FULL = Config(
    name="full", horizons=HORIZONS,
    n_trot={5: 520, 10: 520, 16: 200, 20: 200, 30: 120, 50: 60},
    reps={5: 200, 10: 200, 16: 100, 20: 100, 30: 60, 50: 30},
    random_per_kind=6, repeats_cold=3,
    budget_s={5: 2.5, 10: 8.0, 16: 4.0, 20: 2.5, 30: 2.5, 50: 2.5}, budget_random_s=1.0, callgrind_cases=100,
)
QUICK = Config(
    name="quick", horizons=HORIZONS,
    n_trot={5: 20, 10: 60, 16: 10, 20: 10, 30: 6, 50: 4},
    reps={5: 20, 10: 20, 16: 10, 20: 10, 30: 10, 50: 5},
    random_per_kind=1, repeats_cold=1,
    budget_s={5: 0.25, 10: 0.6, 16: 0.25, 20: 0.25, 30: 0.25, 50: 0.25}, budget_random_s=0.1, callgrind_cases=5,
    callgrind_horizons=(10,), min_problems=1,
    opts=("O2",), dense_exact=False,  # information only: the full run measures both
    hard=hard.HARD_QUICK,
)


class Progress:
    """One status line per step on stderr, with the elapsed time."""

    def __init__(self, enabled: bool = True) -> None:
        self.t0 = time.perf_counter()
        self.enabled = enabled

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def __call__(self, msg: str) -> None:
        if self.enabled:
            s = int(self.elapsed())
            print(f"[bench {s // 60:02d}:{s % 60:02d}] {msg}", file=sys.stderr, flush=True)


# ------------------------------------------------------------------ problems
def trot_set(rec: record.Recording, n: int, count: int) -> ProblemSet:
    spec = record.spec_for(n)
    base = rec.params[:count]
    if n == rec.horizon:
        params = base
    else:
        spec_rec = record.spec_for(rec.horizon)
        params = np.stack([record.rehorizon(p, spec_rec, spec) for p in base])
    return ProblemSet("trot", spec, params, rec.label)


def random_set(n: int, per_kind: int, seed: int = 20240) -> ProblemSet:
    spec = record.spec_for(n)
    rng = np.random.default_rng(seed + n)
    params = []
    for _ in range(per_kind):  # kinds interleaved: a budget-limited prefix sees every kind
        for kind in RANDOM_KINDS:
            while True:
                case = random_case(rng, horizon=n, kind=kind, mit=True)
                if case.values["contacts"].sum() > 0:
                    break
            params.append(case.params(spec))
    return ProblemSet("random", spec, np.stack(params), f"mpcgen.cases.random_case, kinds {', '.join(RANDOM_KINDS)}")


# ------------------------------------------------------------------ statistics
def _ours_entry(r: harness.HarnessResult, u_ref: np.ndarray) -> dict:
    solve = r.median_us - r.build_us
    e = {
        "n_problems": int(r.median_us.size), "reps": r.reps, "mode": r.mode,
        "time_kind": "C harness, CLOCK_MONOTONIC; per problem the median of the repetitions (in passes over the set); "
                     "update = <name>_solve (check + model + condense + QP), build = the same build alone, "
                     "solve = update - build",
        "update": time_stats(r.median_us), "build": time_stats(r.build_us), "solve": time_stats(solve),
        "jitter_p99_max_us": float(r.p99_us.max()),
        "iterations_median": float(np.median(r.iterations)), "iterations_max": int(r.iterations.max()),
        "n_active_max": int(r.n_active.max()), "not_solved": int(np.count_nonzero(r.status != 0)),
        "per_problem": {"update_us": r.median_us.round(4).tolist(), "solve_us": solve.round(4).tolist()},
    }
    e.update(error_stats(r.u, u_ref))
    return e


def _other_entry(v: others.VariantResult, u_ref: np.ndarray) -> dict:
    e = {"n_problems": v.n_done, "n_planned": v.n_planned, "time_kind": v.time_kind,
         "compare_form": others.COMPARE_FORM[v.form], "wall_s": round(v.wall_s, 2),
         "iterations_median": float(np.median(v.iterations)), "iterations_max": int(v.iterations.max()),
         "not_solved": int(np.count_nonzero(~v.ok)), "per_problem": {"time_us": np.round(v.time_us, 3).tolist()}}
    e.update(time_stats(v.time_us))
    e.update(error_stats(v.u, u_ref))
    return e


# ------------------------------------------------------------------ one horizon
def run_ours(pset: ProblemSet, cfg: Config, u_ref: np.ndarray, progress: Progress, *, random: bool = False) -> tuple[dict, dict]:
    """Ours on one problem set: entries keyed solver/start/opt, plus sizes (trot set only)."""
    n = pset.spec.horizon
    entries, sizes = {}, {}
    opts = cfg.opts if not random else ("O2",)
    for solver, (kind, suffix, fact) in OURS_SPECS.items():
        if solver == "exact_dense" and not cfg.dense_exact:
            continue
        spec = record.spec_for(n, solver=kind, suffix=suffix, factorization=fact)
        folder = problem_folder(spec)
        for opt in (opts if solver != "exact_dense" else ("O2",)):
            progress(f"N={n} {pset.name}: compiling ours ({solver}, {opt})")
            binary = harness.compile_harness(spec, folder, opt)
            for s, start in OURS_VARIANTS:
                if s != solver or (random and start == "warm"):
                    continue
                progress(f"N={n} {pset.name}: ours {solver}/{start}/{opt} on {len(pset)} problems x {cfg.reps_for(n)} reps")
                r = harness.run_harness(binary, pset.params, reps=cfg.reps_for(n), mode=start, nu=spec.nu)
                entries[f"{solver}/{start}/{opt}"] = _ours_entry(r, u_ref)
            if not random:
                sz = {"struct_bytes": harness.struct_sizes(binary), "code": harness.code_size(spec, folder, opt)}
                if opt == "O2" and n in cfg.callgrind_horizons and solver != "exact_dense" and harness.have_valgrind():
                    k = min(cfg.callgrind_cases, len(pset))
                    progress(f"N={n}: callgrind ({solver}, {k} updates)")
                    cg = harness.callgrind(binary, pset.params[:k], spec)
                    if n == 10 and solver == "exact":  # repeatable: a second run counts the same
                        again = harness.callgrind(binary, pset.params[:k], spec, ("solve",))
                        cg["repeatable"] = again["solve"]["instructions_total"] == cg["solve"]["instructions_total"]
                    sz["callgrind"] = cg
                sizes[f"{solver}/{opt}"] = sz
    return entries, sizes


def reference(pset: ProblemSet, progress: Progress, check_every: int) -> tuple[np.ndarray, dict]:
    """U_ref (M, 12 N) from DAQP on the reduced QP; ProxQP eps 1e-12 on the full QP on
    every ``check_every``-th problem as a check."""
    progress(f"N={pset.spec.horizon} {pset.name}: reference (DAQP, reduced QP) on {len(pset)} problems")
    u_ref = np.stack([others.reference_u(pset.qp("reduced", i)) for i in range(len(pset))])
    idx = list(range(0, len(pset), max(1, check_every)))
    diffs = [float(np.abs(others.proxqp_tight_u(pset.qp("full", i)) - u_ref[i]).max()) for i in idx]
    return u_ref, {"reference": "DAQP on the reduced QP", "check": "ProxQP eps_abs 1e-12 on the full QP",
                   "checked_problems": len(idx), "max_abs_diff_N": max(diffs)}


def run_others(pset: ProblemSet, cfg: Config, u_ref: np.ndarray, progress: Progress, *, random: bool = False,
               solvers: Sequence[str] = tuple(others.SOLVER_FORMS)) -> dict:
    n = pset.spec.horizon
    out = {}
    budget = cfg.budget_random_s if random else cfg.budget_for(n)
    forms = sorted({f for s, f, _ in others.variants(solvers)})
    progress(f"N={n} {pset.name}: building the {', '.join(forms)} QPs of {len(pset)} problems")
    for i in range(len(pset)):  # outside the solvers' budgets
        for f in forms:
            pset.qp(f, i)
    for solver, form, start in others.variants(solvers):
        if random and start == "warm":
            continue
        progress(f"N={n} {pset.name}: {solver}/{form}/{start} (budget {budget:g} s)")
        try:
            v = others.run_variant(solver, form, start, lambda i: pset.qp(form, i), len(pset),
                                   repeats=cfg.repeats_cold, budget_s=budget, min_problems=cfg.min_problems)
        except Exception as exc:  # report a solver that fails instead of stopping the bench
            out[f"{solver}/{form}/{start}"] = {"error": f"{type(exc).__name__}: {exc}"}
            continue
        out[v.key] = _other_entry(v, u_ref)
    return out


def _ratios(entries_ours: dict, entries_other: dict, headline: str = HEADLINE) -> None:
    """ratio = other's median / ours' median on the same problems (a prefix of the set)."""
    ours = entries_ours.get(headline)
    if not ours:
        return
    solve = np.array(ours["per_problem"]["solve_us"])
    update = np.array(ours["per_problem"]["update_us"])
    for e in entries_other.values():
        if "error" in e:
            continue
        k = e["n_problems"]
        e["ratio_to_ours_solve"] = e["median_us"] / float(np.median(solve[:k]))
        e["ratio_to_ours_update"] = e["median_us"] / float(np.median(update[:k]))


def run_horizon(n: int, rec: record.Recording, cfg: Config, progress: Progress) -> dict:
    res: dict = {}
    for kind in ("trot", "random"):
        if kind == "trot":
            pset = trot_set(rec, n, min(cfg.n_for(n), rec.params.shape[0]))
        else:
            pset = random_set(n, cfg.random_per_kind)
        u_ref, ref_info = reference(pset, progress, check_every=10 if kind == "trot" else 3)
        ours, sizes = run_ours(pset, cfg, u_ref, progress, random=kind == "random")
        oth = run_others(pset, cfg, u_ref, progress, random=kind == "random")
        headline = HEADLINE if kind == "trot" else "exact/cold/O2"
        _ratios(ours, oth, headline)
        if kind == "trot":
            progress(f"N={n}: qpOASES repeated-call check")
            oth_check = {"reduced": others.qpoases_repeat_check(pset.qp("reduced", 0))}
            if n <= 10:
                oth_check["full"] = others.qpoases_repeat_check(pset.qp("full", 0))
        res[kind] = {"n_problems": len(pset), "label": pset.label, "reference": ref_info, "ours": ours,
                     "others": oth, "ratio_baseline": headline}
        if kind == "trot":
            res[kind]["sizes"] = sizes
            res[kind]["qpoases_repeat_check"] = oth_check
            c = pset.builder.contacts(pset.params[0])
            res[kind]["qp_dims"] = {"full": [pset.spec.nu, pset.spec.nc],
                                    "reduced_first": [int(3 * c.sum()), int(5 * c.sum())]}
        pset.drop_qps()
    return res


# ------------------------------------------------------------------ targets
def _best_other(entries: dict, form: str | None, solvers: Sequence[str] | None = None) -> tuple[str, dict] | None:
    best = None
    for key, e in entries.items():
        if "error" in e or e.get("not_solved", 0) > 0.5 * e.get("n_problems", 1):
            continue
        if form is not None and e["compare_form"] != form:
            continue
        if solvers is not None and key.split("/")[0] not in solvers:
            continue
        if best is None or e["median_us"] < best[1]["median_us"]:
            best = (key, e)
    return best


def _speed_targets(add: Callable[[str, bool | None, str], None], tn: dict, n: int, *,
                   full_ratio: Sequence[str], update_forms: Sequence[str]) -> None:
    """At horizon n (trot set): our QP solve >= 2x the fastest other on the reduced QP,
    >= 20x each of ``full_ratio`` on the full QP, and our whole update faster than
    qpOASES' and DAQP's solve alone on each of ``update_forms``."""
    ours = tn["ours"][HEADLINE]
    solve, update = ours["solve"]["median_us"], ours["update"]["median_us"]
    b = _best_other(tn["others"], "reduced")
    if b:
        ratio = b[1]["median_us"] / solve
        add(f">= 2x faster than the fastest other solver on the reduced QP (N = {n}, trot)", ratio >= 2,
            f"ours exact warm QP solve {solve:.2f} us (update {update:.2f} us) vs {b[0]} {b[1]['median_us']:.2f} us: "
            f"{ratio:.1f}x")
    for s in full_ratio:
        b = _best_other(tn["others"], "full", [s])
        if b:
            ratio = b[1]["median_us"] / solve
            add(f">= 20x faster than {s} on the full QP (N = {n}, trot)", ratio >= 20,
                f"ours QP solve {solve:.2f} us vs {b[0]} {b[1]['median_us']:.1f} us: {ratio:.0f}x")
    for s in ("qpoases", "daqp"):
        for form in update_forms:
            b = _best_other(tn["others"], form, [s])
            if b:
                add(f"whole MPC update faster than {s}'s solve alone on the {form} QP (N = {n})",
                    update < b[1]["median_us"],
                    f"ours update {update:.2f} us vs {b[0]} {b[1]['median_us']:.2f} us "
                    f"({b[1]['median_us'] / update:.1f}x)")


def evaluate_targets(results: dict) -> list[dict]:
    """The brief's targets, each with the numbers it was judged on."""
    out = []
    hz = results["horizons"]
    t10 = hz.get("10", {}).get("trot")

    def add(name: str, met: bool | None, detail: str) -> None:
        out.append({"target": name, "met": met, "detail": detail})

    if not t10 or HEADLINE not in t10["ours"]:
        add("N = 10 targets", None, "N = 10 not in this run")
        return out + hard.evaluate(results.get("hard", {}))
    _speed_targets(add, t10, 10, full_ratio=("qpoases", "osqp"), update_forms=("reduced",))
    t16 = hz.get("16", {}).get("trot")
    if t16 and HEADLINE in t16["ours"]:  # the solver issue's second horizon
        _speed_targets(add, t16, 16, full_ratio=(), update_forms=("reduced", "full"))
    solve, update = (t10["ours"][HEADLINE][k]["median_us"] for k in ("solve", "update"))
    for n in ("30", "50"):
        tn = hz.get(n, {}).get("trot")
        if not tn or HEADLINE not in tn["ours"]:
            add(f"fastest at N = {n}", None, f"N = {n} not in this run")
            continue
        s_n = tn["ours"][HEADLINE]["solve"]["median_us"]
        u_n = tn["ours"][HEADLINE]["update"]["median_us"]
        b = _best_other(tn["others"], None)
        if not b:
            continue
        key = b[0]
        other10 = t10["others"].get(key, {}).get("median_us")
        g_ours = s_n / solve
        g_other = b[1]["median_us"] / other10 if other10 else float("nan")
        detail = (f"ours solve {s_n:.1f} us (update {u_n:.1f} us, x{g_ours:.1f} from N = 10) vs fastest other {key} "
                  f"{b[1]['median_us']:.1f} us ({b[1]['median_us'] / s_n:.1f}x ours, x{g_other:.1f} from N = 10)")
        b10 = _best_other(t10["others"], None)
        if b10 and b10[0] != key and b10[0] in tn["others"] and "median_us" in tn["others"][b10[0]]:
            g10 = tn["others"][b10[0]]["median_us"] / b10[1]["median_us"]
            detail += f"; the fastest other at N = 10, {b10[0]}, grows x{g10:.1f}"
        add(f"fastest at N = {n} (QP solve), growth from N = 10 no worse than the best other's",
            bool(s_n < b[1]["median_us"] and (g_ours <= g_other or math.isnan(g_other))), detail)
    cg = t10.get("sizes", {}).get("exact/O2", {}).get("callgrind")
    if cg:
        ipc = cg["solve"]["instructions_per_call"]
        add("whole MPC update at N = 10 under 1 million instructions (callgrind)", ipc < 1e6,
            f"{ipc:,.0f} instructions per update (exact, warm-started sequence of {cg['solve']['calls']} updates"
            + (", repeatable" if cg.get("repeatable") else "") + ")")
    o3 = t10["ours"].get("exact/warm/O3native")
    if o3:
        add("(info) -O3 -march=native", None,
            f"exact warm update {o3['update']['median_us']:.2f} us, solve {o3['solve']['median_us']:.2f} us "
            f"(O2: {update:.2f} / {solve:.2f} us)")
    return out + hard.evaluate(results.get("hard", {}))


# ------------------------------------------------------------------ output
def _fmt(v: float | None, digits: int = 1) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if v >= 1000:
        return f"{v:,.0f}"
    return f"{v:.{digits}f}"


def _row_other(key: str, e: dict) -> str:
    if "error" in e:
        return f"| {key} | failed: {e['error'][:80]} | | | | | | |"
    n = f"{e['n_problems']}" + ("" if e["n_problems"] == e["n_planned"] else f" of {e['n_planned']}")
    return (f"| {key} | {_fmt(e['median_us'])} | {_fmt(e['p99_us'])} | {_fmt(e.get('ratio_to_ours_solve'))}x | "
            f"{e['err_max_N']:.1e} | {_fmt(e['iterations_median'], 0)} / {e['iterations_max']} | "
            f"{e['not_solved']} | {n} |")


def _readme_intro(meta: dict) -> list[str]:
    """Title, how the bench was run, what the times and tolerances mean."""
    lines = [
        "# mpcgen bench results",
        "",
        "Generated by `mpcgen bench`" + (" --quick" if meta["config"] == "quick" else "")
        + f" (mpcgen {meta['mpcgen_version']}); do not edit, re-run the bench. "
        f"Machine: {meta['machine']}, {meta['cpus']} cores, load average {meta['loadavg_start']} at the start and "
        f"{meta['loadavg_end']} at the end; the bench took {meta['wall_s']:.0f} s.",
        "",
        f"Trot problems: {meta['recording']['label']} ({meta['recording']['source']} recording, "
        f"{meta['recording']['n_problems']} consecutive MPC problems at N = {meta['recording']['horizon']}; other "
        "horizons re-horizoned, see `bench/data/README.md`).",
        "",
        "**Times.** Ours: the C harness (`bench/bench_update.c`, -O2 unless said), per problem the median of "
        "repeated timed calls (taken in passes over the set, one call of each problem a pass, so that a burst of "
        "machine noise costs one sample of many problems, not every sample of a few); *update* = `<name>_solve` (parameter check + model + condensing + QP solve), "
        "*build* the same build alone, *solve* = update - build. Others: each solver's own internal time "
        "(qpOASES and HPIPM: CasADi's `t_wall_solver`; OSQP: `run_time` = setup or update (refactorisation, "
        "as every problem has a new P) + solve + polish; DAQP: `setup_time + solve_time` (every problem has a "
        "new H); ProxQP: `setup_time + solve_time`), never including building the QP. Columns: median and p99 "
        "over problems; *ratio* = other's median / our QP-solve median (exact, warm, -O2) on the same "
        "problems; *err* = max over problems of max |U - U_ref| in newtons (U_ref: DAQP on the reduced QP); "
        "*iters* median / max. Cold = every problem from scratch; warm = each problem started from the "
        "previous one's solution (ours: the previous active set, shifted one step).",
        "",
        "Tolerances: OSQP eps_abs = eps_rel = 1e-4 with polishing; ProxQP eps_abs 1e-6; HPIPM (mode speed) "
        f"residuals 1e-6; PIQP eps_abs {others.PIQP_EPS:g} (its own timer `info.run_time`; dense interface on the "
        "dense forms, sparse multistage on the sparse ones); qpOASES MPC preset (`setToMPC`, as MIT); DAQP and "
        "ours exact.",
        "",
    ]
    return lines


def _readme_targets(results: dict) -> list[str]:
    """The targets table."""
    lines = [
        "## Targets",
        "",
        "| target | met | numbers |",
        "|---|---|---|",
    ]
    for t in results["targets"]:
        met = "n/a" if t["met"] is None else ("yes" if t["met"] else "**no**")
        lines.append(f"| {t['target']} | {met} | {t['detail']} |")
    return lines


def _readme_horizon_tables(hz: dict) -> list[str]:
    """Per horizon and set: ours and every other solver, with the reference check."""
    lines: list[str] = []
    for n in sorted(hz, key=int):
        for kind in ("trot", "random"):
            r = hz[n].get(kind)
            if not r:
                continue
            lines += ["", f"## N = {n}, {kind} set ({r['n_problems']} problems)", "",
                      "| solver / form / start | median us | p99 us | ratio | err N | iters | not solved | problems |",
                      "|---|---|---|---|---|---|---|---|"]
            for key, e in r["ours"].items():
                lines.append(
                    f"| **ours {key}** update | {_fmt(e['update']['median_us'], 2)} | {_fmt(e['update']['p99_us'], 2)} | "
                    f"1 | {e['err_max_N']:.1e} | {_fmt(e['iterations_median'], 0)} / {e['iterations_max']} | "
                    f"{e['not_solved']} | {e['n_problems']} |")
                lines.append(
                    f"| ours {key} QP solve (build {_fmt(e['build']['median_us'], 2)}) | "
                    f"{_fmt(e['solve']['median_us'], 2)} | {_fmt(e['solve']['p99_us'], 2)} | | | | | |")
            for key, e in sorted(r["others"].items(), key=lambda kv: kv[1].get("median_us", float("inf"))):
                lines.append(_row_other(key, e))
            ref = r["reference"]
            lines += ["", f"Reference check: {ref['check']} on {ref['checked_problems']} problems differs from "
                      f"U_ref by at most {ref['max_abs_diff_N']:.1e} N."]
            if kind == "trot" and "qpoases_repeat_check" in r:
                qc = r["qpoases_repeat_check"]["reduced"]
                lines.append(f"qpOASES repeated call (CasADi plugin, same Function, same reduced QP): "
                             f"{qc['first_iterations']} then {qc['repeat_iterations']} iterations "
                             f"({'hotstarts' if qc['hotstarts'] else 'does not hotstart'}).")
    return lines


def _readme_hard(results: dict, meta: dict) -> list[str]:
    """The hard-problem section, when the run has one."""
    lines: list[str] = []
    if results.get("hard"):
        lines += hard.render(results["hard"])
        hr = meta.get("hard_run")
        if hr:
            lines += [f"This section was re-run alone (`--hard-only`, {hr['config']} config, {hr['wall_s']:.0f} s, "
                      f"load average {hr['loadavg_end']} at its end); the sections above are from the run described "
                      "at the top.", ""]
    return lines


def _readme_scaling(hz: dict) -> list[str]:
    """Time, sizes and instructions against the horizon (trot set)."""
    lines: list[str] = []
    lines += ["", "## Scaling with the horizon (trot set)", "",
              "| N | ours update us | ours solve us | fastest other (reduced) us | qpOASES reduced warm us | "
              "workspace bytes | update code text / data / bss (linked) | objects text / data / bss | "
              "instructions / update |",
              "|---|---|---|---|---|---|---|---|---|"]
    for n in sorted(hz, key=int):
        r = hz[n].get("trot")
        if not r or HEADLINE not in r["ours"]:
            continue
        o = r["ours"][HEADLINE]
        b = _best_other(r["others"], "reduced")
        q = r["others"].get("qpoases/reduced/warm", {})
        sz = r["sizes"].get("exact/O2", {})
        code = sz.get("code", {})
        lk, ob = code.get("update_linked", {}), code.get("objects_total", {})
        cg = sz.get("callgrind", {}).get("solve", {})
        lines.append(
            f"| {n} | {_fmt(o['update']['median_us'], 2)} | {_fmt(o['solve']['median_us'], 2)} | "
            f"{_fmt(b[1]['median_us']) + ' (' + b[0] + ')' if b else '-'} | {_fmt(q.get('median_us'))} | "
            f"{sz.get('struct_bytes', {}).get('workspace', '-'):,} | "
            f"{lk.get('text', 0):,} / {lk.get('data', 0):,} / {lk.get('bss', 0):,} | "
            f"{ob.get('text', 0):,} / {ob.get('data', 0):,} / {ob.get('bss', 0):,} | "
            f"{_fmt(cg.get('instructions_per_call'))} |")
    lines += ["", "Workspace: `sizeof(<name>_workspace)` (exact solver; `<name>_workspace_size()` returns the same). "
              "Code: `size` of the objects the update compiles (the generated QP-export file `*_qp_data.c`, "
              "which an update does not call, is not compiled), and of what a program running one update links "
              "in with `--gc-sections` (bss = the static workspace). Instructions: callgrind, `<name>_solve` "
              "over a warm-started sequence of trot problems, exact solver, -O2.", "",
              "![time against horizon](time_vs_horizon.png)", ""]
    return lines


#: The Cortex-M results (issue #13), written by ``embedded/run.py report``.
EMBEDDED_RESULTS = Path(__file__).resolve().parent.parent / "embedded" / "RESULTS.json"
def _embedded_row(s: dict, runs: list[dict], clock_mhz: dict[str, int]) -> str:
    """One size row and the instructions of the recorded sets at the same target, opt and N."""
    sec = s["sections"]
    rec = [r for r in runs if (r["target"], r["opt"], r["horizon"]) == (s["target"], s["opt"], s["horizon"])
           and r["dataset"] in ("binding", "trot")]
    med = max((r["insn_median"] for r in rec), default=None)
    mx = max((r["insn_max"] for r in rec), default=None)
    mhz = clock_mhz[s["target"]]
    insn = f"{med:,.0f} / {mx:,} ({med / mhz / 1e3:.2f} / {mx / mhz / 1e3:.2f} ms)" if rec else "-"
    ram = sec.get(".data", 0) + sec.get(".bss", 0)
    return (f"| {s['target']} | {'float' if s['target'] == 'm4f' else 'double'} | {s['opt']} | {s['horizon']} | "
            f"{sec.get('.text', 0):,} | {sec.get('.rodata', 0):,} | {ram:,} ({ram / 1024:.1f} KiB) | "
            f"{s['workspace']:,} ({s['workspace'] / 1024:.1f} KiB) | {insn} |")


def _readme_embedded(path: Path = EMBEDDED_RESULTS) -> list[str]:
    """Cortex-M sizes and QEMU instruction counts (from embedded/RESULTS.json, if present)."""
    if not path.exists():
        return []
    emb = json.loads(path.read_text())
    lines = ["", "## Embedded: Cortex-M sizes and instructions (issue #13)", "",
             "From `embedded/RESULTS.json` (`python embedded/run.py report`; method, accuracy in QEMU and the "
             "full tables: [embedded/RESULTS.md](../embedded/RESULTS.md)). Problem + runtime + bare-metal "
             "harness linked with `--gc-sections`; static RAM = .data + .bss; workspace = "
             "`sizeof(<name>_workspace)` in the least-RAM layout (`--exact-w-rows 0`). Instructions per "
             "`mpc_solve` (cold) over the recorded closed-loop sets (MuJoCo trot with binding friction rows, "
             "bench trot), counted by QEMU (`-icount shift=0`): **executed instructions, not cycles**; the ms "
             "assume 1 instruction per cycle at " + ", ".join(f"{mhz} MHz ({t})" for t, mhz in emb["clock_mhz"].items())
             + ", zero wait states.", "",
             "| target | scalar | opt | N | .text | .rodata | static RAM | workspace | "
             "instructions median / max (ms) |", "|---|---|---|---|---|---|---|---|---|"]
    lines += [_embedded_row(s, emb["runs"], emb["clock_mhz"]) for s in sorted(emb["sizes"], key=lambda s: (s["horizon"], s["target"],
                                                                                       s["opt"]))]
    return lines + [""]


def render_readme(results: dict) -> str:
    meta, hz = results["meta"], results["horizons"]
    lines = [*_readme_intro(meta), *_readme_targets(results), *_readme_horizon_tables(hz),
             *_readme_hard(results, meta), *_readme_scaling(hz), *_readme_embedded()]
    return "\n".join(lines)


def plot(results: dict, path: Path) -> Path | None:
    """Median time against N on the trot set: ours, and per other solver and QP form
    the faster of its cold and warm variants."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import NullFormatter
    except ImportError:
        return None
    hz = results["horizons"]
    ns = sorted(int(n) for n in hz if "trot" in hz[n])
    ours: dict[str, list[tuple[int, float]]] = {}
    best: dict[str, dict[int, tuple[float, str]]] = {}
    for n in ns:
        r = hz[str(n)]["trot"]
        for key, what in (("exact/warm/O2", "update"), ("exact/warm/O2", "solve"), ("admm/warm/O2", "update"),
                          ("exact/warm/O3native", "update"), ("exact_dense/cold/O2", "update")):
            if key in r["ours"]:
                ours.setdefault(f"ours {key} ({'QP solve' if what == 'solve' else 'whole update'})", []).append(
                    (n, r["ours"][key][what]["median_us"]))
        for key, e in r["others"].items():
            if "error" in e:
                continue
            solver, form, start = key.split("/")
            cur = best.setdefault(f"{solver} {form}", {}).get(n)
            if cur is None or e["median_us"] < cur[0]:
                best[f"{solver} {form}"][n] = (e["median_us"], start)
    fig, ax = plt.subplots(figsize=(10, 6.5))
    cmap = plt.get_cmap("tab20")
    markers = "osD^v<>pPX*h"
    for i, (label, pts) in enumerate(sorted(best.items())):
        xs = sorted(pts)
        ax.plot(xs, [pts[x][0] for x in xs], "--", marker=markers[i % len(markers)], ms=4, lw=1.0,
                color=cmap(i % 20), label=label)
    ours_colors = ("black", "tab:red", "tab:blue", "tab:gray", "tab:purple")
    for i, (label, pts) in enumerate(sorted(ours.items())):
        xs, ys = zip(*pts)
        ax.plot(xs, ys, "-o", lw=2.5, color=ours_colors[i % len(ours_colors)], label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(ns)
    ax.set_xticklabels([str(n) for n in ns])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("horizon N")
    ax.set_ylabel("median time per MPC problem [us]")
    ax.set_title("Trot problems: ours (C harness, -O2 unless said) vs others' internal solver time\n"
                 "(others: per QP form the faster of cold / warm)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def render(results: dict, out_dir: Path) -> None:
    """README.md and the plot from a results dict."""
    plot(results, out_dir / "time_vs_horizon.png")
    (out_dir / "README.md").write_text(render_readme(results))


def dumps(obj) -> str:
    """JSON, indented, with lists of numbers kept on one line."""
    text = json.dumps(obj, indent=1, sort_keys=True)
    return re.sub(r"\[\s*(-?[\d.eE+-]+(?:,\s*-?[\d.eE+-]+)*)\s*\]",
                  lambda m: "[" + ", ".join(v.strip() for v in m.group(1).split(",")) + "]", text) + "\n"


def run(cfg: Config, out_dir: Path, *, progress: Progress | None = None, rerecord: bool = False,
        recording: str | Path | None = None) -> dict:
    progress = progress or Progress()
    out_dir.mkdir(parents=True, exist_ok=True)
    load0 = os.getloadavg()
    progress(f"config {cfg.name}: horizons {', '.join(map(str, cfg.horizons))}")
    rec = record.load_or_record(max(cfg.n_trot.values()), path=recording, rerecord=rerecord, progress=progress)
    progress(f"trot problems: {rec.label}, {rec.params.shape[0]} recorded")
    horizons = {}
    for n in cfg.horizons:
        horizons[str(n)] = run_horizon(n, rec, cfg, progress)
    hard_results = hard.run_hard(cfg.hard, progress, cfg.horizons)
    results = {
        "meta": {
            "mpcgen_version": __version__, "config": cfg.name, "config_detail": dataclasses.asdict(cfg),
            "machine": f"{platform.machine()} {platform.processor() or ''}".strip(), "cpus": os.cpu_count(),
            "compiler": build.compiler(), "python": platform.python_version(),
            "loadavg_start": [round(v, 2) for v in load0],
            "recording": {"source": rec.source, "label": rec.label, "horizon": rec.horizon,
                          "n_problems": int(rec.params.shape[0]), "meta": rec.meta},
            "solvers": _solver_versions(),
        },
        "horizons": horizons,
    }
    if hard_results["horizons"] or "closed_loop" in hard_results:
        results["hard"] = hard_results
    for n, r in horizons.items():  # size: per-problem times for N = 10 trot only, worst U for N <= 10
        for kind, rk in r.items():
            for group in ("ours", "others"):
                for e in rk[group].values():
                    if not (n == "10" and kind == "trot"):
                        e.pop("per_problem", None)
                    if int(n) > 10:
                        e.pop("worst", None)
    results["targets"] = evaluate_targets(results)
    results["meta"]["loadavg_end"] = [round(v, 2) for v in os.getloadavg()]
    results["meta"]["wall_s"] = round(progress.elapsed(), 1)
    (out_dir / "results.json").write_text(dumps(results))
    render(results, out_dir)
    progress(f"wrote {out_dir / 'results.json'}, README.md, time_vs_horizon.png ({progress.elapsed():.0f} s)")
    return results


def _solver_versions() -> dict:
    import casadi
    import daqp
    import osqp
    import proxsuite

    return {"casadi": casadi.__version__, "osqp": osqp.__version__, "proxsuite": proxsuite.__version__,
            "daqp": getattr(daqp, "__version__", "?")}


def main_from_args(a: argparse.Namespace) -> int:
    """Run the bench from parsed :func:`mpcgen.bench.args.add_arguments` arguments."""
    if a.render_only:
        path = a.out / "results.json"
        results = json.loads(path.read_text())
        results["targets"] = evaluate_targets(results)
        path.write_text(dumps(results))
        render(results, a.out)
        print(f"rendered {a.out / 'README.md'} and {a.out / 'time_vs_horizon.png'} from {path}")
        return 0
    cfg = QUICK if a.quick else FULL
    if a.horizons:
        cfg = dataclasses.replace(cfg, horizons=tuple(a.horizons))
    if a.hard_only:
        return _hard_only(cfg, a.out)
    if a.no_o3:
        cfg = dataclasses.replace(cfg, opts=("O2",))
    results = run(cfg, a.out, rerecord=a.rerecord, recording=a.recording)
    for t in results["targets"]:
        met = "n/a" if t["met"] is None else ("MET" if t["met"] else "NOT MET")
        print(f"{met:8s} {t['target']}: {t['detail']}")
    return 0


def _hard_only(cfg: Config, out: Path) -> int:
    """Re-run the hard section only, into an existing OUT/results.json."""
    path = out / "results.json"
    results = json.loads(path.read_text())
    progress = Progress()
    results["hard"] = hard.run_hard(cfg.hard, progress, cfg.horizons)
    results["meta"]["hard_run"] = {"config": cfg.name, "loadavg_end": [round(v, 2) for v in os.getloadavg()],
                                   "wall_s": round(progress.elapsed(), 1)}
    results["targets"] = evaluate_targets(results)
    path.write_text(dumps(results))
    render(results, out)
    for t in results["targets"]:
        if t["target"].startswith(("hard", "(info) random", "(info) closed")):
            met = "n/a" if t["met"] is None else ("MET" if t["met"] else "NOT MET")
            print(f"{met:8s} {t['target']}: {t['detail']}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="mpcgen bench", description=__doc__.splitlines()[0])
    add_arguments(ap)
    return main_from_args(ap.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
