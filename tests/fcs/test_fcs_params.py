"""FCS parameters (fcs/params.py, fcs/data/fcs.toml): defaults, strict validation, and the
ground station's parameter list with bounds enforced."""

from __future__ import annotations

from pathlib import Path

import pytest

from fcs.params import FcsParams, load_params, params_from_table
from link.params import ParamError


def test_packaged_defaults_equal_the_dataclass_defaults() -> None:
    p = load_params()
    assert p == FcsParams()
    assert p.outer.kp == (0.41, 0.37, 35.0) and p.outer.kd == (0.75, 0.75, 8.8)  # docs/design.md
    assert p.probe.xbar_B_m == (9.4, 0.8, -0.1)
    assert 0.5 <= p.planner.closure_rate_m_s <= 2.6  # docs/drogue.md §8


@pytest.mark.parametrize(
    "table, field",
    [
        ({"outer": {"kp": [0.41, 0.0, 35.0]}}, "outer.kp[1]"),
        ({"outer": {"kd": [0.75, -1.0, 8.8]}}, "outer.kd[1]"),
        ({"outer": {"controller": "fancy"}}, "outer.controller"),
        ({"probe": {"xbar_B_m": [9.4, 0.8]}}, "probe.xbar_B_m"),
        ({"probe": {"xbar_B_m": [9.4, 0.8, "x"]}}, "probe.xbar_B_m[2]"),
        ({"planner": {"closure_rate_m_s": 3.0}}, "planner.closure_rate_m_s"),
        ({"inner": {"roll_wn": 3.0}}, "inner.roll_wn"),
        ({"modes": {"auto_arm": 1}}, "modes.auto_arm"),
    ],
)
def test_bad_values_name_the_field(table: dict, field: str) -> None:
    with pytest.raises(ParamError) as exc:
        params_from_table(table)
    assert exc.value.field == field


def test_bad_file(tmp_path: Path) -> None:
    f = tmp_path / "fcs.toml"
    f.write_text("[outer]\nkp = [1, 2, -3]\n")
    with pytest.raises(ParamError) as exc:
        load_params(f)
    assert exc.value.field == "outer.kp[2]"


def test_param_list_ids_and_bounds() -> None:
    p = FcsParams()
    entries = p.param_list()
    ids = [e.param_id for e in entries]
    assert len(ids) == len(set(ids)) and all(len(i) <= 16 for i in ids)
    for e in entries:
        assert e.min <= e.value <= e.max, e
    assert {"OL_KP_X", "OL_KD_Z", "PRB_X", "OL_CTRL", "PL_CLOSE_RATE"} <= set(ids)


def test_set_enforces_bounds_and_returns_a_new_object() -> None:
    p = FcsParams()
    q = p.set("OL_KP_Y", 0.5)
    assert q.outer.kp == (0.41, 0.5, 35.0) and p.outer.kp[1] == 0.37
    assert p.set("OL_CTRL", 0).outer.controller == "standard"
    assert p.set("MD_AUTO_ARM", 0).modes.auto_arm is False
    with pytest.raises(ParamError) as exc:
        p.set("PL_CLOSE_RATE", 3.0)
    assert exc.value.field == "PL_CLOSE_RATE"
    with pytest.raises(ParamError) as exc:
        p.set("OL_KP_X", 0.0)  # within [0, 400] but not positive
    assert exc.value.field == "outer.kp[0]"
    with pytest.raises(ParamError):
        p.set("NO_SUCH", 1.0)
    with pytest.raises(ParamError):
        p.set("OL_CTRL", 0.5)
