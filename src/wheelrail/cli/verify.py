"""``wheelrail verify``: the fast solver against the direct time integration on one case."""

from __future__ import annotations

import json

from .format import format_verify, progress_printer
from .build import model_from_args
from .options import (HelpFormatter, add_json_option, add_limit_options, add_model_options,
                      add_no_cache_option)
from .values import limits_from_args

__all__ = ["add_parser", "cmd_verify"]


def add_parser(sub):
    """Add the ``verify`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "verify", help="compare the fast solver with the direct time integration on one case",
        description=(
            "Run the fast solver and the direct (verification) solver on the same case and "
            "compare peak and minimum contact force, where the peaks occur and the RMS of the "
            "force difference over the impact window (from 0.05 m before the impact position "
            "to the end of the run), relative to the fast peak. Model options as for 'run'."),
        formatter_class=HelpFormatter)
    add_model_options(p)
    add_json_option(p, "the table")
    add_no_cache_option(p)
    add_limit_options(p)
    p.set_defaults(func=cmd_verify)
    return p


def cmd_verify(args) -> int:
    """Run both solvers on the case of ``args`` and print the comparison. Returns 0."""
    from ..solvers.verification import verify

    limits = limits_from_args(args)
    model = model_from_args(args)
    r = verify(model, cache=not args.no_cache, limits=limits,
               progress=progress_printer("Green's functions"))
    print(json.dumps(r) if args.json else format_verify(r))
    return 0
