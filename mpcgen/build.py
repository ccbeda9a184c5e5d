"""Compiling generated problem folders (and the runtime) with the system C compiler.

Object files are cached by content (source, headers, compiler and flags), so a problem
that is linked into several libraries (the problem alone, the runtime) compiles once.
"""
from __future__ import annotations

import concurrent.futures
import hashlib
import os
import shutil
import subprocess
from pathlib import Path
from typing import Sequence

STRICT_CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion")
OPT_CFLAGS = ("-O2",)


class BuildError(RuntimeError):
    """The C compiler failed; the message holds its output."""


def compiler() -> str:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise BuildError("no C compiler found (install gcc, or set CC)")
    return cc


def cache_dir() -> Path:
    """Where built problems are cached (``$MPCGEN_CACHE`` or ``~/.cache/mpcgen``)."""
    root = os.environ.get("MPCGEN_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "mpcgen"
    )
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _headers_digest(include_dirs: Sequence[str | Path]) -> str:
    h = hashlib.sha256()
    for d in include_dirs:
        for hdr in sorted(Path(d).glob("*.h")):
            h.update(hdr.name.encode())
            h.update(hdr.read_bytes())
    return h.hexdigest()


def compile_object(src: str | Path, base_cmd: Sequence[str], headers: str) -> Path:
    """Compile one C file to an object in the cache (reused when nothing changed)."""
    src = Path(src)
    key = hashlib.sha256(" ".join(base_cmd).encode() + headers.encode() + src.read_bytes()).hexdigest()[:24]
    obj = cache_dir() / "obj" / f"{src.stem}-{key}.o"
    if obj.exists():
        return obj
    obj.parent.mkdir(parents=True, exist_ok=True)
    tmp = obj.with_name(obj.name + f".tmp{os.getpid()}")
    res = subprocess.run([*base_cmd, "-c", str(src), "-o", str(tmp)], capture_output=True, text=True)
    if res.returncode != 0:
        raise BuildError(f"C build failed: {' '.join(base_cmd)} -c {src}\n{res.stderr}")
    os.replace(tmp, obj)
    return obj


def compile_shared(sources: Sequence[str | Path], out: str | Path, *, include_dirs: Sequence[str | Path] = (),
                   cflags: Sequence[str] = STRICT_CFLAGS + OPT_CFLAGS, defines: Sequence[str] = ()) -> Path:
    """Compile C sources (in parallel, objects cached) and link one shared library ``out``."""
    out = Path(out)
    base = [compiler(), *cflags, "-fPIC", *(f"-I{d}" for d in include_dirs), *(f"-D{d}" for d in defines)]
    headers = _headers_digest(include_dirs)
    # The full-QP data (CasADi's qp and sparse_qp, used by tests and by users' own
    # solvers, never on the update path) compiles 3x faster at -O1.
    light = [f if not f.startswith("-O") else "-O1" for f in base]

    def one(src: str | Path) -> Path:
        return compile_object(src, light if str(src).endswith("_qp_data.c") else base, headers)

    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        objs = list(pool.map(one, sources))
    digest = hashlib.sha256("".join(str(o) for o in objs).encode()).hexdigest()
    stamp = out.with_suffix(out.suffix + ".sha256")
    if out.exists() and stamp.exists() and stamp.read_text() == digest:
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".tmp{os.getpid()}")
    res = subprocess.run([compiler(), "-shared", *map(str, objs), "-o", str(tmp), "-lm"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        raise BuildError(f"link failed: {res.stderr}")
    os.replace(tmp, out)
    stamp.write_text(digest)
    return out


def problem_sources(folder: str | Path) -> list[Path]:
    """The .c files of a generated problem folder, in a fixed order."""
    return sorted(Path(folder).glob("*.c"))
