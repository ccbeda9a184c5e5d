"""Emission of one generated problem folder: CasADi C for the QP data, the embedded
solver sources specialised by prefix and dimensions, one public header, a manifest and a
README. Output is deterministic: regenerating gives byte-identical files."""
from __future__ import annotations

import hashlib
import json
import re
import tempfile
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import casadi as ca

from . import condense, dynamics
from ._version import __version__
from .cflags import STRICT_CFLAGS
from .emit_defaults import defaults_block
from .status import status_names
from .problem import NX, NU_STEP, N_LEGS, ROWS_PER_FOOT, Factorization, ProblemSpec, Scalar, SolverKind

#: Solver sources copied (prefixed) into every problem folder, in link order; the QP
#: solver's own file is added by :func:`solver_sources`.
COMMON_SOURCES = ("mpcg_linalg", "mpcg_condense")
SOLVER_FILES = {SolverKind.EXACT: "mpcg_exact", SolverKind.ADMM: "mpcg_admm"}
ALL_SOURCES = (*COMMON_SOURCES, "mpcg_riccati", *SOLVER_FILES.values(), "mpcg_mpc", "mpcg_config")


def solver_sources(spec: ProblemSpec) -> tuple[str, ...]:
    """Stems of the C sources (and headers) a problem folder holds, in order."""
    stagewise = ("mpcg_riccati",) if spec.factorization is Factorization.RICCATI else ()
    return (*COMMON_SOURCES, *stagewise, SOLVER_FILES[spec.solver], "mpcg_mpc")


def csrc_dir() -> Path:
    """Folder of the solver C sources shipped with the package."""
    return Path(str(resources.files("mpcgen") / "csrc"))


def _read_csrc(name: str) -> str:
    return (csrc_dir() / name).read_text()


def source_digest() -> str:
    """Hash of every C source the emission copies (part of the problem hash)."""
    h = hashlib.sha256()
    for stem in sorted(ALL_SOURCES):
        for ext in (".c", ".h"):
            path = csrc_dir() / (stem + ext)
            if path.exists():
                h.update(path.name.encode())
                h.update(path.read_bytes())
    return h.hexdigest()


def problem_hash(spec: ProblemSpec) -> str:
    """Key of the generated code: options, mpcgen version, CasADi version and sources."""
    blob = json.dumps(
        {"spec": spec.options_hash(), "casadi": ca.__version__, "sources": source_digest()},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _prefixed(text: str, prefix: str) -> str:
    """Replace the template prefix ``mpcg_`` / ``MPCG_`` with the problem's."""
    text = re.sub(r"\bmpcg_", prefix + "_", text)
    text = re.sub(r"\bMPCG_", prefix.upper() + "_", text)
    return text


def _strip_header(text: str, stem: str) -> str:
    """Body of a csrc header without its include guard and local includes."""
    guard = stem.upper() + "_H"
    lines = []
    for line in text.splitlines():
        if re.match(rf"#(ifndef|define)\s+{guard}\b", line) or re.match(rf"#endif\s*/\*\s*{guard}", line):
            continue
        if re.match(r'#include\s+"mpcg_[a-z_]+\.h"', line):
            continue
        lines.append(line)
    return "\n".join(lines).strip() + "\n"


def _casadi_c(funcs: list[ca.Function], fname: str, prefix: str, with_header: bool) -> tuple[str, str]:
    cg = ca.CodeGenerator(
        fname, {"with_header": with_header, "casadi_int": "int", "casadi_real": "double", "prefix": f"{prefix}_"}
    )
    for f in funcs:
        cg.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + "/")
        src = Path(tmp, fname).read_text()
        hdr = Path(tmp, fname[:-2] + ".h").read_text() if with_header else ""
    # Name every parameter the generated bodies may leave unused.
    src = re.sub(
        r"^((?:CASADI_SYMBOL_EXPORT )?(?:static )?int [A-Za-z0-9_]+\(const casadi_real\*\* arg, "
        r"casadi_real\*\* res, casadi_int\* iw, casadi_real\* w, int mem\)\s*\{)",
        r"\1\n  (void)arg; (void)res; (void)iw; (void)w; (void)mem;",
        src,
        flags=re.M,
    )
    src = re.sub(r"^((?:CASADI_SYMBOL_EXPORT )?void [A-Za-z0-9_]+_release\(int mem\)\s*\{)",
                 r"\1\n  (void)mem;", src, flags=re.M)
    src = re.sub(r'#include "[a-z0-9_]+\.h"\n', f'#include "{prefix}.h"\n', src, count=1)
    src = f"/* mpcgen {__version__}: CasADi {ca.__version__} code for problem {prefix}. */\n" + src
    return src, hdr


def _casadi_functions(spec: ProblemSpec, prefix: str) -> dict[str, ca.Function]:
    """The CasADi functions the folder holds: the model (on every MPC update) and, when the
    spec asks for the full-QP export, the condensed and sparse QPs."""
    funcs = {"model": condense.model_function(spec, f"{prefix}_model")}
    if spec.export_full_qp:
        funcs["qp"] = condense.condensed_qp(spec, f"{prefix}_qp")
        funcs["sparse_qp"] = condense.sparse_qp(spec, f"{prefix}_sparse_qp")
    return funcs


