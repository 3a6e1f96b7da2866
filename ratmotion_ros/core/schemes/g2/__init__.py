"""
The G2 scheme of degree 6 (paper, Section 6; doc/theory.md, sections 3 to 6 and 9).

``scheme`` builds it: ``cubic`` solves Theorem 5, ``perturbation`` applies Remark 6 where its
condition fails, ``quintic_guard`` and the rotation guard (``schemes.shape_guard``) reject
shapes, and ``time_law`` traverses each cubic so that the motion is C2 in time.
"""
