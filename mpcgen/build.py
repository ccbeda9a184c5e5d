"""Compiling generated problem folders (and the runtime) with the system C compiler."""
from __future__ import annotations

import concurrent.futures
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Sequence

STRICT_CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-Wconversion")
OPT_CFLAGS = ("-O2",)


class BuildError(RuntimeError):
    """The C compiler failed; the message holds its output."""


def compiler() -> str:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise BuildError("no C compiler found (set CC)")
    return cc


def cache_dir() -> Path:
    """Where built problems are cached (``$MPCGEN_CACHE`` or ``~/.cache/mpcgen``)."""
    root = os.environ.get("MPCGEN_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "mpcgen"
    )
    path = Path(root)
    path.mkdir(parents=True, exist_ok=True)
    return path


def compile_shared(sources: Sequence[str | Path], out: str | Path, *, include_dirs: Sequence[str | Path] = (),
                   cflags: Sequence[str] = STRICT_CFLAGS + OPT_CFLAGS, defines: Sequence[str] = ()) -> Path:
    """Compile C sources into one shared library ``out`` (rebuilt only when inputs change)."""
    out = Path(out)
    cmd = [compiler(), *cflags, "-fPIC", "-shared", *(f"-I{d}" for d in include_dirs),
           *(f"-D{d}" for d in defines), *map(str, sources), "-o", str(out), "-lm"]
    digest = hashlib.sha256(" ".join(cmd).encode())
    for s in sources:
        digest.update(Path(s).read_bytes())
    for d in include_dirs:
        for h in sorted(Path(d).glob("*.h")):
            digest.update(h.read_bytes())
    stamp = out.with_suffix(out.suffix + ".sha256")
    if out.exists() and stamp.exists() and stamp.read_text() == digest.hexdigest():
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".tmp{os.getpid()}")
    objdir = Path(tempfile.mkdtemp(prefix="mpcgen-obj-", dir=out.parent))
    try:
        base = [compiler(), *cflags, "-fPIC", *(f"-I{d}" for d in include_dirs), *(f"-D{d}" for d in defines)]

        def one(src: Path) -> Path:  # compile units in parallel: the CasADi file dominates
            obj = objdir / (Path(src).stem + ".o")
            res = subprocess.run([*base, "-c", str(src), "-o", str(obj)], capture_output=True, text=True)
            if res.returncode != 0:
                raise BuildError(f"C build failed: {' '.join(base)} -c {src}\n{res.stderr}")
            return obj

        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            objs = list(pool.map(one, [Path(s) for s in sources]))
        res = subprocess.run([compiler(), "-shared", *map(str, objs), "-o", str(tmp), "-lm"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            raise BuildError(f"link failed: {res.stderr}")
    finally:
        shutil.rmtree(objdir, ignore_errors=True)
    os.replace(tmp, out)
    stamp.write_text(digest.hexdigest())
    return out


def problem_sources(folder: str | Path) -> list[Path]:
    """The .c files of a generated problem folder, in a fixed order."""
    return sorted(Path(folder).glob("*.c"))