def _casadi_header_body(funcs: list[ca.Function], prefix: str) -> str:
    """Declarations of CasADi's header for ``funcs``: no extern "C" wrappers (the including
    header has its own), no version / size helpers, no SZ_* macros (the emitted
    ``<NAME>_<FN>_SZ_*`` are the ones the sources use)."""
    _, hdr = _casadi_c(funcs, f"{prefix}_all.c", prefix, True)
    hdr = hdr.replace('#ifdef __cplusplus\nextern "C" {\n#endif\n', "")
    hdr = hdr.replace('#ifdef __cplusplus\n} /* extern "C" */\n#endif\n', "")
    body = hdr[hdr.index("#ifndef casadi_real") :].strip() + "\n"
    body = re.sub(r"^void [a-z0-9_]+_casadi_version.*\n|^int [a-z0-9_]+_casadi_(int|real)_size.*\n", "",
                  body, flags=re.M)
    body = re.sub(r"^#define [a-z0-9_]+_SZ_(ARG|RES|IW|W) .*\n", "", body, flags=re.M)
    return resolve_conditionals(body, CASADI_TYPES)


def _casadi_sources(spec: ProblemSpec, prefix: str) -> tuple[str, str | None, str, str | None]:
    """(model C, QP-data C or None, model declarations, QP-data declarations or None) of
    the CasADi functions, warning-free under -Wextra.

    The model function is on every MPC update; the full condensed and sparse QPs are for
    users who bring their own solver (and for the tests), so they live in their own file
    and header, written only when ``spec.export_full_qp`` asks for it.
    """
    funcs = _casadi_functions(spec, prefix)
    model_src, _ = _casadi_c([funcs["model"]], f"{prefix}_casadi.c", prefix, False)
    model_hdr = _casadi_header_body([funcs["model"]], prefix)
    if not spec.export_full_qp:
        return model_src, None, model_hdr, None
    qp_funcs = [funcs["qp"], funcs["sparse_qp"]]
    qp_src, _ = _casadi_c(qp_funcs, f"{prefix}_qp_data.c", prefix + "_qpd", False)
    return model_src, qp_src, model_hdr, _casadi_header_body(qp_funcs, prefix)


def _qp_data_header(spec: ProblemSpec, body: str) -> str:
    prefix = spec.name
    doc = (f"/**\n * @file {prefix}_qp_data.h\n * @brief The full condensed QP (`{prefix}_qp`: H, g, A,"
           f" bounds) and the sparse QP\n *        (`{prefix}_sparse_qp`) as CasADi functions of the"
           f" parameter vector, for\n *        users who bring their own QP solver (written with"
           " --export-full-qp).\n *\n * Call them as any CasADi-generated function: arg[0] = p"
           f" (double[{prefix.upper()}_NP]),\n * work sizes from {prefix}_qp_work(); layouts in"
           " manifest.json (\"layouts\").\n */")
    return _guarded(f"{prefix}_qp_data.h", doc, [f'#include "{prefix}.h"', "", _section("CasADi functions", body)],
                    cplusplus=True)


def _work_sizes(spec: ProblemSpec) -> dict[str, tuple[int, int, int, int]]:
    """(sz_arg, sz_res, sz_iw, sz_w) of each CasADi function."""
    return {name: (int(f.sz_arg()), int(f.sz_res()), int(f.sz_iw()), int(f.sz_w()))
            for name, f in _casadi_functions(spec, spec.name).items()}


#: Longest line the emission writes into headers it assembles (CasADi's .c excepted).
MAX_COLUMNS = 100

_DIRECTIVE = re.compile(r"^\s*#\s*(ifdef|ifndef|if|elif|else|endif)\b\s*([A-Za-z0-9_]*)")


def _branch(kind: str, name: str, known: dict[str, bool]) -> bool | None:
    """Value of ``#ifdef name`` / ``#ifndef name`` when ``name`` is known, else None."""
    if kind in ("ifdef", "ifndef") and name in known:
        return known[name] if kind == "ifdef" else not known[name]
    return None


def resolve_conditionals(text: str, known: dict[str, bool]) -> str:
    """``text`` with every ``#ifdef``/``#ifndef`` on a macro of ``known`` (name -> defined)
    replaced by its live branch; other conditionals are kept as written (their bodies are
    still resolved). This drops the templates' stand-alone fall-backs and dead branches."""
    out: list[str] = []
    stack: list[bool | None] = []  # per open conditional: live branch of a known one, or None
    active = [True]
    for line in text.splitlines():
        m = _DIRECTIVE.match(line)
        kind = m.group(1) if m else ""
        if kind in ("ifdef", "ifndef", "if"):
            value = _branch(kind, m.group(2), known)
            stack.append(value)
            active.append(active[-1] and value is not False)
            if value is None and active[-1]:
                out.append(line)
            continue
        if kind == "elif" and stack and stack[-1] is not None:
            raise ValueError(f"#elif after a resolved conditional: {line!r}")
        if kind == "else" and stack and stack[-1] is not None:
            stack[-1] = not stack[-1]
            active[-1] = active[-2] and stack[-1]
            continue
        if kind == "endif" and stack:
            value = stack.pop()
            active.pop()
            if value is None and active[-1]:
                out.append(line)
            continue
        if active[-1]:
            out.append(line)
    return "\n".join(out) + "\n"


@dataclass
class Chunk:
    """One top-level item of a header: its leading comments and one declaration."""

    kind: str  # "func" (prototype), "macro" (#define), "type" (typedef, other), "doc"
    lines: list[str]
    blank_before: bool

    @property
    def text(self) -> str:
        return "\n".join(self.lines)


