"""The bench's hard-problem section (issue #12): recorded closed-loop sets where
constraints bind and the seeded random hard set (:mod:`.hard_sets`), ours hot and
cold-cache, stage-wise and dense, against the anchors in their best forms:

- DAQP: its Python timer (``daqp/reduced``) and its own C library in a C harness
  (``daqp_native/reduced``, :mod:`.native`);
- qpOASES: CasADi plugin on the reduced QP (cold, and warm = hotstarted along the set);
- HPIPM: CasADi plugin (``hpipm/sparse_reduced``) and its own OCP-QP C API in a C harness
  (``hpipm_native/sparse_reduced``, robust mode, tolerances 1e-10);
- PIQP: dense interface on the reduced QP, sparse (multistage KKT) on the reduced
  sparse QP, eps_abs 1e-9, its own timer.

Cold cache: our update timed after writing a buffer of twice the last-level cache
(``bench_update.c`` EVICT_BYTES), one timed call per problem, in order, warm-started
(recorded sets) or from scratch (random set).
"""
from __future__ import annotations

import dataclasses
import time
from typing import Callable

import numpy as np

from mpcgen import DENSE_MAX_HORIZON, Factorization, auto_factorization

from . import hard_sets, harness, native, others
from .sets import ProblemSet, error_stats, problem_folder, time_stats

#: anchors: (solver, form, start); ``*_native`` run in C harnesses
ANCHORS = (("daqp", "reduced", "cold"), ("daqp_native", "reduced", "cold"), ("qpoases", "reduced", "cold"),
           ("qpoases", "reduced", "warm"), ("hpipm", "sparse_reduced", "cold"),
           ("hpipm_native", "sparse_reduced", "cold"), ("hpipm_native_speed", "sparse_reduced", "cold"),
           ("piqp", "reduced", "cold"),
           ("piqp", "sparse_reduced", "cold"))
TOLERANCES = {
    "daqp": "exact (dual active set)", "daqp_native": "exact (dual active set, default settings)",
    "qpoases": "MPC preset (setToMPC)", "hpipm": f"mode speed, residuals {others.HPIPM_TOL:g} (CasADi plugin)",
    "hpipm_native": f"mode {native.HPIPM_MODE}, tol_stat/eq/ineq/comp {native.HPIPM_TOL:g}",
    "hpipm_native_speed": f"mode speed, tol_stat/eq/ineq/comp {others.HPIPM_TOL:g} (the plugin's settings)",
    "piqp": f"eps_abs {others.PIQP_EPS:g}, eps_rel 0",
}
#: a set is "binding" when at least this share of its problems has an active constraint
BINDING_SHARE = 0.1
#: the order sets are run, judged and shown in: the recorded sets as hard_sets lists them, then
#: the random set (results.json stores them sorted by name, so its key order is not this)
SET_ORDER = (*(h.name for h in hard_sets.HARD_SETS), "random_hard")


@dataclasses.dataclass(frozen=True)
class HardConfig:
    """Sizes and budgets of the hard section."""

    horizons: tuple[int, ...] = (5, 10, 16)  # recorded sets at 10 and 16; N = 5: random set only
    sets: tuple[str, ...] = tuple(h.name for h in hard_sets.HARD_SETS)
    n_problems: int = hard_sets.N_PROBLEMS
    n_random: int = 300
    reps: int = 15
    native_reps: int = 1
    native_problems: int = 130  # native anchors: the first problems of each set (HPIPM: ~10 ms each here)
    anchor_budget_s: float = 3.0
    anchor_repeats: int = 3  # Python-timed anchors: solves per problem (median)
    evict_samples: int = 60  # cold-cache updates timed per set (an eviction costs ~0.1 s here)
    min_problems: int = 30
    closed_loop: bool = True
    instruction_horizons: tuple[int, ...] = (10, 16)  # recorded sets counted per update under callgrind


HARD_FULL = HardConfig()
HARD_QUICK = HardConfig(horizons=(10,), sets=("slippery_push",), n_problems=60, n_random=20, reps=5,
                        native_reps=1, native_problems=20, anchor_budget_s=0.4, anchor_repeats=1, evict_samples=10, min_problems=5,
                        closed_loop=False)


