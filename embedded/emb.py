"""Cortex-M builds and QEMU runs of generated problems (issue #13): the library behind
``embedded/run.py``, ``make embedded`` and ``tests/test_embedded.py``.

A *build* is one generated problem + the mpcgen runtime + the bare-metal harness of this
folder (startup.c, board.c, harness.c), cross-compiled by ``embedded/Makefile`` for one
target at one optimisation level, with a table of parameter vectors compiled in. A *run*
boots it on the QEMU MPS2 board of its target with semihosting, the harness solves every
case cold through the runtime and prints status, emulator timer ticks and first-step
forces (IEEE bits), which :func:`parse_output` reads back.

Instruction counts: QEMU runs with ``-icount shift=0`` (virtual time advances exactly
1 ns per executed instruction) and the harness reads the CMSDK timer (25 MHz board clock,
so one tick = 40 instructions) around each ``mpc_solve``; the harness also times a loop
of exactly 2 n + 1 instructions, from which :class:`Run` checks the 40 instructions per
tick. These are instruction counts, not cycles.
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from mpcgen import build, cases, codegen
from mpcgen.binding import STATUS_NAMES, Solver
from mpcgen.problem import ProblemSpec, Scalar

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
MIT_SAMPLE = REPO / "tests" / "data" / "mit_reference_sample.json"
RECORDED = {
    "binding": REPO / "tests" / "data" / "trot_mujoco_binding.npz",
    "trot": REPO / "bench" / "data" / "trot_mujoco.npz",
}
HARNESS_FILES = ("startup.c", "board.c", "harness.c", "board.h", "emb_cases.h", "Makefile", "sections.ld",
                 "mps2_an386.ld", "mps2_an500.ld")
RUNTIME_FILES = ("mpc_runtime.c", "mpc_runtime.h", "mpc_gait.c", "mpc_gait.h", "mpc_reference.c",
                 "mpc_reference.h")
INSTRUCTIONS_PER_TICK = 40  # 1 ns per instruction (-icount shift=0), 25 MHz timer
TICKS_PER_US = 25  # the 25 MHz board clock: board_clock_us, the runtime's clock on the board
SIZE_SECTIONS = (".text", ".rodata", ".data", ".bss")

# x86 double vs emulator: the acceptance tolerances of issue #13.
DOUBLE_ATOL = 1e-9
FLOAT_RTOL, FLOAT_ATOL = 1e-3, 0.05


class Target(enum.Enum):
    """A Cortex-M target: its harness build and its QEMU board."""

    M4F = "m4f"
    M7 = "m7"

    @property
    def machine(self) -> str:
        return {"m4f": "mps2-an386", "m7": "mps2-an500"}[self.value]

    @property
    def scalar(self) -> Scalar:
        """The scalar its FPU does in hardware: single on the M4F, double on the M7."""
        return Scalar.FLOAT if self is Target.M4F else Scalar.DOUBLE

    @property
    def clock_mhz(self) -> int:
        """Clock of a typical real board: STM32F405 (M4F) 168 MHz, STM32H743 (M7) 480 MHz."""
        return 168 if self is Target.M4F else 480


class Opt(enum.Enum):
    O2 = "-O2"
    OS = "-Os"


class EmbeddedError(RuntimeError):
    """A cross build or an emulator run failed; the message holds the tool's output."""


def toolchain_missing() -> list[str]:
    """Names of the tools that are not on PATH (empty when everything is installed)."""
    tools = ("arm-none-eabi-gcc", "arm-none-eabi-size", "arm-none-eabi-nm", "qemu-system-arm", "make")
    return [t for t in tools if shutil.which(t) is None]


# ----------------------------------------------------------------------------- problems
#: Rows of W = H^-1 N_A the boards' exact solver keeps: none, the least-RAM layout
#: (``ProblemSpec.exact_w_rows``; hosted builds keep every row, the fastest).
EXACT_W_ROWS = 0
#: When the boards' exact solver switches to its primal-dual active-set phase: never, which
#: also leaves its workspace out (``ProblemSpec.exact_pdas_at``; hosted builds use the
#: default).
EXACT_PDAS_AT = 0


def problem_spec(*, horizon: int, scalar: Scalar) -> ProblemSpec:
    """The Mini Cheetah problem of ``horizon`` (MIT defaults) in the least-RAM layout,
    named emb_n<N>_d|f."""
    suffix = "f" if scalar is Scalar.FLOAT else "d"
    return ProblemSpec(name=f"emb_n{horizon}_{suffix}", horizon=horizon, scalar=scalar,
                       exact_w_rows=EXACT_W_ROWS, exact_pdas_at=EXACT_PDAS_AT)