def _code_of(line: str, in_comment: bool) -> tuple[str, bool]:
    """The code of ``line`` with comments removed, and whether a comment is still open."""
    code, i = [], 0
    while i < len(line):
        if in_comment:
            j = line.find("*/", i)
            if j < 0:
                return "".join(code), True
            in_comment, i = False, j + 2
        elif line.startswith("/*", i):
            in_comment, i = True, i + 2
        elif line.startswith("//", i):
            break
        else:
            code.append(line[i])
            i += 1
    return "".join(code), in_comment


def _kind_of(code: str) -> str:
    code = code.strip()
    if code.startswith("#"):
        return "macro" if re.match(r"#\s*define\b", code) else "type"
    if not code.startswith("typedef") and re.match(r"[A-Za-z_][^{;=]*\([^{]*\)\s*;$", code, flags=re.S):
        return "func"
    return "type"


def _is_done(stmt_code: list[str], depth: int, pp_depth: int) -> bool:
    """Whether the statement whose code lines are ``stmt_code`` is complete."""
    first, last = stmt_code[0].strip(), stmt_code[-1].rstrip()
    if first.startswith("#"):
        opener = _DIRECTIVE.match(first)
        if opener and opener.group(1) in ("ifdef", "ifndef", "if"):
            return pp_depth == 0
        return not last.endswith("\\")
    return depth == 0 and pp_depth == 0 and last.endswith(";")


def _chunk_kind(stmt_code: list[str]) -> str:
    body = [c for c in stmt_code if c.strip() and not _DIRECTIVE.match(c)]
    kinds = {_kind_of(c) for c in _statements(body)} or {"type"}
    return kinds.pop() if len(kinds) == 1 else "type"


def split_header(text: str) -> list[Chunk]:
    """Top-level chunks of a (conditional-resolved) header body, in order: comments that
    stand alone are "doc" chunks; a comment directly above a declaration belongs to it; a
    remaining conditional block is one chunk (a function chunk only if it declares nothing
    else)."""
    chunks: list[Chunk] = []
    pending: list[str] = []
    stmt: list[str] = []
    stmt_code: list[str] = []
    blank, in_comment, depth, pp_depth = False, False, 0, 0
    for line in text.splitlines():
        code, still_open = _code_of(line, in_comment)
        if not stmt and not in_comment and not line.strip():
            if pending:
                chunks.append(Chunk("doc", pending, blank))
                pending = []
            blank = True
            continue
        in_comment = still_open
        if not stmt and not code.strip():
            pending.append(line)
            continue
        stmt.append(line)
        stmt_code.append(code)
        m = _DIRECTIVE.match(code)
        if m and m.group(1) in ("ifdef", "ifndef", "if"):
            pp_depth += 1
        elif m and m.group(1) == "endif":
            pp_depth -= 1
        depth += code.count("{") - code.count("}")
        if _is_done(stmt_code, depth, pp_depth):
            chunks.append(Chunk(_chunk_kind(stmt_code), pending + stmt, blank))
            pending, stmt, stmt_code, blank = [], [], [], False
    if pending or stmt:
        chunks.append(Chunk("doc", pending + stmt, blank))
    return chunks


def _statements(code_lines: list[str]) -> list[str]:
    """Code lines grouped into statements (preprocessor lines alone, C up to ``;`` at depth 0)."""
    out, cur, depth = [], "", 0
    for c in code_lines:
        if not cur and c.strip().startswith("#"):
            out.append(c)
            continue
        cur += c + "\n"
        depth += c.count("{") - c.count("}")
        if depth == 0 and c.rstrip().endswith(";"):
            out.append(cur)
            cur = ""
    return out + ([cur] if cur.strip() else [])


def render_chunks(chunks: list[Chunk]) -> str:
    """Chunks back to text, keeping the blank lines that separated them."""
    lines: list[str] = []
    for c in chunks:
        if c.blank_before and lines:
            lines.append("")
        lines += c.lines
    return "\n".join(lines).strip("\n") + "\n"


def _break_code(line: str, limit: int) -> list[str]:
    """A code line (no string literals, no comment) broken at a space: after the shallowest
    last ", " (else before a binary operator) within ``limit``, the continuation aligned
    after the innermost open bracket (or at the line's indent)."""
    lead = len(line) - len(line.lstrip())
    best: tuple[int, int, int, int] | None = None  # (rank, -depth, position, column)
    opens: list[int] = []
    for i, ch in enumerate(line[:limit]):
        if ch in "([{":
            opens.append(i)
        elif ch in ")]}" and opens:
            opens.pop()
        if ch != " " or i <= lead:
            continue
        rank = 2 if line[i - 1] == "," else 1 if re.match(r" (&&|\|\||[-+*/%?:=]) ", line[i:]) else 0
        col = opens[-1] + 1 if opens and opens[-1] > lead and line[opens[-1]] != "{" else lead + 4
        if line[i - 1] in "{;":  # a one-line block: its body on the next line
            rank, col = 1, lead + 4
        if rank:
            cand = (rank, -len(opens), i, col)
            best = cand if best is None or cand[:2] >= best[:2] else best
    if best is None:
        return [line]
    cut, col = best[2], best[3]
    head, rest = line[:cut].rstrip(), " " * col + line[cut:].lstrip()
    if len(rest) >= len(line) or not rest.strip():
        return [line]
    return [head] + (_break_code(rest, limit) if len(rest) > limit else [rest])


def _break_comment(line: str, start: int, limit: int, cont: str) -> list[str]:
    """A line whose text from ``start`` on is comment, broken at spaces; continuation
    lines start with ``cont``."""
    cut = line.rfind(" ", start + 3, limit + 1)
    if cut < 0 or not line[cut:].strip() or not line[:cut].strip():
        return [line]
    head, rest = line[:cut].rstrip(), cont + line[cut:].lstrip()
    if len(rest) >= len(line):
        return [line]
    return [head] + (_break_comment(rest, len(cont) - 1, limit, cont) if len(rest) > limit else [rest])


