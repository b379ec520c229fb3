"""``.. wheelrail-cli::``: the command-line reference, from the argument parser itself.

The directive renders ``wheelrail --help`` and every subcommand's ``--help`` (argparse's
``format_help``, at a fixed width of 80 columns, as a terminal shows it) as one section each,
so the reference is the text a user sees and has one source: :func:`wheelrail.cli.build_parser`.
"""

import os

try:
    from docutils import nodes
    from docutils.statemachine import StringList
    from sphinx.util.docutils import SphinxDirective
    from sphinx.util.nodes import nested_parse_with_titles
except ImportError:        # help_texts() alone (the test suite, without the docs tools)
    SphinxDirective = object

__all__ = ["CliReference", "setup", "help_texts"]


def help_texts(width: int = 80) -> dict:
    """{command: help text}: ``wheelrail`` first, then each subcommand in the parser's order.

    Parameters
    ----------
    width : int
        Columns argparse wraps the text to.
    """
    old = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = str(width)
    try:
        from wheelrail.cli import build_parser

        parser = build_parser()
        out = {"wheelrail": parser.format_help()}
        for name, sub in parser.commands.items():
            out[f"wheelrail {name}"] = sub.format_help()
    finally:
        if old is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old
    return out


class CliReference(SphinxDirective):
    """One section per command: its help text as a literal block."""

    has_content = False

    def run(self):
        lines = []
        for command, text in help_texts().items():
            lines += [command, "-" * len(command), "", ".. code-block:: text", ""]
            lines += ["   " + line if line.strip() else "" for line in text.splitlines()]
            lines.append("")
        node = nodes.section()
        node.document = self.state.document
        nested_parse_with_titles(self.state, StringList(lines, source="wheelrail.cli"), node)
        return node.children


def setup(app):
    app.add_directive("wheelrail-cli", CliReference)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
