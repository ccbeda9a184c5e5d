"""The generated folder is a product: a short public header (<= 12 functions) that a program
can use alone, an internal header for the rest, its own CMakeLists.txt and Makefile, no
line over 100 columns, no macro with two values (but the alternatives of one #if in one header),
no template fall-backs or empty blocks."""
from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from mpcgen import codegen
from mpcgen.api import spec_for_robot, standing_case
from mpcgen.build import STRICT_CFLAGS, compiler
from mpcgen.problem import ProblemSpec

#: (robot options) of the folders checked: the default problem, and ADMM in float dense.
VARIANTS = {
    "default": {},
    "admm_float": {"solver": "admm", "scalar": "float", "factorization": "dense", "name": "mc_admm_float"},
    "qp_export": {"export_full_qp": True, "feet": "per_step", "horizon": 3, "name": "mc_qp_export"},
}
MAX_PUBLIC_FUNCTIONS = 12
MAX_COLUMNS = 100


@pytest.fixture(scope="module", params=sorted(VARIANTS))
def folder(request, tmp_path_factory) -> tuple[ProblemSpec, Path]:
    options = {"horizon": 10, **VARIANTS[request.param]}
    spec = spec_for_robot("mini_cheetah", dt=0.026, **options)
    return spec, codegen.generate(spec, tmp_path_factory.mktemp(request.param) / spec.name)


@pytest.fixture(scope="module")
def default_folder(tmp_path_factory) -> tuple[ProblemSpec, Path]:
    spec = spec_for_robot("mini_cheetah", horizon=10, dt=0.026)
    return spec, codegen.generate(spec, tmp_path_factory.mktemp("built") / spec.name)


def _headers(folder: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(folder.glob("*.h"))}


def _without_comments(text: str) -> str:
    return re.sub(r"/\*.*?\*/|//[^\n]*", " ", text, flags=re.S)


def _prototypes(header: str) -> list[str]:
    """Function declarations at file scope: statements ending in ``);`` outside braces."""
    code = _without_comments(header.replace("\\\n", " "))
    code = re.sub(r"#ifdef __cplusplus\n.*?#endif", "", code, flags=re.S)
    code = "\n".join(ln for ln in code.splitlines() if not ln.lstrip().startswith("#"))
    out, depth, cur = [], 0, ""
    for ch in code:
        depth += (ch == "{") - (ch == "}")
        cur += ch
        if ch in ";}" and depth == 0:
            stmt = " ".join(cur.split())
            if stmt.endswith(");") and "(" in stmt and not stmt.startswith(("typedef", "}")):
                out.append(stmt)
            cur = ""
    return out


def test_public_header_declares_few_functions_internal_holds_the_rest(folder):
    spec, path = folder
    public = _prototypes((path / f"{spec.name}.h").read_text())
    names = [re.search(r"(\w+)\s*\(", p).group(1) for p in public]
    assert len(public) <= MAX_PUBLIC_FUNCTIONS, names
    for needed in ("init", "default_settings", "solve"):
        assert f"{spec.name}_{needed}" in names
    internal = _prototypes((path / f"{spec.name}_internal.h").read_text())
    assert any(f"{spec.name}_chol" in p for p in internal) and any(f"{spec.name}_model(" in p for p in internal)
    assert not set(public) & set(internal)
    for src in path.glob("*.c"):
        if "casadi" not in src.name and "qp_data" not in src.name:
            assert f'#include "{spec.name}_internal.h"' in src.read_text(), src.name


def test_public_header_sections_in_order_and_documented(folder):
    spec, path = folder
    text = (path / f"{spec.name}.h").read_text()
    up = spec.name.upper()
    marks = [f"#define {up}_N ", f"#define {up}_P_POSITION ", f"typedef enum {spec.name}_status",
             f"typedef struct {spec.name}_settings", f"typedef struct {spec.name}_info",
             f"typedef struct {spec.name}_workspace", f"int {spec.name}_solve("]
    positions = [text.index(m) for m in marks]
    assert positions == sorted(positions)
    for proto in _prototypes(text):  # each declaration right after a doc comment
        name = re.search(r"(\w+)\s*\(", proto).group(1)
        decl = re.search(rf"^[A-Za-z].*\b{name}\(", text, flags=re.M)
        assert text[: decl.start()].rstrip().endswith("*/"), name
    assert f"#define {up}_DEFAULT_MASS " in text