def _fit_directive(line: str, limit: int) -> list[str]:
    """A preprocessor line: aligned spaces collapsed, a trailing one-line comment moved
    above it, then a long #define body continued on the next line."""
    line = re.sub(r"(\S)\s{2,}(\\|/\*)", r"\1 \2", line)
    at = line.find("/*")
    if len(line) > limit and at > 0 and line.rstrip().endswith("*/") and line.count("/*") == 1:
        note = line[at:].replace("/**<", "/**", 1)
        return _fit_line(note, False, False, limit) + _fit_directive(line[:at].rstrip(), limit)
    m = re.match(r"(#\s*define\s+[A-Za-z0-9_]+(\([^)]*\))?)\s+(.*)$", line)
    if len(line) > limit and m and not line.rstrip().endswith("\\") and "/*" not in line:
        return [m.group(1) + " \\", "    " + m.group(3)]
    return [line]


def _fit_macro_body(line: str, limit: int) -> list[str]:
    """A line of a multi-line macro body: aligned spaces before its backslash collapsed,
    then broken as code with a backslash ending every piece but the macro's last."""
    line = re.sub(r"(\S)\s{2,}(\\|/\*)", r"\1 \2", line)
    if len(line) <= limit or "/*" in line or '"' in line or "'" in line:
        return [line]
    cont = line.rstrip().endswith("\\")
    body = line.rstrip()[:-1].rstrip() if cont else line
    pieces = _break_code(body, limit - 2)
    return [p + " \\" for p in pieces[:-1]] + [pieces[-1] + (" \\" if cont else "")]


def _fit_line(line: str, in_comment: bool, in_macro: bool, limit: int) -> list[str]:
    code, _ = _code_of(line, in_comment)
    if in_macro or code.lstrip().startswith("#"):
        return _fit_macro_body(line, limit) if in_macro else _fit_directive(line, limit)
    lead = len(line) - len(line.lstrip())
    if in_comment:
        prefix = re.match(r"\s*\*?\s*", line).group(0)
        return _break_comment(line, len(prefix), limit, prefix if prefix.strip() else " " * lead)
    if not code.strip():
        return _break_comment(line, lead + 2, limit, " " * lead + " * ")
    if "//" in line:
        return [line]
    at = line.find("/*")
    if at < 0:
        return [line] if '"' in line or "'" in line else _break_code(line, limit)
    line = line[:at].rstrip() + " " + line[at:]
    at = line.find("/*")
    if len(line) <= limit:
        return [line]
    code_part = _fit_line(line[:at].rstrip(), False, False, limit)
    note = line[at:]
    if line.rstrip().endswith("*/") and line.count("/*") == 1:  # a one-line note: above
        return _fit_line(" " * lead + note.replace("/**<", "/**", 1), False, False, limit) + code_part
    if at > limit // 2 or len(code_part) > 1:  # an opening note: on its own line below
        return code_part + _break_comment(" " * (lead + 4) + note, lead + 4, limit, " " * (lead + 8))
    return _break_comment(line, at, limit, " " * (at + 4))


def fit_columns(text: str, limit: int = MAX_COLUMNS) -> str:
    """``text`` (C) with lines longer than ``limit`` broken where C allows it: comments at
    spaces, code at commas or operators inside parentheses, aligned runs of spaces in
    directives collapsed. Only whitespace changes, so the compiled code does not."""
    out: list[str] = []
    in_comment = in_macro = False
    for line in text.split("\n"):
        if len(line) > limit:
            out += _fit_line(line, in_comment, in_macro, limit)
        else:
            out.append(line)
        code, in_comment = _code_of(line, in_comment)
        in_macro = (in_macro or code.lstrip().startswith("#")) and line.rstrip().endswith("\\")
    return "\n".join(out)


def _define(up: str, name: str, value: object, doc: str) -> str:
    return f"#define {up}_{name} {value} /**< {doc} */"


def _option_macros(spec: ProblemSpec, up: str) -> list[str]:
    """Which problem this is: build flags and dimensions."""
    lines = []
    if spec.factorization is Factorization.RICCATI:
        lines.append(_define(up, "EXACT_RICCATI", 1, "H factorised stage-wise, never formed"))
    if spec.solver is SolverKind.ADMM:
        lines.append(_define(up, "SOLVER_ADMM", 1, "QP solver: ADMM (else exact active set)"))
    if spec.scalar is Scalar.FLOAT:
        lines.append(_define(up, "USE_FLOAT", 1, "solver arithmetic in float"))
    if spec.w_rows is not None:
        lines.append(_define(up, "EXACT_W_ROWS", spec.w_rows,
                             "rows of W = H^-1 N_A kept (the rest: one more solve each)"))
    if spec.solver is SolverKind.EXACT:  # (0 for the dense factorisation, which has no PDAS phase)
        lines.append(_define(up, "EXACT_PDAS_AT", spec.pdas_at or 0,
                             "active-set size that starts the PDAS phase (0: never)"))
        lines.append(_define(up, "EXACT_PDAS_DENSE_NY", spec.pdas_dense or 0,
                             "most unknowns a PDAS iteration factors densely (0: never)"))
    dims: list[tuple[str, object, str]] = [
        ("N", spec.horizon, "horizon length"),
        ("NX", NX, "state size"),
        ("NU_STEP", NU_STEP, "forces per step (4 legs x 3, leg-major)"),
        ("NU", spec.nu, "condensed QP variables (12 N)"),
        ("NC", spec.nc, "constraint rows (20 N)"),
        ("N_LEGS", N_LEGS, "legs: FR, FL, HR, HL"),
        ("ROWS_PER_FOOT", ROWS_PER_FOOT, "friction rows per foot"),
        ("NP", spec.layout.size, "runtime parameters"),
        ("NV_MAX", spec.nu, "most reduced QP variables (all feet in stance)"),
        ("N_FEET_SETS", spec.n_feet_sets, "foot-position sets: 1 (fixed) or N (per step)"),
    ]
    return lines + [_define(up, name, value, doc) for name, value, doc in dims]


