"""Status codes of an MPC update, read from the one place that defines them: the C enum
``mpcg_status`` of the solver sources (``csrc/mpcg_mpc.h``). The runtime's ``mpc_status``
has the same values; every Python module (bindings, sim, bench) reads them here."""
from __future__ import annotations

import ctypes
import functools
import re
from importlib import resources

_ENUM = re.compile(r"typedef enum mpcg_status \{(?P<body>.*?)\} mpcg_status;", re.S)
_ENTRY = re.compile(r"\bMPCG_(?P<name>[A-Z_]+)\s*=\s*(?P<code>-?\d+)")


@functools.lru_cache(maxsize=1)
def status_names() -> dict[int, str]:
    """Code -> lower-case name (0: "solved", ...), in the C enum's order."""
    text = (resources.files("mpcgen") / "csrc" / "mpcg_mpc.h").read_text()
    m = _ENUM.search(text)
    if m is None:
        raise RuntimeError("csrc/mpcg_mpc.h: enum mpcg_status not found")
    names = {int(e["code"]): e["name"].lower() for e in _ENTRY.finditer(m["body"])}
    if names.get(0) != "solved":
        raise RuntimeError(f"csrc/mpcg_mpc.h: unexpected mpcg_status values {names}")
    return names


def status_codes() -> dict[str, int]:
    """Name -> code, the inverse of :func:`status_names`."""
    return {name: code for code, name in status_names().items()}


def status_name(code: int) -> str:
    """The name of ``code`` ("unknown(<code>)" for a value the enum does not have)."""
    return status_names().get(int(code), f"unknown({int(code)})")


#: Name -> code, for modules that want a constant mapping (sim logs, bench).
STATUS_CODES = status_codes()
#: Code -> name.
STATUS_NAMES = status_names()


def check_struct_sizes(lib: object, structs: dict[str, type]) -> None:
    """Check ctypes mirrors against the library's own ``sizeof``: for each
    ``symbol -> ctypes type``, a library that exports ``unsigned long symbol(void)`` must
    report the mirror's size (RuntimeError otherwise; symbols it lacks are not checked)."""
    for symbol, ctype in structs.items():
        fn = getattr(lib, symbol, None)
        if fn is None:
            continue
        fn.restype = ctypes.c_ulong
        fn.argtypes = []
        if int(fn()) != ctypes.sizeof(ctype):
            raise RuntimeError(f"{symbol}() = {int(fn())} but the Python mirror {ctype.__name__} has "
                               f"{ctypes.sizeof(ctype)} bytes: the binding does not match the C library")
