"""The aar command and its tools (launch, campaign, plots, benchmarks; link.jitcache)."""

from pathlib import Path as _Path

from link.jitcache import invalidate_stale as _invalidate_stale

_HERE = _Path(__file__).resolve().parent
_invalidate_stale(_HERE, _HERE.parent / "plant_sim")  # its bench kernels call the plant's
