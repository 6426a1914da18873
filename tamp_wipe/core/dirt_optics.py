"""How dirt of a given thickness looks: the one opacity law the simulator draws and perception inverts.

Dirt of thickness ``h`` [units of a fresh patch] over a surface of colour ``C`` shows
``(1 - a) C + a D``, ``D`` the dirt's own colour, with the opacity

    a = h / (h + s),        s = the opacity scale (half cover at h = s),

the reflectance of a scattering layer over its background in the Kubelka-Munk model
without absorption. Thin dirt darkens the surface in proportion to its thickness
(``a ~ h / s``); thick dirt keeps darkening, by ``s / (h + s)^2`` per unit, so an 8-bit
texture still tells 2.5 units from 3 (by 3 to 4 grey levels at the default scale; the
exponential cover ``1 - exp(-h / 0.5)`` used before left at most one grey level between
2.5 units and any thicker dirt, so no camera could read stubbornness above about 2).

The default scale 0.35 makes 0.05 units (the clean threshold) cover 12.5 % of the surface
and a fresh patch (1.0) 74 %; a larger scale would resolve thick dirt better but hide thin
dirt and dirt on the wood-grain table (whose grain masks covers below about 60 %).
"""

from __future__ import annotations

import numpy as np

DEFAULT_OPACITY_SCALE = 0.35
"""Thickness at which dirt covers half of the surface colour [thickness units]."""


def dirt_opacity(thickness: np.ndarray | float, scale: float = DEFAULT_OPACITY_SCALE) -> np.ndarray:
    """Opacity in [0, 1) of dirt of the given thickness (negative counts as none).

    Args:
        thickness: Dirt thickness [units of a fresh patch].
        scale: Opacity scale ``s`` [thickness units], > 0.

    Returns:
        ``h / (h + s)`` with ``h = max(thickness, 0)``, same shape as ``thickness``.
    """
    h = np.maximum(np.asarray(thickness, dtype=np.float64), 0.0)
    return h / (h + scale)


def thickness_from_opacity(opacity: np.ndarray | float, scale: float = DEFAULT_OPACITY_SCALE) -> np.ndarray:
    """The inverse of :func:`dirt_opacity`: thickness of dirt of this opacity.

    Args:
        opacity: Opacity, clipped to [0, 1) (1 would be infinitely thick).
        scale: Opacity scale ``s`` [thickness units], > 0.

    Returns:
        ``s a / (1 - a)`` [thickness units], same shape as ``opacity``.
    """
    a = np.clip(np.asarray(opacity, dtype=np.float64), 0.0, np.nextafter(1.0, 0.0))
    return scale * a / (1.0 - a)
