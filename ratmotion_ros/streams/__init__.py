"""
The stream layer: recorded pose streams into motions in time, and motions into output samples.

ROS-free (numpy, the core and ``msg_adapters``): the bag tool runs it on a bag's topics.
Stamped poses are decoded and cleaned (:mod:`.poses`), put in time order and split into
motions at gaps (:mod:`.timeline`), given output stamps (:mod:`.plans`), fitted by the core
and sampled (:mod:`.resample`), and encoded as output messages (:mod:`.outputs`); a TF chain
joins the edges of a tree of frames (:mod:`.tf_tree`, :mod:`.tf_chain`).
"""
