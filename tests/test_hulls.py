"""A long curve's view without making all its samples (issue 13 item 2): the
drawing's viewBox comes from the blocks whose hull can hold an extreme. A
hull is a box from the block's points alone (curves.base.LocalPlan.
window_bounds: each Bézier control point is a fixed combination of a
window's four points), for the types whose segments are one matrix of
their points (cardinal, uniform B-spline).

Two things are checked: every hull holds every sample of its block, and the
document is byte for byte the one that bounding every block gives, for any
type, chunk size, precision and offset.
"""

from __future__ import annotations

import io
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import spline_cli.pipeline.convert as pipeline
from spline_cli.curves.plan import CurveSpec, plan
from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.convert import ConvertOptions, sample_curves, write_sampled
from spline_cli.sampling.uniform import indexed_blocks, indexed_hulls
from spline_cli.writers import svg

BOUNDED = [("cardinal", {}), ("cardinal", {"tension": 0.7}), ("cardinal", {"tension": -0.5}),
           ("cardinal", {"ends": "closed"}), ("cardinal", {"ends": "double"}), ("bspline", {}),
           ("bspline", {"ends": "closed"}), ("bspline", {"ends": "double"})]
#: Types whose segments are not one matrix of four points: bounded by making every block, as before.
UNBOUNDED = [("catmull-rom", {"alpha": 0.5}), ("hermite", {}), ("linear", {}), ("natural", {}), ("monotone", {}),
             ("cardinal", {"knots": "x"})]


def walk(seed: int, count: int, dims: int = 2, offset: float = 0.0, scale: float = 1.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    points = offset + scale * np.cumsum(rng.standard_normal((count, dims)), axis=0)
    points[:, 0] = np.sort(points[:, 0]) + scale * np.arange(count)  # increasing x: every type reads it
    return points


def control(points: np.ndarray, curve_type: str, seed: int) -> ControlCurve:
    tangents = np.random.default_rng(seed + 1).standard_normal(points.shape) if curve_type == "hermite" else None
    return ControlCurve(points, tangents=tangents)


@pytest.mark.parametrize("curve_type, options", BOUNDED)
@pytest.mark.parametrize("offset, scale", [(0.0, 1.0), (1e15, 1.0), (0.0, 1e-300), (-3e6, 1e5), (0.0, 1e300)])
@pytest.mark.parametrize("dims", [2, 3])
def test_every_hull_holds_every_sample_of_its_block(curve_type, options, offset, scale, dims):
    points = walk(7, 300, dims, offset=offset, scale=scale)
    curve_plan = plan(ControlCurve(points), CurveSpec(curve_type=curve_type, **options))
    for samples, chunk in [(16, 32), (5, 7), (4096, 1)]:
        count, block = indexed_blocks(curve_plan, samples, chunk)
        hull_count, hull = indexed_hulls(curve_plan, samples, chunk)
        assert hull_count == count
        for index in range(count):
            made, box = block(index), hull(index)
            assert box.shape == (1, 2, dims)
            assert (box[0, 0] <= made.min(axis=0)).all() and (made.max(axis=0) <= box[0, 1]).all(), index


@pytest.mark.parametrize("curve_type, options", UNBOUNDED)
def test_types_that_are_not_one_matrix_have_no_hulls(curve_type, options):
    curve_plan = plan(control(walk(2, 50), curve_type, 2), CurveSpec(curve_type=curve_type, **options))
    assert indexed_hulls(curve_plan, 16) is None


def test_a_hull_is_close_to_its_block():
    """The boxes are not vacuous: within half the block's extent of its own bounds (a box is wider than
    the block by the windows' negative weights times their extent)."""
    curve_plan = plan(ControlCurve(walk(3, 2000)), CurveSpec())
    count, block = indexed_blocks(curve_plan, 16, 64)
    _, hull = indexed_hulls(curve_plan, 16, 64)
    for index in range(count - 1):
        made, box = block(index), hull(index)[0]
        extent = made.max(axis=0) - made.min(axis=0)
        assert (made.min(axis=0) - box[0] <= 0.5 * extent).all() and (box[1] - made.max(axis=0) <= 0.5 * extent).all()


def drawing(curves: list[ControlCurve], options: ConvertOptions, hulls: bool) -> bytes:
    sampled = sample_curves(curves, options)
    if not hulls:
        sampled = [replace(curve, hulls=None) for curve in sampled]
    stream = io.BytesIO()
    write_sampled(stream, sampled, "svg", options)
    return stream.getvalue()


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2**31), count=st.integers(2, 400), which=st.integers(0, len(BOUNDED) - 1),
       samples=st.sampled_from([1, 3, 16]), chunk=st.integers(1, 64), precision=st.sampled_from([None, 0, 2, 5]),
       offset=st.sampled_from([0.0, 1e9, -1e15]), curves=st.integers(1, 3))
