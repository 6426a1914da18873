"""The built-in operators of the wipe domain, registered as ``tamp_wipe.operators`` entry points.

Beside them, the wipe geometry they share: sponge poses (:mod:`~tamp_wipe.operators.geometry`),
costs (:mod:`~tamp_wipe.operators.costs`), contact segments
(:mod:`~tamp_wipe.operators.segments`), strokes (:mod:`~tamp_wipe.operators.strokes`), the
reach pull-back (:mod:`~tamp_wipe.operators.reach`) and contact plans
(:mod:`~tamp_wipe.operators.contact_plan`).
"""

from tamp_wipe.operators.approach import Approach, ApproachGrounding
from tamp_wipe.operators.ascend import Ascend, AscendGrounding
from tamp_wipe.operators.contact_plan import ContactPlan, build_contact_plan, plan_contact
from tamp_wipe.operators.descend import Descend, DescendGrounding
from tamp_wipe.operators.geometry import HEADING_RAD, HOVER_HEIGHT_M, TRANSIT_HEIGHT_M, sponge_ik
from tamp_wipe.operators.segments import ContactSegment, contact_segments, plan_segments
from tamp_wipe.operators.strokes import Stroke
from tamp_wipe.operators.wipe import CoveredWipe, Wipe, WipeGrounding

__all__ = [
    "HEADING_RAD",
    "HOVER_HEIGHT_M",
    "TRANSIT_HEIGHT_M",
    "Approach",
    "ApproachGrounding",
    "Ascend",
    "AscendGrounding",
    "ContactPlan",
    "ContactSegment",
    "CoveredWipe",
    "Descend",
    "DescendGrounding",
    "Stroke",
    "Wipe",
    "WipeGrounding",
    "build_contact_plan",
    "contact_segments",
    "plan_contact",
    "plan_segments",
    "sponge_ik",
]
