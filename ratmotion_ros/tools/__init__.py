"""Tools beside the node and the bag tool: the paper report, the demo, the sample bags."""
