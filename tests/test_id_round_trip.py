"""Curve ids read back (issue 12): whatever text a curve's id is, spline-cli
reads its own CSV, JSON and SVG output back with the same ids, or (CSV
only, for a line break or NUL, which no CSV row of its can hold) refuses to
write it in one line.  The reader is spline-cli's own (parse_bytes); the ids
come from hypothesis' text strategy."""

from __future__ import annotations

import io
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import spline_cli
from spline_cli.common.errors import DataError
from spline_cli.readers.files import parse_bytes
from spline_cli.readers.table import parse_csv

SAMPLES = [np.array([[0.0, 0.0], [1.0, float(index)]]) for index in range(4)]
IDS = st.lists(st.text(max_size=12), min_size=2, max_size=4, unique=True)
#: What XML 1.0 cannot carry (the writer's U+FFFD) and what an SVG title's reader strips.
NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def written(ids: list[str], fmt: str) -> bytes:
    stream = io.BytesIO()
    spline_cli.write(stream, SAMPLES[: len(ids)], fmt, ids=ids)
    return stream.getvalue()


def read_ids(data: bytes, fmt: str) -> list:
    return [curve.curve_id for curve in parse_bytes(data, "out", fmt)]


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(IDS)
def test_csv_ids_read_back_or_are_refused_before_anything_is_written(ids):
    if any(character in text for text in ids for character in "\n\r\x00"):
        stream = io.BytesIO()
        with pytest.raises(DataError, match="a curve id in CSV cannot hold a line break or a NUL character"):
            spline_cli.write(stream, SAMPLES[: len(ids)], "csv", ids=ids)
        assert stream.getvalue() == b""
        return
    assert read_ids(written(ids, "csv"), "csv") == ids


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(IDS)
def test_json_ids_read_back(ids):
    data = written(ids, "json")
    assert "\u2028".encode() not in data and "\u2029".encode() not in data
    assert read_ids(data, "json") == ids


@settings(max_examples=300, deadline=None, derandomize=True, database=None)
@given(st.lists(st.text(max_size=12).map(str.strip).filter(lambda text: text and not NOT_XML.search(text)),
                min_size=2, max_size=4, unique=True))
def test_svg_titles_read_back_as_the_ids(ids):
    assert read_ids(written(ids, "svg"), "svg") == ids


@pytest.mark.parametrize("label", ["#1", "a#b", "a\u2028b", "a\u2029b", "x\x85y", "v\x0bw", "c,d", 'q"q', " pad ",
                                   "", "tab\tx", "é", "1e5"])
def test_a_hostile_id_reads_back_from_csv(label):
    assert read_ids(written([label, "plain"], "csv"), "csv") == [label, "plain"]


def test_plain_ids_are_written_as_they_are():
    assert written(["a", "b 2"], "csv").decode().splitlines()[1].startswith("a,")
    assert written(["a", "b 2"], "csv").decode().splitlines()[-1].startswith("b 2,")


def test_an_svg_title_keeps_a_carriage_return():
    assert read_ids(written(["a\rb", "a\r\nb"], "svg"), "svg") == ["a\rb", "a\r\nb"]


def test_a_hash_inside_quotes_is_data_and_after_them_a_comment():
    curves = parse_csv('curve,x,y\n"#a",0,0 # a comment\n"#a",1,1\n"b#",2,2\n"b#",3,3 #"not a quote\n')
    assert [curve.curve_id for curve in curves] == ["#a", "b#"]
    assert [curve.points.tolist() for curve in curves] == [[[0, 0], [1, 1]], [[2, 2], [3, 3]]]


def test_a_quoted_empty_id_is_an_id_and_an_unquoted_empty_one_an_error():
    assert [curve.curve_id for curve in parse_csv('curve,x,y\n"",0,0\n"",1,1\n')] == [""]
    with pytest.raises(DataError, match="empty curve id"):
        parse_csv("curve,x,y\n,0,0\n,1,1\n")


def test_a_curve_id_with_a_line_break_is_refused_on_csv_output_and_leaves_no_file(tmp_path):
    from click.testing import CliRunner

    from spline_cli.cli.app import cli

    source = tmp_path / "in.json"
    source.write_text('{"curves": [{"id": "a\\nb", "points": [[0, 0], [1, 1]]},'
                      ' {"id": "c", "points": [[0, 1], [1, 0]]}]}')
    result = CliRunner().invoke(cli, ["convert", str(source), "-o", str(tmp_path / "out.csv")])
    assert result.exit_code == 1
    assert not (tmp_path / "out.csv").exists()
    result = CliRunner().invoke(cli, ["convert", str(source), "--to", "json"])
    assert result.exit_code == 0
    assert read_ids(result.stdout_bytes, "json") == ["a\nb", "c"]
