"""The ``ratmotion`` node: keyframe topics in, sampled motions and diagnostics out."""

from .signals import handle_stop_signals


def main(args=None):
    """
    Run the node (``ratmotion_node``); exit status as :func:`ratmotion_ros.node.node.main`.

    SIGINT and SIGTERM are handled from here on, before rclpy, numpy and the core are
    imported: a signal during those imports also ends the process with 0 and no traceback.
    """
    handle_stop_signals()
    try:
        from .node import main as run
    except KeyboardInterrupt:
        return 0
    return run(args)
