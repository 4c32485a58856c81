"""``python -m ltlsym``: the ``ltlsym`` command (see docs/cli.md)."""

import sys

from .cli import main

sys.exit(main())
