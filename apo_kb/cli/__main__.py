"""``python -m apo_kb.cli``: the same as the ``apo-kb`` command."""

import sys

from apo_kb.cli import main

if __name__ == "__main__":
    sys.exit(main())
