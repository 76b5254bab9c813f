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


# ---------------------------------------------------------------- whole-document inputs: JSON and GeoJSON


#: Documents whose tables are read by numpy (with TABLE_BYTES 0) or left to
#: json.loads: both must give the same curves, or the same message.
JSON_DOCUMENTS = [
    b'[[0,0],[1,1],[2,3]]',
    b' [ [0 , 0] ,\n [1,1e3] ] ',
    b'{"points": [[0,0],[1,-0],[2,-0.0]], "tangents": [[1,1],[1,1],[1,1]]}',
    b'{"curves": [{"id": "a", "points": [[0,0],[1,1]]}, {"points": [[5,5],[6,7]], "samples": [[1,2],[3,4]]}]}',
    b'[[0,0],[1,1,2]]',
    b'[[0,0],[1,"1"]]',
    b'[[0,0],[1,true]]',
    b'[[0],[1]]',
    b'[[0,0],[1e400,1]]',
    b'[[0,0],[01,1]]',
    b'[[0,0],[1.,1]]',
    b'[[0,0],[1,1],]',
    b'[[0,0] [1,1]]',
    b'{[[0,0],[1,1]]: 1}',
    b'[[[0,0],[1,1]]]',
    b'[[0,0],[1,1]]]',
    b'[[0,0],[1,1]',
    b'{"type": "LineString", "coordinates": [[0,0],[1,1],[2,0]]}',
    b'{"type": "MultiLineString", "coordinates": [[0,0],[1,1]]}',
    b'{"type": "MultiLineString", "coordinates": [[[0,0],[1,1]], [[2,2],[3,3.5]]]}',
    b'{"type":"Polygon","coordinates":[[[0,0],[1,0],[1,1],[0,0]]]}',
    b'{"type":"Feature","properties":{"name":[[1,2]]},"geometry":{"type":"LineString","coordinates":[[0,0],[1,1]]}}',
    b'[[0,0],[123456789012345678901234567890,1]]',
    b'[[0,0],[1' + b'0'*400 + b',1]]',
    b'{"points": "x", "s": "[[1,2],[3,4]]"}',
    b'{"points": [[1,2],["]",4]]}',
    b'\xef\xbb\xbf[[0,0],[1,1]]',
    b'[[0,0],[1,1]]\x00',
    b'{"curves":[{"points":[[0,0],[1,1]], "type": NaN}]}',
    b'{"points": [[0,0],[1,1]], "id": [[1,2]]}',
    b'[[0,0],[1,1]] [[2,2]]',
    b'{"a": [[1,2],[3,4]], "points": [[0,0],[1,1]]}',
    b'[{"x": 1, "y": 2}, {"x": 2, "y": 3}]',
]


def read_json(document: bytes, fmt: str, fast: bool, monkeypatch) -> object:
    """The curves of a document as (points, tangents, id, options), or its error message."""
    from spline_cli.common.errors import DataError
    from spline_cli.readers import jsonin
    from spline_cli.readers.files import parse_bytes

    with monkeypatch.context() as patch:
        patch.setattr(jsonin, "TABLE_BYTES", 0)
        if not fast:
            patch.setattr(jsonin, "load_json_points", jsonin.load_json)
        try:
            curves = parse_bytes(document, "in.json", fmt)
        except DataError as error:
            return str(error)
    return [(curve.points.tobytes(), curve.points.shape, None if curve.tangents is None else curve.tangents.tobytes(),
             curve.curve_id, curve.options) for curve in curves]


@pytest.mark.parametrize("document", JSON_DOCUMENTS)
def test_tables_read_by_numpy_give_what_json_loads_gives(document, monkeypatch):
    fmt = "geojson" if b'"type"' in document else "json"
    assert read_json(document, fmt, True, monkeypatch) == read_json(document, fmt, False, monkeypatch)


def test_a_table_of_numbers_becomes_one_array(monkeypatch):
    from spline_cli.readers import jsonin

    monkeypatch.setattr(jsonin, "TABLE_BYTES", 0)
    document = jsonin.load_json_points(b'{"curves": [{"points": [[0, 1], [2, 3.5]], "samples": [[1, 2]]}]}')
    points = document["curves"][0]["points"]
    assert isinstance(points, jsonin.NumberRows) and points.array.tolist() == [[0.0, 1.0], [2.0, 3.5]]
    assert document["curves"][0]["samples"] == [[1, 2]]  # not a point list: as json.loads gives it