def _parameter_macros(spec: ProblemSpec, up: str) -> list[str]:
    lines = [f"/* Offsets in the runtime parameter vector (double[{up}_NP], row-major arrays). */"]
    for name, (off, shape) in spec.layout.offsets().items():
        shape_s = " x ".join(str(d) for d in shape)
        lines.append(f"#define {up}_P_{name.upper()} {off} /**< {name}: {shape_s} */")
    return lines


def _structure_macros(spec: ProblemSpec, prefix: str) -> list[str]:
    """Sizes the internal types need: the model's structure and CasADi work sizes."""
    up = prefix.upper()
    p1_rows, p2_rows = condense.power_factor_rows(spec)
    lines = [
        _define(up, "ZOH_OFFSET", repr(dynamics.zoh_offset(spec.discretization)),
                "c0 in A_d^k B_d = P1 + (k + c0) P2"),
        _define(up, "P1_NROWS", len(p1_rows), "non-zero rows of P1"),
        _define(up, "P2_NROWS", len(p2_rows), "non-zero rows of P2"),
        _define(up, "P_CROSS", int(bool(set(p1_rows) & set(p2_rows))),
                "1 if P1 and P2 share rows (cross terms needed)"),
    ]
    for fname, sizes in _work_sizes(spec).items():
        for what, n in zip(("SZ_ARG", "SZ_RES", "SZ_IW", "SZ_W"), sizes):
            doc = {"SZ_ARG": "arg pointers", "SZ_RES": "res pointers", "SZ_IW": "int work",
                   "SZ_W": "real work"}[what]
            lines.append(_define(up, f"{fname.upper()}_{what}", n, f"{doc} of {prefix}_{fname}"))
    return lines


def _table_macros(spec: ProblemSpec, up: str) -> list[str]:
    """Index tables of the generated model's structure (used by the condensing)."""
    ad_nz = condense.a_d_nonzeros(spec)
    p1_rows, p2_rows = condense.power_factor_rows(spec)
    return [
        "/** Structurally non-zero entries of A_d (rows, then columns). */",
        f"#define {up}_AD_NNZ {len(ad_nz)}",
        *_wrapped_initialiser(f"{up}_AD_ROWS", [r for r, _ in ad_nz]),
        *_wrapped_initialiser(f"{up}_AD_COLS", [c for _, c in ad_nz]),
        "/** Non-zero rows of P1 (structure of the generated model). */",
        *_wrapped_initialiser(f"{up}_P1_ROWS", p1_rows),
        "/** Non-zero rows of P2. */",
        *_wrapped_initialiser(f"{up}_P2_ROWS", p2_rows),
    ]


def _wrapped_initialiser(name: str, values: list[int]) -> list[str]:
    """``#define name {v0, v1, ...}``, continued with backslashes past MAX_COLUMNS."""
    one = f"#define {name} {{{', '.join(map(str, values))}}}"
    if len(one) <= MAX_COLUMNS:
        return [one]
    lines, cur = [f"#define {name} {{ \\"], "    "
    for i, v in enumerate(values):
        piece = f"{v}" + ("," if i + 1 < len(values) else "}")
        if len(cur) + len(piece) + 3 > MAX_COLUMNS:
            lines.append(cur.rstrip() + " \\")
            cur = "    "
        cur += piece + " "
    return lines + [cur.rstrip()]


def _known_macros(spec: ProblemSpec, up: str, emitted: str) -> dict[str, bool]:
    """Macros whose definedness the emission knows: everything it defines, and the build
    flags (defined or not by the spec). Conditionals on these are resolved at emission."""
    known = {name: True for name in re.findall(r"^#define\s+([A-Za-z0-9_]+)", emitted, flags=re.M)}
    flags = {"EXACT_RICCATI": spec.factorization is Factorization.RICCATI,
             "SOLVER_ADMM": spec.solver is SolverKind.ADMM,
             "USE_FLOAT": spec.scalar is Scalar.FLOAT, "AD_DENSE": False}
    known.update({f"{up}_{k}": v for k, v in flags.items()})
    return known


@dataclass
class _Template:
    """One csrc header of the folder, prefixed, resolved and cut into chunks."""

    stem: str
    doc: list[str]
    chunks: list[Chunk]

    def of(self, *kinds: str) -> list[Chunk]:
        """Chunks of these kinds, each standalone comment kept with the chunk after it."""
        out, pending = [], []
        for c in self.chunks:
            if c.kind == "doc":
                pending.append(c)
                continue
            if c.kind in kinds:
                out += pending + [c]
            pending = []
        return out


def _load_template(stem: str, prefix: str, known: dict[str, bool]) -> _Template:
    text = _prefixed(_strip_header(_read_csrc(stem + ".h"), stem), prefix)
    chunks = split_header(resolve_conditionals(text, known))
    doc: list[str] = []
    if chunks and chunks[0].kind == "doc" and "@file" in chunks[0].text:
        doc = [re.sub(r"@brief\s+", "", ln).replace("/**", "/*", 1) for ln in chunks.pop(0).lines
               if "@file" not in ln]
        if chunks:
            chunks[0].blank_before = False
    return _Template(stem, doc, chunks)


