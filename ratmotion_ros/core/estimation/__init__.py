"""
The estimation stage: the Hermite data the caller did not give, from the keyframes.

``stage`` completes the knot data, by local quartic fits (``quartic``, the paper's method of
Section 8) or by C2 splines (``spline``); ``choice`` is ``'auto'``, which decides per motion
from a G2 solve on the quartic data; ``pauses`` holds the keyframes a motion stands still
between at rest (doc/theory.md, sections 7 and 12).
"""
