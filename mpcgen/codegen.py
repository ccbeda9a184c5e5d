"""Emission of one generated problem folder: CasADi C for the QP data, the embedded
solver sources specialised by prefix and dimensions, one public header, a manifest and a
README. Output is deterministic: regenerating gives byte-identical files."""
from __future__ import annotations

import hashlib
import json
import re
import tempfile
from importlib import resources
from pathlib import Path

import casadi as ca

from . import condense, dynamics
from ._version import __version__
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


def _casadi_sources(spec: ProblemSpec, prefix: str) -> tuple[str, str | None, str]:
    """(model C, QP-data C or None, header body) of the CasADi functions, warning-free
    under -Wextra.

    The model function is on every MPC update; the full condensed and sparse QPs are for
    users who bring their own solver (and for the tests), so they live in their own file,
    written only when ``spec.export_full_qp`` asks for it.
    """
    funcs = _casadi_functions(spec, prefix)
    model_src, _ = _casadi_c([funcs["model"]], f"{prefix}_casadi.c", prefix, False)
    qp_src = None
    if spec.export_full_qp:
        qp_src, _ = _casadi_c([funcs["qp"], funcs["sparse_qp"]], f"{prefix}_qp_data.c", prefix + "_qpd", False)
    _, hdr = _casadi_c(list(funcs.values()), f"{prefix}_all.c", prefix, True)
    # Header body: drop the extern "C" wrappers (the public header has its own).
    hdr = hdr.replace('#ifdef __cplusplus\nextern "C" {\n#endif\n', "")
    hdr = hdr.replace('#ifdef __cplusplus\n} /* extern "C" */\n#endif\n', "")
    hdr_body = hdr[hdr.index("#ifndef casadi_real") :].strip() + "\n"
    hdr_body = re.sub(r"^void [a-z0-9_]+_casadi_version.*\n|^int [a-z0-9_]+_casadi_(int|real)_size.*\n", "",
                      hdr_body, flags=re.M)
    return model_src, qp_src, hdr_body


def _work_sizes(spec: ProblemSpec) -> dict[str, tuple[int, int, int, int]]:
    """(sz_arg, sz_res, sz_iw, sz_w) of each CasADi function."""
    return {name: (int(f.sz_arg()), int(f.sz_res()), int(f.sz_iw()), int(f.sz_w()))
            for name, f in _casadi_functions(spec, spec.name).items()}


def _macro_block(spec: ProblemSpec, prefix: str) -> str:
    up = prefix.upper()
    p1_rows, p2_rows = condense.power_factor_rows(spec)
    cross = bool(set(p1_rows) & set(p2_rows))
    defs: list[tuple[str, object, str]] = [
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
        ("ZOH_OFFSET", repr(dynamics.zoh_offset(spec.discretization)),
         "c0 in A_d^k B_d = P1 + (k + c0) P2"),
        ("P1_NROWS", len(p1_rows), "non-zero rows of P1"),
        ("P2_NROWS", len(p2_rows), "non-zero rows of P2"),
        ("P_CROSS", int(cross), "1 if P1 and P2 share rows (cross terms needed)"),
    ]
    lines = []
    for name, value, doc in defs:
        lines.append(f"#define {up}_{name} {value} /**< {doc} */")
    lines.append("")
    lines.append("/* Offsets of the runtime parameter vector (double[" + up + "_NP], row-major arrays). */")
    for name, (off, shape) in spec.layout.offsets().items():
        shape_s = " x ".join(str(d) for d in shape)
        lines.append(f"#define {up}_P_{name.upper()} {off} /**< {name}: {shape_s} */")
    lines.append("")
    sizes = _work_sizes(spec)
    for fname, (n_arg, n_res, iw, w) in sizes.items():
        lines.append(f"#define {up}_{fname.upper()}_SZ_ARG {n_arg} /**< arg pointers of {prefix}_{fname} */")
        lines.append(f"#define {up}_{fname.upper()}_SZ_RES {n_res} /**< res pointers of {prefix}_{fname} */")
        lines.append(f"#define {up}_{fname.upper()}_SZ_IW {iw} /**< int work of {prefix}_{fname} */")
        lines.append(f"#define {up}_{fname.upper()}_SZ_W {w} /**< real work of {prefix}_{fname} */")
    if spec.scalar is Scalar.FLOAT:
        lines.insert(0, f"#define {up}_USE_FLOAT 1 /**< solver arithmetic in float */")
    if spec.solver is SolverKind.ADMM:
        lines.insert(0, f"#define {up}_SOLVER_ADMM 1 /**< QP solver: ADMM (else exact active set) */")
    if spec.factorization is Factorization.RICCATI:
        lines.insert(0, f"#define {up}_EXACT_RICCATI 1 /**< H factorised stage-wise, never formed */")
    ad_nz = condense.a_d_nonzeros(spec)
    tables = [
        "/** Structurally non-zero entries of A_d (rows, then columns). */",
        f"#define {up}_AD_NNZ {len(ad_nz)}",
        f"#define {up}_AD_ROWS {{{', '.join(str(r) for r, _ in ad_nz)}}}",
        f"#define {up}_AD_COLS {{{', '.join(str(c) for _, c in ad_nz)}}}",
        "/** Non-zero rows of P1 (structure of the generated model). */",
        f"#define {up}_P1_ROWS {{{', '.join(map(str, p1_rows))}}}",
        "/** Non-zero rows of P2. */",
        f"#define {up}_P2_ROWS {{{', '.join(map(str, p2_rows))}}}",
    ]
    return "\n".join(lines + [""] + tables) + "\n"