def _section(title: str, body: list[str] | str) -> str:
    text = body if isinstance(body, str) else "\n".join(body) + "\n"
    return f"/* ---- {title} ---- */\n" + text.strip("\n") + "\n"


def _guarded(name: str, doc: str, sections: list[str], *, cplusplus: bool) -> str:
    """A header file: doc comment, include guard, optional extern "C", the sections."""
    guard = re.sub(r"[^A-Z0-9]", "_", name.upper())
    head = [doc, f"#ifndef {guard}", f"#define {guard}", ""]
    tail = ["", f"#endif /* {guard} */"]
    if cplusplus:
        head += ["#ifdef __cplusplus", 'extern "C" {', "#endif", ""]
        tail = ["", "#ifdef __cplusplus", "}", "#endif"] + tail
    body = "\n".join(s.rstrip("\n") for s in sections)
    lines = [ln for raw in (head + [body] + tail) for ln in raw.split("\n")]
    return "\n".join(lines) + "\n"


def _public_doc(spec: ProblemSpec, mpc_doc: list[str]) -> str:
    prefix = spec.name
    about = "\n".join(" *" + ln[2:] if ln.startswith(" *") else ln for ln in mpc_doc
                      if ln.strip() not in ("/*", "*/", "/**"))
    return (f"/**\n * @file {prefix}.h\n * @brief Public header of the generated MPC problem `{prefix}`"
            f" (mpcgen {__version__}).\n *\n"
            f" * Horizon N = {spec.horizon}, discretization {spec.discretization.value}, feet"
            f" {spec.feet.value}, scalar {spec.scalar.value},\n * solver {spec.solver.value}"
            f" ({spec.factorization.value} factorisation).\n *\n"
            f"{about}\n"
            f" * Use: `static {prefix}_workspace ws;`, {prefix}_init(&ws), {prefix}_default_settings(&s),\n"
            f" * then {prefix}_solve(&ws, p, &s, u, &info) once per MPC tick. Everything else the\n"
            f" * sources share is in {prefix}_internal.h (not part of the interface).\n */")


#: CasADi's scalar types, defined (not defaulted) in the internal header.
CASADI_TYPES = {"casadi_real": False, "casadi_int": False}


def render_headers(spec: ProblemSpec, casadi_header: str) -> dict[str, str]:
    """The folder's headers by file name: the public ``<name>.h``, ``<name>_types.h`` (the
    internal types the workspace holds, included by the public header) and
    ``<name>_internal.h`` (every other declaration the sources share)."""
    prefix, up = spec.name, spec.name.upper()
    public_macros = _option_macros(spec, up) + [""] + _parameter_macros(spec, up)
    defaults = defaults_block(spec, up)
    structure, tables = _structure_macros(spec, prefix), _table_macros(spec, up)
    known = _known_macros(spec, up, "\n".join(public_macros + structure + tables) + defaults)
    mpc = _load_template("mpcg_mpc", prefix, known)
    inner = [_load_template(s, prefix, known) for s in ("mpcg_config", *solver_sources(spec)[:-1])]
    mpc_types = mpc.of("type")
    cut = next((i for i, c in enumerate(mpc_types) if f"{prefix}_workspace;" in c.text), len(mpc_types))
    public = [
        _section("Problem options and dimensions", _option_macros(spec, up)),
        _section("Default parameter values", defaults),
        _section("Parameter vector layout", _parameter_macros(spec, up)),
        _section("Accepted parameter ranges and constants", render_chunks(mpc.of("macro"))),
        _section("Status, settings and information", render_chunks(mpc_types[:cut])),
        _section("Workspace", f'#include "{prefix}_types.h" /* solver types the workspace holds */\n\n'
                 + render_chunks(mpc_types[cut:])),
        _section("Functions", render_chunks(mpc.of("func"))),
    ]
    types = [_section("Structure of the generated model", structure)]
    types += [_section(t.stem[5:], render_chunks(t.of("macro", "type"))) for t in inner if t.of("macro", "type")]
    internal = [_section("Structure tables of the generated model", tables),
                _section("CasADi model function", casadi_header)]
    internal += [_section(t.stem[5:], "\n".join(t.doc) + "\n\n" + render_chunks(t.of("func")))
                 for t in inner if t.of("func")]
    types_doc = (f"/**\n * @file {prefix}_types.h\n * @brief Solver-internal types held by "
                 f"{prefix}_workspace; included by {prefix}.h\n *        (do not include it alone,"
                 " do not use its members).\n */")
    internal_doc = (f"/**\n * @file {prefix}_internal.h\n * @brief Declarations the sources of "
                    f"`{prefix}` share: linear algebra, condensing,\n *        factorisations, the QP "
                    "solver and the CasADi model. Not part of the interface.\n */")
    return {
        f"{prefix}.h": _guarded(f"{prefix}.h", _public_doc(spec, mpc.doc), _spaced(public), cplusplus=True),
        f"{prefix}_types.h": _guarded(f"{prefix}_types.h", types_doc, _spaced(types), cplusplus=False),
        f"{prefix}_internal.h": _guarded(f"{prefix}_internal.h", internal_doc,
                                         [f'#include "{prefix}.h"', ""] + _spaced(internal), cplusplus=False),
    }


