"""Memory proportional to what is kept (issue 12, "Resources and hangs" 2
and 3): a huge -n, many small curves and whole-document inputs.

Peaks are measured in-process with tracemalloc (numpy reports its buffers
to it), so the bounds hold whatever else runs on the machine; each bound
is a fraction of what holding the whole output (or the parsed document)
would take, measured against that size in the test itself.
"""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from spline_cli.pipeline.convert import ConvertOptions, convert
from spline_cli.sampling import uniform


def peak_of(action) -> int:
    """The largest traced allocation total while ``action()`` runs, in bytes."""
    tracemalloc.start()
    try:
        action()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def converted(tmp_path: Path, source: Path, fmt: str, **settings) -> tuple[int, Path]:
    """(peak bytes, output path) of one conversion of ``source`` to ``fmt``."""
    options = ConvertOptions()
    fields = settings.pop("fields", None)
    options.settings.update(settings)
    options.explicit = frozenset(settings)
    options.fields = fields
    target = tmp_path / f"out.{fmt}"
    peak = peak_of(lambda: convert([str(source)], str(target), None, fmt, options))
    return peak, target


# ---------------------------------------------------------------- a huge -n


HUGE_N = 4_000_000


@pytest.mark.parametrize("fmt, fields", [("csv", None), ("svg", None), ("json", None), ("csv", ("u", "x", "y"))])
def test_two_points_with_a_huge_n_are_sampled_in_blocks_of_samples(tmp_path, fmt, fields):
    source = tmp_path / "two.csv"
    source.write_text("x,y\n0,0\n1,1\n")
    peak, target = converted(tmp_path, source, fmt, samples=HUGE_N, fields=fields)
    whole_samples = HUGE_N * 2 * 8  # the samples of the one segment as one float array: 64 MB
    assert target.stat().st_size > 2 * whole_samples  # the output is really there
    assert peak < whole_samples / 2, f"{peak / 1e6:.1f} MB"


def test_blocks_never_exceed_the_sample_limit_and_give_the_same_bytes():
    from spline_cli.curves.plan import CurveSpec, plan
    from spline_cli.model.control import ControlCurve

    points = np.random.default_rng(3).random((9, 2))
    for curve_type in ("cardinal", "bspline", "polynomial", "linear", "catmull-rom", "natural"):
        curve_plan = plan(ControlCurve(points=points), CurveSpec(curve_type))
        whole = np.concatenate([curve_plan.build().sample_uniform(50), curve_plan.end_point()[None, :]])
        for chunk_segments, chunk_samples in ((1, 7), (3, 13), (2, 50), (100, 49), (4096, 1 << 16)):
            blocks = list(uniform.sample_blocks(curve_plan, 50, chunk_segments, chunk_samples))
            assert max(block.shape[0] for block in blocks) <= chunk_samples
            assert np.concatenate(blocks).tobytes() == whole.tobytes(), (curve_type, chunk_segments, chunk_samples)


def test_piece_blocks_are_the_rows_of_sample_uniform():
    from spline_cli.curves.plan import CurveSpec, plan
    from spline_cli.model.control import ControlCurve

    points = np.random.default_rng(4).random((6, 3))
    piece = plan(ControlCurve(points=points), CurveSpec("bspline")).build()
    whole = piece.sample_uniform(40)
    for limit in (1, 39, 41, 200, 10_000):
        blocks = list(uniform.piece_blocks(piece, 40, limit))
        assert max(block.shape[0] for block in blocks) <= max(limit, 1)
        assert np.concatenate(blocks).tobytes() == whole.tobytes()


def test_info_checks_the_hull_of_a_huge_n_in_blocks():
    from spline_cli.analysis.info import inspect_plan
    from spline_cli.curves.plan import CurveSpec, plan
    from spline_cli.model.control import ControlCurve

    control = ControlCurve(points=np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0], [3.0, 1.0]]))
    curve_plan = plan(control, CurveSpec("bspline", "clamped"))
    result = {}
    peak = peak_of(lambda: result.setdefault("info", inspect_plan(control, curve_plan, "bspline", "clamped",
                                                                   samples_per_segment=HUGE_N)))
    assert result["info"].sample_count == 5 * HUGE_N + 1
    assert peak < HUGE_N * 2 * 8 / 4, f"{peak / 1e6:.1f} MB"