def random_walk_text(count: int, seed: int) -> tuple[np.ndarray, bytes]:
    walk = np.cumsum(np.random.default_rng(seed).standard_normal((count, 2)), axis=0)
    return walk, ",".join(f"[{x!r},{y!r}]" for x, y in walk.tolist()).encode()


@pytest.mark.parametrize("shape", ["json", "geojson"])
def test_a_long_point_list_is_read_in_about_the_memory_of_its_text(tmp_path, shape):
    from spline_cli.readers.files import read_curves

    walk, rows = random_walk_text(300_000, 5)
    if shape == "json":
        document = b'{"points": [' + rows + b"]}"
    else:
        document = (b'{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {},'
                    b' "geometry": {"type": "LineString", "coordinates": [' + rows + b"]}}]}")
    source = tmp_path / f"walk.{shape}"
    source.write_bytes(document)
    result = {}
    peak = peak_of(lambda: result.setdefault("curves", read_curves(str(source))))
    [curve] = result["curves"]
    assert curve.points.tobytes() == walk.tobytes()  # repr round-trips: the very same doubles
    # the text (13 MB) and the array (4.8 MB); json.loads' lists and floats alone take over 40 MB
    assert peak < 1.6 * len(document), f"{peak / 1e6:.1f} MB for {len(document) / 1e6:.1f} MB"


# ---------------------------------------------------------------- whole-document inputs: SVG


def svg_curves(document: bytes, warnings: list[str] | None = None):
    from spline_cli.readers.svgdrawing import parse_svg

    return parse_svg(document, (warnings if warnings is not None else []).append)


def test_groups_that_draw_nothing_are_dropped_as_they_are_read():
    empty = 300_000
    document = (b'<svg xmlns="http://www.w3.org/2000/svg">' + b"<g/>" * empty
                + b'<g><a></a></g><polyline points="0,0 1,1 2,0"/></svg>')
    result = {}
    peak = peak_of(lambda: result.setdefault("curves", svg_curves(document)))
    [curve] = result["curves"]
    assert curve.points.tolist() == [[0, 0], [1, 1], [2, 0]]
    # kept, each element and its line take over 150 bytes: 45 MB
    assert peak < 8 * len(document), f"{peak / 1e6:.1f} MB for {len(document) / 1e6:.1f} MB"


def test_a_message_counts_the_dropped_groups_among_the_groups():
    from spline_cli.common.errors import DataError

    document = (b'<svg xmlns="http://www.w3.org/2000/svg">\n<g/><g><g/></g>\n'
                b'<g transform="turn(3)"><line x2="1"/></g></svg>')
    with pytest.raises(DataError) as raised:
        svg_curves(document)
    assert "<g> number 4" in str(raised.value) and raised.value.line == 3


def test_an_empty_group_a_switch_chooses_still_draws_nothing():
    document = b'<svg xmlns="http://www.w3.org/2000/svg"><switch><g/><line x2="1"/></switch><line x2="2"/></svg>'
    assert [curve.points.tolist() for curve in svg_curves(document)] == [[[0, 0], [2, 0]]]


def test_a_long_points_attribute_is_read_a_window_at_a_time():
    from spline_cli.readers import outlines

    pairs = np.round(np.random.default_rng(6).random((200_000, 2)) * 1000, 6)
    text = " ".join(f"{x!r},{y!r}" for x, y in pairs.tolist())
    document = f'<svg xmlns="http://www.w3.org/2000/svg"><polyline points="{text}"/></svg>'.encode()
    result = {}
    peak = peak_of(lambda: result.setdefault("curves", svg_curves(document)))
    [curve] = result["curves"]
    assert curve.points.tobytes() == pairs.tobytes()
    # the XML parser alone peaks at 5x the document (expat's buffers and the attribute's text); a Python
    # float and string per number, as read before, took 20 MB more (10x)
    assert peak < 6 * len(document), f"{peak / 1e6:.1f} MB for {len(document) / 1e6:.1f} MB"
    fail = ValueError
    assert outlines.number_list("1,2 " * 40_000, fail, "points").tolist() == [1.0, 2.0] * 40_000
    # compact forms still go through the tokenizer: "1-2" is 1 then -2
    assert outlines.number_list("1-2 " * 40_000, fail, "points").tolist() == [1.0, -2.0] * 40_000


