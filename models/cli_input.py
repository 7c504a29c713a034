"""The command line's guards on its input and its interruption (``models.cli``): what argparse alone would
get wrong or let pass silently. Kept apart so that the command line stays argument parsing and printing."""
from __future__ import annotations

import re
import sys

from .parameters import ConfigError, parse_override


def warn_repeated_sets(args) -> None:
    """A key given twice by ``--set`` (the last one is used), or ``--solver`` beside ``--set simulation.solver``,
    is said before the run: one of the two values is silently dropped otherwise."""
    seen = {}
    for item in getattr(args, "set", None) or ():
        try:
            section, key, _ = parse_override(item)
        except ConfigError:
            continue  # refused with its message when the config is loaded
        name = f"{section.strip()}.{key.strip()}"
        if name in seen and seen[name] != item:
            print(f"wheelset-drive: warning: --set {name} given twice ({seen[name]!r}, then {item!r}): the last one "
                  f"is used", file=sys.stderr)
        seen[name] = item
    if getattr(args, "solver", None) and "simulation.solver" in seen:
        print(f"wheelset-drive: warning: --solver {args.solver} and --set {seen['simulation.solver']!r} both name "
              f"the solver: --solver {args.solver} is used", file=sys.stderr)


def ctrl_c_in_a_finalizer(default):
    """A ``sys.unraisablehook``: a Ctrl-C that lands in a finalizer (a weakref callback, a ``__del__``) is
    swallowed by Python, which prints "Exception ignored in ..." with a traceback and goes on, so the command
    would run to its end as if no Ctrl-C had come. Raise the signal again instead, 50 ms later from a timer
    thread (raised here, it would land in this hook, and be swallowed again): the command stops there, as
    after any Ctrl-C. Every other unraisable exception goes to ``default``."""
    import signal
    import threading

    def hook(info):
        if isinstance(info.exc_value, KeyboardInterrupt) or info.exc_type is KeyboardInterrupt:
            again = threading.Timer(0.05, signal.raise_signal, (signal.SIGINT,))
            again.daemon = True
            again.start()
            return
        default(info)
    return hook


#: Options whose value may start with "-" (a negative number or range): argparse would take "-10:100:5" for an
#: option, so ``--speeds -10:100:5`` is joined into ``--speeds=-10:100:5`` and refused by the command's own check.
VALUE_OPTIONS = ("--speeds", "--speed", "--s0", "--k2", "--band", "--window", "--map", "--param", "--set")


def join_dash_values(argv):
    out, k = [], 0
    while k < len(argv):
        if argv[k] in VALUE_OPTIONS and k + 1 < len(argv) and re.match(r"-[\d.]", argv[k + 1]):
            out.append(f"{argv[k]}={argv[k + 1]}")
            k += 2
            continue
        out.append(argv[k])
        k += 1
    return out