def _digest(paths: Sequence[Path], extra: str = "") -> str:
    h = hashlib.sha256(extra.encode())
    for p in paths:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def generate(spec: ProblemSpec, root: Path) -> Path:
    """The generated folder of ``spec`` under ``root``. Files are rewritten only when
    the generator's output changed, so make's timestamps stay valid across calls."""
    folder = root / "gen" / spec.name
    fresh = codegen.generate(spec, root / "gen" / "tmp" / spec.name)
    folder.mkdir(parents=True, exist_ok=True)
    names = {f.name for f in fresh.iterdir()}
    for f in sorted(folder.iterdir()):
        if f.name not in names:
            f.unlink()
    for f in sorted(fresh.iterdir()):
        dst = folder / f.name
        if not dst.exists() or dst.read_bytes() != f.read_bytes():
            shutil.copyfile(f, dst)
    return folder


# ----------------------------------------------------------------------------- cases
def mit_params() -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """MIT sample cases by horizon: (parameter vectors, MIT's first-step forces (n, 12))."""
    data = json.loads(MIT_SAMPLE.read_text())
    out: dict[int, tuple[list, list]] = {}
    for c in data["cases"]:
        case = cases.parse_case(c)
        spec = problem_spec(horizon=case.horizon, scalar=Scalar.DOUBLE)
        ps, fs = out.setdefault(case.horizon, ([], []))
        ps.append(case.params(spec))
        fs.append(np.asarray(c["expected"]["forces"], dtype=float).reshape(12))
    return {n: (np.array(ps), np.array(fs)) for n, (ps, fs) in sorted(out.items())}


def recorded_params(name: str, *, horizon: int = 10, limit: int | None = None) -> np.ndarray:
    """Parameter vectors of a recorded closed-loop run (``RECORDED``), at ``horizon``
    (other horizons by ``mpcgen.bench.record.rehorizon``, as the bench does)."""
    from mpcgen.bench.record import rehorizon  # the bench's own re-horizon rule

    params = np.load(RECORDED[name])["params"][:limit]
    if horizon == 10:
        return params
    src = problem_spec(horizon=10, scalar=Scalar.DOUBLE)
    dst = problem_spec(horizon=horizon, scalar=Scalar.DOUBLE)

    def one(p: np.ndarray) -> np.ndarray:
        try:
            return rehorizon(p, src, dst, gait="trotting")
        except ValueError:  # the standing phase before the trot of the binding recording
            return rehorizon(p, src, dst, gait="standing")

    return np.array([one(p) for p in params])


def write_cases(params: np.ndarray, path: Path) -> None:
    """The C table of ``params`` (one row per case), exact: C99 hex float literals."""
    rows = ",\n".join("{" + ", ".join(float(x).hex() for x in row) + "}" for row in params)
    path.write_text('#include "emb_cases.h"\n\n'
                    f"const int emb_n_cases = {len(params)};\n"
                    f"const double emb_cases[][MPC_NP] = {{\n{rows}\n}};\n")


# ----------------------------------------------------------------------------- builds
@dataclasses.dataclass(frozen=True)
class Build:
    target: Target
    opt: Opt
    spec: ProblemSpec
    folder: Path  # generated problem
    out: Path     # objects, map, ELF files

    @property
    def elf(self) -> Path:
        return self.out / "harness.elf"


def make_build(*, target: Target, opt: Opt, spec: ProblemSpec, folder: Path, root: Path) -> Build:
    """A build folder under ``root``, keyed by the content of everything it compiles
    (problem, runtime, harness, target, flags) so unchanged builds reuse their objects."""
    srcs = sorted(folder.glob("*.[ch]")) + [REPO / "runtime" / f for f in RUNTIME_FILES] \
        + [HERE / f for f in HARNESS_FILES]
    key = _digest(srcs, f"{target.value}{opt.value}{spec.name}")
    return Build(target=target, opt=opt, spec=spec, folder=folder,
                 out=root / "build" / f"{spec.name}-{target.value}{opt.value}-{key}")


