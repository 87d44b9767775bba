"""link.jitcache: numba cache files are deleted exactly when the sources they were compiled
from (the package's, or a dependency's) change."""

from __future__ import annotations

from pathlib import Path

from link.jitcache import STAMP_NAME, invalidate_stale


def _pkg(root: Path, name: str) -> Path:
    d = root / name
    (d / "__pycache__").mkdir(parents=True)
    (d / "k.py").write_text("x = 1\n")
    return d


def _cache(d: Path) -> list[Path]:
    files = [d / "__pycache__" / "k.f-3.py311.nbi", d / "__pycache__" / "k.f-3.py311.1.nbc"]
    for f in files:
        f.write_bytes(b"machine code")
    return files


def test_cache_cleared_on_source_change_only(tmp_path, monkeypatch) -> None:
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    pkg, dep = _pkg(tmp_path, "pkg"), _pkg(tmp_path, "dep")
    files = _cache(pkg)
    assert invalidate_stale(pkg, dep)  # no stamp yet: unknown provenance, cleared
    assert not any(f.exists() for f in files)
    assert (pkg / "__pycache__" / STAMP_NAME).is_file()
    files = _cache(pkg)
    assert not invalidate_stale(pkg, dep)  # unchanged sources: the cache stays
    assert all(f.exists() for f in files)
    (dep / "k.py").write_text("x = 2\n")  # a callee's module changed
    assert invalidate_stale(pkg, dep)
    assert not any(f.exists() for f in files)
    files = _cache(pkg)
    (pkg / "new.py").write_text("")  # a new module counts too
    assert invalidate_stale(pkg, dep)


def test_numba_cache_dir_is_left_to_the_user(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "elsewhere"))
    pkg = _pkg(tmp_path, "pkg")
    files = _cache(pkg)
    assert not invalidate_stale(pkg)
    assert all(f.exists() for f in files)
