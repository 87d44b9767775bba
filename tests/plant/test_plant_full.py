"""The whole plant wired in one place (plant_sim.plant): start geometry, steadiness,
determinism, the helicopter flying through the same air, and configuration checks.

Sources: docs/design.md ("The paper's scenario": probe tip 5 m behind the drogue at the start,
offset by delta0 per axis; rates as integer multiples), docs/drogue.md §3.10 (the run starts from
the static equilibrium, so the drogue is steady).
"""

from __future__ import annotations

import numpy as np
import pytest

from link.messages import ActuatorCommand
from link.params import ParamError
from plant_sim.plant import PlantConfig, PlantCore, load_plant_config
from plant_sim.runs import RunDraw, draw_run


def _trim_cmd(core: PlantCore) -> ActuatorCommand:
    return ActuatorCommand(core.t_us, core.k, *core.u_trim)


@pytest.fixture(scope="module")
def paper_core() -> PlantCore:
    core = PlantCore()
    core.reset(RunDraw(7, 0, (0.1, -0.05, 0.15), 3.0, 1))
    return core


def test_start_geometry(paper_core: PlantCore) -> None:
    """Probe tip start_gap_m behind the drogue along the (northbound) track, then delta0.
    Exact up to float round-off (1e-9 m)."""
    info = paper_core.info
    assert info is not None
    rel = info.p_probe_N - info.p_drogue_N
    expected = np.array([-5.0, 0.0, 0.0]) + np.array([0.1, -0.05, 0.15])
    assert np.allclose(rel, expected, atol=1e-9)


def test_start_is_near_steady(paper_core: PlantCore) -> None:
    """Trimmed in formation (in the crosswind and tanker wake at its hub, fuselage and tail):
    the CG acceleration at t = 0 is what the trim tolerance leaves (measured 0.04 m/s^2; the
    bound 0.15 m/s^2 is the trim's 5e-4 scaled-residual tolerance on du, dv, dw, 1 ft/s per
    s each, summed). A still-air trim released here accelerated at 0.36 m/s^2 sideways and
    0.25 m/s^2 vertically (measured), and pitched 1.6 deg over the approach."""
    own = paper_core.own_ship()
    assert np.linalg.norm(own.a_N_m_s2) < 0.15
    assert paper_core.formation_residual < 5e-4
    dr = paper_core.drogue_state()
    # the hose starts at its static equilibrium: drogue acceleration ~ 0 (the bow wave of the
    # helicopter 5 m behind is not part of the equilibrium; measured 0.02 m/s^2)
    assert np.linalg.norm(dr.a_N_m_s2) < 0.1


def test_drogue_steady_and_tow_point_motion() -> None:
    """Open loop for 1 s in steady air: the drogue moves with the tanker at its ground speed
    and stays within a few cm of its equilibrium track (bow wave and start transients only)."""
    core = PlantCore()
    _, d0 = core.reset(RunDraw(1, 0, (0.0, 0.0, 0.0), 0.0, 1))
    for _ in range(100):
        _, _, ev = core.step(_trim_cmd(core))
        assert ev is None
    info = core.info
    assert info is not None
    v_t = 110.0 * 1852.0 / 3600.0
    drift = info.p_drogue_N - (np.asarray(d0.p_N_m) + np.array([v_t, 0.0, 0.0]) * 1.0)
    assert np.linalg.norm(drift) < 0.05


def test_same_seed_same_result() -> None:
    """Reproducible: the same draw gives bit-identical states after 50 steps."""

    def run() -> np.ndarray:
        core = PlantCore(PlantConfig(scenario="kc130j-110kt"))
        core.reset(draw_run(3, 0))
        for _ in range(50):
            core.step(_trim_cmd(core))
        return np.concatenate([core.x, core.xh])

    assert np.array_equal(run(), run())


def test_helicopter_flies_through_the_same_air() -> None:
    """Crosswind and the tanker's wake reach the helicopter: its air-relative sideslip velocity
    differs from the no-wind trim's (the trim sees still air)."""
    core = PlantCore()
    own0, _ = core.reset(RunDraw(1, 0, (0.0, 0.0, 0.0), 5.0, 1))
    core2 = PlantCore()
    own1, _ = core2.reset(RunDraw(1, 0, (0.0, 0.0, 0.0), -5.0, 1))
    # ground velocities equal (both follow the tanker's track), headings differ by the crab
    assert np.allclose(own0.v_N_m_s, own1.v_N_m_s, atol=1e-6)
    dpsi = own0.euler_rad[2] - own1.euler_rad[2]
    # wind toward the right (+5 kt) -> head left into it; +-5 kt across 110 kt TAS
    crab = -2 * np.arcsin(5.0 * 0.514444 / 56.58)
    assert dpsi == pytest.approx(crab, abs=0.01)  # wake sidewash moves it by < 0.6 deg


def test_docking_is_detected_and_ends_the_run() -> None:
    """Start 0.6 m behind the drogue and push the cyclic forward (lower lon %, the stick
    convention of docs/uh60.md §2.7): the probe crosses the drogue plane, the plant reports the
    docking event (hit or miss) and the run ends there."""
    core = PlantCore(PlantConfig(start_gap_m=0.6))
    core.reset(RunDraw(1, 0, (0.0, 0.0, 0.0), 0.0, 1))
    u = core.u_trim.copy()
    u[1] -= 4.0  # forward cyclic: accelerate toward the drogue
    ev = None
    for _ in range(400):
        _, _, ev = core.step(ActuatorCommand(core.t_us, core.k, *u))
        if ev is not None:
            break
    assert ev is not None and core.done
    assert ev.closure_rate_m_s > 0.0
    with pytest.raises(RuntimeError):
        core.step(ActuatorCommand(core.t_us, core.k, *u))


def test_config_rate_checks() -> None:
    with pytest.raises(ParamError, match="plant_rate_hz"):
        PlantConfig(plant_rate_hz=250, fcs_rate_hz=100)
    with pytest.raises(ParamError, match="fcs_rate_hz"):
        PlantConfig(fcs_rate_hz=100, drogue_rate_hz=30)
    with pytest.raises(ParamError, match="plant.weight_lb"):
        load_plant_config(weight_lb=-1.0)
    with pytest.raises(ParamError, match="plant.bogus"):
        load_plant_config(bogus=1)


def test_config_file_is_strict(tmp_path) -> None:
    good = tmp_path / "plant.toml"
    good.write_text('[plant]\nscenario = "kc130j-110kt"\nweight_lb = 15000.0\n')
    cfg = load_plant_config(str(good))
    assert cfg.scenario == "kc130j-110kt" and cfg.weight_lb == 15000.0
    stray = tmp_path / "stray.toml"  # a table the plant does not read is refused, not ignored
    stray.write_text("[hose]\nn_links = 3\n")
    with pytest.raises(ParamError) as ei:
        load_plant_config(str(stray))
    assert ei.value.field == "hose"
    typo = tmp_path / "typo.toml"
    typo.write_text("[plant]\nweigth_lb = 15000.0\n")
    with pytest.raises(ParamError, match="plant.weigth_lb"):
        load_plant_config(str(typo))
