"""Every document the code, data, tests and docs cite is in the repository: a ``*.md`` or
``*.tex`` it names exists (as a path from the repository root, or as a file beside the one
citing it), every ``docs/NAME.md §N`` names a section that document has, and nothing cites an
issue tracker's entry ("issue 5") that a reader of the repository cannot open.

``PENDING`` lists the files still citing the research notes the models were first written
from; each is rewritten to cite ``docs/`` as its module is next changed (the list only
shrinks: a file left on it that no longer needs it fails too)."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TEXT = (".py", ".toml", ".md", ".txt", ".cfg")
SKIP_DIRS = {".git", "__pycache__", "build", "dist", "figures"}

#: Files whose citations wait for the rewrite of their module (see the module doc).
PENDING: frozenset[str] = frozenset()

_DOC = re.compile(r"(?<![\w/.-])((?:[\w-]+/)*[\w-]+\.(?:md|tex))\b")
_SECTION = re.compile(r"\b(docs/[\w-]+\.md) §(\d+(?:\.\d+)*)")
_ISSUE = re.compile(r"\bissues? #?\d+\b", re.IGNORECASE)


def _files() -> list[Path]:
    out = []
    for top, dirs, names in os.walk(ROOT):
        dirs[:] = sorted(
            d for d in dirs if d not in SKIP_DIRS and not d.startswith(".") and "egg-info" not in d
        )
        out += [Path(top) / n for n in sorted(names) if Path(n).suffix in TEXT]
    return out


def _sections(doc: Path) -> set[str]:
    return set(re.findall(r"^#+ (\d+(?:\.\d+)*)\.? ", doc.read_text(), re.M))


def problems(path: Path, text: str) -> list[str]:
    """What is wrong with the citations of ``text`` (the content of ``path``)."""
    found = []
    for m in _DOC.finditer(text):
        name = m.group(1)
        before, after = text[m.start() - 1 : m.start()], text[m.end() : m.end() + 1]
        if before and before in "'\"" and after == before:
            continue  # a path component in code ("docs" / "ICD.md"), not a citation
        if not ((ROOT / name).is_file() or (path.parent / name).is_file()):
            found.append(f"cites {name}, which the repository does not hold")
    for m in _SECTION.finditer(text):
        doc = ROOT / m.group(1)
        if doc.is_file() and m.group(2).rstrip(".") not in _sections(doc):
            found.append(f"cites {m.group(1)} §{m.group(2)}, which has no such section")
    for m in _ISSUE.finditer(text):
        found.append(f"cites {m.group(0)!r}: say what it asked, or cite docs/")
    return found


def test_every_citation_is_in_the_repository() -> None:
    bad = []
    for p in _files():
        rel = p.relative_to(ROOT).as_posix()
        if rel in PENDING or rel == "tests/test_citations.py":
            continue
        bad += [f"{rel}: {why}" for why in sorted(set(problems(p, p.read_text())))]
    assert not bad, "\n".join(bad)


def test_pending_files_still_need_it() -> None:
    done = [f for f in sorted(PENDING) if not problems(ROOT / f, (ROOT / f).read_text())]
    assert not done, f"cite only the repository now; take them off PENDING: {done}"


@pytest.mark.parametrize(
    ("text", "n"),
    [
        ("see drogue.md §4.3", 1),  # a research note the repository does not hold
        ("see docs/drogue.md §4.3", 0),
        ("see docs/drogue.md §99", 1),  # no such section
        ("the issue 5 band", 1),
        ("docs/ICD.md and README.md", 0),
        ('ROOT / "docs" / "ICD.md"', 0),
    ],
)
def test_the_checker(text: str, n: int) -> None:
    assert len(problems(ROOT / "README.md", text)) == n
