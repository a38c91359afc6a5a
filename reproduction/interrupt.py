"""Ctrl-C while `python -m reproduction` loads: one line and exit code 130, never a traceback.

Importing this module (the first statement of `reproduction/__init__.py`, before numpy and scipy load, which takes
about two seconds) installs, when the process is the command line, a SIGINT handler that prints one line and ends
the process with code 130: nothing has been computed or written yet, so there is nothing to keep.  The command line
(`reproduction.cli.main`) puts Python's own handler back (`restore`) as its first step, from where a Ctrl-C is a
KeyboardInterrupt that it reports with what was kept.  In any other process (a library user, the tests, the
figures) importing it changes nothing.  A Ctrl-C in the interpreter's own start-up, before this module runs (30 ms
of CPU time: `python -c pass` in the project's venv on Debian 12), is Python's.
"""

import os
import signal
import sys

__all__ = ["LINE", "command_line", "install", "restore"]

#: What a Ctrl-C while the libraries load prints (on stderr).
LINE = "interrupted: while loading, before any work (nothing was computed or written)"
#: The names the command line runs under: `python -m reproduction`, or a script or folder named reproduction.
NAMES = ("reproduction", "reproduction.__main__")


def command_line(argv: list[str], orig_argv: list[str]) -> bool:
    """Whether this process is the command line, from `sys.argv` and `sys.orig_argv`: while Python locates the
    module of `python -m NAME`, argv[0] is "-m" and NAME follows the -m option in orig_argv; a script or folder
    named `reproduction` is argv[0] itself.

    Args:
        argv: `sys.argv`.
        orig_argv: `sys.orig_argv`, the interpreter's own command line.

    Returns:
        True for `python -m reproduction ...` (and `python -Im reproduction`, `python -mreproduction`).
    """
    if not argv:
        return False
    if argv[0] != "-m":
        path = os.path.normpath(argv[0])
        if os.path.basename(path) == "__main__.py":
            path = os.path.dirname(path)
        return os.path.basename(path) == "reproduction"
    for k, token in enumerate(orig_argv[1:], start=1):
        # options of one letter, maybe grouped (-Im); -X and -W take arguments that may hold an "m"
        if token[:1] != "-" or token[:2] in ("-X", "-W", "--"):
            continue
        if "m" in token:
            name = token[token.index("m") + 1:] or (orig_argv[k + 1] if k + 1 < len(orig_argv) else "")
            return name in NAMES
    return False


def _interrupted_while_loading(signum, frame) -> None:
    os.write(2, (LINE + "\n").encode())
    os._exit(130)


def install() -> bool:
    """Install the loading-time handler if this is the command line (`command_line`), in the main thread, and
    SIGINT is Python's default (an ignored SIGINT, as in a background job, stays ignored).  Returns whether it
    was installed."""
    if not command_line(sys.argv, getattr(sys, "orig_argv", [])):
        return False
    if signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        return False
    signal.signal(signal.SIGINT, _interrupted_while_loading)
    return True


def restore() -> None:
    """Python's handler back in place of the loading-time one (a Ctrl-C is then a KeyboardInterrupt)."""
    if signal.getsignal(signal.SIGINT) is _interrupted_while_loading:
        signal.signal(signal.SIGINT, signal.default_int_handler)


install()
