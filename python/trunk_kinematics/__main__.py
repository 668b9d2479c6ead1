"""``python -m trunk_kinematics``: the command line."""

import sys

from trunk_kinematics.cli import main

sys.exit(main())