def test_the_document_is_the_one_bounding_every_block_gives(monkeypatch, seed, count, which, samples, chunk,
                                                            precision, offset, curves):
    monkeypatch.setattr(pipeline, "EAGER_SAMPLES", 0)  # every curve streamed, as a long one is
    monkeypatch.setattr(pipeline, "EAGER_STREAMED_SEGMENTS", 0)
    monkeypatch.setattr(svg, "SPOOLED_ROWS", 0)  # and made again when written: its view from the hulls
    curve_type, options_ = BOUNDED[which]
    if count < 3 and options_.get("ends") == "closed":
        count = 3
    controls = [ControlCurve(walk(seed + k, count, offset=offset)) for k in range(curves)]
    options = ConvertOptions(settings={**pipeline.DEFAULTS, "type": curve_type, "samples": samples, **options_},
                             precision=precision, chunk_segments=chunk)
    assert drawing(controls, options, hulls=True) == drawing(controls, options, hulls=False)


def test_few_blocks_are_made_for_the_view(monkeypatch):
    """The point of the hulls: a long curve's view makes a handful of its blocks, not all."""
    monkeypatch.setattr(pipeline, "EAGER_SAMPLES", 0)
    options = ConvertOptions(chunk_segments=256)
    [curve] = sample_curves([ControlCurve(walk(11, 20_000))], options)
    count, make = curve.indexed
    calls: list[int] = []
    text = svg._PointText(None)
    text.add(curve.chunks(), again=curve.chunks, rows=curve.count,
             indexed=(count, lambda index: calls.append(index) or make(index)), hulls=curve.hulls)
    assert count > 60 and len(set(calls)) <= 12
    every = np.concatenate([make(index) for index in range(count)])
    assert text.bounds() == (every[:, 0].min() + 0.0, every[:, 1].min() + 0.0, every[:, 0].max() + 0.0,
                             every[:, 1].max() + 0.0)


def test_a_curve_too_near_the_top_is_the_same_error_before_anything_is_written(monkeypatch, tmp_path):
    """Blocks whose hull is not known (points so large the samples could
    overflow) are made first: the curve is refused with the line the CSV
    output gives, and no file is written."""
    from click.testing import CliRunner

    from spline_cli.cli.app import cli

    monkeypatch.setattr(pipeline, "EAGER_SAMPLES", 0)
    monkeypatch.setattr(pipeline, "EAGER_STREAMED_SEGMENTS", 0)
    monkeypatch.setattr(svg, "SPOOLED_ROWS", 0)
    y = np.where(np.arange(400) % 2, 1.7e308, -1.7e308)
    y[:300] = np.sin(np.arange(300))  # the overflow comes late in the curve
    rows = "\n".join(f"{x!r},{v!r}" for x, v in zip(range(400), y.tolist(), strict=True))
    (tmp_path / "top.csv").write_text("x,y\n" + rows + "\n")
    runner = CliRunner()
    drawn = runner.invoke(cli, ["convert", str(tmp_path / "top.csv"), "--chunk-segments", "16",
                                "-o", str(tmp_path / "out.svg")])
    sampled = runner.invoke(cli, ["convert", str(tmp_path / "top.csv"), "--chunk-segments", "16",
                                  "-o", str(tmp_path / "out.csv")])
    assert drawn.exit_code == sampled.exit_code == 1
    assert drawn.output == sampled.output and "double precision" in drawn.output
    assert not (tmp_path / "out.svg").exists() and not (tmp_path / "out.csv").exists()
