"""For tests that interrupt a child ``aprim``: the child must get SIGINT's default action.

A shell without job control starts a background command (``make test &``, ``nohup``) with
SIGINT ignored. The ignored disposition is inherited, and Python then installs no
KeyboardInterrupt handler, so the child never sees the Ctrl-C the test sends. Session 9's
suite, started that way, failed both SIGINT tests that way (they pass in a foreground run).
"""

from __future__ import annotations

import signal

__all__ = ["sigint_default"]


def sigint_default() -> None:
    """``preexec_fn`` for :class:`subprocess.Popen`: SIGINT back to its default action."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
