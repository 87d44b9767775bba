"""The air the tanker, hose, drogue and helicopter fly through (docs/drogue.md §5).

``field.wind_at`` is the one njit entry point; ``field.pack_wind`` builds its packed
parameters from a scenario. Components: steady crosswind, Dryden frozen turbulence
(``dryden``), tanker wake (``wake``), helicopter bow wave (``bow_wave``).
"""

from plant_sim.wind.bow_wave import HS_P, HS_PSI, HS_THRUST, HS_V, HS_VALID, HS_VI, N_HELI
from plant_sim.wind.field import no_helicopter, pack_wind, wind_at
from plant_sim.wind.layout import N_WP

__all__ = [
    "HS_P", "HS_PSI", "HS_THRUST", "HS_V", "HS_VALID", "HS_VI", "N_HELI", "N_WP",
    "no_helicopter", "pack_wind", "wind_at",
]  # fmt: skip
