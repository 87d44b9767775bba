"""The flight-control software: inner and outer loops, planner, modes (link.jitcache)."""

from pathlib import Path as _Path

from link.jitcache import invalidate_stale as _invalidate_stale

_invalidate_stale(_Path(__file__).resolve().parent)  # before any cached kernel loads
