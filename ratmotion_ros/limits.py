"""Limits shared by the node and the bag tool."""

# Largest encoded output message (bytes, CDR): inputs whose output would be larger are
# rejected before anything is computed. Counts the real encoded size, a Path's repeated frame
# ids included (msg_adapters.cdr.pose_array_size, path_size).
MAX_OUTPUT_BYTES = 256 * 2 ** 20
