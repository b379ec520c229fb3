"""``wheelrail config``: write a model as TOML, each field with its unit and valid range."""

from __future__ import annotations

import sys

from ..errors import ParameterError
from .build import model_from_args
from .options import HelpFormatter, add_model_options
from .paths import TOML, check_output

__all__ = ["add_parser", "cmd_config"]


def add_parser(sub):
    """Add the ``config`` subcommand to the subparsers ``sub``; returns its parser."""
    p = sub.add_parser(
        "config", help="write the default model (or the one the options describe) as TOML",
        description=(
            "Write a whole model as TOML, SI units, each field with its unit and valid range "
            "as a comment: the defaults (the paper's), or the model the options describe "
            "(the same options as 'run', applied as 'run' applies them, so that 'wheelrail "
            "run --config FILE' runs exactly that model). Without FILE the text goes to "
            "stdout."),
        formatter_class=HelpFormatter)
    p.add_argument("file", nargs="?", metavar="FILE", help="TOML file to write (default: stdout)")
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    add_model_options(p)
    p.set_defaults(func=cmd_config)
    return p


def cmd_config(args) -> int:
    """Write the model of ``args`` as TOML to ``args.file`` or stdout. Returns 0."""
    if args.force and args.file is None:
        raise ParameterError("--force overwrites FILE, and there is none: the model goes to "
                             "stdout; give FILE or leave out --force")
    path = None if args.file is None else check_output(args.file, "FILE", TOML, force=args.force)
    model = model_from_args(args)
    text = model.to_toml_text()
    if path is None:
        sys.stdout.write(text)
        return 0
    path.write_text(text, encoding="utf-8")
    print(f"wheelrail: model written to {path}", file=sys.stderr)
    return 0