def test_lines_within_100_columns(folder):
    spec, path = folder
    for p in sorted(path.iterdir()):
        if p.suffix in (".c", ".h", ".txt", "") and "_casadi" not in p.name and "_qp_data" not in p.name:
            long = [i + 1 for i, ln in enumerate(p.read_text().splitlines()) if len(ln) > MAX_COLUMNS]
            assert not long, (p.name, long[:5])


def _defines(text: str) -> list[tuple[str, str]]:
    """(name, value) of every #define, continuation lines joined, comments dropped."""
    return [(name, value) for name, value, _ in _defines_in_branches(text)]


def _defines_in_branches(text: str) -> list[tuple[str, str, tuple[tuple[int, int], ...]]]:
    """(name, value, branch path) of every #define: the path lists, for each enclosing #if
    group, (group number, branch number); #elif / #else start a new branch."""
    code = _without_comments(text.replace("\\\n", " "))
    out, stack, groups = [], [], 0
    for line in code.splitlines():
        directive = re.match(r"^\s*#\s*(if|ifdef|ifndef|elif|else|endif|define)\b(.*)$", line)
        if not directive:
            continue
        kind, rest = directive.groups()
        if kind in ("if", "ifdef", "ifndef"):
            groups += 1
            stack.append((groups, 0))
        elif kind in ("elif", "else"):
            stack[-1] = (stack[-1][0], stack[-1][1] + 1)
        elif kind == "endif":
            stack.pop()
        else:
            m = re.match(r"\s+(\w+(?:\([^)]*\))?)[ \t]*(.*)$", rest)
            out.append((m.group(1), " ".join(m.group(2).split()), tuple(stack)))
    return out


def _exclusive(a: tuple[tuple[int, int], ...], b: tuple[tuple[int, int], ...]) -> bool:
    """Two branch paths no compilation takes both of: different branches of one group."""
    return any(x[0] == y[0] and x[1] != y[1] for x, y in zip(a, b))


def test_no_macro_defined_twice_with_different_values(folder):
    spec, path = folder
    """Across the headers (case-insensitive, so ``X_SZ_W`` and ``x_SZ_W`` are one name); a
    source may define its own macros (float / double alternatives), never a header's anew."""
    seen: dict[str, set[str]] = {}
    where: dict[str, list[tuple[str, str, tuple]]] = {}
    for hname, text in _headers(path).items():
        for name, value, branch in _defines_in_branches(text):
            seen.setdefault(name.split("(")[0].upper(), set()).add(value)
            where.setdefault(name.split("(")[0].upper(), []).append((hname, value, branch))
    # Two values are one fact only as the alternatives of one #if group in one header (the
    # build picks one: e.g. the unroll hint, empty under -Os); anything else is a clash.
    twice = {n: v for n, v in seen.items() if len(v) > 1
             and not all(ha == hb and (va == vb or _exclusive(ba, bb))
                         for ha, va, ba in where[n] for hb, vb, bb in where[n])}
    assert not twice
    for src in sorted(path.glob("*.c")):
        for name, value in _defines(src.read_text()):
            key = name.split("(")[0].upper()
            assert key not in seen or seen[key] == {value}, (src.name, name)


def test_no_fallbacks_empty_blocks_or_stray_file_tags(folder):
    spec, path = folder
    names = {p.name for p in path.iterdir()}
    for src in sorted(path.glob("*.[ch]")):  # headers named anywhere exist
        assert set(re.findall(rf"\b{spec.name}\w*\.h\b", src.read_text())) <= names, src.name
    for hname, text in _headers(path).items():
        for tag in re.findall(r"@file\s+(\S+)", text):
            assert tag in names, (hname, tag)
        code = [ln.strip() for ln in _without_comments(text).splitlines() if ln.strip()]
        for a, b in zip(code, code[1:]):
            if re.match(r"#\s*if", a):
                assert not re.match(r"#\s*(endif|else|elif)", b), (hname, a)
            m = re.match(r"#\s*ifndef\s+(\w+)", a)
            if m and not m.group(1).endswith("_H"):
                assert not re.match(rf"#\s*define\s+{m.group(1)}\b", b), (hname, a, b)


def test_full_qp_export_has_its_own_header(folder):
    """The exported QP functions are declared in <name>_qp_data.h, only when exported."""
    spec, path = folder
    qp_header = path / f"{spec.name}_qp_data.h"
    assert qp_header.exists() == spec.export_full_qp == (path / f"{spec.name}_qp_data.c").exists()
    if spec.export_full_qp:
        names = [re.search(r"(\w+)\s*\(", p).group(1) for p in _prototypes(qp_header.read_text())]
        assert f"{spec.name}_qp" in names and f"{spec.name}_sparse_qp" in names
    for name, text in _headers(path).items():  # and nowhere else
        if name != qp_header.name:
            assert f"{spec.name}_sparse_qp(" not in text, name


