"""``python -m ratmotion_ros.bag_tool``: run ``ratmotion_bag``."""

import sys

from .cli import main

sys.exit(main())
