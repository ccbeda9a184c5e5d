"""Ours, measured in C: the timing harness (``bench_update.c``), code and workspace
size, and callgrind instruction counts of whole MPC updates."""
from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np

from mpcgen import build
from mpcgen.problem import ProblemSpec

HERE = Path(__file__).resolve().parent
HARNESS_C = HERE / "bench_update.c"
SIZE_MAIN_C = HERE / "size_main.c"

#: Compiler flag sets (also used to link): the headline build, the tuned one, and one under
#: ASan + UBSan that stops at the first finding (tests/test_pdas.py runs the hard sets on it).
OPT_FLAGS: dict[str, tuple[str, ...]] = {
    "O2": ("-O2",),
    "O3native": ("-O3", "-march=native"),
    "sanitize": ("-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined",
                 "-fno-sanitize-recover=all"),
}
STRICT = build.STRICT_CFLAGS  # the one list (mpcgen/cflags.py)


class HarnessError(RuntimeError):
    """The harness failed to build or run."""


def bench_dir() -> Path:
    d = build.cache_dir() / "bench"
    d.mkdir(parents=True, exist_ok=True)
    return d


def _defines(spec: ProblemSpec) -> list[str]:
    name = spec.name
    return [f'-DPROBLEM_HEADER="{name}.h"', f"-DPFX(x)={name}_##x", f"-DPROBLEM_UPPER={name.upper()}"]


def _run(cmd: Sequence[str], **kw) -> subprocess.CompletedProcess:
    res = subprocess.run(list(cmd), capture_output=True, text=True, **kw)
    if res.returncode != 0:
        raise HarnessError(f"{' '.join(map(str, cmd))} failed ({res.returncode}):\n{res.stderr[-3000:]}")
    return res


def _cached_binary(key_parts: Sequence[str], sources: Sequence[Path], stem: str) -> tuple[Path, bool]:
    h = hashlib.sha256()
    for k in key_parts:
        h.update(k.encode())
    for s in sources:
        h.update(Path(s).read_bytes())
    out = bench_dir() / f"{stem}-{h.hexdigest()[:12]}"
    return out, out.exists()


def update_sources(folder: Path) -> tuple[list[Path], list[Path]]:
    """(sources an MPC update needs, sources it may not): the generated QP-export file
    (``*_qp_data.c``: the condensed / sparse QP functions for other solvers) is compiled
    only if linking without it fails."""
    srcs = build.problem_sources(folder)
    optional = [s for s in srcs if s.name.endswith("_qp_data.c")]
    return [s for s in srcs if s not in optional], optional


