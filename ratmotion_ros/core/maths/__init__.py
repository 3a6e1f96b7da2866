"""
The mathematics the stages share: Bézier polynomials, quaternion conventions, linear systems.

Nothing here knows of keyframes, schemes or motions: ``bezier`` (Bernstein-Bézier stacks),
``quaternion`` (storage order, the kinematic mapping of the paper's Section 2), ``c1_cubic``
(the C1 cubic ``r`` of the paper's eq. (20)) and ``gram_schmidt`` (the 4 x 4 solves of
Theorems 2 and 5 and their conditioning).
"""
