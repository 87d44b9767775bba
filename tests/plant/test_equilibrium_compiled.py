"""The hose equilibrium compiled (``plant_sim.equilibrium._march_pass``, the Newton
Jacobian ``_jacobian_packed``) against its Python loops (``compiled=False``): equal to the
bit, in still air and in each drag model's steady air (crosswind and tanker wake), so a
run's start does not depend on which one ran."""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim import equilibrium as E
from plant_sim.scenario import load_scenario
from plant_sim.wind import no_helicopter, pack_wind, wind_at


def _inputs(name: str, crosswind_kt: float) -> tuple:
    import dataclasses

    from plant_sim import tanker as tk

    sc = load_scenario(name).with_overrides(crosswind_kt=crosswind_kt)
    w = sc.wind
    sc = dataclasses.replace(
        sc,
        wind=dataclasses.replace(
            w,
            turbulence=dataclasses.replace(w.turbulence, enabled=False, sigma_m_s=None),
            bow_wave=dataclasses.replace(w.bow_wave, enabled=False),
        ),
    )
    rho, nu = sc.air()
    tp = tk.tanker_params(sc)
    wind = tk.steady_wind_N(sc)
    p0, v0, _a0 = tk.tow_point(0.0, tp, wind)
    psi, _vg = tk.heading_and_ground_speed(tp, wind)
    hp = sc.hose_hp(np.array([np.cos(psi), np.sin(psi), 0.0]))
    wp, grid, scl = pack_wind(sc)
    hs = no_helicopter()

    def wind_fn(pts: np.ndarray) -> np.ndarray:
        out = np.zeros_like(pts)
        wind_at(np.ascontiguousarray(pts + p0), 0.0, out, hs, wp, grid, scl)
        return out

    return sc.hose.lengths(), hp, rho, nu, np.asarray(v0, dtype=float), wind_fn


@pytest.mark.parametrize("name", ["kc130j-110kt", "rflysim-15m"])
@pytest.mark.parametrize("crosswind_kt", [0.0, -4.3, 2.7])
def test_compiled_march_is_the_python_march(name: str, crosswind_kt: float) -> None:
    lengths, hp, rho, nu, v0, wind_fn = _inputs(name, crosswind_kt)
    for wf in (wind_fn, None):
        a = E.march(lengths, hp, rho, nu, v0, wf, compiled=True)
        b = E.march(lengths, hp, rho, nu, v0, wf, compiled=False)
        assert a[0].tobytes() == b[0].tobytes()
        assert a[1].tobytes() == b[1].tobytes()


@pytest.mark.parametrize("name", ["kc130j-110kt", "rflysim-15m", "light"])
@pytest.mark.parametrize("crosswind_kt", [0.0, -4.3, 2.7])
def test_compiled_equilibrium_is_the_python_one(
    name: str, crosswind_kt: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """solve_scenario's equilibrium (a PackedWind: march and Newton Jacobian compiled)
    against the same solve with ``compiled=False`` (the Python loops)."""
    sc = load_scenario(name).with_overrides(crosswind_kt=crosswind_kt)
    a = E.solve_scenario(sc, n_modes=0).eq
    real = E.static_equilibrium

    def python_only(*args: object, **kw: object) -> E.Equilibrium:
        return real(*args, **kw, compiled=False)  # type: ignore[arg-type]

    monkeypatch.setattr(E, "static_equilibrium", python_only)
    b = E.solve_scenario(sc, n_modes=0).eq
    for f in ("xh", "p_T_m", "tension_n"):
        assert getattr(a, f).tobytes() == getattr(b, f).tobytes(), f
    assert a.residual == b.residual