def render_header(spec: ProblemSpec, casadi_header: str) -> str:
    prefix = spec.name
    up = prefix.upper()
    parts = [
        f"/**\n * @file {prefix}.h\n * @brief Public header of the generated MPC problem `{prefix}`"
        f" (mpcgen {__version__}).\n *\n"
        f" * Horizon N = {spec.horizon}, discretization {spec.discretization.value}, feet"
        f" {spec.feet.value}, scalar {spec.scalar.value}, solver {spec.solver.value}"
        f" ({spec.factorization.value} factorisation).\n"
        " * Layouts: the parameter vector is double[NP] with row-major arrays at the P_*\n"
        " * offsets below; forces U are leg-major, [step][leg][axis], world frame, ground on\n"
        " * robot; CasADi matrices are dense column-major unless a sparsity is given.\n */",
        f"#ifndef {up}_H",
        f"#define {up}_H",
        "",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        "",
        "/* ---- Dimensions and parameter layout ---- */",
        _macro_block(spec, prefix),
        "/* ---- CasADi functions: model" + (", condensed QP and sparse QP data" if spec.export_full_qp else "")
        + " ---- */",
        casadi_header,
    ]
    for stem in ("mpcg_config", *solver_sources(spec)):
        path = csrc_dir() / (stem + ".h")
        parts.append(f"/* ---- {stem[5:]} ---- */")
        parts.append(_prefixed(_strip_header(path.read_text(), stem), prefix))
    parts += ["#ifdef __cplusplus", "}", "#endif", "", f"#endif /* {up}_H */", ""]
    return "\n".join(parts)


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
        "Build: compile every `.c` file here with a C99 compiler and link with `-lm`;",
        f"include `{name}.h`. Nothing allocates; declare `static {name}_workspace ws;`.",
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


def _problem_files(spec: ProblemSpec) -> dict[str, str]:
    """The C sources and the header of a problem folder, by file name."""
    prefix = spec.name
    files: dict[str, str] = {}
    model_src, qp_src, hdr_body = _casadi_sources(spec, prefix)
    files[f"{prefix}_casadi.c"] = model_src
    if qp_src is not None:
        files[f"{prefix}_qp_data.c"] = qp_src
    files[f"{prefix}.h"] = render_header(spec, hdr_body)
    for stem in solver_sources(spec):
        text = (csrc_dir() / (stem + ".c")).read_text()
        text = re.sub(r'#include\s+"mpcg_[a-z_]+\.h"\n', "", text)
        text = _prefixed(text, prefix)
        text = f'#include "{prefix}.h"\n' + text
        files[f"{prefix}_{stem[5:]}.c"] = text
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
