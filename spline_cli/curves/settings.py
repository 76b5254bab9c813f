"""Which curve to build for one input curve: the settings given on the
command line (or to spline_cli.build) win over a JSON curve's own options,
which win over the defaults (docs/reference.md section 5)."""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from typing import Any

from spline_cli.common.errors import DataError, shown
from spline_cli.common.names import DEFAULTS, END_POLICIES, KNOTS, SAMPLES_RANGE, TENSION_RANGE
from spline_cli.common.registry import CURVE_TYPES
from spline_cli.curves.base import CurveSpec
from spline_cli.model.control import ControlCurve


def is_finite(number: int | float) -> bool:
    try:
        return math.isfinite(number)
    except OverflowError:  # an integer beyond double range
        return False


def check_option(name: str, value: Any, where: str = "") -> Any:
    """Validate one per-curve JSON option; ``where`` prefixes the message."""
    if name == "type":
        if value not in CURVE_TYPES:
            raise DataError(f"{where}type: unknown curve type {shown(value)} (one of {', '.join(CURVE_TYPES)})")
    elif name == "ends":
        if value not in END_POLICIES:
            raise DataError(f"{where}ends: unknown end policy {shown(value)} (one of {', '.join(END_POLICIES)})")
    elif name == "knots":
        if value not in KNOTS:
            raise DataError(f"{where}knots: unknown knots {shown(value)} (one of {', '.join(KNOTS)})")
    elif name in ("tension", "alpha"):
        if type(value) not in (int, float) or not is_finite(value):
            raise DataError(f"{where}{name}: expected a finite number, got {shown(value)}")
        low, high = (0, 1) if name == "alpha" else TENSION_RANGE
        if not low <= value <= high:
            raise DataError(f"{where}{name}: must be between {low:g} and {high:g}, got {shown(value)}")
        value = float(value)
    elif name == "samples":
        if type(value) is not int or value < SAMPLES_RANGE[0]:
            raise DataError(f"{where}samples: expected a whole number >= 1, got {shown(value)}")
        if value > SAMPLES_RANGE[1]:
            raise DataError(f"{where}samples: at most {SAMPLES_RANGE[1]:,} (as -n), got {shown(value)}")
    return value


def resolve(curve: ControlCurve, settings: Mapping[str, Any], explicit: Collection[str]) -> tuple[CurveSpec, int]:
    """The curve's spec and samples per segment: ``settings`` (type, ends,
    tension, alpha, knots, samples), except where the curve's own options
    say otherwise and the setting is not among the ``explicit`` ones."""
    chosen = {"knots": DEFAULTS["knots"], **settings}
    for name, value in curve.options.items():
        checked = check_option(name, value)
        if name not in explicit:
            chosen[name] = checked
    spec = CurveSpec(chosen["type"], chosen["ends"], chosen["tension"], chosen["alpha"], chosen["knots"])
    return spec, chosen["samples"]
