"""
The schemes: Hermite data at the knots in, the segments of a rational motion out.

One module or package per construction of the paper: ``g1_quartic`` (Section 5, Theorem 2),
``g2`` (Section 6: Theorem 5's cubic, Remark 6's perturbation, its guards and time law),
``translation`` (Section 7) and ``c2_quintic`` (Section 8's baseline, the G2 fallback). What
they share: ``stage`` (the one entry, ``build_scheme``), ``build`` (what each returns),
``segments`` (their records) and ``shape_guard``.
"""