def _ours(pset: ProblemSet, robot: str, cfg: HardConfig, u_ref: np.ndarray, progress: Callable[[str], None],
          *, recorded: bool) -> tuple[dict, dict]:
    """Our variants: entries, and per-problem update times by key (for the ratios)."""
    n = pset.spec.horizon
    entries, per = {}, {}
    ev = harness.evict_bytes()
    other = "riccati" if auto_factorization(n) is Factorization.DENSE else "dense"
    for fact, suffix in ((None, ""), (other, f"_{other}")):  # ours (the default, auto), the other one
        spec = hard_sets.spec_for(robot, n, factorization=fact, suffix=suffix)
        binary = harness.compile_harness(spec, problem_folder(spec), "O2")
        name = "exact" if fact is None else "exact_alt"
        runs = [("cold", "hot", 0), ("warm", "hot", 0)] if recorded else [("cold", "hot", 0)]
        if fact is None:
            runs.append(("warm" if recorded else "cold", "evict", ev))
        for start, cache, evict in runs:
            progress(f"hard N={n} {pset.name}: ours {name}/{start}/{cache}")
            reps = cfg.reps if not evict else 1
            every = max(1, -(-len(pset) // cfg.evict_samples)) if evict else 1
            r = harness.run_harness(binary, pset.params, reps=reps, mode=start, nu=spec.nu, evict=evict,
                                    evict_every=every)
            key = f"{name}/{start}/{cache}"
            t = r.median_us[::every]  # evict: the evicted updates only
            e = {"update": time_stats(t), "build": time_stats(r.build_us), "reps": reps, "timed_problems": int(t.size),
                 "update_cpu": time_stats(r.cpu_median_us[::every]) if r.cpu_median_us is not None else None,
                 "iterations_total": int(r.iterations.sum()), "iterations_median": float(np.median(r.iterations)),
                 "iterations_max": int(r.iterations.max()), "n_active_max": int(r.n_active.max()),
                 "not_solved": int(np.count_nonzero(r.status != 0)), "n_problems": len(pset),
                 "evict_bytes": evict, "factorization": spec.factorization.value}
            e.update({k: v for k, v in error_stats(r.u, u_ref).items() if k != "worst"})
            if key == "exact/warm/hot":
                e["guess"] = guess_quality(spec, pset.params, r.u)
            if key == "exact/cold/hot":
                act = r.n_active[r.n_active > 0]
                e["active"] = {"share": float(np.mean(r.n_active > 0)),
                               "size_median": float(np.median(act)) if act.size else 0.0,
                               "size_max": int(r.n_active.max())}
            entries[key] = e
            per[key] = r.median_us
    return entries, per


def _anchor(solver: str, form: str, start: str, pset: ProblemSet, cfg: HardConfig) -> tuple[others.VariantResult, dict]:
    qps = [pset.qp(form, i) for i in range(len(pset))]
    if solver in ("hpipm_native", "hpipm_native_speed"):
        speed = solver == "hpipm_native_speed"
        run = native.run_hpipm(qps[: cfg.native_problems], reps=cfg.native_reps,
                               mode="speed" if speed else native.HPIPM_MODE,
                               tol=others.HPIPM_TOL if speed else native.HPIPM_TOL)
        run.result.n_planned = len(qps)
        return run.result, _parts(run)
    if solver == "daqp_native":
        run = native.run_daqp(qps[: cfg.native_problems], reps=cfg.native_reps)
        run.result.n_planned = len(qps)
        return run.result, _parts(run)
    v = others.run_variant(solver, form, start, lambda i: qps[i], len(pset), repeats=cfg.anchor_repeats,
                           budget_s=cfg.anchor_budget_s, min_problems=cfg.min_problems)
    return v, {}


def _parts(run: native.NativeRun) -> dict:
    out = {f"{k}_median": float(np.median(v)) for k, v in run.parts.items()}
    out["cpu"] = time_stats(run.parts["cpu_us"])
    return out


def _anchors(pset: ProblemSet, cfg: HardConfig, u_ref: np.ndarray, progress: Callable[[str], None], *,
             recorded: bool) -> dict:
    out = {}
    for i in range(len(pset)):  # QPs built outside the budgets
        pset.qp("reduced", i)
        pset.qp("sparse_reduced", i)
    for solver, form, start in ANCHORS:
        if start == "warm" and not recorded:
            continue
        key = f"{solver}/{form}/{start}"
        progress(f"hard N={pset.spec.horizon} {pset.name}: {key}")
        t0 = time.perf_counter()
        try:
            v, parts = _anchor(solver, form, start, pset, cfg)
        except Exception as exc:  # a failing anchor is reported, not fatal
            out[key] = {"error": f"{type(exc).__name__}: {exc}"}
            continue
        k = v.n_done
        e = {"n_problems": k, "n_planned": len(pset), "time_kind": v.time_kind, "tolerance": TOLERANCES[solver],
             "iterations_median": float(np.median(v.iterations)), "iterations_max": int(v.iterations.max()),
             "not_solved": int(np.count_nonzero(~v.ok)), "wall_s": round(time.perf_counter() - t0, 2), **parts}
        e.update(time_stats(v.time_us))
        e.update({kk: vv for kk, vv in error_stats(v.u, u_ref).items() if kk != "worst"})
        out[key] = e
    return out


def _add_ratios(anchors: dict, ours_update: np.ndarray) -> None:
    """Each anchor's ratios against ours on the same (first n_problems) problems."""
    for e in anchors.values():
        if "error" in e:
            continue
        e.update(_ratio_fields(e["median_us"], e["p99_us"], ours_update[: e["n_problems"]]))


def _ratio_fields(median_us: float, p99_us: float, ours_k: np.ndarray) -> dict:
    """An anchor's median and p99 over ours on the same problems (``ours_k``)."""
    med, p99 = float(np.median(ours_k)), float(np.percentile(ours_k, 99))
    return {"ours_median_us_same": med, "ours_p99_us_same": p99,
            "ratio_median": median_us / med, "ratio_p99": p99_us / p99}


def _time_headline(pset: ProblemSet, robot: str, cfg: HardConfig, headline: str) -> np.ndarray:
    """Our headline's per-problem update times (hot, median of ``cfg.reps`` calls)."""
    spec = hard_sets.spec_for(robot, pset.spec.horizon)
    binary = harness.compile_harness(spec, problem_folder(spec), "O2")
    return harness.run_harness(binary, pset.params, reps=cfg.reps, mode=headline.split("/")[1], nu=spec.nu).median_us


def _ours_again(pset: ProblemSet, robot: str, cfg: HardConfig, headline: str, first: np.ndarray,
                progress: Callable[[str], None]) -> tuple[dict, np.ndarray, np.ndarray]:
    """Our headline timed a second time, after the anchors (minutes later): the drift of the
    machine's speed between the two passes, and per problem the slower of the two, which the
    ratios use (the drift counts against us, never for us); also the second pass's times."""
    progress(f"hard N={pset.spec.horizon} {pset.name}: ours {headline} again, after the anchors")
    second = _time_headline(pset, robot, cfg, headline)
    slower = np.maximum(first, second)
    return ({"update": time_stats(second), "update_slower_pass": time_stats(slower),
             "drift_median": float(np.median(second) / np.median(first))}, slower, second)


def _ratios_against(t: np.ndarray, ours: np.ndarray) -> dict:
    """An anchor's per-problem times ``t`` against ours on the same (first) problems."""
    stats = time_stats(t)
    return {"median_us": stats["median_us"], "p99_us": stats["p99_us"], "n_problems": int(t.size),
            **_ratio_fields(stats["median_us"], stats["p99_us"], ours[: t.size])}


def _bracket(pset: ProblemSet, robot: str, cfg: HardConfig, headline: str, anchors: dict, second: np.ndarray,
             progress: Callable[[str], None]) -> None:
    """The two fastest anchors at the median and at the p99 timed again right after our second
    pass, then ours a third time: each such anchor gets ``bracket``, its ratios against the
    slower of our two passes around it, seconds apart (per problem the slower of ours);
    :func:`_ratio` then takes the smaller of an anchor's two ratios."""
    keys: list[str] = []
    for ratio in ("ratio_median", "ratio_p99"):
        rest = dict(anchors)
        for _ in range(2):  # the two fastest at this statistic
            best = _fastest(rest, ratio, bracketed=False)
            if not best:
                break
            rest.pop(best[0])
            if best[0] not in keys:
                keys.append(best[0])
    times = {}
    for key in keys:
        solver, form, start = key.split("/")
        progress(f"hard N={pset.spec.horizon} {pset.name}: {key} again, between our 2nd and 3rd passes")
        times[key] = _anchor(solver, form, start, pset, cfg)[0].time_us
    if not times:
        return
    progress(f"hard N={pset.spec.horizon} {pset.name}: ours {headline}, 3rd pass")
    third = _time_headline(pset, robot, cfg, headline)
    slower = np.maximum(second, third)
    for key, t in times.items():
        anchors[key]["bracket"] = _ratios_against(t, slower)
        anchors[key]["bracket"]["ours_third_median_us"] = float(np.median(third))


def run_set(name: str, label: str, robot: str, params: np.ndarray, cfg: HardConfig,
            progress: Callable[[str], None], *, recorded: bool, meta: dict | None = None) -> dict:
    """One hard set at one horizon: reference, ours, anchors."""
    spec = _spec_matching(robot, params.shape[1])
    pset = ProblemSet(name, spec, params, label)
    progress(f"hard N={spec.horizon} {name}: reference (DAQP, reduced QP) on {len(pset)} problems")
    u_ref = np.stack([others.reference_u(pset.qp("reduced", i)) for i in range(len(pset))])
    ours, per = _ours(pset, robot, cfg, u_ref, progress, recorded=recorded)
    if recorded:
        _count_instructions(pset, robot, cfg, ours["exact/warm/hot"], progress)
    headline = "exact/warm/hot" if recorded else "exact/cold/hot"
    anchors = _anchors(pset, cfg, u_ref, progress, recorded=recorded)
    ours[headline + "/after"], slower, second = _ours_again(pset, robot, cfg, headline, per[headline], progress)
    _add_ratios(anchors, slower)
    _bracket(pset, robot, cfg, headline, anchors, second, progress)
    pset.drop_qps()
    return {"label": label, "robot": robot, "recorded": recorded, "n_problems": len(pset), "headline": headline,
            "meta": meta or {}, "ours": ours, "anchors": anchors}


#: a row counts as at its bound when its slack is below this (N; the answers hold 1e-9)
ZERO_SLACK_N = 1e-7


def zero_slack_rows(spec, params: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows at their bound in the answers ``u`` (M, 12 N): (M, N, 4, 6) booleans, rows in
    mpcg_exact's order (four pyramid faces, fz >= 0, fz <= f_max; a foot at f = 0 has five),
    and the stance pattern (M, N, 4)."""
    n, m = spec.horizon, params.shape[0]
    off = spec.layout.offsets()
    c0 = off["contacts"][0]
    stance = params[:, c0:c0 + 4 * n].reshape(m, n, 4) > 0.5
    mu = params[:, off["mu"][0]][:, None, None]
    fmax = params[:, off["f_max"][0]][:, None, None]
    f = u.reshape(m, n, 4, 3)
    fx, fy, fz = f[..., 0], f[..., 1], f[..., 2]
    slack = np.stack([mu * fz + fx, mu * fz - fx, mu * fz + fy, mu * fz - fy, fz, fmax - fz], axis=-1)
    return (np.abs(slack) < ZERO_SLACK_N) & stance[..., None], stance


def guess_quality(spec, params: np.ndarray, u: np.ndarray) -> dict:
    """How far the warm start's guess is from each answer of a recorded sequence: the rows at
    their bound in the previous answer, one step on (the MPC shift), against this answer's,
    as the number of rows in one and not the other; statistics over the problems (after the
    first) with a row at its bound; ``per_problem`` (all problems, 0 for the first)."""
    rows, stance = zero_slack_rows(spec, params, u)
    shifted = np.zeros_like(rows)
    shifted[1:, :-1] = rows[:-1, 1:]
    shifted &= stance[..., None]
    off = (shifted ^ rows).reshape(len(params), -1).sum(axis=1)
    off[0] = 0
    binding = rows.reshape(len(params), -1).any(axis=1)
    binding[0] = False
    out: dict = {"per_problem": off.tolist(), "rows": rows.reshape(len(params), -1).sum(axis=1).tolist(),
                 "binding_problems": int(binding.sum())}
    if binding.any():
        d = off[binding]
        out.update(exact_share=float(np.mean(d == 0)), off_median=float(np.median(d)),
                   off_p99=float(np.percentile(d, 99)), off_max=int(d.max()))
    return out


def _count_instructions(pset: ProblemSet, robot: str, cfg: HardConfig, warm: dict,
                        progress: Callable[[str], None]) -> None:
    """Per-update instruction counts of the warm-started sequence (callgrind; the horizons of
    ``cfg.instruction_horizons``) into ``warm["instructions"]``, with the worst problem's rows
    at their bound and its guess's distance, and the same problems solved cold
    (``["cold"]``: what the warm start saves in work, not in iterations); drops the guess's
    per-problem lists."""
    g = warm.get("guess", {})
    off, rows = g.pop("per_problem", None), g.pop("rows", None)
    n = pset.spec.horizon
    if n not in cfg.instruction_horizons or not harness.have_valgrind():
        return
    progress(f"hard N={n} {pset.name}: callgrind, instructions per update, warm and cold ({len(pset)} problems)")
    spec = hard_sets.spec_for(robot, n)
    binary = harness.compile_harness(spec, problem_folder(spec), "O2")
    counts = harness.callgrind_per_update(binary, pset.params, spec)
    cold = harness.callgrind_per_update(binary, pset.params, spec, mode="cold")
    worst = int(np.argmax(counts))
    stats = _instruction_stats(counts)
    warm["instructions"] = {**stats, "max_over_median": float(counts[worst] / stats["median"]),
                            "worst_problem": worst, "worst_rows_at_bound": int(rows[worst]) if rows else None,
                            "worst_guess_off": int(off[worst]) if off else None, "cold": _instruction_stats(cold)}


def _instruction_stats(counts: np.ndarray) -> dict:
    """Median, p99, max and total of per-update instruction counts."""
    return {"median": float(np.median(counts)), "p99": float(np.percentile(counts, 99)), "max": int(counts.max()),
            "total": int(counts.sum())}


def _spec_matching(robot: str, n_params: int):
    """The robot's problem whose parameter vector has ``n_params`` entries."""
    for n in (5, 10, 16, 20, 30, 50):
        spec = hard_sets.spec_for(robot, n)
        if spec.layout.size == n_params:
            return spec
    raise ValueError(f"no {robot} horizon with {n_params} parameters")


def run_hard(cfg: HardConfig, progress: Callable[[str], None], horizons: tuple[int, ...]) -> dict:
    """Every hard set at every horizon of ``cfg`` that is also in ``horizons``."""
    out: dict = {"config": dataclasses.asdict(cfg), "evict_bytes": harness.evict_bytes(),
                 "llc_bytes": harness.llc_bytes(), "tolerances": TOLERANCES, "binding_share": BINDING_SHARE,
                 "horizons": {}}
    for n in (h for h in cfg.horizons if h in horizons):
        res: dict = {}
        if n in hard_sets.HARD_HORIZONS:
            for name in cfg.sets:
                hs = hard_sets.HARD_BY_NAME[name]
                loaded = hard_sets.load_hard(hs, n)
                if loaded is None:
                    progress(f"hard N={n} {name}: not recorded (python -m mpcgen.bench.hard_sets), skipped")
                    continue
                params, meta, _ = loaded
                res[name] = run_set(name, hs.what, hs.robot, params[: cfg.n_problems], cfg, progress,
                                    recorded=True, meta=meta)
        spec = hard_sets.spec_for("mini_cheetah", n)
        rnd = hard_sets.random_hard_params(spec, cfg.n_random)
        res["random_hard"] = run_set("random_hard", "seeded random hard cases (hard_sets.random_hard_params)",
                                     "mini_cheetah", rnd, cfg, progress, recorded=False)
        out["horizons"][str(n)] = res
    if cfg.closed_loop and 10 in horizons:
        out["closed_loop"] = closed_loop_check(progress)
    return out


def set_items(sets: dict) -> list[tuple[str, dict]]:
    """A horizon's sets in :data:`SET_ORDER` (unknown names after, sorted): the same order for
    a fresh run and for ``--render-only`` on its results.json."""
    rank = {name: i for i, name in enumerate(SET_ORDER)}
    return sorted(sets.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0]))


def closed_loop_check(progress: Callable[[str], None]) -> dict:
    """Item 6: the in-loop C time of the 1 m/s trot, run again in MuJoCo now, against the same
    problems in the harness right after, hot and cold-cache (warm-started, as in the loop);
    also whether the run reproduced the stored recording's problems."""
    progress("closed-loop check: MuJoCo trot at 1 m/s, N = 10 (in-loop C time of every solve)")
    rec = hard_sets.run_closed_loop(hard_sets.CLOSED_LOOP, 10)
    params = rec["params"]
    stored = hard_sets.load_hard(hard_sets.CLOSED_LOOP, 10)
    spec = hard_sets.spec_for("mini_cheetah", 10)
    binary = harness.compile_harness(spec, problem_folder(spec), "O2")
    out = {"meta": rec["meta"], "in_loop": time_stats(rec["sim_solve_us"]), "n_problems": int(params.shape[0]),
           "same_as_recording": stored is not None and np.array_equal(stored[0], params)}
    if stored is not None and stored[0].shape == params.shape:
        out["max_diff_from_recording"] = float(np.abs(stored[0] - params).max())
    every = 4
    out["evict_every"] = every
    for label, mode, reps, ev in (("hot_warm", "warm", 15, 0), ("hot_cold", "cold", 15, 0),
                                  ("evict_warm", "warm", 1, harness.evict_bytes()),
                                  ("evict_cold", "cold", 1, harness.evict_bytes())):
        progress(f"closed-loop check: {label}")
        r = harness.run_harness(binary, params, reps=reps, mode=mode, nu=spec.nu, evict=ev,
                                evict_every=every if ev else 1)
        out[label] = time_stats(r.median_us[::every] if ev else r.median_us)
        out[label]["iterations_max"] = int(r.iterations.max())
    return out


# ------------------------------------------------------------------ targets
def _ratio(e: dict, ratio: str, bracketed: bool = True) -> float:
    """An anchor's ``ratio``; where it was also timed between two of our passes, the smaller
    of its two ratios (an anchor's own timings differ by up to 2x here, so a verdict holds
    only when both agree)."""
    return min(e[ratio], e["bracket"][ratio]) if bracketed and "bracket" in e else e[ratio]


def _fastest(anchors: dict, ratio: str, bracketed: bool = True) -> tuple[str, dict] | None:
    """The anchor with the smallest ``ratio`` (its time over ours on the same problems; with
    ``bracketed``, :func:`_ratio`'s smaller of two timings where there are two, see
    :func:`_bracket`); the CasADi HPIPM plugin is shown but not an anchor (native HPIPM is)."""
    best = None
    for key, e in anchors.items():
        if "error" in e or key.startswith("hpipm/") or e["not_solved"] > 0.5 * e["n_problems"]:
            continue
        if best is None or _ratio(e, ratio, bracketed) < _ratio(best[1], ratio, bracketed):
            best = (key, e)
    return best


def _anchor_text(key: str, e: dict, stat: str, ratio: str) -> str:
    """'key t us (r x)', with the bracketed timing when there is one."""
    text = f"{key} {_f(e[stat])} us ({e[ratio]:.1f}x)"
    b = e.get("bracket")
    if b:
        text += (f", again between our 2nd and 3rd passes {_f(b[stat])} us against our {_f(b['ours_' + stat[:-3] + '_us_same'])}"
                 f" us ({b[ratio]:.1f}x)")
    return text


def _ours_for_ratios(r: dict) -> tuple[dict, str]:
    """Our headline as the ratios use it: per problem the slower of the two passes when the
    second (after the anchors) was run, and how it is described."""
    after = r["ours"].get(r["headline"] + "/after")
    if after:
        return after["update_slower_pass"], (f"{r['headline']}, slower of 2 passes (2nd / 1st median "
                                             f"{after['drift_median']:.2f})")
    return r["ours"][r["headline"]]["update"], r["headline"]


def _speed_target(add: Callable[[str, bool | None, str], None], n: str, name: str, r: dict) -> None:
    """The >= 3x target of one set: the fastest anchor at the median and at the p99 by
    :func:`_ratio` (the smaller of an anchor's two ratios where it was timed twice)."""
    o, what = _ours_for_ratios(r)
    bm, bp = _fastest(r["anchors"], "ratio_median"), _fastest(r["anchors"], "ratio_p99")
    if not bm or not bp:
        return
    met = _ratio(bm[1], "ratio_median") >= 3 and _ratio(bp[1], "ratio_p99") >= 3
    add(f"hard: update >= 3x faster than the fastest anchor at median and p99 ({name}, N = {n})", met,
        f"ours {what} {o['median_us']:.1f} / p99 {o['p99_us']:.1f} us; fastest at the median "
        f"{_anchor_text(bm[0], bm[1], 'median_us', 'ratio_median')}; at p99 "
        f"{_anchor_text(bp[0], bp[1], 'p99_us', 'ratio_p99')}")


def evaluate(hard: dict) -> list[dict]:
    """Issue #12's acceptance targets on the hard section, each with its numbers."""
    out: list[dict] = []

    def add(name: str, met: bool | None, detail: str) -> None:
        out.append({"target": name, "met": met, "detail": detail})

    for n, sets in sorted(hard.get("horizons", {}).items(), key=lambda kv: int(kv[0])):
        if n not in ("10", "16"):
            continue
        for name, r in set_items(sets):
            _speed_target(add, n, name, r)
            ours = r["ours"]
            if r["recorded"]:
                cold, warm = ours["exact/cold/hot"], ours["exact/warm/hot"]
                share = cold["active"]["share"]
                ic, iw = cold["iterations_total"], warm["iterations_total"]
                binding = share >= hard["binding_share"]
                met = iw <= ic and (not binding or iw <= 0.6 * ic)
                add(f"hard: warm total iterations <= cold{' and >= 40 % fewer (binding set)' if binding else ''} "
                    f"({name}, N = {n})", met,
                    f"warm {iw} vs cold {ic} iterations ({(1 - iw / ic) * 100 if ic else 0:.0f} % fewer); "
                    f"active constraint in {share * 100:.0f} % of the problems")
                if n == "10":
                    u = warm["update"]
                    ins = warm.get("instructions")
                    add(f"hard: max update <= 4x median, hot, warm ({name}, N = 10)",
                        u["max_us"] <= 4 * u["median_us"],
                        f"max {u['max_us']:.1f} us, median {u['median_us']:.1f} us ({u['max_us'] / u['median_us']:.1f}x)"
                        + (f"; in instructions (callgrind, the same sequence) {ins['max_over_median']:.2f}x"
                           if ins else ""))
            else:
                u = ours["exact/cold/hot"]["update"]
                bp = _fastest(r["anchors"], "ratio_p99")
                detail = (f"ours cold max {u['max_us']:.0f} us, p99 {u['p99_us']:.0f} us; fastest anchor at p99 "
                          f"{_anchor_text(bp[0], bp[1], 'p99_us', 'ratio_p99')}" if bp else "")
                if n == "10":
                    add("hard: random hard set N = 10 max < 600 us", u["max_us"] < 600, detail)
                    if bp:
                        add("hard: random hard set N = 10 p99 >= 6x faster than the best anchor's p99",
                            _ratio(bp[1], "ratio_p99") >= 6, detail)
                else:
                    add(f"(info) random hard set N = {n}", None, detail)
    cl = hard.get("closed_loop")
    if cl and "error" not in cl:
        add("(info) closed-loop median explained (1 m/s trot, N = 10)", None, closed_loop_text(cl))
    return out


def closed_loop_text(cl: dict) -> str:
    """The closed-loop timing check in words: where the loop's median lies against the hot and
    the cache-evicted harness figures on the same problems, and what that leaves to explain."""
    loop, hot, ev = cl["in_loop"]["median_us"], cl["hot_warm"]["median_us"], cl["evict_warm"]["median_us"]
    diff, rec = cl.get("max_diff_from_recording"), "`bench/data/hard_trot1_n10.npz`"
    differs = (f"are not bit for bit those of {rec}" if diff is None else
               f"differ from those of {rec} by at most {diff:.1e} (the largest parameter difference)")
    rerun = ("" if "same_as_recording" not in cl else
             f"; the loop was run again in this bench run, just before the harness, and its problems "
             f"{f'are bit for bit those of {rec}' if cl['same_as_recording'] else differs}")
    facts = (f"in the MuJoCo loop {loop:.1f} us median (p99 {cl['in_loop']['p99_us']:.1f}); the same "
             f"{cl['n_problems']} problems in the harness: hot {hot:.1f} us warm / {cl['hot_cold']['median_us']:.1f} us "
             f"cold, after evicting the caches {ev:.1f} us warm / {cl['evict_cold']['median_us']:.1f} us cold "
             f"(max iterations {cl['hot_warm']['iterations_max']}: nothing binds, so binding is not the cause{rerun}). ")
    extra = ("the loop's timer also covers the runtime's gait table and reference (`mpc_solve` in "
             "`mpc_runtime.c`, a -fPIC shared-library build) and counts whole us")
    if loop <= hot:
        return facts + f"The loop is as fast as the hot harness: the caches cost it nothing measurable; {extra}"
    if ev > hot and loop <= ev:
        frac = (loop - hot) / (ev - hot) * 100
        return (facts + f"The loop's median lies {frac:.0f} % of the way from the hot to the fully evicted figure "
                f"(warm): the loop runs with partly cold caches; {extra}, which is at most the loop-minus-hot "
                f"difference ({loop - hot:.1f} us)")
    cache = max(ev - hot, 0.0)
    return (facts + f"The loop's median is above even the evicted figure: cold caches explain at most "
            f"{cache:.1f} of the {loop - hot:.1f} us between the loop and the hot harness; the rest, at least "
            f"{loop - hot - cache:.1f} us, is not a matter of data caches: {extra}, and it runs right after the "
            "simulation's own code (branch predictors and TLB as the simulation left them)")


# ------------------------------------------------------------------ README
def _f(v: float | None) -> str:
    if v is None:
        return "-"
    return f"{v:,.0f}" if v >= 1000 else f"{v:.1f}"


def render(hard: dict) -> list[str]:
    """README lines of the hard section."""
    tol = "; ".join(f"{k}: {v}" for k, v in hard["tolerances"].items())
    lines = ["", "## Hard problems (issue #12)", "",
             "Recorded sets: consecutive MPC problems of closed-loop MuJoCo runs at the set's horizon "
             "(`bench/data/hard_<set>_n<N>.npz`, `python -m mpcgen.bench.hard_sets`); `random_hard`: seeded cases "
             "with large velocity errors, tilts to 0.8 rad, mu 0.01-0.3, f_max 0.6-1.5 x the weight share, 1-3 "
             "contacts per step (`hard_sets.random_hard_params`). *active*: share of problems with an active "
             "constraint at the solution (ours, cold), active-set size median (of those) / max. Ours: whole update "
             "(`<name>_solve`), C harness, -O2, with the default factorisation (`auto`: dense up to N = "
             f"{DENSE_MAX_HORIZON}, stage-wise beyond; *other factorisation*: the same solver on the other one); *hot*: median of repeated calls per problem (in passes over the set, one call of each problem a pass); *evict*: one call "
             f"after writing {hard['evict_bytes'] / 2**20:.0f} MiB (2x the {hard['llc_bytes'] / 2**20:.0f} MiB "
             f"last-level cache), on every k-th problem of the set in order ({hard['config']['evict_samples']} per "
             "set; warm-started from the previous problem on recorded sets). Times are per-problem figures; "
             "median / p99 / max over problems. *CPU clock*: the same hot updates on the thread's CPU clock "
             "(`CLOCK_THREAD_CPUTIME_ID`: preemption by the machine's other processes not counted; native anchors "
             "too, in their cells). "
             f"Iterations: total over the set. Anchor tolerances: {tol}. Caution: ours is the median of "
             f"{hard['config']['reps']} calls per problem, the Python-timed anchors of at most "
             f"{hard['config']['anchor_repeats']} (one once their budget is spent), the native anchors of "
             f"{hard['config']['native_reps']}; on a loaded machine a wall-clock p99 of few samples includes "
             "preemption by other processes, so the p99 ratios flatter ours; the CPU-clock figures (ours, native "
             "DAQP and HPIPM) do not have that bias. The machine's speed drifts over minutes (other "
             "tenants), so our headline is timed twice, before and after the set's anchors; *2nd pass*: the "
             "second pass's median and its ratio to the first. The ratios to the anchors take, per problem, the "
             "slower of our two passes. The two fastest anchors at the median and the two at the p99 are then timed "
             "once more, right after our second pass and followed by our third (seconds apart: *b* in the "
             "fastest-anchor columns, against the slower of our 2nd and 3rd passes per problem; *1st*: the "
             "anchor's first timing against the slower of our first two). An anchor's two timings can differ by "
             "up to 2x while ours stay within a few per cent, so the targets take the smaller of its two ratios: "
             "a verdict holds only when both timings agree.", ""]
    for n, sets in sorted(hard.get("horizons", {}).items(), key=lambda kv: int(kv[0])):
        lines += [f"### N = {n}", "",
                  "| set | problems | active | sizes | ours warm hot med / p99 / max | ours cold hot med / p99 / max | "
                  "ours headline, CPU clock, med / p99 / max | ours evict med / p99 | other factorisation cold med / p99 | "
                  "iterations cold / warm | 2nd pass med (2nd / 1st) | fastest anchor med (x) | "
                  "fastest anchor p99 (x) |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for name, r in set_items(sets):
            lines.append(_summary_row(name, r))
        keys = [f"{s}/{f}/{st}" for s, f, st in ANCHORS]
        lines += ["", f"Anchors at N = {n}: median / p99 us (problems solved of the set where the budget stopped "
                  "it; max |U - U_ref| N):", "",
                  "| set | " + " | ".join(keys) + " |", "|---|" + "---|" * len(keys)]
        for name, r in set_items(sets):
            cells = []
            for k in keys:
                e = r["anchors"].get(k)
                if not e:
                    cells.append("")
                elif "error" in e:
                    cells.append("failed")
                else:
                    part = "" if e["n_problems"] == e["n_planned"] else f" ({e['n_problems']})"
                    cpu = f" (CPU {_f(e['cpu']['median_us'])} / {_f(e['cpu']['p99_us'])})" if "cpu" in e else ""
                    cells.append(f"{_f(e['median_us'])} / {_f(e['p99_us'])}{part}{cpu}; {e['err_max_N']:.0e}")
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _worst_case_table(hard)
    lines += _dense_table(hard)
    cl = hard.get("closed_loop")
    if cl:
        lines += ["### Closed-loop median", "", closed_loop_text(cl) if "error" not in cl else cl["error"], ""]
    return lines


def _worst_case_table(hard: dict) -> list[str]:
    """Instructions per update of the warm-started sequences and the warm start's guess."""
    rows = []
    for n, sets in sorted(hard.get("horizons", {}).items(), key=lambda kv: int(kv[0])):
        for name, r in set_items(sets):
            warm = r["ours"].get("exact/warm/hot", {})
            ins, g, u = warm.get("instructions"), warm.get("guess"), warm.get("update")
            if not ins:
                continue
            guess = (f"{g['exact_share'] * 100:.0f} % | {g['off_median']:.0f} / {g['off_p99']:.0f} / {g['off_max']}"
                     if g and g.get("binding_problems") else "- | -")
            rows.append(f"| {n} | {name} | {ins['median'] / 1e3:,.1f}k / {ins['p99'] / 1e3:,.1f}k / "
                        f"{ins['max'] / 1e3:,.1f}k | {ins['max_over_median']:.2f} | "
                        f"{u['max_us'] / u['median_us']:.2f} | {warm_vs_cold_cell(ins)} | #{ins['worst_problem']}: "
                        f"{ins['worst_rows_at_bound']}, {ins['worst_guess_off']} | {guess} |")
    if not rows:
        return []
    return ["### Worst case of the warm-started sequences", "",
            "Instructions per whole update (callgrind on the harness's `seq` pass: each problem warm-started "
            "from the one before, as on the robot; collection inside the top-level solve only; deterministic), "
            "beside the wall clock's max / median (hot, warm, as the target judges it). *Rows at bound*: rows "
            f"whose slack in our answer is below {ZERO_SLACK_N:.0e} N (a foot at f = 0 has five). *Guess off*: "
            "rows at their bound in the previous answer one step on (what the warm start starts from) but not "
            "in this one, or the other way round; *exact* and *off* over the problems with a row at its bound. "
            "Each row the dual active-set method adds costs it one solve with H (a backward and a forward "
            "sweep over the horizon). *Warm vs cold*: the warm pass's instructions against the same problems "
            "solved cold (harness mode `cold`), over the set / at the p99 / at the max (negative: the warm "
            "start does less work); the iterations it saves (above) cost their rows' solves all the same.", "",
            "| N | set | instructions med / p99 / max | max / median (instructions) | max / median (wall) | "
            "warm vs cold: total / p99 / max | worst problem: rows at bound, guess off | guess exact | "
            "guess off med / p99 / max |",
            "|---|---|---|---|---|---|---|---|---|", *rows, ""]


def warm_vs_cold_cell(ins: dict) -> str:
    """The warm pass's instructions against the cold pass's: total / p99 / max, in per cent
    ("-" when the cold pass is missing, as in results.json from before it was counted)."""
    cold = ins.get("cold")
    if not cold or "total" not in ins:
        return "-"
    return " / ".join(f"{100 * (ins[k] / cold[k] - 1):+.1f} %" for k in ("total", "p99", "max"))


def _dense_table(hard: dict) -> list[str]:
    """Stage-wise (Riccati) against dense Cholesky factorisation, same active-set solver."""
    lines = ["### Dense vs stage-wise factorisation", "",
             "Whole update, hot; median / p99 / max us; *dense / stage-wise* = ratio of the medians (< 1: dense "
             "faster).", "",
             "| N | set | start | stage-wise | dense | dense / stage-wise (median) | (p99) |", "|---|---|---|---|---|---|---|"]
    for n, sets in sorted(hard.get("horizons", {}).items(), key=lambda kv: int(kv[0])):
        for name, r in set_items(sets):
            for start in ("cold", "warm"):
                pair = {e["factorization"]: e for e in (r["ours"].get(f"{v}/{start}/hot") for v in ("exact", "exact_alt"))
                        if e and "factorization" in e}
                a, b = pair.get("riccati"), pair.get("dense")
                if not a or not b:
                    continue
                ua, ub = a["update"], b["update"]
                lines.append(f"| {n} | {name} | {start} | {_f(ua['median_us'])} / {_f(ua['p99_us'])} / "
                             f"{_f(ua['max_us'])} | {_f(ub['median_us'])} / {_f(ub['p99_us'])} / {_f(ub['max_us'])} | "
                             f"{ub['median_us'] / ua['median_us']:.2f} | {ub['p99_us'] / ua['p99_us']:.2f} |")
    return lines + [""]


def _fastest_cell(best: tuple[str, dict] | None, stat: str, ratio: str) -> str:
    """Summary cell of the fastest anchor: its figure and ratio; where it was timed twice, both
    (*1st*; *b*: between our 2nd and 3rd passes), the verdict taking the smaller ratio."""
    if not best:
        return "-"
    key, e = best
    b = e.get("bracket")
    if b:
        return f"{key} 1st {_f(e[stat])} ({e[ratio]:.1f}x), b {_f(b[stat])} ({b[ratio]:.1f}x)"
    return f"{_f(e[stat])} {key} ({e[ratio]:.1f}x)"


def _summary_row(name: str, r: dict) -> str:
    o = r["ours"]
    cold = o["exact/cold/hot"]
    act = cold["active"]

    def mpm(key: str, with_max: bool = True) -> str:
        e = o.get(key)
        if not e:
            return "-"
        u = e["update"]
        return f"{_f(u['median_us'])} / {_f(u['p99_us'])}" + (f" / {_f(u['max_us'])}" if with_max else "")

    warm = o.get("exact/warm/hot")
    c = o[r["headline"]].get("update_cpu")
    cpu = f"{_f(c['median_us'])} / {_f(c['p99_us'])} / {_f(c['max_us'])}" if c else "-"
    iters = f"{cold['iterations_total']} / {warm['iterations_total'] if warm else '-'}"
    ev = "exact/warm/evict" if r["recorded"] else "exact/cold/evict"
    bm, bp = _fastest(r["anchors"], "ratio_median"), _fastest(r["anchors"], "ratio_p99")
    fm = _fastest_cell(bm, "median_us", "ratio_median")
    fp = _fastest_cell(bp, "p99_us", "ratio_p99")
    after = o.get(r["headline"] + "/after")
    second = f"{_f(after['update']['median_us'])} ({after['drift_median']:.2f})" if after else "-"
    return (f"| {name} | {r['n_problems']} | {act['share'] * 100:.0f} % | {act['size_median']:.0f} / {act['size_max']} | "
            f"{mpm('exact/warm/hot')} | {mpm('exact/cold/hot')} | {cpu} | {mpm(ev, False)} | "
            f"{mpm('exact_alt/cold/hot', False)} | {iters} | {second} | {fm} | {fp} |")