# ---------------------------------------------------------------- many small curves


def small_curves_text(count: int, seed: int, points: int = 5) -> str:
    """``count`` curves of ``points`` points each, separated by blank lines."""
    rows = np.round(np.random.default_rng(seed).random((count, points, 2)) * 100, 3)
    return "\n".join("".join(f"{x!r},{y!r}\n" for x, y in curve) for curve in rows.tolist())


def convert_text(tmp_path: Path, text: str, fmt: str, *args: str) -> tuple[int, bytes, str]:
    from click.testing import CliRunner

    from spline_cli.cli.app import cli

    source = tmp_path / "many.csv"
    source.write_text(text)
    target = tmp_path / f"out.{fmt}"
    result = CliRunner().invoke(cli, ["convert", str(source), "-o", str(target), *args], catch_exceptions=False)
    return result.exit_code, target.read_bytes() if target.exists() else b"", result.stderr


CURVE_KINDS = [
    ("cardinal", "clamped"), ("cardinal", "open"), ("cardinal", "closed"), ("bspline", "clamped"),
    ("bspline", "double"), ("bspline", "closed"), ("catmull-rom", "clamped"), ("catmull-rom", "closed"),
    ("linear", "clamped"), ("linear", "closed"), ("natural", "clamped"), ("monotone", "clamped"),
]


@pytest.mark.parametrize("curve_type, ends", CURVE_KINDS)
@pytest.mark.parametrize("fmt", ["csv", "svg"])
def test_small_curves_sampled_together_give_the_bytes_of_each_alone(tmp_path, monkeypatch, curve_type, ends, fmt):
    text = small_curves_text(300, 7)
    if curve_type == "monotone":  # increasing x
        text = "\n".join("".join(f"{index},{line.split(',')[1]}\n" for index, line in enumerate(block.splitlines()))
                         for block in text.split("\n\n"))
    args = ("--type", curve_type, "--ends", ends, "-n", "5")
    together = convert_text(tmp_path, text, fmt, *args)
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)  # every curve alone
    alone = convert_text(tmp_path, text, fmt, *args)
    assert together[0] == 0 and together == alone


def test_hermite_curves_with_tangents_are_sampled_together_too(tmp_path, monkeypatch):
    rows = np.round(np.random.default_rng(8).random((200, 3, 4)), 3).tolist()
    text = "x,y,dx,dy,curve\n" + "".join(f"{x},{y},{dx},{dy},c{index}\n" for index, curve in enumerate(rows)
                                         for x, y, dx, dy in curve)
    together = convert_text(tmp_path, text, "csv", "--type", "hermite")
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)
    assert together[0] == 0 and together == convert_text(tmp_path, text, "csv", "--type", "hermite")


def test_an_overflow_in_one_small_curve_names_that_curve_as_alone(tmp_path, monkeypatch):
    text = small_curves_text(50, 9) + "\n1e308,0\n-1e308,1\n1e308,2\n-1e308,3\n\n" + small_curves_text(5, 10)
    together = convert_text(tmp_path, text, "csv", "--type", "bspline")
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)
    alone = convert_text(tmp_path, text, "csv", "--type", "bspline")
    assert together[0] == 1 and together == alone
    assert "curve 50:" in together[2] and together[2].count("\n") == 1


def test_a_sample_limit_applies_to_small_curves(tmp_path):
    code, _, stderr = convert_text(tmp_path, small_curves_text(3, 11), "csv", "--max-samples", "10")
    assert code == 1 and "curve 0: 65 samples would be written (4 segments x 16)" in stderr  # 5 points, clamped
    assert stderr.count("\n") == 1


def test_only_one_run_of_small_curves_is_held_sampled_at_a_time():
    from spline_cli.curves.plan import CurveSpec, plan
    from spline_cli.model.control import ControlCurve

    curves = [ControlCurve(points=points) for points in np.random.default_rng(12).random((40, 3, 2))]
    group = uniform.SampledTogether([plan(curve, CurveSpec()) for curve in curves], 16)
    assert group.check()
    firsts = [next(iter(group.chunks(index)())) for index in range(len(curves))]
    assert group._samples is None  # dropped once the last curve had its samples
    for curve, samples in zip(curves, firsts, strict=True):
        alone = np.concatenate(list(uniform.sample_blocks(plan(curve, CurveSpec()), 16)))
        assert samples.tobytes() == alone.tobytes()


