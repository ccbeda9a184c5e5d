"""Compiling generated problem folders (and the runtime) with the system C compiler.

This module is the one place that knows the strict C flags and how a build is cached;
the package, the tests (``tests/cbuild.py``), ``tests/c/Makefile`` (through
``python -m mpcgen.build --print-cflags``) and the bench use it.

The cache (``$MPCGEN_CACHE``, else ``$XDG_CACHE_HOME/mpcgen``, else ``~/.cache/mpcgen``)
is keyed on everything that determines its content:

* a **problem folder** ``<name>-<problem_key>`` on the spec's name and generation-time
  options and on :func:`generator_digest`: the mpcgen version, the CasADi and NumPy
  versions and the bytes of every file of the installed ``mpcgen`` package (the Python
  emitters, the C templates, the robot files). Editing any of them gives a new key;
* an **object** ``obj/<stem>-<key>.o`` on the compiler (path and version), its flags (include paths aside),
  the bytes of the source and of every header in the include folders;
* a **library** ``lib/<name>-<key>.so`` on the keys of its objects, so on the emitted
  files' own content: a generator change that changes the output rebuilds, whatever
  the folder key says. A library written to a path of the caller's carries a
  ``.sha256`` stamp of the same key and is relinked when it differs.

Every artifact is written to a temporary name and moved into place with
``os.replace`` (a folder with ``os.rename``), under a per-key ``fcntl`` lock, so
several processes (or threads) building the same problem at once get one valid build.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import fcntl
import functools
import hashlib
import importlib.metadata
import json
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Iterator, Sequence

from ._version import __version__
from .cflags import STRICT_CFLAGS

if TYPE_CHECKING:
    from .problem import ProblemSpec

#: The flags every C source of the project builds under (C99, all warnings as errors).
OPT_CFLAGS = ("-O2",)
#: Root of the installed package: what :func:`generator_digest` hashes.
PACKAGE_DIR = Path(__file__).resolve().parent


class BuildError(RuntimeError):
    """The C compiler failed; the message holds its output."""


def compiler() -> str:
    """The C compiler: ``$CC``, else ``cc``, else ``gcc`` (BuildError when none is found)."""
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


@contextlib.contextmanager
def _locked(key: str) -> Iterator[None]:
    """Exclusive lock ``cache_dir()/locks/<key>.lock`` (between processes and threads)."""
    d = cache_dir() / "locks"
    d.mkdir(parents=True, exist_ok=True)
    with open(d / f"{key}.lock", "a+b") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _tmp_name(path: Path) -> Path:
    """A temporary sibling of ``path``, unique to this process and thread."""
    return path.with_name(f".{path.name}.tmp{os.getpid()}-{os.urandom(4).hex()}")


def atomic_write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and ``os.replace``."""
    path = Path(path)
    tmp = _tmp_name(path)
    tmp.write_text(text)
    os.replace(tmp, path)


def _hash_tree(h: "hashlib._Hash", root: Path) -> None:
    for p in sorted(root.rglob("*")):
        if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc":
            h.update(str(p.relative_to(root)).encode() + b"\0")
            h.update(p.read_bytes())


def generator_digest() -> str:
    """Hash of what emits a problem: mpcgen's version and files, CasADi's and NumPy's versions."""
    h = hashlib.sha256()
    for dist in ("casadi", "numpy"):
        h.update(f"{dist}={importlib.metadata.version(dist)};".encode())
    h.update(f"mpcgen={__version__};".encode())
    _hash_tree(h, PACKAGE_DIR)
    return h.hexdigest()


