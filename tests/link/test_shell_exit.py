"""``link.shell.skip_final_collection``: a process's exit skips the interpreter's final full
collection (docs/performance.md, "Start-up and exit"): the hook freezes what is tracked."""

from __future__ import annotations

import subprocess
import sys

PROBE = """
import atexit, gc
from link.shell import skip_final_collection
skip_final_collection(); skip_final_collection()  # idempotent: one hook
before = gc.get_freeze_count()
atexit._run_exitfuncs()  # what the interpreter runs before its finalisation
print(before, gc.get_freeze_count(), len(gc.get_objects()))
"""


def test_the_exit_hook_freezes_every_tracked_object() -> None:
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()  # fmt: skip
    before, frozen, left = map(int, out)
    assert before == 0
    assert frozen > 1000  # the interpreter and the imports: thousands of objects
    assert left < 100  # what the final collection would traverse: the print's own objects


def test_every_aar_command_installs_it() -> None:
    probe = (
        "import atexit, gc, contextlib, io\n"
        "from tools.cli import main\n"
        "with contextlib.suppress(SystemExit), contextlib.redirect_stdout(io.StringIO()):\n"
        "    main(['bench', '--help'])\n"
        "atexit._run_exitfuncs()\n"
        "print(gc.get_freeze_count())\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=60, check=True).stdout.split()  # fmt: skip
    assert int(out[-1]) > 1000
