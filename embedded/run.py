"""Cortex-M builds, QEMU runs and the results table of issue #13.

    python embedded/run.py build            # `make embedded`: both targets, -O2 and -Os, N = 10 and 16
    python embedded/run.py report [--quick] # everything: sizes, accuracy, instructions -> embedded/RESULTS.md
    python embedded/run.py render           # RESULTS.md again from RESULTS.json (builds must still exist)

Build folders live under $EMB_ROOT (default build/embedded in the repository).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import emb  # noqa: E402
from mpcgen import cases  # noqa: E402
from mpcgen.cflags import STRICT_CFLAGS  # noqa: E402
from mpcgen.problem import Scalar  # noqa: E402

STRUCT_PARTS = ("workspace", "exact_work", "ric", "condensed")


def _root() -> Path:
    return Path(os.environ.get("EMB_ROOT") or emb.REPO / "build" / "embedded")


@dataclasses.dataclass
class SizeRow:
    target: str
    opt: str
    horizon: int
    sections: dict
    workspace: int
    runtime: int
    stack: int

    @property
    def static_ram(self) -> int:
        return self.sections.get(".data", 0) + self.sections.get(".bss", 0)


def _build(target: emb.Target, opt: emb.Opt, horizon: int, root: Path) -> emb.Build:
    spec = emb.problem_spec(horizon=horizon, scalar=target.scalar)
    folder = emb.generate(spec, root)
    return emb.make_build(target=target, opt=opt, spec=spec, folder=folder, root=root)


def size_row(target: emb.Target, opt: emb.Opt, horizon: int, root: Path) -> SizeRow:
    """Sizes of the build (one case compiled in, its table excluded) and one run for
    the workspace size and the stack high-water mark."""
    b = _build(target, opt, horizon, root)
    params = emb.recorded_params("trot", horizon=horizon, limit=1)
    run = emb.run_elf(target, emb.link(b, params, jobs=emb.env_jobs()))
    sec = emb.section_sizes(b.elf)
    sec[".text"] = sec.get(".text", 0) + sec.get(".vectors", 0) + sec.get(".ARM.exidx", 0)
    return SizeRow(target=target.value, opt=opt.value, horizon=horizon,
                   sections={k: sec.get(k, 0) for k in emb.SIZE_SECTIONS}, workspace=run.workspace_bytes,
                   runtime=run.runtime_bytes, stack=run.stack_used)


def size_table(rows: list[SizeRow]) -> str:
    out = ["| target | scalar | opt | N | .text | .rodata | .data | .bss | static RAM (.data+.bss) | workspace "
           "| mpc_runtime | stack used |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        scalar = emb.Target(r.target).scalar.value
        s = r.sections
        out.append(f"| {r.target} | {scalar} | {r.opt} | {r.horizon} | {s['.text']} | {s['.rodata']} | {s['.data']} "
                   f"| {s['.bss']} | {r.static_ram} ({r.static_ram / 1024:.1f} KiB) | {r.workspace} "
                   f"({r.workspace / 1024:.1f} KiB) | {r.runtime} | {r.stack} |")
    return "\n".join(out)


# ----------------------------------------------------------------------------- datasets
def datasets(horizon: int, *, quick: bool) -> dict[str, np.ndarray]:
    """Parameter vectors at ``horizon``: MIT sample (its own horizons only), the recorded
    closed-loop runs (re-horizoned for N != 10) and random MIT-cost cases of every kind."""
    out: dict[str, np.ndarray] = {}
    mit = emb.mit_params()
    if horizon in mit:
        out["mit"] = mit[horizon][0]
    if horizon >= 10:
        limit = 60 if quick else None
        out["binding"] = emb.recorded_params("binding", horizon=horizon, limit=limit)
        out["trot"] = emb.recorded_params("trot", horizon=horizon, limit=limit)
        rng = np.random.default_rng(1300 + horizon)
        spec = emb.problem_spec(horizon=horizon, scalar=Scalar.DOUBLE)
        kinds = cases.RANDOM_KINDS
        out["random"] = np.array([cases.random_case(rng, horizon=horizon, kind=kinds[i % len(kinds)], mit=True)
                                  .params(spec) for i in range(20 if quick else 140)])
    return out


@dataclasses.dataclass
class RunRow:
    target: str
    opt: str
    horizon: int
    dataset: str
    n: int
    statuses: dict
    max_abs: float       # max |u - x86 double| over cases and forces [N]
    max_ratio: float     # float tolerance ratio (<= 1 passes)
    vs_x86_same: float   # max |u - x86 build of the same scalar| [N]
    params_equal: bool
    insn_median: float
    insn_max: int
    iters_max: int
    build_median: float  # instructions of <problem>_build_qp alone

    def passes(self) -> bool:
        ok = self.max_abs <= emb.DOUBLE_ATOL if self.target == "m7" else self.max_ratio <= 1.0
        return ok and self.params_equal


def run_rows(target: emb.Target, opt: emb.Opt, horizon: int, root: Path, *, quick: bool) -> list[RunRow]:
    b = _build(target, opt, horizon, root)
    spec_d = emb.problem_spec(horizon=horizon, scalar=Scalar.DOUBLE)
    folder_d = emb.generate(spec_d, root)
    rows = []
    for name, params in datasets(horizon, quick=quick).items():
        run = emb.run_elf(target, emb.link(b, params, jobs=emb.env_jobs()))
        _, ref = emb.x86_solve(spec_d, folder_d, params)
        _, same = emb.x86_solve(b.spec, b.folder, params)
        u = run.forces
        st: dict[str, int] = {}
        for c in run.cases:
            st[c.status] = st.get(c.status, 0) + 1
        rows.append(RunRow(target=target.value, opt=opt.value, horizon=horizon, dataset=name, n=len(params),
                           statuses=st, max_abs=float(np.max(np.abs(u - ref))),
                           max_ratio=float(np.max(emb.float_error(u, ref))),
                           vs_x86_same=float(np.max(np.abs(u - same))),
                           params_equal=all(c.params_equal for c in run.cases),
                           insn_median=float(np.median(run.instructions)), insn_max=int(run.instructions.max()),
                           iters_max=max(c.iterations for c in run.cases),
                           build_median=float(np.median(run.build_instructions))))
    return rows


def accuracy_table(rows: list[RunRow]) -> str:
    out = ["| target | opt | N | set | cases | statuses | max abs diff vs x86 double [N] | float tol. ratio "
           "(<= 1) | max diff vs x86 same scalar [N] | pass |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        st = ", ".join(f"{k} {v}" for k, v in sorted(r.statuses.items()))
        out.append(f"| {r.target} | {r.opt} | {r.horizon} | {r.dataset} | {r.n} | {st} | {r.max_abs:.2e} "
                   f"| {r.max_ratio:.3f} | {r.vs_x86_same:.2e} | {'yes' if r.passes() else 'NO'} |")
    return "\n".join(out)


def insn_table(rows: list[RunRow]) -> str:
    out = ["| target | opt | N | set | cases | instructions median | max | max QP iterations "
           "| ms median / max at the board clock | QP build alone, median |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mhz = emb.Target(r.target).clock_mhz
        out.append(f"| {r.target} | {r.opt} | {r.horizon} | {r.dataset} | {r.n} | {r.insn_median:,.0f} "
                   f"| {r.insn_max:,} | {r.iters_max} | {r.insn_median / mhz / 1e3:.2f} / "
                   f"{r.insn_max / mhz / 1e3:.2f} at {mhz} MHz | {r.build_median:,.0f} |")
    return "\n".join(out)


# ----------------------------------------------------------------------------- RAM breakdown
def _ptype(elf: Path, type_name: str) -> list[tuple[str, int]]:
    res = subprocess.run(["gdb", "-batch", "-ex", "set max-value-size unlimited", "-ex", f"ptype/o {type_name}",
                          str(elf)], capture_output=True, text=True)
    fields = []
    for ln in res.stdout.splitlines():
        m = re.match(r"/\*\s+\d+\s+\|\s+(\d+)\s+\*/\s+(.+);$", ln.strip())
        if m and ln.startswith("/*"):
            fields.append((m.group(2).strip(), int(m.group(1))))
    return fields


def ram_breakdown(b: emb.Build, *, min_bytes: int = 1024) -> list[tuple[str, int]]:
    """Members of the workspace and its solver structs of at least ``min_bytes``."""
    if not shutil.which("gdb"):
        return []
    out = []
    for part in STRUCT_PARTS:
        for decl, size in _ptype(b.elf, f"{b.spec.name}_{part}"):
            if size >= min_bytes:
                out.append((f"{part}: {decl}", size))
    return sorted(out, key=lambda t: -t[1])


def double_promotion(b: emb.Build) -> dict[str, int]:
    """-Wdouble-promotion warnings per file of the float build (problem incl. the
    full-QP data file, runtime)."""
    counts: dict[str, int] = {}
    for w in emb.warnings_of(b, "-Wdouble-promotion", jobs=emb.env_jobs()):
        f = Path(w.split(":")[0]).name
        counts[f] = counts.get(f, 0) + 1
    return counts


# ----------------------------------------------------------------------------- commands
def cmd_build(root: Path) -> None:
    """`make embedded`: both targets at -O2 and -Os for N = 10 and 16, sizes table."""
    missing = emb.toolchain_missing()
    if missing:
        raise SystemExit(f"missing tools: {', '.join(missing)} (run scripts/install-system-deps.sh)")
    rows = [size_row(t, o, n, root) for n in (10, 16) for t in emb.Target for o in emb.Opt]
    print(size_table(rows))
    print(f"\nELF files under {root / 'build'}")


def _method(root: Path) -> str:
    gcc = subprocess.run(["arm-none-eabi-gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    qemu = subprocess.run(["qemu-system-arm", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    b = _build(emb.Target.M4F, emb.Opt.O2, 10, root)
    return (f"Toolchain: `{gcc}` (Debian gcc-arm-none-eabi, newlib-nano), `{qemu}`.\n\n"
            f"Flags: `{' '.join(STRICT_CFLAGS)} -mthumb -ffunction-sections "
            "-fdata-sections`, plus `-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard` (m4f, "
            "float problem) or `-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard` (m7, double problem); linked "
            "with `-nostartfiles --specs=nano.specs -Wl,--gc-sections -lm -lc -lgcc` and our own startup "
            "(embedded/startup.c) and linker scripts. The runtime reads no clock of its own: the harness "
            "gives it the board's timer through `mpc_set_clock` (`board_clock_us`, whole microseconds of the "
            "25 MHz timer 0), so `mpc_info.solve_time_us` is measured on the board.\n\n"
            f"QEMU: `{' '.join(emb.qemu_command(emb.Target.M4F, Path('harness.elf')))}` "
            "(mps2-an500 for m7). The harness sets every parameter through the runtime's setters, then "
            "`mpc_solve` (cold start, the default settings), and reads the CMSDK APB timer 0 (25 MHz) "
            "before and after `mpc_solve` only. With `-icount shift=0` QEMU's virtual clock advances 1 ns per "
            "executed instruction, so one timer tick is 40 instructions (checked every run on a loop of "
            "exactly 2 n + 1 instructions: 40.000 per tick; resolution +-40 instructions). "
            "**These are executed instructions, not cycles.** The ms figures assume one instruction per cycle "
            "at the board clock (168 MHz STM32F405-class M4F, 480 MHz STM32H7-class M7) with code and data "
            "in zero-wait-state memory (CCM/TCM): real cycle counts differ (FPU latencies, divides, "
            "branches, flash wait states; the M7's dual issue can be faster than 1 IPC).\n\n"
            f"Double-precision comparisons: the x86-64 host build (gcc, the project's strict flags, -O2) of the "
            f"same problem through `mpcgen.binding.Solver`, cold. Problems: Mini Cheetah, dt 0.026, exact solver "
            f"(Riccati), generated as `emb_n<N>_d|f` (e.g. {b.spec.name}) with `exact_w_rows = "
            f"{emb.EXACT_W_ROWS}` (`mpcgen generate --exact-w-rows {emb.EXACT_W_ROWS}`): the workspace keeps no row "
            "of W = H^-1 N_A (q x nv reals, 57.6 KB of the float build at N = 10 otherwise) and applies W by one "
            "more stage-wise solve per product instead; the x86 builds (bench, tests) keep every row, the "
            "fastest (on x86 the least-RAM layout costs 6-35 % more instructions on binding sets, nothing "
            f"where no constraint binds); and `exact_pdas_at = {emb.EXACT_PDAS_AT}` (`--exact-pdas-at "
            f"{emb.EXACT_PDAS_AT}`): no primal-dual active-set phase for large active sets, whose workspace "
            "(the restricted Hessian's factors, rows and cost-to-go matrices, 60.6 KB in double at N = 10) "
            "the hosted builds keep.\n")


def _ram_section(rows: list[SizeRow], root: Path) -> str:
    lines = []
    for n in (10, 16, 30):
        f = next((r for r in rows if r.target == "m4f" and r.opt == "-O2" and r.horizon == n), None)
        d = next((r for r in rows if r.target == "m7" and r.opt == "-O2" and r.horizon == n), None)
        if f and d:
            lines.append(f"| {n} | {f.static_ram} ({f.static_ram / 1024:.1f} KiB) | {f.workspace} | "
                         f"{d.workspace} ({d.workspace / 1024:.1f} KiB) | {d.static_ram} |")
    b = _build(emb.Target.M4F, emb.Opt.O2, 10, root)
    top = ram_breakdown(b)
    sym = emb.largest_symbols(b.elf, count=6)
    out = ["| N | m4f float static RAM (goal <= 64 KiB at N = 10) | m4f float workspace | m7 double workspace "
           "(goal <= 100 KiB at N = 10) | m7 static RAM |", "|---|---|---|---|---|", *lines, "",
           "Largest static-RAM symbols of the m4f float N = 10 build (`arm-none-eabi-nm -S --size-sort`): "
           + ", ".join(f"`{s}` {z} B" for s, z in sym) + ".", "",
           "What fills the m4f float N = 10 workspace (`gdb ptype/o` on the ELF's debug info, members >= 1 KiB):",
           "", "| struct: member | bytes |", "|---|---|", *[f"| `{d}` | {z} |" for d, z in top]]
    return "\n".join(out)


def collect(root: Path, *, quick: bool) -> dict:
    """Every measurement of the report (sizes at N = 10, 16, 30; runs at -O2 for N = 5
    (MIT) ... 30, at -Os for N = 10; -Wdouble-promotion of the float build)."""
    horizons = (10, 16) if quick else (10, 16, 30)
    sizes = [size_row(t, o, n, root) for n in horizons for t in emb.Target for o in emb.Opt]
    runs: list[RunRow] = []
    for t in emb.Target:
        for n in (5, *horizons):
            runs += run_rows(t, emb.Opt.O2, n, root, quick=quick)
        runs += [r for r in run_rows(t, emb.Opt.OS, 10, root, quick=quick) if r.dataset != "mit"]
    promo = double_promotion(_build(emb.Target.M4F, emb.Opt.O2, 10, root))
    return {"sizes": [dataclasses.asdict(r) for r in sizes], "runs": [dataclasses.asdict(r) for r in runs],
            "double_promotion": promo, "clock_mhz": {t.value: t.clock_mhz for t in emb.Target}}


def _summary(sizes: list[SizeRow], runs: list[RunRow]) -> str:
    def size(t: str, n: int) -> SizeRow | None:
        return next((r for r in sizes if r.target == t and r.opt == "-O2" and r.horizon == n), None)

    out = []
    f10, d10 = size("m4f", 10), size("m7", 10)
    if f10 and d10:
        out.append(f"- Static RAM of the m4f float build at N = 10: {f10.static_ram / 1024:.1f} KiB (goal <= 64 KiB: "
                   f"{'met' if f10.static_ram <= 64 * 1024 else 'not met'}); double workspace at N = 10: "
                   f"{d10.workspace / 1024:.1f} KiB (goal <= 100 KiB: "
                   f"{'met' if d10.workspace <= 100 * 1024 else 'not met'}).")
    bad = [r for r in runs if not r.passes()]
    out.append(f"- Accuracy: {sum(r.n for r in runs)} board solves in {len(runs)} (target, opt, N, set) runs; "
               + ("all within tolerance." if not bad else
                  "outside tolerance: " + ", ".join(f"{r.target} N={r.horizon} {r.dataset}" for r in bad) + "."))
    for t in ("m4f", "m7"):
        rec = [r for r in runs if r.target == t and r.opt == "-O2" and r.horizon == 10 and r.dataset in ("binding", "trot")]
        if rec:
            med = max(r.insn_median for r in rec)
            mx = max(r.insn_max for r in rec)
            bld = max(r.build_median for r in rec)
            mhz = emb.Target(t).clock_mhz
            out.append(f"- {t} N = 10 recorded sets: median update <= {med:,.0f} instructions, max {mx:,} "
                       f"(~{med / mhz / 1e3:.2f} / {mx / mhz / 1e3:.2f} ms at {mhz} MHz, 1 instruction per cycle "
                       f"assumed); of the median, {bld:,.0f} instructions are the QP build alone.")
    return "\n".join(out)


def _findings(runs: list[RunRow], root: Path) -> str:
    """Computed observations: where the float build emulates double, float vs x86 float."""
    out = []
    share = {}
    for t in ("m4f", "m7"):
        rec = [r for r in runs if r.target == t and r.opt == "-O2" and r.horizon == 10 and r.dataset == "trot"]
        if rec:
            share[t] = (rec[0].build_median, rec[0].insn_median)
    if len(share) == 2:
        b = _build(emb.Target.M4F, emb.Opt.O2, 10, root)
        calls = ", ".join(f"`{f}` {c}" for f, c in emb.soft_double_calls(b.elf))
        out.append(f"- The m4f float build spends {share['m4f'][0]:,.0f} of {share['m4f'][1]:,.0f} instructions of a "
                   f"trot update (N = 10) in the QP build, the m7 double build {share['m7'][0]:,.0f}: the model "
                   "(CasADi code, `casadi_real` double), the parameter check and the workspace's model arrays "
                   "stay double in float builds and run in software double on the single-precision FPU. Call "
                   f"sites of `__aeabi_d{{add,sub,mul,div}}` by function: {calls}.")
    same = [r.vs_x86_same for r in runs if r.target == "m4f"]
    if same:
        out.append(f"- The m4f float forces differ from the x86 float build of the same problem by at most "
                   f"{max(same):.1e} N over every set: the float error is the algorithm's, not the board's "
                   "(both use IEEE single, no FMA contraction under -std=c99).")
    return "\n".join(out)


def render(data: dict, root: Path, *, note: str = "") -> str:
    sizes = [SizeRow(**r) for r in data["sizes"]]
    runs = [RunRow(**r) for r in data["runs"]]
    promo = data["double_promotion"]
    text = ["# Cortex-M builds and QEMU runs (issue #13)", "",
            "Produced by `python embedded/run.py report` (embedded/run.py, embedded/emb.py); raw numbers in "
            "RESULTS.json." + (f" {note}" if note else ""), "", "## Summary", "", _summary(sizes, runs),
            _findings(runs, root), "",
            "## Method", "", _method(root), "## Sizes", "",
            "Linked harness ELF (problem + runtime + startup/harness, `--gc-sections`; the compiled-in case "
            "table is its own section and not counted). `.text` includes the vector table; `static RAM` is "
            ".data + .bss and includes the harness's own buffers (2 KiB at N = 10: the output line and a "
            "parameter copy); `workspace` is `sizeof(<name>_workspace)`, `mpc_runtime` the runtime struct that "
            "holds it (both inside .bss); `stack used` is the painted-stack high-water mark over the run.", "",
            size_table(sizes), "",
            "Strict flags: every object above compiles with `-Werror` on both targets (the build fails "
            "otherwise). `-Wdouble-promotion` on the float build (problem and runtime), warnings per file: "
            + (", ".join(f"{k} {v}" for k, v in sorted(promo.items())) or "none") + ".", "",
            "## RAM", "", _ram_section(sizes, root), "",
            "## Accuracy in QEMU", "",
            "Tolerances: m7 (double) within 1e-9 N of x86 double; m4f (float) within 1e-3 relative or 0.05 N, "
            "whichever is larger (ratio <= 1), of x86 double. Sets: `mit` the 40 MIT sample cases (their own "
            "horizons 5, 10, 16), `binding` tests/data/trot_mujoco_binding.npz (251, friction rows bind), "
            "`trot` bench/data/trot_mujoco.npz (520), both re-horizoned for N != 10 "
            "(`mpcgen.bench.record.rehorizon`), `random` `mpcgen.cases.random_case(mit=True)` over all kinds "
            "(standing ... flight). The last column compares with the x86 build of the same scalar type.", "",
            accuracy_table(runs), "",
            "## Instructions per update", "",
            "Instructions of one `mpc_solve` (cold); the last column is `<name>_build_qp` alone (model, "
            "condensing, QP build) on the same parameters.", "", insn_table(runs), ""]
    return "\n".join(text)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=("build", "report", "render"))
    ap.add_argument("--quick", action="store_true", help="report: N = 10, 16 and fewer recorded cases")
    ap.add_argument("--out", type=Path, default=emb.HERE / "RESULTS.md", help="Markdown; the JSON goes beside it")
    ap.add_argument("--note", default="", help="a sentence for the top of RESULTS.md (e.g. the commit measured)")
    args = ap.parse_args(argv)
    root = _root()
    if args.command == "build":
        cmd_build(root)
        return
    raw = args.out.with_suffix(".json")
    if args.command == "report":
        raw.write_text(json.dumps(collect(root, quick=args.quick), indent=1) + "\n")
    args.out.write_text(render(json.loads(raw.read_text()), root, note=args.note))
    print(args.out.read_text())


if __name__ == "__main__":
    main()
