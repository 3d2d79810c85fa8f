"""`python -m offroad` is the `offroad` command."""

import sys

from offroad.cli import main

if __name__ == "__main__":
    sys.exit(main())
