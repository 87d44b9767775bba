"""The plant: UH-60, tanker, hose and drogue, wind, contact (numba kernels, link.jitcache)."""

from pathlib import Path as _Path

from link.jitcache import invalidate_stale as _invalidate_stale

_invalidate_stale(_Path(__file__).resolve().parent)  # before any cached kernel loads
