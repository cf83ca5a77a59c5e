"""The ``aprim`` command line. Thin: it parses arguments and calls the parts that do the work.

Each command group is a module with an ``add_*`` function per sub-command: ``cmd_check``,
``cmd_run`` (run, replay), ``cmd_campaign``, ``cmd_world`` (view, plan-path) and ``cmd_models``
(export, analyze); what they share is in :mod:`aprim.cli_support`. They import their solvers
and simulators inside the command functions, so ``aprim check`` never loads MuJoCo.

Exit codes: 0 success (all proved), 1 something refuted / a run that did not reach its goal,
2 bad input or usage (one line on stderr, never a traceback), 3 something stayed unknown.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence

from aprim import cmd_campaign, cmd_check, cmd_models, cmd_recheck, cmd_run, cmd_world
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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    import os

    from aprim.headless import choose_gl_backend, render_hint

    choose_gl_backend(os.environ)  # before anything imports MuJoCo
    parser = build_parser()
    args = parser.parse_args(argv)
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
