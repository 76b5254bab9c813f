"""--tolerance as a stream (issue 10, step 5): the pooled, chunked search of
spline_cli.sampling.tolerance chooses exactly the chords of the rule as
stated for a whole curve at once (``_farthest_chords``), for any chunking,
and a tolerance whose sample count is surely beyond --max-samples is refused
before the search.  (The rule itself is checked against the curve in
tests/test_resample.py.)
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from spline_cli.cli.app import cli
from spline_cli.curves.plan import CurveSpec, build, plan
from spline_cli.model.control import ControlCurve
from spline_cli.sampling import tolerance
from spline_cli.sampling.tolerance import (
    _CHORD,
    CHORD_MARGIN,
    _chord_rows,
    _cubic_deviations,
    _cubic_deviations_all,
    _farthest_chords,
    _planar_rows,
    by_tolerance,
    chord_deviation,
    estimate_count,
    tolerance_blocks,
    tolerance_sampling,
)

RNG = np.random.default_rng(1010)
WALK = np.cumsum(RNG.standard_normal((3000, 2)), axis=0)


def run(*args: str, stdin: str | None = None):
    return CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")


def reference(curve, e: float) -> tuple[np.ndarray, np.ndarray]:
    """(segment, u) by the rule applied to every segment at once, as
    spline-cli did before the search was pooled."""
    allowed = e * (1.0 - CHORD_MARGIN)
    breaks: list[list[float]] = [[0.0] for _ in range(curve.segment_count)]
    position = np.zeros(curve.segment_count)
    active = np.arange(curve.segment_count)
    while active.size:
        ends = _farthest_chords(curve, active, position[active], allowed)
        for segment, u in zip(active.tolist(), ends.tolist(), strict=True):
            if u < 1.0:
                breaks[segment].append(u)
        position[active] = ends
        active = active[ends < 1.0]
    segment = np.concatenate([np.full(len(row), index) for index, row in enumerate(breaks)])
    return segment, np.concatenate([np.asarray(row) for row in breaks])


def streamed(curve_plan, e: float, chunk: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    blocks = list(tolerance_blocks(curve_plan, e, None, chunk))
    return tuple(np.concatenate([block[index] for block in blocks]) for index in range(3))


CASES = [
    ("cardinal", "clamped", WALK[:120], 5e-4),
    ("catmull-rom", "closed", WALK[300:400] * 1e-3, 1e-6),
    ("bspline", "open", WALK[450:550] + 1e12, 1e-3),  # huge offsets: rounding bounds of 1e-4 and more
    ("natural", "clamped", WALK[600:700], 1e-2),
    ("monotone", "clamped", np.column_stack([np.cumsum(RNG.random(120) + 0.01), WALK[700:820, 1]]), 1e-3),
    ("hermite", "clamped", WALK[820:900], 1e-3),
    ("linear", "open", WALK[900:1000], 1e-9),
    ("cardinal", "zero", np.repeat(WALK[1000:1060], 2, axis=0), 1e-4),  # coincident points
    ("catmull-rom", "open", np.column_stack([np.arange(50.0), 2.0 * np.arange(50.0)]), 1e-12),  # a straight line
    ("cardinal", "closed", np.column_stack([np.cos(np.arange(40) * 2.4), np.sin(np.arange(40) * 2.4)]), 1e-4),
    ("bspline", "clamped", np.cumsum(RNG.standard_normal((80, 3)), axis=0), 1e-3),  # 3-D
    ("polynomial", "open", WALK[1100:1108], 1e-3),
]


#: Curves over x (--knots x): uneven x, a period for closed.
UNEVEN_X = np.cumsum(RNG.random(150) * 3.0 + 0.01)
PERIOD = np.column_stack([UNEVEN_X[:60], np.append(WALK[1200:1259, 1], WALK[1200, 1])])
OVER_X_CASES = [
    ("natural", "clamped", np.column_stack([UNEVEN_X[:100], WALK[1300:1400, 1]]), 1e-3),
    ("natural", "closed", PERIOD, 1e-3),
    ("cardinal", "closed", PERIOD, 1e-4),
    ("cardinal", "zero", np.column_stack([UNEVEN_X[:80], WALK[1400:1480, 1]]), 1e-3),
    ("hermite", "clamped", np.column_stack([UNEVEN_X[:70], WALK[1500:1570, 1]]), 1e-3),
    ("monotone", "clamped", np.column_stack([UNEVEN_X[:90], WALK[1600:1690, 1]]), 1e-3),
]


@pytest.mark.parametrize(("kind", "ends", "points", "e", "knots"),
                         [(*case, "uniform") for case in CASES] + [(*case, "x") for case in OVER_X_CASES],
                         ids=[f"{case[0]}-{case[1]}-{index}" for index, case in enumerate(CASES)]
                         + [f"{case[0]}-{case[1]}-over-x-{index}" for index, case in enumerate(OVER_X_CASES)])
def test_the_pooled_search_chooses_the_rules_chords(kind, ends, points, e, knots, monkeypatch):
    tangents = np.gradient(points, axis=0) if kind == "hermite" else None
    curve_plan = plan(ControlCurve(points, tangents), CurveSpec(kind, ends, knots=knots))
    curve = curve_plan.build()
    segment, u = reference(curve, e)
    expected = np.concatenate([curve.evaluate(segment, u), curve.end_point[None, :]])
    for pool, chunk in ((tolerance.POOL_ROWS, 4096), (5, 7), (64, 1)):
        monkeypatch.setattr(tolerance, "POOL_ROWS", pool)
        points_, segment_, u_ = streamed(curve_plan, e, chunk)
        assert np.array_equal(segment_[:-1], segment) and np.array_equal(u_[:-1], u), (pool, chunk)
        assert np.array_equal(points_, expected)
    assert np.array_equal(by_tolerance(curve, e), expected)


def test_any_chunk_size_gives_the_same_bytes():
    text = "\n".join(f"{x!r} {y!r}" for x, y in WALK[:2500].tolist()) + "\n"
    outputs = {size: run("convert", "--tolerance", "0.002", "--chunk-segments", size, stdin=text).stdout_bytes
               for size in ("1", "7", "4096")}
    assert outputs["1"] == outputs["7"] == outputs["4096"]
    assert outputs["1"].count(b"\n") > 5 * 2500  # about 8 samples per segment


def test_fields_stream_with_the_samples_for_any_chunk_size():
    text = "\n".join(f"{x!r} {y!r}" for x, y in WALK[:400].tolist()) + "\n"
    for fmt in ("csv", "json"):
        outputs = {run("convert", "--tolerance", "0.002", "--fields", "segment,u,t,x,y,speed,curvature,s",
                       "--to", fmt, "--chunk-segments", size, stdin=text).stdout_bytes for size in ("1", "7", "4096")}
        assert len(outputs) == 1
    plain = run("convert", "--tolerance", "0.002", stdin=text).output.splitlines()
    fields = run("convert", "--tolerance", "0.002", "--fields", "x,y", "--chunk-segments", "7", stdin=text)
    assert fields.output.splitlines()[1:] == plain[1:]


def test_a_streamed_curve_gives_the_same_samples_as_a_sampled_one():
    curve_plan = plan(ControlCurve(WALK[:2000]), CurveSpec())
    now = tolerance_sampling(curve_plan, 1e-3, None, 4096, eager_samples=1 << 30)
    later = tolerance_sampling(curve_plan, 1e-3, None, 100, eager_samples=0)
    assert now.count is not None and later.count is None
    blocks = list(later.blocks())
    assert len(blocks) == 21  # 20 pieces of 100 segments, then the end point
    assert np.array_equal(np.concatenate(blocks), np.concatenate(list(now.blocks())))


def test_the_fast_deviations_have_chord_deviations_bits():
    curve = build(ControlCurve(np.concatenate([WALK[:1500], WALK[1500:] * 1e-6 + 1e6])), CurveSpec())
    count = 40000
    segment = RNG.integers(0, curve.segment_count, count)
    start = RNG.random(count) * RNG.choice([0.0, 1.0], count)
    end = start + (1.0 - start) * RNG.random(count) ** RNG.choice([1.0, 3.0, 8.0], count)
    end = np.where(RNG.random(count) < 0.3, 1.0, end)
    expected = chord_deviation(curve, segment, start, end)
    rows = _planar_rows(curve.coeffs[segment])
    rows[_CHORD] = _chord_rows(rows, start)  # chords from start (the pool's rows hold their chord's start)
    with np.errstate(all="ignore"):
        deviation, valid = _cubic_deviations(rows, start, end)
        everything = _cubic_deviations_all(rows, start, end)
    assert valid[segment < 1500].mean() > 0.3  # random chords, many tiny; the shifted half: bounds too wide
    assert np.array_equal(deviation[valid], expected[valid])
    assert np.array_equal(everything, expected)


def test_the_estimate_is_below_the_count():
    for kind, ends, points, e in CASES:
        tangents = np.gradient(points, axis=0) if kind == "hermite" else None
        curve_plan = plan(ControlCurve(points, tangents), CurveSpec(kind, ends))
        count = len(streamed(curve_plan, e, 4096)[0])
        assert curve_plan.segment_count + 1 <= estimate_count(tolerance._PlanSource(curve_plan), e) <= count


def test_a_tolerance_far_too_fine_is_refused_before_the_search():
    result = run("convert", "--tolerance", "1e-300", stdin="0 0\n1 2\n2 1\n3 3\n")
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert "--max-samples" in result.output and "--tolerance 1e-300" in result.output


def test_the_search_counts_against_max_samples():
    result = run("convert", "--tolerance", "1e-4", "--max-samples", "60", stdin="0 0\n1 2\n2 1\n3 3\n")
    assert result.exit_code == 1
    assert "--max-samples" in result.output
    assert run("convert", "--tolerance", "1e-4", stdin="0 0\n1 2\n2 1\n3 3\n").exit_code == 0