# ---------------------------------------------------------------- many small curves held as arrays


def two_point_table(count: int, seed: int) -> str:
    rows = np.round(np.random.default_rng(seed).random((count, 2, 2)) * 100, 2).tolist()
    return "\n".join(f"{a!r},{b!r}\n{c!r},{d!r}\n" for (a, b), (c, d) in rows)


def test_a_table_of_many_curves_reads_as_arrays_the_same_curves_as_line_by_line(monkeypatch):
    from spline_cli.model.control import ControlCurves
    from spline_cli.readers import table

    text = "x,y\n" + small_curves_text(3000, 21, points=3) + "\n\n\n" + small_curves_text(50, 22, points=1)
    lazy = table.parse_csv(text)
    assert isinstance(lazy, list)  # few curves: a list, as always
    monkeypatch.setattr(table, "LAZY_CURVES", 0)
    lazy = table.parse_csv(text)
    # the first block (FIRST_BLOCK_BYTES) settles the layout line by line, a curve each; the rest are arrays
    assert isinstance(lazy, ControlCurves) and len(lazy.parts()) < 2000
    monkeypatch.setattr(table.CsvParser, "_feed_plain", lambda self, raw, first_line: False)
    alone = table.parse_csv(text)
    assert len(lazy) == len(alone) == 3050
    for read, reference in zip(lazy, alone, strict=True):
        assert read.points.tobytes() == reference.points.tobytes() and read.line == reference.line
        assert read.line_of(len(read.points) - 1) == reference.line_of(len(reference.points) - 1)
    assert lazy[-1].points.tolist() == alone[-1].points.tolist() and lazy[1234].line == alone[1234].line


ARRAY_KINDS = [("cardinal", "clamped"), ("cardinal", "open"), ("cardinal", "closed"), ("cardinal", "zero"),
               ("catmull-rom", "clamped"), ("catmull-rom", "closed"), ("catmull-rom", "double"),
               ("bspline", "clamped"), ("bspline", "double"), ("bspline", "closed"), ("linear", "clamped"),
               ("linear", "closed")]


@pytest.mark.parametrize("curve_type, ends", ARRAY_KINDS)
def test_many_small_curves_held_as_arrays_give_the_bytes_of_each_alone(tmp_path, monkeypatch, curve_type, ends):
    from spline_cli.readers import table

    text = small_curves_text(400, 23, points=4) + "\n" + small_curves_text(300, 24, points=5)
    args = ("--type", curve_type, "--ends", ends, "-n", "3")
    monkeypatch.setattr(table, "LAZY_CURVES", 0)
    arrays = convert_text(tmp_path, text, "csv", *args)
    monkeypatch.setattr(table, "LAZY_CURVES", 10**9)
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)  # every curve alone
    alone = convert_text(tmp_path, text, "csv", *args)
    assert arrays[0] == 0 and arrays == alone


def test_hermite_curves_held_as_arrays_give_the_bytes_of_each_alone(tmp_path, monkeypatch):
    from spline_cli.readers import table

    rows = np.round(np.random.default_rng(25).random((500, 3, 4)), 3).tolist()
    text = "x,y,dx,dy\n" + "\n".join("".join(f"{x},{y},{dx},{dy}\n" for x, y, dx, dy in curve) for curve in rows)
    monkeypatch.setattr(table, "LAZY_CURVES", 0)
    arrays = convert_text(tmp_path, text, "csv", "--type", "hermite", "--ends", "closed")
    monkeypatch.setattr(table, "LAZY_CURVES", 10**9)
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)
    assert arrays[0] == 0 and arrays == convert_text(tmp_path, text, "csv", "--type", "hermite", "--ends", "closed")