def _compile_jobs(jobs: Sequence[tuple[Sequence[str], Path, Path]]) -> None:
    """Compile (cmd, source, object) jobs, all at once (the CasADi file dominates)."""
    procs = [(subprocess.Popen([*cmd, "-c", str(src), "-o", str(obj)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True), src) for cmd, src, obj in jobs]
    for proc, src in procs:
        _, err = proc.communicate()
        if proc.returncode != 0:
            raise HarnessError(f"compiling {src} failed:\n{err[-3000:]}")


def _compile_objects(cmd: Sequence[str], sources: Sequence[Path], objdir: Path) -> list[Path]:
    objs = [objdir / (src.stem + ".o") for src in sources]
    _compile_jobs([(cmd, src, obj) for src, obj in zip(sources, objs)])
    return objs


def _link(objs: Sequence[Path], out: Path, extra: Sequence[str] = ()) -> bool:
    res = subprocess.run([build.compiler(), *map(str, objs), *extra, "-o", str(out), "-lm"], capture_output=True,
                         text=True)
    return res.returncode == 0


def compile_harness(spec: ProblemSpec, folder: Path, opt: str = "O2") -> Path:
    """The harness executable for one generated problem folder and flag set (cached)."""
    folder = Path(folder)
    needed, optional = update_sources(folder)
    sources = [HARNESS_C, *needed]
    headers = sorted(folder.glob("*.h"))
    cmd = [build.compiler(), *STRICT, *OPT_FLAGS[opt], f"-I{folder}", *_defines(spec)]
    out, cached = _cached_binary([*cmd, opt], [*sources, *optional, *headers], f"update_{spec.name}_{opt}")
    if cached:
        return out
    objdir = Path(tempfile.mkdtemp(prefix="objs-", dir=bench_dir()))
    try:
        objs = _compile_objects(cmd, sources, objdir)
        tmp = out.with_name(out.name + f".tmp{os.getpid()}")
        if not _link(objs, tmp, OPT_FLAGS[opt]):
            objs += _compile_objects(cmd, optional, objdir)
            if not _link(objs, tmp, OPT_FLAGS[opt]):
                _run([build.compiler(), *map(str, objs), *OPT_FLAGS[opt], "-o", str(tmp), "-lm"])
        os.replace(tmp, out)
    finally:
        shutil.rmtree(objdir, ignore_errors=True)
    return out


@dataclasses.dataclass(frozen=True)
class HarnessResult:
    """Per case (problem) of one harness run."""

    median_us: np.ndarray  # (M,) whole update, median over repetitions
    p99_us: np.ndarray  # (M,) 99th percentile over repetitions
    min_us: np.ndarray  # (M,)
    build_us: np.ndarray  # (M,) check + model + condense, as the update does it (mean)
    iterations: np.ndarray  # (M,) int
    status: np.ndarray  # (M,) int, 0 = solved
    n_active: np.ndarray  # (M,) int (exact solver)
    u: np.ndarray  # (M, 12 N) forces of each case's last update
    reps: int
    mode: str
    cpu_median_us: np.ndarray | None = None  # (M,) the same updates on the thread's CPU clock


def _pin() -> list[str]:
    """Run on the last core (less scheduler noise) when taskset is there."""
    ncpu = os.cpu_count() or 1
    if shutil.which("taskset") and ncpu > 1:
        return ["taskset", "-c", str(ncpu - 1)]
    return []


def llc_bytes() -> int:
    """Size of the largest cache of CPU 0 (sysfs; 32 MiB if unknown)."""
    best = 0
    for f in Path("/sys/devices/system/cpu/cpu0/cache").glob("index*/size"):
        m = re.fullmatch(r"(\d+)([KMG]?)", f.read_text().strip())
        if m:
            best = max(best, int(m.group(1)) * {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30}[m.group(2)])
    return best or 32 << 20


def evict_bytes() -> int:
    """The cold-cache runs' eviction buffer: twice the last-level cache."""
    return 2 * llc_bytes()


def run_harness(binary: Path, params: np.ndarray, *, reps: int, mode: str, nu: int,
                evict: int = 0, evict_every: int = 1) -> HarnessResult:
    """Run the harness on parameter vectors (M, NP); ``evict`` > 0: write a buffer of
    that many bytes before the timed updates of cases 0, evict_every, 2 evict_every, ...
    (cold caches; the other cases are timed hot)."""
    with tempfile.TemporaryDirectory(dir=bench_dir()) as tmp:
        pfile, ufile = Path(tmp, "params.bin"), Path(tmp, "u.bin")
        np.ascontiguousarray(params, dtype=np.float64).tofile(pfile)
        res = _run([*_pin(), str(binary), str(pfile), str(reps), mode, str(ufile), str(int(evict)),
                    str(int(evict_every))])
        u = np.fromfile(ufile, dtype=np.float64).reshape(-1, nu)
    rows = np.array([[float(v) for v in line.split()] for line in res.stdout.strip().splitlines()])
    if rows.shape[0] != params.shape[0]:
        raise HarnessError(f"harness printed {rows.shape[0]} lines for {params.shape[0]} cases")
    return HarnessResult(median_us=rows[:, 0], p99_us=rows[:, 1], min_us=rows[:, 2], build_us=rows[:, 3],
                         iterations=rows[:, 4].astype(int), status=rows[:, 5].astype(int),
                         n_active=rows[:, 6].astype(int), u=u, reps=reps, mode=mode,
                         cpu_median_us=rows[:, 7] if rows.shape[1] > 7 else None)


def struct_sizes(binary: Path) -> dict[str, int]:
    """sizeof(workspace), sizeof(settings), sizeof(info) of the problem (bytes); the
    harness also checks ``<name>_workspace_size()`` returns the same."""
    out = _run([str(binary), "--sizes"]).stdout.split()
    return {"workspace": int(out[0]), "settings": int(out[1]), "info": int(out[2])}


def _size_of(path: Path) -> dict[str, int]:
    """text, data, bss (Berkeley format: rodata is counted in text)."""
    line = _run(["size", "-B", str(path)]).stdout.strip().splitlines()[1].split()
    return {"text": int(line[0]), "data": int(line[1]), "bss": int(line[2])}


def code_size(spec: ProblemSpec, folder: Path, opt: str = "O2") -> dict:
    """``size`` of each object an MPC update compiles, and of what a program running one
    update links in with dead code removed (cached by sources and flags)."""
    folder = Path(folder)
    cc = build.compiler()
    cflags = [*STRICT, *OPT_FLAGS[opt], f"-I{folder}", *_defines(spec)]
    needed, _ = update_sources(folder)
    stamp, cached = _cached_binary([cc, *cflags, "size"], [SIZE_MAIN_C, *needed, *sorted(folder.glob("*.h"))],
                                   f"size_{spec.name}_{opt}.json")
    if cached:
        return json.loads(stamp.read_text())
    sections = ["-ffunction-sections", "-fdata-sections"]
    objects: dict[str, dict[str, int]] = {}
    with tempfile.TemporaryDirectory(dir=bench_dir()) as tmp:
        plain = [Path(tmp, src.stem + ".o") for src in needed]
        objs = [Path(tmp, src.stem + ".gc.o") for src in needed]
        _compile_jobs([([cc, *cflags], src, obj) for src, obj in zip(needed, plain)]
                      + [([cc, *cflags, *sections], src, obj) for src, obj in zip(needed, objs)])
        for src, obj in zip(needed, plain):
            objects[src.name] = _size_of(obj)
        prog, base = Path(tmp, "prog"), Path(tmp, "base")
        _run([cc, *cflags, *sections, str(SIZE_MAIN_C), *map(str, objs), "-Wl,--gc-sections", "-o", str(prog), "-lm"])
        _run([cc, *cflags, *sections, "-DBASELINE", str(SIZE_MAIN_C), "-Wl,--gc-sections", "-o", str(base), "-lm"])
        sp, sb = _size_of(prog), _size_of(base)
    total = {k: sum(o[k] for o in objects.values()) for k in ("text", "data", "bss")}
    linked = {k: sp[k] - sb[k] for k in ("text", "data", "bss")}
    out = {"objects": objects, "objects_total": total, "update_linked": linked, "flags": " ".join(OPT_FLAGS[opt])}
    stamp.write_text(json.dumps(out, sort_keys=True))
    return out


def have_valgrind() -> bool:
    return shutil.which("valgrind") is not None


def callgrind_per_update(binary: Path, params: np.ndarray, spec: ProblemSpec, mode: str = "seq") -> np.ndarray:
    """Instructions (Ir) of each ``<name>_solve`` call, one per case, over one pass of the
    cases in order: ``mode`` "seq" warm-starts each from the one before (the robot's
    sequence), "cold" solves each from scratch. Callgrind collects inside the top-level solve
    only and dumps after each call. Deterministic for a given binary and data, so a ratio of
    two of them does not move with the machine's load."""
    if mode not in ("seq", "cold"):
        raise ValueError(f"mode must be seq or cold, not {mode!r}")
    fn = f"{spec.name}_solve"  # the exact name: a pattern would also match nested *_solve
    counts: dict[int, int] = {}
    with tempfile.TemporaryDirectory(dir=bench_dir()) as tmp:
        pfile, cg = Path(tmp, "params.bin"), Path(tmp, "callgrind.out")
        np.ascontiguousarray(params, dtype=np.float64).tofile(pfile)
        _run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", f"--toggle-collect={fn}",
              f"--dump-after={fn}", str(binary), str(pfile), "1", mode])
        for f in Path(tmp).glob("callgrind.out.*"):
            m = re.search(r"^summary:\s*(\d+)", f.read_text(), flags=re.M)
            if m and f.suffix[1:].isdigit():
                counts[int(f.suffix[1:])] = int(m.group(1))
    n = int(params.shape[0])
    if sorted(counts) != list(range(1, n + 1)):
        raise HarnessError(f"callgrind dumped {len(counts)} {fn} calls for {n} cases")
    return np.array([counts[i] for i in range(1, n + 1)], dtype=np.int64)


def callgrind(binary: Path, params: np.ndarray, spec: ProblemSpec,
              functions: Sequence[str] = ("solve", "model", "condense")) -> dict:
    """Instructions (Ir, inclusive) per call of ``<name>_<function>`` over one
    warm-started pass of the cases in order (harness mode ``seq``): deterministic for a
    given binary and data."""
    out = {}
    with tempfile.TemporaryDirectory(dir=bench_dir()) as tmp:
        pfile, cg = Path(tmp, "params.bin"), Path(tmp, "callgrind.out")
        np.ascontiguousarray(params, dtype=np.float64).tofile(pfile)
        _run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", str(binary), str(pfile), "1", "seq"])
        text = _run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(cg)]).stdout
    for fn in functions:
        m = re.search(rf"^\s*([\d,]+)\s+\(\s*[\d.]+%\)\s+\S*:{spec.name}_{fn}\b", text, flags=re.M)
        if not m:
            if fn == functions[0]:
                raise HarnessError(f"{spec.name}_{fn} not in the callgrind profile")
            continue  # inlined or not called
        ir = int(m.group(1).replace(",", ""))
        out[fn] = {"instructions_total": ir, "calls": int(params.shape[0]), "instructions_per_call": ir / params.shape[0]}
    return out
