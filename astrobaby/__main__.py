"""``python -m astrobaby``: the command line (:func:`astrobaby.cosim.cli.main`)."""

import sys

from astrobaby.cosim.cli import main

sys.exit(main())
