"""The `goalassist` command line: parses and calls. Each application registers its own
commands (`add_commands`), in the order ``--help`` lists them."""

from __future__ import annotations

import argparse
import importlib
import sys

import numpy as np

#: The modules whose `add_commands` register the subcommands: the study, the library's own
#: (plan, demo), the simulated wearer's (animate) and the live loop's (run, stream-wearer, train).
COMMANDS = ("goalassist.study.commands", "goalassist.commands", "goalassist.wearer.commands", "goalassist.realtime.commands")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = argparse.ArgumentParser(
        prog="goalassist",
        description="Intention-driven optimal assistive control of a pneumatic exoskeleton, on SIMULATED subjects.",
        epilog="Run 'goalassist <command> --help' for the options of a command.",
    )
    p.add_argument("--version", action="version", version=f"goalassist {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="{reproduce,check-harness,ablation,report,sweep,plan,demo,animate,run,stream-wearer,train}")
    for module in COMMANDS:
        importlib.import_module(module).add_commands(sub)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    np.set_printoptions(precision=4, suppress=True)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
