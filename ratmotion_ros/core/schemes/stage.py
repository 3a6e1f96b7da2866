"""The scheme stage: knot data in, one ``SchemeBuild`` out, whichever scheme is asked for."""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from .build import SchemeBuild
from .c2_quintic import build_c2
from .g1_quartic import build_g1
from .g2.scheme import build_g2
from ..knot_data import KnotData


@dataclass(frozen=True)
class SchemeOptions:
    """
    A validated scheme and its options.

    Attributes
    ----------
    scheme : str
        One of ``SCHEMES``.
    g1_phi : ndarray, shape (M, 2), optional
        ``'g1'`` only: ``phi_0', phi_1'`` of each of the M intervals.
    g1_inserted : str, optional
        ``'g1'`` only: one of ``G1_INSERTED``.

    """

    scheme: str
    g1_phi: np.ndarray | None = None
    g1_inserted: str | None = None


def build_scheme(knot_data: KnotData, options: SchemeOptions) -> SchemeBuild:
    """
    Build the segments of the motion through ``knot_data`` with the scheme of ``options``.

    Parameters
    ----------
    knot_data : KnotData
        Consistent Hermite data at all knots.
    options : SchemeOptions
        The scheme and its options, validated.

    Returns
    -------
    SchemeBuild

    """
    if options.scheme == 'g2':
        return build_g2(knot_data)
    if options.scheme == 'c2':
        return build_c2(knot_data)
    # Validated: a 'g1' scheme has both options.
    return build_g1(knot_data, cast(np.ndarray, options.g1_phi), cast(str, options.g1_inserted))
