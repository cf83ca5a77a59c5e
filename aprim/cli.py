"""The ``aprim`` command line. Thin: it parses arguments and calls the parts that do the work.

Each command group is a module with an ``add_*`` function per sub-command: ``cmd_check``,
``cmd_run`` (run, replay), ``cmd_campaign``, ``cmd_world`` (view, plan-path) and ``cmd_models``
(export, analyze); what they share is in :mod:`aprim.cli_support`. They import their solvers
and simulators inside the command functions, so ``aprim check`` never loads MuJoCo.

Exit codes: 0 success (all proved), 1 something refuted / a run that did not reach its goal,
2 bad input or usage (one line on stderr, never a traceback), 3 something stayed unknown.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from aprim import (
    cmd_campaign,
    cmd_check,
    cmd_models,
    cmd_recheck,
    cmd_repair,
    cmd_run,
    cmd_world,
)
from aprim.cli_support import (
    EXIT_OK,
    EXIT_REFUTED,
    EXIT_UNKNOWN,
    EXIT_USAGE,
    Parser,
    Subparsers,
)
from spec.errors import MissionError, SpecError

__all__ = ["EXIT_OK", "EXIT_REFUTED", "EXIT_UNKNOWN", "EXIT_USAGE", "build_parser", "main"]

# in the order ``aprim --help`` lists them
_COMMANDS: tuple[Callable[[Subparsers], None], ...] = (
    cmd_check.add_check,
    cmd_repair.add_repair,
    cmd_run.add_run,
    cmd_campaign.add_campaign,
    cmd_run.add_replay,
    cmd_world.add_view,
    cmd_world.add_plan_path,
    cmd_models.add_export,
    cmd_models.add_analyze,
    cmd_recheck.add_recheck,
)


def build_parser() -> Parser:
    parser = Parser(prog="aprim", description="Verified action-primitive missions.")
    from aprim import __version__

    parser.add_argument("--version", action="version", version=f"aprim {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for add in _COMMANDS:
        add(sub)
    for command in sub.choices.values():  # the options every sub-command shares
        talk = command.add_mutually_exclusive_group()
        talk.add_argument("-q", "--quiet", action="store_true",
                          help="print only the result: no progress or notes on stderr")
        talk.add_argument("-v", "--verbose", action="store_true",
                          help="more detail where the command has it (progress every second)")
    return parser


def _sub_command(parser: Parser, name: str | None) -> Parser:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction) and name in action.choices:
            found: Parser = action.choices[name]
            return found
    return parser


class Terminated(KeyboardInterrupt):
    """SIGTERM (``kill``, a CI job's timeout, a container stopping), taken like Ctrl-C: staged
    outputs are removed, campaign workers killed, the run says it was interrupted."""


def _terminated(signum: int, frame: object) -> None:
    raise Terminated()


def main(argv: Sequence[str] | None = None) -> int:
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return _main(argv)
    before = signal.signal(signal.SIGTERM, _terminated)
    try:
        return _main(argv)
    finally:
        signal.signal(signal.SIGTERM, before)


def _main(argv: Sequence[str] | None) -> int:
    import os

    from aprim.headless import choose_gl_backend, render_hint

    choose_gl_backend(os.environ)  # before anything imports MuJoCo
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:  # name the sub-command's help, not aprim's
        _sub_command(parser, args.command).error(f"unrecognized arguments: {' '.join(extra)}")
    try:
        code = int(args.func(args))
        return code
    except SpecError as exc:
        sys.stderr.write(exc.one_line() + "\n")
        return EXIT_USAGE
    except MissionError as exc:
        sys.stderr.write(f"aprim: error: {exc}\n")
        return EXIT_USAGE
    except BrokenPipeError:
        # the reader (e.g. `| head`) went away: stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        sys.stderr.write(f"aprim: error: {where}{exc.strerror or exc}\n")
        return EXIT_USAGE
    except Terminated:
        sys.stderr.write("aprim: interrupted (SIGTERM)\n")
        return 130  # the exit code of an interrupted run, whichever signal
    except KeyboardInterrupt:
        sys.stderr.write("aprim: interrupted\n")
        return 130
    except Exception as exc:  # MuJoCo's FatalError when no renderer can be opened
        if type(exc).__module__.startswith("mujoco"):
            sys.stderr.write(render_hint(exc) + "\n")
            return EXIT_USAGE
        raise


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