def problem_key(spec: "ProblemSpec") -> str:
    """Cache key of ``spec``'s generated folder: its options and :func:`generator_digest`."""
    blob = json.dumps({"spec": spec.options_hash(), "generator": generator_digest()}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _headers_digest(include_dirs: Sequence[str | Path]) -> str:
    h = hashlib.sha256()
    for i, d in enumerate(include_dirs):
        for hdr in sorted(Path(d).glob("*.h")):
            h.update(f"{i}:{hdr.name}\0".encode())
            h.update(hdr.read_bytes())
    return h.hexdigest()


@functools.lru_cache(maxsize=None)
def compiler_version(cc: str) -> str:
    """First line of ``cc --version`` (part of the object key)."""
    res = subprocess.run([cc, "--version"], capture_output=True, text=True)
    return (res.stdout.splitlines() or [""])[0]


def _object_key(src: Path, base_cmd: Sequence[str], headers: str) -> str:
    # Include paths are left out: their content is in ``headers``, so one problem
    # generated in two folders compiles once.
    flags = [compiler_version(base_cmd[0]), *(f for f in base_cmd if not f.startswith("-I"))]
    blob = "\0".join(flags).encode() + b"\0" + headers.encode() + b"\0" + src.read_bytes()
    return hashlib.sha256(blob).hexdigest()[:24]


def compile_object(src: str | Path, base_cmd: Sequence[str], headers: str) -> Path:
    """Compile one C file to an object in the cache (reused when nothing changed)."""
    src = Path(src)
    key = _object_key(src, base_cmd, headers)
    obj = cache_dir() / "obj" / f"{src.stem}-{key}.o"
    if obj.exists():
        return obj
    obj.parent.mkdir(parents=True, exist_ok=True)
    with _locked(f"obj-{key}"):
        if obj.exists():  # built by another process while this one waited
            return obj
        tmp = _tmp_name(obj)
        res = subprocess.run([*base_cmd, "-c", str(src), "-o", str(tmp)], capture_output=True, text=True)
        if res.returncode != 0:
            tmp.unlink(missing_ok=True)
            raise BuildError(f"C build failed: {' '.join(base_cmd)} -c {src}\n{res.stderr}")
        os.replace(tmp, obj)
    return obj


def _link(objs: Sequence[Path], out: Path) -> None:
    tmp = _tmp_name(out)
    res = subprocess.run([compiler(), "-shared", *map(str, objs), "-o", str(tmp), "-lm"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        tmp.unlink(missing_ok=True)
        raise BuildError(f"link failed: {res.stderr}")
    os.replace(tmp, out)


def compile_shared(sources: Sequence[str | Path], out: str | Path | None = None, *,
                   include_dirs: Sequence[str | Path] = (), cflags: Sequence[str] = STRICT_CFLAGS + OPT_CFLAGS,
                   defines: Sequence[str] = (), name: str = "lib") -> Path:
    """Compile C sources (in parallel, objects cached) and link one shared library.

    With ``out=None`` the library is ``cache_dir()/lib/<name>-<key>.so``, the key being
    that of its objects (content-addressed, never rewritten). With an ``out`` path the
    library is relinked when its ``.sha256`` stamp differs from that key.
    """
    base = [compiler(), *cflags, "-fPIC", *(f"-I{d}" for d in include_dirs), *(f"-D{d}" for d in defines)]
    headers = _headers_digest(include_dirs)
    # The full-QP data (CasADi's qp and sparse_qp, used by tests and by users' own
    # solvers, never on the update path) compiles 3x faster at -O1.
    light = [f if not f.startswith("-O") else "-O1" for f in base]

    def one(src: str | Path) -> Path:
        return compile_object(src, light if str(src).endswith("_qp_data.c") else base, headers)

    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        objs = list(pool.map(one, sources))
    digest = hashlib.sha256("\0".join(o.name for o in objs).encode()).hexdigest()
    if out is None:
        lib = cache_dir() / "lib" / f"{name}-{digest[:16]}.so"
        lib.parent.mkdir(parents=True, exist_ok=True)
        with _locked(f"lib-{lib.name}"):
            if not lib.exists():
                _link(objs, lib)
        return lib
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    stamp = out.with_suffix(out.suffix + ".sha256")
    with _locked("out-" + hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:24]):
        if out.exists() and stamp.exists() and stamp.read_text() == digest:
            return out
        _link(objs, out)
        atomic_write_text(stamp, digest)
    return out


def compile_executable(sources: Sequence[str | Path], *, name: str, include_dirs: Sequence[str | Path] = (),
                       cflags: Sequence[str] = STRICT_CFLAGS + OPT_CFLAGS, defines: Sequence[str] = (),
                       ldflags: Sequence[str] = ()) -> Path:
    """Compile C sources (objects cached) and link ``cache_dir()/bin/<name>-<key>``.

    ``cflags`` are used for linking too (sanitizers); ``ldflags`` come after the objects
    (``-lcmocka``); the key is that of the objects plus both flag lists.
    """
    base = [compiler(), *cflags, *(f"-I{d}" for d in include_dirs), *(f"-D{d}" for d in defines)]
    headers = _headers_digest(include_dirs)
    objs = [compile_object(src, base, headers) for src in sources]
    blob = "\0".join([*(o.name for o in objs), *cflags, "|", *ldflags])
    exe = cache_dir() / "bin" / f"{name}-{hashlib.sha256(blob.encode()).hexdigest()[:16]}"
    exe.parent.mkdir(parents=True, exist_ok=True)
    with _locked(f"bin-{exe.name}"):
        if not exe.exists():
            tmp = _tmp_name(exe)
            res = subprocess.run([compiler(), *cflags, *map(str, objs), "-o", str(tmp), *ldflags, "-lm"],
                                 capture_output=True, text=True)
            if res.returncode != 0:
                tmp.unlink(missing_ok=True)
                raise BuildError(f"link failed: {res.stderr}")
            os.replace(tmp, exe)
    return exe


def problem_sources(folder: str | Path) -> list[Path]:
    """The .c files of a generated problem folder, in a fixed order."""
    return sorted(Path(folder).glob("*.c"))


def generated_folder(spec: "ProblemSpec") -> Path:
    """``spec``'s problem folder in the cache, generated once (atomically) per key."""
    from . import codegen

    folder = cache_dir() / f"{spec.name}-{problem_key(spec)}"
    if (folder / "manifest.json").exists():
        return folder
    with _locked(f"gen-{folder.name}"):
        if not (folder / "manifest.json").exists():
            tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=cache_dir()))
            try:
                codegen.generate(spec, tmp)
                if folder.exists():  # a half-written folder of an older layout
                    shutil.rmtree(folder)
                os.rename(tmp, folder)
            finally:
                shutil.rmtree(tmp, ignore_errors=True)
    return folder


def build_problem(spec: "ProblemSpec") -> tuple[Path, Path]:
    """Generate (once per :func:`problem_key`) and compile ``spec`` in the cache.

    Returns (folder, shared library); the library is content-addressed on the emitted files.
    """
    folder = generated_folder(spec)
    lib = compile_shared(problem_sources(folder), include_dirs=[folder], name=f"lib{spec.name}")
    return folder, lib


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m mpcgen.build --print-cflags``: the strict flags, for Makefiles."""
    ap = argparse.ArgumentParser(prog="python -m mpcgen.build", description=main.__doc__)
    ap.add_argument("--print-cflags", action="store_true", help="print the strict C flags")
    ap.add_argument("--print-cache", action="store_true", help="print the cache folder")
    a = ap.parse_args(argv)
    if a.print_cflags:
        print(" ".join(STRICT_CFLAGS))
    if a.print_cache:
        print(cache_dir())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