def _spaced(sections: list[str]) -> list[str]:
    """Sections separated by one blank line."""
    out: list[str] = []
    for s in sections:
        out += [s.rstrip("\n"), ""]
    return out[:-1]




def _cmake_lists(name: str, sources: list[str]) -> str:
    """CMakeLists.txt: a C99 static library target ``name``, include folder PUBLIC."""
    opt = f"{name.upper()}_STRICT_WARNINGS"
    warn = " ".join(f for f in STRICT_CFLAGS if f != "-std=c99")
    srcs = "\n".join(f"    {s}" for s in sources)
    return (f"# Generated by mpcgen {__version__}: the MPC problem {name} as a static library.\n"
            "# Use: add_subdirectory(<this folder>) and target_link_libraries(<yours> PRIVATE "
            f"{name}).\n"
            "cmake_minimum_required(VERSION 3.13)\n"
            f"project({name} LANGUAGES C)\n\n"
            f'option({opt}\n       "Compile with {warn}" OFF)\n\n'
            f"add_library({name} STATIC\n{srcs})\n"
            f"set_target_properties({name} PROPERTIES\n"
            "    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)\n"
            f"target_include_directories({name} PUBLIC ${{CMAKE_CURRENT_SOURCE_DIR}})\n"
            f"if(NOT MSVC)\n  target_link_libraries({name} PUBLIC m)\nendif()\n"
            f"if({opt})\n  target_compile_options({name} PRIVATE\n    {warn})\nendif()\n")


def _makefile(name: str, sources: list[str], headers: list[str]) -> str:
    """A plain (POSIX make) Makefile building lib<name>.a with $(CC) and the strict flags."""
    def listed(var: str, items: list[str]) -> str:
        return f"{var} = \\\n" + " \\\n".join(f"    {i}" for i in items) + "\n"

    return (f"# Generated by mpcgen {__version__}: builds lib{name}.a\n"
            f"# (link your program with lib{name}.a -lm).\n"
            "CC = cc\nAR = ar\nCFLAGS = -O2\n"
            f"STRICT_CFLAGS = {' '.join(STRICT_CFLAGS)}\n"
            + listed("SRCS", sources) + listed("HDRS", headers) +
            "OBJS = $(SRCS:.c=.o)\n\n"
            f"all: lib{name}.a\n\n"
            f"lib{name}.a: $(OBJS)\n\t$(AR) rcs $@ $(OBJS)\n\n"
            "$(OBJS): $(HDRS)\n\n"
            ".SUFFIXES: .c .o\n.c.o:\n\t$(CC) $(STRICT_CFLAGS) $(CFLAGS) -I. -c $< -o $@\n\n"
            f"clean:\n\trm -f $(OBJS) lib{name}.a\n\n"
            ".PHONY: all clean\n")


def build_files(spec: ProblemSpec, names: list[str]) -> dict[str, str]:
    """CMakeLists.txt and Makefile of the folder whose C files are ``names``."""
    sources = sorted(n for n in names if n.endswith(".c"))
    headers = sorted(n for n in names if n.endswith(".h"))
    return {"CMakeLists.txt": _cmake_lists(spec.name, sources),
            "Makefile": _makefile(spec.name, sources, headers)}


def _render_readme(manifest: dict) -> str:
    d = manifest["dimensions"]
    o = manifest["options"]
    name = manifest["name"]
    lines = [
        f"# {name}",
        "",
        f"Generated by mpcgen {manifest['mpcgen_version']} (problem hash `{manifest['problem_hash']}`).",
        f"Convex MPC, horizon N = {d['N']}, {o['discretization']} discretization, {o['feet']} feet,"
        f" {o['scalar']} arithmetic, {o['solver']} solver ({o['factorization']} factorisation).",
        "",
        f"Use: include `{name}.h` (the interface: dimensions, parameter offsets, status, settings,",
        f"info, the workspace type and the functions) and link `lib{name}.a` and `-lm`. Nothing",
        f"allocates; declare `static {name}_workspace ws;`, call `{name}_init(&ws)` and",
        f"`{name}_default_settings(&s)` once, then `{name}_solve(&ws, p, &s, u, &info)` per tick.",
        f"`{name}_types.h` and `{name}_internal.h` are what the sources share, not the interface.",
        "",
        f"Build: `make` (plain Makefile, strict C99 warnings, `CC=... CFLAGS=...` to override), or",
        f"`add_subdirectory(<this folder>)` and `target_link_libraries(<target> PRIVATE {name})` in",
        f"CMake (`-D{name.upper()}_STRICT_WARNINGS=ON` for the strict warnings), or compile every",
        "`.c` file here with any C99 compiler.",
        "",
        "## Parameters (`double p[NP]`, row-major)",
        "",
        "| name | offset | shape |",
        "|---|---|---|",
    ]
    for e in manifest["parameters"]:
        lines.append(f"| {e['name']} | {e['offset']} | {' x '.join(map(str, e['shape']))} |")
    lines += [
        "",
        "## Files",
        "",
    ]
    for fname in sorted(manifest["files"]):
        lines.append(f"- `{fname}`")
    lines.append("")
    return "\n".join(lines)


class OutputFolderError(ValueError):
    """The output folder holds files that are not an earlier generation of a problem."""


#: Files a generation writes besides those its manifest lists.
_META_FILES = ("README.md", "manifest.json")


def _earlier_generation(out: Path) -> set[str] | None:
    """Names of the files an earlier generation wrote into ``out`` (from its manifest), or
    None if ``out`` holds no mpcgen manifest."""
    path = out / "manifest.json"
    try:
        man = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(man, dict) or "problem_hash" not in man or not isinstance(man.get("files"), dict):
        return None
    return {str(n) for n in man["files"]} | set(_META_FILES)


