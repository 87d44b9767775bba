"""The gain-schedule file format (fcs/schedule.py): strict loading, round trip, linear
interpolation on airspeed with clamping at the ends."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fcs.schedule import Schedule
from link.params import ParamError


def _schedule(rng: np.random.Generator, speeds: tuple[float, ...] = (0.0, 60.0, 120.0)) -> Schedule:
    n = len(speeds)
    return Schedule(
        speeds,
        rng.normal(size=(n, 8, 8)),
        rng.normal(size=(n, 8, 4)),
        rng.normal(size=(n, 8)),
        rng.uniform(0, 100, size=(n, 4)),
    )


def test_round_trip(tmp_path: Path) -> None:
    s = _schedule(np.random.default_rng(1))
    p = tmp_path / "schedule.json"
    p.write_text(s.to_json())
    s2 = Schedule.load(p)
    assert s2.to_json() == s.to_json()
    assert np.array_equal(s2.A, s.A) and np.array_equal(s2.u_trim_pct, s.u_trim_pct)


def test_interpolation_and_clamping() -> None:
    s = _schedule(np.random.default_rng(2))
    m = s.at(90.0)  # halfway between 60 and 120 kt
    # linear interpolation of doubles: exact to rounding (1e-12 relative to O(1) entries)
    assert np.allclose(m.A, 0.5 * (s.A[1] + s.A[2]), atol=1e-12)
    assert np.allclose(m.x_trim, 0.5 * (s.x_trim[1] + s.x_trim[2]), atol=1e-12)
    assert np.array_equal(s.at(-10.0).B, s.B[0])
    assert np.array_equal(s.at(500.0).B, s.B[-1])
    assert np.array_equal(s.at(60.0).A, s.A[1])


def _doc() -> dict:
    return _schedule(np.random.default_rng(3)).to_dict()


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d.update(extra=1), "schedule.extra"),
        (lambda d: d.pop("alt_m"), "schedule.alt_m"),
        (lambda d: d.update(version=2), "schedule.version"),
        (lambda d: d.update(states=["u"]), "schedule.states"),
        (lambda d: d["points"][1]["A"].pop(), "schedule.points[1].A"),
        (lambda d: d["points"][0].update(B=[[0.0] * 3] * 8), "schedule.points[0].B"),
        (
            lambda d: d["points"][2]["x_trim"].__setitem__(0, float("nan")),
            "schedule.points[2].x_trim",
        ),
        (lambda d: d["points"][2].update(speed_kt=10.0), "schedule.points"),
        (lambda d: d.update(points=[]), "schedule.points"),
        (lambda d: d["points"][0].update(gain=1.0), "schedule.points[0].gain"),
    ],
)
def test_strict_loading_names_the_field(mutate, field: str) -> None:
    d = _doc()
    mutate(d)
    with pytest.raises(ParamError) as exc:
        Schedule.from_dict(json.loads(json.dumps(d)))
    assert exc.value.field == field


def test_missing_or_malformed_file(tmp_path: Path) -> None:
    with pytest.raises(ParamError):
        Schedule.load(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ParamError):
        Schedule.load(bad)
