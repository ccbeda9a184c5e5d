"""`mpcgen check`: the generated solver against DAQP / qpOASES and against the forces a
case file expects."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from mpcgen import check

REPO = Path(__file__).resolve().parents[1]
MIT = Path(__file__).parent / "data" / "mit_reference_sample.json"


def run_check(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mpcgen.cli", "check", *args], cwd=REPO, capture_output=True,
                          text=True, timeout=900)


def test_mit_sample_reproduced():
    res = run_check(str(MIT))
    assert res.returncode == 0, res.stdout + res.stderr
    summary = res.stdout.strip().splitlines()[-1]
    n = len(json.loads(MIT.read_text())["cases"])
    assert f"expected forces of {n} case(s) reproduced" in summary and summary.endswith("PASS"), summary


def test_wrong_expected_forces_fail(tmp_path):
    data = json.loads(MIT.read_text())
    cases = data["cases"][:6]
    cases[3]["expected"]["forces"][1][2] += 0.5  # 0.5 N off on one foot
    path = tmp_path / "wrong.json"
    path.write_text(json.dumps({"cases": cases}))
    res = run_check(str(path), "--reference", "casadi")
    assert res.returncode == 1, res.stdout + res.stderr
    rows = res.stdout.strip().splitlines()
    assert rows[1].split()[0] == "3" and "FAIL" in rows[1]  # worst first
    assert all("ok" in r for r in rows[2:-1])
    assert rows[-1].endswith("FAIL")


def test_report_orders_worst_first_and_counts_invalid_cases():
    data = json.loads(MIT.read_text())["cases"][:4]
    raw = [data[0], dict(data[1], mu=-1.0), data[2], data[3]]
    raw[2]["expected"]["forces"][0][0] += 1e-3
    report = check.check_cases(raw, tol=1e-6)
    assert not report.passed
    order = [r.index for r in report.worst_first()]
    assert set(order[:2]) == {1, 2} and order[0] == 1  # not solved first, then the largest difference
    assert report.rows[1].status == "invalid_input" and "mu" in report.rows[1].error
    ok = report.rows[0]
    assert ok.passed(1e-6) and ok.vs_reference <= 1e-9 and ok.kkt <= 1e-9 and ok.primal <= 1e-12
    assert 1e-6 < report.rows[2].vs_expected <= 1e-3
    assert check.check_cases(raw[:1] + raw[3:], tol=1e-6).passed


def test_kkt_residuals_see_a_wrong_point():
    h = np.diag([2.0, 2.0])
    g = np.array([-2.0, -2.0])
    a = np.array([[1.0, 1.0]])
    lba, uba = np.array([-np.inf]), np.array([1.0])
    x_opt = np.array([0.5, 0.5])
    assert max(check.kkt_residuals(h, g, a, lba, uba, x_opt)) <= 1e-12
    viol, stat = check.kkt_residuals(h, g, a, lba, uba, np.array([0.8, 0.8]))
    assert viol > 0.5
    viol, stat = check.kkt_residuals(h, g, a, lba, uba, np.array([0.2, 0.2]))
    assert viol == 0.0 and stat > 0.5
