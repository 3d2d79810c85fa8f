"""`python -m offroad` is the `offroad` command."""

import sys

from offroad.cli import main

sys.exit(main())