@pytest.mark.parametrize("bad, message", [
    ("0,0\n", "curve 700: cardinal with --ends clamped needs at least 2 points, got 1"),
    ("1e308,0\n-1e308,1\n1e308,2\n-1e308,3\n", "curve 700: bspline cannot be computed this near the top"),
])
def test_a_bad_curve_among_many_held_as_arrays_is_named_as_alone(tmp_path, monkeypatch, bad, message):
    from spline_cli.readers import table

    text = small_curves_text(700, 26) + "\n" + bad + "\n" + small_curves_text(300, 27)
    args = ("--type", "bspline") if "bspline" in message else ()
    monkeypatch.setattr(table, "LAZY_CURVES", 0)
    arrays = convert_text(tmp_path, text, "csv", *args)
    monkeypatch.setattr(table, "LAZY_CURVES", 10**9)
    assert arrays[0] == 1 and arrays == convert_text(tmp_path, text, "csv", *args)
    assert message in arrays[2] and arrays[2].count("\n") == 1


@pytest.mark.parametrize("arrays", [True, False], ids=["arrays", "plans"])
def test_a_linear_curve_near_the_top_among_many_is_sampled_from_its_own_ends(tmp_path, monkeypatch, arrays):
    """Its step p_k+1 - p_k overflows, and the batched curve's next start
    is another curve's: the run is checked once for coefficients that are
    not finite and such a curve sampled alone, (1 - u) p_k + u p_k+1."""
    from spline_cli.readers import table

    text = small_curves_text(700, 31) + "\n1.7e308,0\n-1.7e308,1\n1e308,2\n\n" + small_curves_text(300, 32)
    monkeypatch.setattr(table, "LAZY_CURVES", 0 if arrays else 10**9)
    together = convert_text(tmp_path, text, "csv", "-t", "linear", "-n", "2")
    monkeypatch.setattr(table, "LAZY_CURVES", 10**9)
    monkeypatch.setattr(uniform, "SMALL_SEGMENTS", 0)
    alone = convert_text(tmp_path, text, "csv", "-t", "linear", "-n", "2")
    assert together[0] == 0 and together == alone
    assert b"\n700,-3.4999999999999996e+307,1.5\n" in together[1]


def test_curves_held_as_arrays_in_several_inputs_are_numbered_on(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from spline_cli.cli.app import cli
    from spline_cli.readers import table

    for name, seed in (("a.csv", 28), ("b.csv", 29)):
        (tmp_path / name).write_text(small_curves_text(200, seed, points=2))

    def run() -> bytes:
        result = CliRunner().invoke(cli, ["convert", str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "-n", "2"])
        assert result.exit_code == 0
        return result.stdout_bytes

    monkeypatch.setattr(table, "LAZY_CURVES", 0)
    arrays = run()
    assert b"\n399," in arrays
    monkeypatch.setattr(table, "LAZY_CURVES", 10**9)
    assert arrays == run()


def held_and_written(tmp_path: Path, count: int) -> tuple[int, int]:
    """(bytes held once read, peak bytes added while planned, sampled and
    written as CSV) for a table of ``count`` two-point curves."""
    from spline_cli.pipeline.convert import read_all, sample_curves, write_sampled

    source = tmp_path / f"pairs{count}.csv"
    source.write_text(two_point_table(count, 30))
    options = ConvertOptions()
    tracemalloc.start()
    try:
        curves = read_all([str(source)], None, options, lambda message: None)
        held = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        with open(tmp_path / "out.csv", "wb") as stream:
            write_sampled(stream, sample_curves(curves, options, runs=True), "csv", options)
        written = tracemalloc.get_traced_memory()[1] - held
    finally:
        tracemalloc.stop()
    assert (tmp_path / "out.csv").read_bytes().count(b"\n") == count * 17 + 1
    return held, written


def test_many_small_curves_cost_no_python_object_each(tmp_path):
    """Memory proportional to the points with a small constant: each
    40,000 more two-point curves add about 48 bytes a curve once read (two
    2-D points, a start and a line) and nearly nothing while planned,
    sampled and written (a block of samples at a time), where a Python
    object per curve (a ControlCurve, a plan, a SampledCurve) took 2 KB."""
    small, large = held_and_written(tmp_path, 20_000), held_and_written(tmp_path, 60_000)
    more = 40_000
    assert large[0] - small[0] < 80 * more, f"{(large[0] - small[0]) / more:.0f} bytes a curve held"
    assert large[1] - small[1] < 80 * more, f"{(large[1] - small[1]) / more:.0f} bytes a curve written"
