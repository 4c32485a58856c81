"""``python -m ltlsym``: the ``ltlsym`` command (see docs/cli.md)."""

import sys

from .running.cli import main

sys.exit(main())