def _make(b: Build, goal: str, *, jobs: int, extra: Sequence[str] = ()) -> str:
    cmd = ["make", "-s", "-C", str(HERE), f"-j{jobs}", goal, f"TARGET={b.target.value}", f"OPT={b.opt.value}",
           f"PROBLEM_DIR={b.folder}", f"PROBLEM={b.spec.name}", f"CASES={b.out / 'emb_cases.c'}",
           f"OUT={b.out}", f"PYTHON={sys.executable}", *extra]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise EmbeddedError(f"{' '.join(cmd)}\n{res.stdout}\n{res.stderr}")
    return res.stdout + res.stderr


def link(b: Build, params: np.ndarray, *, jobs: int = 2) -> Path:
    """Builds ``b`` with ``params`` as its case table; returns the ELF."""
    b.out.mkdir(parents=True, exist_ok=True)
    write_cases(params, b.out / "emb_cases.c")
    (b.out / "emb_cases.o").unlink(missing_ok=True)
    _make(b, "all", jobs=jobs)
    return b.elf


def warnings_of(b: Build, flag: str, *, jobs: int = 2) -> list[str]:
    """Compiler warnings of the problem + runtime objects (with the full-QP data file if
    the folder has one) under an extra warning ``flag`` (e.g. -Wdouble-promotion), not as errors."""
    probe = dataclasses.replace(b, out=b.out.with_name(b.out.name + "-warn" + flag.lstrip("-")))
    out = _make(probe, "objects", jobs=jobs, extra=["QP_DATA=1", f"EXTRA_CFLAGS={flag} -Wno-error={flag[2:]}"])
    return [ln for ln in out.splitlines() if "warning:" in ln]


def section_sizes(elf: Path) -> dict[str, int]:
    """Bytes per section (``arm-none-eabi-size -A``)."""
    res = subprocess.run(["arm-none-eabi-size", "-A", str(elf)], capture_output=True, text=True, check=True)
    sizes: dict[str, int] = {}
    for ln in res.stdout.splitlines():
        parts = ln.split()
        if len(parts) == 3 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def largest_symbols(elf: Path, *, kinds: str = "bBdD", count: int = 8) -> list[tuple[str, int]]:
    """The largest static-RAM (kinds bBdD) or flash (tTrR) symbols: (name, bytes)."""
    res = subprocess.run(["arm-none-eabi-nm", "-S", "--size-sort", "-r", str(elf)], capture_output=True,
                         text=True, check=True)
    out = []
    for ln in res.stdout.splitlines():
        parts = ln.split()
        if len(parts) == 4 and parts[2] in kinds:
            out.append((parts[3], int(parts[1], 16)))
    return out[:count]


def struct_layout(elf: Path, type_name: str) -> str:
    """``ptype/o`` of a C type from the ELF's debug info (host gdb), or '' without gdb."""
    if shutil.which("gdb") is None:
        return ""
    res = subprocess.run(["gdb", "-batch", "-ex", f"ptype/o {type_name}", str(elf)], capture_output=True,
                         text=True)
    return res.stdout


# ----------------------------------------------------------------------------- runs
@dataclasses.dataclass(frozen=True)
class CaseResult:
    setter_error: int
    status: str
    iterations: int
    n_active: int
    ticks: int
    params_equal: bool
    build_ticks: int    # <problem>_build_qp alone (the model, condensing, QP build)
    forces: np.ndarray  # (12,)
    solve_us: int       # mpc_info.solve_time_us: the runtime's own timing through its clock hook

    @property
    def instructions(self) -> int:
        return self.ticks * INSTRUCTIONS_PER_TICK

    @property
    def build_instructions(self) -> int:
        return self.build_ticks * INSTRUCTIONS_PER_TICK


@dataclasses.dataclass(frozen=True)
class Run:
    horizon: int
    np_: int
    workspace_bytes: int
    runtime_bytes: int
    scalar_bytes: int
    calibration_ticks: int
    calibration_loops: int
    cases: list[CaseResult]
    stack_used: int
    stack_reserved: int

    @property
    def instructions_per_tick(self) -> float:
        """Measured from the calibration loop (2 n + 1 instructions)."""
        return (2 * self.calibration_loops + 1) / self.calibration_ticks

    @property
    def forces(self) -> np.ndarray:
        return np.array([c.forces for c in self.cases])

    @property
    def instructions(self) -> np.ndarray:
        return np.array([c.instructions for c in self.cases])

    @property
    def build_instructions(self) -> np.ndarray:
        return np.array([c.build_instructions for c in self.cases])


def _hex_double(s: str) -> float:
    return struct.unpack("<d", int(s, 16).to_bytes(8, "little"))[0]


