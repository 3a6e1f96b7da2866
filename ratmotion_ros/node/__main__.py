"""``python -m ratmotion_ros.node``: run the node, as ``ros2 run ratmotion_ros ratmotion_node``."""

import sys

from . import main

sys.exit(main())
