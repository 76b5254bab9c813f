"""Build a curve from control points: check the curve type, end policy and
point count against the registry (spline_cli.common.registry), then hand the
points to the type's own module (spline_cli.curves.<type>), whose plan builds
any range of segments on its own.
"""

from __future__ import annotations

import importlib

import numpy as np

from spline_cli.common.errors import DataError, shortened
from spline_cli.common.names import END_POLICIES, KNOTS
from spline_cli.common.registry import TYPES, refusal
from spline_cli.curves.base import CurveSpec, LocalPlan
from spline_cli.curves.polynomial import PolynomialPlan
from spline_cli.model.barycentric import BarycentricPolynomial
from spline_cli.model.control import ControlCurve
from spline_cli.model.cubic import PiecewiseCubic

__all__ = ["CurveSpec", "build", "plan", "segment_count"]


def segment_count(curve_type: str, ends: str, points: int, knots: str = "uniform") -> int:
    """Number of segments for ``points`` control points (docs/reference.md section 3)."""
    return TYPES[curve_type].segment_count(ends, points, knots)


def plan(curve: ControlCurve, spec: CurveSpec) -> LocalPlan | PolynomialPlan:
    """Check the curve against the spec and describe how to build it."""
    if spec.curve_type not in TYPES:
        raise DataError(f"unknown curve type {shortened(spec.curve_type)}")
    if spec.ends not in END_POLICIES:
        raise DataError(f"unknown end policy {shortened(spec.ends)}")
    if spec.knots not in KNOTS:
        raise DataError(f"unknown knots {shortened(spec.knots)}")
    record = TYPES[spec.curve_type]
    refused = refusal(spec.curve_type, spec.ends, spec.knots)
    if refused is not None:  # before the count: more points would not help
        raise DataError(refused)
    count = len(curve.points)
    needed = record.minimum_points(spec.ends, spec.knots)
    if count < needed:
        over = " --knots x" if spec.knots == "x" else ""
        raise DataError(f"{spec.curve_type} with --ends {spec.ends}{over} needs at least {needed} points, got {count}")
    # Only the module of the type asked for is imported: a lighter start-up.
    builder = importlib.import_module(f"spline_cli.curves.{record.module}")
    return builder.plan(curve, spec, record.segment_count(spec.ends, count, spec.knots))


def build(curve: ControlCurve, spec: CurveSpec) -> PiecewiseCubic | BarycentricPolynomial:
    """The curve's piecewise form, all segments at once."""
    with np.errstate(all="ignore"):
        return plan(curve, spec).build()
