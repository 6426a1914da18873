"""Physical constants and the paper's force analysis (eq. 2-4), pure numpy."""

from __future__ import annotations

import math
from typing import NamedTuple

GRAVITY_MPS2 = 9.81
CLEAN_THRESHOLD = 0.05
"""A dirt-map cell counts as clean below this thickness [units of a fresh patch]."""


class ForceWindow(NamedTuple):
    """Admissible sponge normal force on one surface.

    Attributes:
        min_n: Smallest force that keeps a steady contact [N].
        max_n: Largest force before the surface slides (inf for the fixed table) [N].
        setpoint_n: The force to command, inside the window [N].
    """

    min_n: float
    max_n: float
    setpoint_n: float


PLATE_TORSION_FACTOR = 2.0 / 3.0
"""The friction torque a plate resists, as a fraction of ``mu_pt W R`` (a disk of radius R
under a uniform load W spinning about its centre: 2/3) [-]."""


def plate_slip_force_n(
    mass_kg: float,
    mu_sponge_plate: float,
    mu_plate_table: float,
    *,
    lever_arm_m: float = 0.0,
    radius_m: float = 0.1,
) -> float:
    """Normal force above which wiping a loose plate drags it along [N].

    While the sponge slides, it pulls the plate sideways with mu_sp * F; the table holds the
    plate with up to mu_pt * (F + m g). The plate stays put while
    mu_sp * F < mu_pt * (F + m g), i.e. F < mu_pt m g / (mu_sp - mu_pt) when mu_sp > mu_pt,
    and for every F otherwise.

    A pull whose line passes ``lever_arm_m`` from the plate's centre (a stroke near the rim,
    across the radius) also twists the plate, and the table's friction resists a force and a
    torque together less than either alone. With the elliptic limit surface
    (F_t / (mu_pt W))^2 + (T / (k mu_pt W R))^2 <= 1 (W = F + m g, k =
    :data:`PLATE_TORSION_FACTOR`), the pull F_t = mu_sp F at lever d holds while
    mu_sp s F < mu_pt (F + m g), s = sqrt(1 + (d / (k R))^2). In simulation a stroke 69 mm
    off the centre of a 0.5 kg plate (10 cm radius) dragged it 1.8 mm at 5.2 N and 21 mm at
    6.3 N, one 35 mm off 3.6 mm at 6.3 N, one through the centre 0.6 mm at 6.3 N: this
    threshold is 3.5, 5.5 and 7.4 N there.

    Args:
        mass_kg: Plate mass [kg].
        mu_sponge_plate: Sponge-plate friction coefficient.
        mu_plate_table: Plate-table friction coefficient.
        lever_arm_m: Distance of the pull's line of action from the plate centre (>= 0) [m].
        radius_m: Plate radius [m] (> 0).

    Returns:
        The slip threshold [N]; ``inf`` if the plate never slides.
    """
    s = math.hypot(1.0, abs(float(lever_arm_m)) / (PLATE_TORSION_FACTOR * float(radius_m)))
    if mu_sponge_plate * s <= mu_plate_table:
        return float("inf")
    return mu_plate_table * mass_kg * GRAVITY_MPS2 / (mu_sponge_plate * s - mu_plate_table)


def force_window(
    max_n: float,
    *,
    min_n: float = 2.0,
    nominal_n: float = 10.0,
    safety: float = 0.5,
) -> ForceWindow:
    """The window [min_n, max_n) and a setpoint inside it.

    The setpoint is ``nominal_n`` where the window allows, else ``safety * max_n``.

    Args:
        max_n: Slip threshold of the surface [N] (``inf`` for a fixed surface).
        min_n: Smallest useful pressing force [N].
        nominal_n: Preferred force (one pass clears a unit patch at 10 N) [N].
        safety: Fraction of ``max_n`` used when ``nominal_n`` does not fit. One half: at
            0.7 the sponge's pull (mu_sp F) came within 15 % of what holds a plate
            (mu_pt (F + m g)), and the contact's force peaks (up to twice the setpoint at
            stroke reversals) dragged plates by up to 2 cm in the e2e runs; at 0.5 they
            stayed within 0.5 mm, at the price of one more pass.

    Returns:
        The window with its setpoint; ``setpoint_n < min_n`` signals an empty window.
    """
    setpoint = nominal_n if nominal_n < safety * max_n else safety * max_n
    return ForceWindow(min_n=min_n, max_n=max_n, setpoint_n=float(setpoint))


SPONGE_SATURATION_BAND = 0.2
"""Fraction of its capacity over which a filling sponge loses its grip on dirt."""


def sponge_efficiency(load: float, capacity: float) -> float:
    """Fraction of Preston's removal a sponge holding ``load`` achieves.

    A sponge wipes at full strength until it is ``1 - SPONGE_SATURATION_BAND`` full, then
    ever less, linearly, down to nothing when full: ``clip((C - L) / (band C), 0, 1)``.

    Args:
        load: Dirt held [thickness units x m^2].
        capacity: What it holds when full [thickness units x m^2]; inf never fills.
    """
    if math.isinf(capacity):
        return 1.0
    return min(1.0, max(0.0, (capacity - load) / (SPONGE_SATURATION_BAND * capacity)))
