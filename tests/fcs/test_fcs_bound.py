"""The docking-error bound (paper eq. 16, fcs/bound.py and ``aar bound``) against a hand
computation, and bad gains."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fcs.bound import docking_bound, lyapunov_value
from link.params import ParamError
from tools.cli import main


def test_paper_numbers_by_hand() -> None:
    # (0.18 + 0.51) / min(0.41, 0.37, 35) = 0.69 / 0.37 = 1.86486... m (the paper's "1.8 m")
    b = docking_bound()
    assert math.isclose(b.e_norm_bound_m, 0.69 / 0.37, rel_tol=1e-12)
    # 0.69^2 / 2 * (35 / 0.37^2 + 1 / 0.75^2) = 0.23805 * (255.6611 + 1.7778) = 61.2833
    assert math.isclose(b.lyapunov_level, 0.23805 * (35 / 0.1369 + 1 / 0.5625), rel_tol=1e-12)
    assert math.isclose(b.lyapunov_level, 61.2833, abs_tol=1e-4)


def test_full_matrix_gains_use_singular_values() -> None:
    KP = np.array([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]])  # eigenvalues 1, 3, 5
    b = docking_bound(KP, np.eye(3), 0.5, 0.5)
    assert math.isclose(b.sigma_min_kp, 1.0, rel_tol=1e-12)
    assert math.isclose(b.sigma_max_kp, 5.0, rel_tol=1e-12)
    assert math.isclose(b.e_norm_bound_m, 1.0, rel_tol=1e-12)


@pytest.mark.parametrize(
    "kp, kd, field",
    [
        ((0.4, 0.0, 1.0), (1, 1, 1), "kp"),
        ((0.4, 0.3, 1.0), (1, -1, 1), "kd"),
        (np.array([[1.0, 2.0, 0], [0, 1, 0], [0, 0, 1]]), (1, 1, 1), "kp"),
        ((1.0, 2.0), (1, 1, 1), "kp"),
    ],
)
def test_bad_gains(kp, kd, field: str) -> None:
    with pytest.raises(ParamError) as exc:
        docking_bound(kp, kd)
    assert exc.value.field == field


def test_lyapunov_value_is_the_quadratic_form() -> None:
    e, ed = np.array([1.0, 0.0, 0.0]), np.array([0.0, 2.0, 0.0])
    assert math.isclose(
        lyapunov_value(e, ed, (0.41, 0.37, 35), (0.75, 0.75, 8.8)), 0.5 * 0.41 + 2.0
    )


def test_cli_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bound", "--kp", "0.41,0.37,35", "--kd", "0.75,0.75,8.8", "--delta-d", "0.18",
                 "--delta-r", "0.51", "--json"]) == 0  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert math.isclose(out["e_norm_bound_m"], 1.8648648648648647, rel_tol=1e-12)
    assert round(out["e_norm_bound_m"], 3) == 1.865


def test_cli_bad_gain_is_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bound", "--kp", "1,-2,3"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "kp" in err[0]
    with pytest.raises(SystemExit) as exc:
        main(["bound", "--kd", "1,2"])
    assert exc.value.code == 2
    assert "kd" in capsys.readouterr().err
