"""``python -m wheelrail ...``: the ``wheelrail`` command (:func:`wheelrail.cli.main`)."""

import sys

from .cli import main

__all__: list = []

if __name__ == "__main__":
    sys.exit(main())