def parse_output(text: str) -> Run:
    """Reads the harness's lines (see harness.c)."""
    head = calib = stack = None
    results: list[CaseResult] = []
    done = False
    for ln in text.splitlines():
        f = ln.split()
        if not f:
            continue
        if f[0] == "H":
            head = [int(x, 16) for x in f[1:7]]
        elif f[0] == "K":
            calib = (int(f[1], 16), int(f[2], 16))
        elif f[0] == "C":
            v = [int(x, 16) for x in f[2:9]]
            err = v[0] - (1 << 32) if v[0] >= 1 << 31 else v[0]
            status = STATUS_NAMES.get(v[1], f"unknown({v[1]})")
            results.append(CaseResult(setter_error=err, status=status, iterations=v[2], n_active=v[3], ticks=v[4],
                                      params_equal=bool(v[5]), build_ticks=v[6],
                                      forces=np.array([_hex_double(x) for x in f[9:21]]),
                                      solve_us=int(f[21], 16)))
        elif f[0] == "S":
            stack = (int(f[1], 16), int(f[2], 16))
        elif f[0] == "E":
            done = True
    if head is None or calib is None or stack is None or not done or len(results) != head[4]:
        raise EmbeddedError(f"incomplete harness output:\n{text[-2000:]}")
    return Run(horizon=head[0], np_=head[1], workspace_bytes=head[2], runtime_bytes=head[3], scalar_bytes=head[5],
               calibration_ticks=calib[0], calibration_loops=calib[1], cases=results, stack_used=stack[0],
               stack_reserved=stack[1])


def qemu_command(target: Target, elf: Path) -> list[str]:
    return ["qemu-system-arm", "-machine", target.machine, "-nographic", "-monitor", "none", "-serial", "none",
            "-semihosting-config", "enable=on,target=native", "-icount", "shift=0,align=off,sleep=off",
            "-kernel", str(elf)]


def run_elf(target: Target, elf: Path, *, timeout: float = 600.0) -> Run:
    """Boots ``elf`` on the target's board and parses what the harness printed."""
    # QEMU 7.2 writes the semihosting console to stderr when stdout is not a terminal
    res = subprocess.run(qemu_command(target, elf), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=timeout)
    if res.returncode != 0:
        raise EmbeddedError(f"qemu exit {res.returncode}:\n{res.stdout[-2000:]}")
    return parse_output(res.stdout)


# ----------------------------------------------------------------------------- x86 reference
def x86_solve(spec: ProblemSpec, folder: Path, params: np.ndarray) -> tuple[list[str], np.ndarray]:
    """Statuses and first-step forces (n, 12) of the host build of ``folder`` (cold)."""
    lib = build.compile_shared(build.problem_sources(folder), build.cache_dir() / "emb" / f"lib{spec.name}.so",
                               include_dirs=[folder])
    solver = Solver(lib, spec)
    statuses, forces = [], []
    for p in params:
        r = solver.solve(p, warm_start=False)
        statuses.append(r.status)
        forces.append(r.forces.reshape(12))
    return statuses, np.array(forces)


def float_error(u: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per case, the largest |u - ref| over max(0.05 N, 1e-3 |ref|): <= 1 passes the
    float tolerance (1e-3 relative or 0.05 N, whichever is larger)."""
    allowed = np.maximum(FLOAT_ATOL, FLOAT_RTOL * np.abs(ref))
    return np.max(np.abs(u - ref) / allowed, axis=1)


def env_jobs() -> int:
    """Parallel compile jobs: $EMB_JOBS, default 2 (the machine is shared)."""
    return int(os.environ.get("EMB_JOBS", "2"))


def soft_double_calls(elf: Path, *, count: int = 5) -> list[tuple[str, int]]:
    """Functions of ``elf`` with the most call sites of the software double-precision
    routines (__aeabi_dadd/dsub/dmul/ddiv): where a single-precision FPU emulates double."""
    res = subprocess.run(["arm-none-eabi-objdump", "-d", str(elf)], capture_output=True, text=True, check=True)
    calls: dict[str, int] = {}
    func = ""
    for ln in res.stdout.splitlines():
        if ln.endswith(">:") and " <" in ln:
            func = ln.split(" <", 1)[1][:-2]
        elif "bl\t" in ln and any(f"<__aeabi_d{op}>" in ln for op in ("add", "sub", "mul", "div")):
            calls[func] = calls.get(func, 0) + 1
    return sorted(calls.items(), key=lambda t: -t[1])[:count]
