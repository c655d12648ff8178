"""``uqrotor`` command line: one entry point, one subcommand per analysis.

Exit status: 0 success; 2 bad options, bad input or a malformed config (a one-line message
naming the option or key, the value and what is allowed); 1 a failure at run time (no
equilibrium, no convergence, contact), reported in one line. Tracebacks only with
``--debug``. Subcommands live in ``uqrotor/cli/<name>.py`` and expose ``register(subparsers)``;
each parser sets ``func=run`` with ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys

from uqrotor import __version__
from uqrotor.errors import InvalidInputError, UqrotorError

__all__ = ["main", "build_parser", "OneLineParser"]

#: subcommand modules, in the order ``--help`` lists them
SUBCOMMANDS = ("bearing", "rotor", "campaign", "diagnose")


#: namespace attribute recording the options given so far, ``{dest: (option, value)}``;
#: :func:`main` hands it to the subcommand as ``args.options_given`` (``{dest: option}``)
_GIVEN = "_uqrotor_options_given"


def _given(namespace) -> dict:
    given = getattr(namespace, _GIVEN, None)
    if given is None:
        given = {}
        setattr(namespace, _GIVEN, given)
    return given


class _StoreOnce(argparse._StoreAction):
    """argparse's ``store``, except that repeating an option with a *different* value is an
    error: argparse would keep the last value and silently drop the others (issue 12: never
    drop a value the user gave). Options that take several values say so and use
    ``action="extend"`` (``--speed-rpm 1000 --speed-rpm 4000``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        given = _given(namespace)
        if self.dest in given and given[self.dest][1] != values:
            first, value0 = given[self.dest]
            raise argparse.ArgumentError(
                self, f"given twice with different values ({first} {_shown(value0)} and "
                      f"{option_string} {_shown(values)}): give it once")
        given.setdefault(self.dest, (option_string, values))
        setattr(namespace, self.dest, values)


class _StoreTrueRecorded(argparse._StoreTrueAction):
    """``store_true`` that records the option as given (``args.options_given``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        _given(namespace).setdefault(self.dest, (option_string, True))
        super().__call__(parser, namespace, values, option_string)


class _ExtendRecorded(argparse._ExtendAction):
    """``extend`` that records the option as given (``args.options_given``)."""

    def __call__(self, parser, namespace, values, option_string=None):
        _given(namespace).setdefault(self.dest, (option_string, values))
        super().__call__(parser, namespace, values, option_string)


def _shown(values) -> str:
    return " ".join(map(str, values)) if isinstance(values, list) else str(values)


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (``prog: error: message``), exit 2, and
    whose single-value options refuse to be repeated with another value (:class:`_StoreOnce`;
    argument groups share the parser's action registry)."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("action", None, _StoreOnce)
        self.register("action", "store", _StoreOnce)
        self.register("action", "store_true", _StoreTrueRecorded)
        self.register("action", "extend", _ExtendRecorded)

    def error(self, message):  # noqa: D102 - argparse API
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="uqrotor",
        description="Rotor dynamics on hydrodynamic journal bearings under uncertainty. "
                    "All inputs and outputs in SI units unless an option name says otherwise "
                    "(e.g. --speed-rpm). Run 'uqrotor <command> --help' for each command.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"uqrotor {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the Python traceback of a failure (for bug reports)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name in SUBCOMMANDS:
        module_name = f"uqrotor.cli.{name}"
        if importlib.util.find_spec(module_name) is None:
            continue
        importlib.import_module(module_name).register(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    given = getattr(args, _GIVEN, {})
    if hasattr(args, _GIVEN):
        delattr(args, _GIVEN)
    # which options the user gave (a subcommand refuses those its analysis does not use)
    args.options_given = {dest: option for dest, (option, _) in given.items()}
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    prog = f"uqrotor {args.command}"
    try:
        return int(args.func(args) or 0)
    except InvalidInputError as exc:
        if args.debug:
            raise
        print(f"{prog}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except UqrotorError as exc:
        if args.debug:
            raise
        print(f"{prog}: failed: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        import os
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as exc:  # noqa: BLE001 - the promise is: no traceback without --debug
        if args.debug:
            raise
        print(f"{prog}: internal error: {type(exc).__name__}: {_one_line(exc)} "
              "(rerun with --debug for the traceback)", file=sys.stderr)
        return 1


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
