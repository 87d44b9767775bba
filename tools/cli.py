"""The ``aar`` command: one entry point, one module per subcommand.

Each subcommand lives in ``tools/<module>.py`` and defines::

    HELP = "one line"
    def register(p: argparse.ArgumentParser) -> None: ...   # add its arguments
    def run(args: argparse.Namespace) -> int: ...           # do the work, return exit status

Modules are imported only when their subcommand runs, so ``aar --help`` stays fast.
A :class:`link.params.ParamError` (or an argparse error) becomes one line on stderr
naming the field, and exit status 2; no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys

# subcommand -> (module, one-line help). Help is here so `aar --help` needs no imports.
COMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("tools.demo_cmd", "the README's main job: fly one SIL docking (or trim + bench)"),
    "trim": ("tools.trim_cmd", "trim the UH-60 in level flight"),
    "linearize": ("tools.linearize_cmd", "linearize the UH-60 about a level-flight trim"),
    "response": ("tools.response", "open-loop stick step from a level-flight trim of the UH-60"),
    "validate": ("tools.validate", "the UH-60 against flight test: trim, power, Bode, report"),
    "schedule": ("tools.schedule_cmd", "regenerate the FCS gain-schedule data file"),
    "drogue": ("tools.drogue_cmd", "hose-drogue static equilibrium and lowest modes"),
    "bound": ("tools.bound_cmd", "the paper's docking-error bound (eq. 16)"),
    "bench": ("tools.bench_cmd", "benchmarks: plant, sil"),
    "campaign": ("tools.campaign_cmd", "Monte-Carlo docking campaign (Table I)"),
    "sweep": ("tools.sweep_cmd", "success rate against a scenario setting, one campaign a value"),
    "plots": ("tools.plots_cmd", "redraw a campaign's figures from its result files"),
    "sil": ("tools.sil_cmd", "launch plant and FCS processes and fly one docking"),
    "plant": ("tools.plant_cmd", "run the plant process (MAVLink + zenoh)"),
    "fcs": ("tools.fcs_cmd", "run the flight-control process (MAVLink + zenoh)"),
    "monitor": ("tools.monitor_cmd", "watch a running FCS over its ground-station link"),
    "keygen": ("tools.keygen_cmd", "write a new MAVLink 2 signing key file (mode 0600)"),
}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


def _build(argv: list[str]) -> tuple[argparse.ArgumentParser, object | None]:
    parser = _Parser(prog="aar", description="Helicopter aerial-refueling SIL tools.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    chosen = argv[0] if argv and not argv[0].startswith("-") else None
    module = None
    for name, (modname, helptext) in COMMANDS.items():
        p = sub.add_parser(name, help=helptext, description=helptext)
        if name == chosen:
            try:
                module = importlib.import_module(modname)
            except ModuleNotFoundError as exc:
                if exc.name != modname:
                    raise
                parser.exit(2, f"aar: error: {name}: not implemented yet\n")
            module.register(p)
    return parser, module


def main(argv: list[str] | None = None) -> int:
    from link.params import ParamError
    from link.shell import skip_final_collection

    skip_final_collection()  # an exit 0.2 s sooner once numba is loaded (link.shell)

    argv = list(sys.argv[1:] if argv is None else argv)
    parser, module = _build(argv)
    args = parser.parse_args(argv)
    if module is None:
        parser.print_help()
        return 2
    try:
        return int(module.run(args) or 0)  # type: ignore[attr-defined]
    except ParamError as exc:
        print(f"aar {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"aar {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
