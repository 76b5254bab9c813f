"""The CSV and JSON writers through their own API (spline_cli.writers): one
writer per format, for the coordinates and for --fields alike; blocks of
samples may be empty (a block iterator is free to yield one) and change
nothing in the output.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from spline_cli.writers.csv import format_columns, write_csv
from spline_cli.writers.json import write_json
from spline_cli.writers.numbers import format_number, format_rows
from spline_cli.writers.sampled import SampledCurve

BLOCK = np.array([[0.0, 1.0, 0.5], [1.0, 2.0, 0.25]])  # segment, x, y
EMPTY = np.empty((0, 3))
XY, EMPTY_XY = BLOCK[:, 1:], EMPTY[:, 1:]


def curve(label, *blocks: np.ndarray) -> SampledCurve:
    return SampledCurve(label, lambda: iter(blocks), np.zeros((2, 2)), dims=blocks[0].shape[1])


def written(writer, curves, **options) -> bytes:
    stream = io.BytesIO()
    writer(stream, curves, **options)
    return stream.getvalue()


@pytest.mark.parametrize("blocks", [(XY[:1], EMPTY_XY, XY[1:]), (XY, EMPTY_XY), (EMPTY_XY, XY)],
                         ids=["between", "last", "first"])
def test_an_empty_block_changes_nothing_in_json_output(blocks):
    """Before: an empty last block left the previous block's comma, ``],\\n\\n]}``."""
    whole = written(write_json, [curve("a", XY), curve("b", XY)])
    assert written(write_json, [curve("a", *blocks), curve("b", XY)]) == whole
    assert json.loads(whole)["curves"][0] == {"id": "a", "points": [[1.0, 0.5], [2.0, 0.25]]}


@pytest.mark.parametrize("fields", [("x", "y"), ("curve", "segment", "x", "y"), ("segment", "y")])
def test_an_empty_block_changes_nothing_in_json_output_with_fields(fields):
    names = [name for name in fields if name != "curve"]
    columns = [["segment", "x", "y"].index(name) for name in names]
    whole = written(write_json, [curve(7, BLOCK[:, columns])], fields=fields)
    assert written(write_json, [curve(7, BLOCK[:, columns], EMPTY[:, columns])], fields=fields) == whole
    assert written(write_json, [curve(7, EMPTY[:, columns], BLOCK[:, columns])], fields=fields) == whole


def test_an_empty_block_with_a_curve_column_writes_no_row():
    """Before: format_columns wrote a row of the label alone, ``a,``, for an empty block."""
    assert format_columns(EMPTY, ("segment", "x", "y"), None, prefix=b"a,") == b""
    assert format_columns(EMPTY_XY, ("x", "y"), None, prefix=b"a,") == b""
    fields = ("curve", "segment", "x", "y")
    assert written(write_csv, [curve("a", BLOCK, EMPTY)], fields=fields) == (
        b"curve,segment,x,y\na,0,1.0,0.5\na,1,2.0,0.25\n")


def test_an_empty_block_changes_nothing_in_csv_output_of_several_curves():
    whole = written(write_csv, [curve("a", XY), curve("b", XY)])
    assert whole == b"curve,x,y\na,1.0,0.5\na,2.0,0.25\nb,1.0,0.5\nb,2.0,0.25\n"
    assert written(write_csv, [curve("a", EMPTY_XY, XY, EMPTY_XY), curve("b", XY)]) == whole


def test_the_coordinates_are_the_fields_curve_x_y_of_several_curves():
    curves = [curve("a", XY), curve('b,"c"', XY)]
    for writer in (write_csv, write_json):
        assert written(writer, curves) == written(writer, curves, fields=("curve", "x", "y"))


def test_fields_curve_alone_writes_the_label_of_every_sample():
    """Before: an internal error in CSV (no value columns)."""
    labels = np.empty((2, 0))
    assert written(write_csv, [curve("a", labels), curve("b", labels[:1])], fields=("curve",)) == (
        b"curve\na\na\nb\n")
    assert written(write_json, [curve("a", labels)], fields=("curve",)) == b'{"curves":[\n{"id":"a"}\n]}\n'


def test_integer_fields_are_written_without_a_decimal_point():
    csv_text = written(write_csv, [curve(0, BLOCK)], fields=("segment", "x", "y"))
    assert csv_text == b"segment,x,y\n0,1.0,0.5\n1,2.0,0.25\n"
    document = json.loads(written(write_json, [curve(0, BLOCK)], fields=("segment", "x", "y")))
    assert document["curves"][0]["segment"] == [0, 1]


# ---------------------------------------------------------------- --precision rounds as '%.*f' does


def _near_halfway(precision: int, count: int, seed: int) -> np.ndarray:
    """Doubles at and one ulp either side of decimal halfway points k.5 / 10^P."""
    rng = np.random.default_rng(seed)
    halfway = (rng.integers(-10**9, 10**9, count) + 0.5) / 10.0**precision
    below, above = np.nextafter(halfway, -np.inf), np.nextafter(halfway, np.inf)
    return np.concatenate([halfway, below, above, [9391.4225, 0.125, -0.125, 2.5, -2.5, 0.5]])


@pytest.mark.parametrize("precision", range(0, 10))
def test_precision_rounds_the_exact_value_as_python_format_does(precision):
    values = _near_halfway(precision, 7000, seed=precision)
    expected = [float(format(value, f".{precision}f")) for value in values.tolist()]
    text = format_rows(values[:, None], precision).decode().split()
    assert [float(number) for number in text] == expected


def test_precision_three_of_the_reported_value():
    assert format_number(9391.4225, 3) == "9391.423"  # printf '%.3f' 9391.4225