def _prepare_output(out: Path, new_files: set[str], *, force: bool) -> None:
    """Create ``out``; remove the files of an earlier generation that this one does not
    write. Nothing else is ever removed: a non-empty folder that is not a generated
    problem is refused unless ``force`` (then its files are kept, same names overwritten)."""
    if out.exists() and not out.is_dir():
        raise OutputFolderError(f"{out} exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    earlier = _earlier_generation(out)
    if earlier is None:
        if any(out.iterdir()) and not force:
            raise OutputFolderError(f"{out} is not empty and holds no mpcgen manifest; refusing to write into it "
                                    "(choose an empty folder, or --force to write beside its files)")
        return
    for name in sorted(earlier - new_files):
        stale = out / name
        if "/" not in name and stale.is_file():
            stale.unlink()


def _retarget_header_names(text: str, prefix: str) -> str:
    """Comments of the templates name their own headers (``<prefix>_riccati.h`` after
    prefixing); in the folder those declarations live in the public header (mpc) or the
    internal one (the rest)."""
    text = re.sub(rf"\b{prefix}_mpc\.h\b", f"{prefix}.h", text)
    return re.sub(rf"\b{prefix}_(config|linalg|condense|riccati|exact|admm)\.h\b", f"{prefix}_internal.h", text)


def _problem_files(spec: ProblemSpec) -> dict[str, str]:
    """The C sources and the header of a problem folder, by file name."""
    prefix = spec.name
    files: dict[str, str] = {}
    model_src, qp_src, hdr_body, qp_hdr = _casadi_sources(spec, prefix)
    files[f"{prefix}_casadi.c"] = model_src
    if qp_src is not None and qp_hdr is not None:
        files[f"{prefix}_qp_data.c"] = qp_src
        files[f"{prefix}_qp_data.h"] = _qp_data_header(spec, qp_hdr)
    files.update(render_headers(spec, hdr_body))
    for stem in solver_sources(spec):
        text = (csrc_dir() / (stem + ".c")).read_text()
        text = re.sub(r'#include\s+"mpcg_[a-z_]+\.h"\n', "", text)
        text = _prefixed(text, prefix)
        text = f'#include "{prefix}_internal.h"\n' + text
        files[f"{prefix}_{stem[5:]}.c"] = text
    for name in files:
        if name not in (f"{prefix}_casadi.c", f"{prefix}_qp_data.c"):  # CasADi's own code
            files[name] = fit_columns(_retarget_header_names(files[name], prefix))
    files.update(build_files(spec, sorted(files)))
    return files


def _manifest(spec: ProblemSpec, files: dict[str, str]) -> dict:
    prefix = spec.name
    return {
        "name": prefix,
        "mpcgen_version": __version__,
        "casadi_version": ca.__version__,
        "problem_hash": problem_hash(spec),
        "dimensions": {"N": spec.horizon, "nx": NX, "nu": spec.nu, "nc": spec.nc, "np": spec.layout.size,
                       "nv_max": spec.nu},
        "options": spec.options(),
        "defaults": {k: (v[0] if isinstance(v, list) and len(v) == 1 else v)
                     for k, v in spec.default_values().items()},
        "robot": spec.robot,
        "parameters": [
            {"name": n, "offset": off, "shape": list(shape)} for n, (off, shape) in spec.layout.offsets().items()
        ],
        "status": {str(code): name for code, name in status_names().items()},
        "layouts": {
            "parameters": "double[np]; each entry row-major at its offset",
            "U": "double[N][4][3]: step, leg (FR, FL, HR, HL), axis; world frame; ground on robot",
            "state": "x = [roll, pitch, yaw, p(3), w_world(3), v_world(3), g], g = -gravity",
            "H": "dense nu x nu (symmetric; CasADi column-major)",
            "A": "sparse nc x nu, CasADi compressed column; rows 5*(4*i+leg)+r: fz+fx/mu, fz-fx/mu, fz+fy/mu, fz-fy/mu, fz",
            "bounds": "lba = 0; uba = inf for pyramid rows, contacts[i][leg] * f_max for the fz row",
        },
        "casadi_functions": {f"{prefix}_{n}": {"sz_arg": na, "sz_res": nr, "sz_iw": iw, "sz_w": w}
                             for n, (na, nr, iw, w) in _work_sizes(spec).items()},
        "files": {name: hashlib.sha256(text.encode()).hexdigest() for name, text in sorted(files.items())},
    }


def generate(spec: ProblemSpec, out_dir: str | Path, *, force: bool = False) -> Path:
    """Write the problem folder ``out_dir`` for ``spec`` and return its path.

    Only files an earlier generation listed in this folder's manifest are removed; a
    non-empty folder without a manifest is refused unless ``force``
    (:class:`OutputFolderError`)."""
    out = Path(out_dir)
    if spec.factorization is Factorization.RICCATI:
        condense.check_stagewise_structure(spec)
    files = _problem_files(spec)
    manifest = _manifest(spec, files)
    files["README.md"] = _render_readme(manifest)
    files["manifest.json"] = json.dumps(manifest, indent=2, sort_keys=True, allow_nan=False) + "\n"
    _prepare_output(out, set(files), force=force)
    for name, text in files.items():  # the manifest last: a folder without one is incomplete
        if name != "manifest.json":
            (out / name).write_text(text)
    (out / "manifest.json").write_text(files["manifest.json"])
    return out