def test_manifest_lists_the_build_files(folder):
    spec, path = folder
    files = json.loads((path / "manifest.json").read_text())["files"]
    for name in ("CMakeLists.txt", "Makefile", f"{spec.name}.h", f"{spec.name}_internal.h"):
        assert name in files
    assert f"STRICT_CFLAGS = {' '.join(STRICT_CFLAGS)}" in (path / "Makefile").read_text()


def _user_program(spec: ProblemSpec) -> str:
    """A program that knows only the public header: standing case -> solved, forces sane."""
    p = standing_case(spec).params(spec)
    values = ", ".join(repr(float(v)) for v in p)
    n, up = spec.name, spec.name.upper()
    return f"""#include "{n}.h"

static {n}_workspace ws;
static const double p[{up}_NP] = {{{values}}};

int main(void) {{
    static double u[{up}_NU];
    {n}_settings s;
    {n}_info info;
    double fz = 0.0;
    int leg;
    if ({n}_init(&ws) != 0) return 2;
    {n}_default_settings(&s);
    if ({n}_solve(&ws, p, &s, u, &info) != {up}_SOLVED || info.status != {up}_SOLVED) return 3;
    for (leg = 0; leg < {up}_N_LEGS; ++leg) fz += u[3 * leg + 2];
    return fz > 0.5 * {up}_DEFAULT_MASS * {up}_DEFAULT_GRAVITY ? 0 : 4;
}}
"""


def _copy(folder: Path, dst: Path) -> Path:
    shutil.copytree(folder, dst)
    return dst


#: optimisation levels every solver source must compile at warning-free (GCC's
#: -Wmaybe-uninitialized and array-bounds warnings depend on how much it inlines: the bench's
#: -O3 -march=native build once failed where -O2 passed)
OPT_LEVELS = (("-O1",), ("-O2",), ("-O3", "-march=native"), ("-Os",))


def test_sources_compile_warning_free_at_every_optimisation_level(folder, tmp_path):
    """Each C source of the folder compiles with the strict flags (-Werror) at -O1, -O2,
    -O3 -march=native and -Os, double and float (the variants)."""
    spec, path = folder
    for src in sorted(path.glob("*.c")):
        for opt in OPT_LEVELS:
            res = subprocess.run([compiler(), *STRICT_CFLAGS, *opt, f"-I{path}", "-c", str(src), "-o",
                                  str(tmp_path / "x.o")], capture_output=True, text=True)
            assert res.returncode == 0, (src.name, opt, res.stderr[-2000:])


def test_folder_builds_with_its_makefile_and_a_public_only_program_runs(default_folder, tmp_path):
    spec, path = default_folder
    work = _copy(path, tmp_path / spec.name)
    subprocess.run(["make", "-j2", f"CC={compiler()}"], cwd=work, check=True, capture_output=True)
    assert (work / f"lib{spec.name}.a").is_file()
    (tmp_path / "main.c").write_text(_user_program(spec))
    exe = tmp_path / "user"
    subprocess.run([compiler(), *STRICT_CFLAGS, "-O2", f"-I{work}", str(tmp_path / "main.c"),
                    str(work / f"lib{spec.name}.a"), "-lm", "-o", str(exe)], check=True)
    assert subprocess.run([str(exe)]).returncode == 0


def test_folder_builds_with_its_cmakelists_as_a_subdirectory(default_folder, tmp_path):
    spec, path = default_folder
    (tmp_path / "app").mkdir()
    (tmp_path / "app" / "main.c").write_text(_user_program(spec))
    (tmp_path / "app" / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(user_app LANGUAGES C)\n"
        f"add_subdirectory({path.as_posix()} problem)\nadd_executable(user main.c)\n"
        "set_target_properties(user PROPERTIES C_STANDARD 99)\n"
        f"target_link_libraries(user PRIVATE {spec.name})\n")
    build = tmp_path / "build"
    env_cc = [f"-DCMAKE_C_COMPILER={shutil.which(compiler()) or compiler()}"]
    subprocess.run(["cmake", "-S", str(tmp_path / "app"), "-B", str(build), *env_cc,
                    f"-D{spec.name.upper()}_STRICT_WARNINGS=ON"], check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, capture_output=True)
    assert (build / "problem" / f"lib{spec.name}.a").is_file()
    assert subprocess.run([str(build / "user")]).returncode == 0
