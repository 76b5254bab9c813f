"""The curves' SVG elements are written as text (writers.svg._CurveElements),
exactly as svgwrite's pretty-printed document had them, for any curve id;
and many curves to one SVG cost the writer a few hundred bytes each."""

from __future__ import annotations

import io
import tracemalloc

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from spline_cli.model.control import ControlCurve
from spline_cli.pipeline.convert import ConvertOptions, sample_curves, write_sampled
from spline_cli.writers import svg
from spline_cli.writers.sampled import SampledCurve, SvgOptions
from spline_cli.writers.svg import NOT_XML, _streamed_polyline, import_svgwrite, write_svg


def svgwrite_element(label: object, points: str, colour: str, width: str, indent: str) -> str:
    """The element svgwrite and xml.dom.minidom made of one curve (the way
    writers.svg built it before): a polyline with a title, pretty-printed
    at ``indent``, the carriage returns written as &#13;."""
    drawing = import_svgwrite().Drawing(debug=False)
    element = _streamed_polyline()("POINTS", class_="curve", stroke=colour, stroke_width=width)
    element.set_desc(title=NOT_XML.sub("\ufffd", str(label)).replace("\r", "@CR@"))
    drawing.add(drawing.g()).add(element)  # in a layer, as the curves are
    buffer = io.StringIO()
    drawing.write(buffer, pretty=True, indent=1)
    text = buffer.getvalue().replace("@CR@", "&#13;")
    start = text.index(indent + "<polyline")
    element = text[start : text.index("</polyline>") + len("</polyline>\n")]
    return element.replace('points="POINTS"', f'points="{points}"')


def written_element(label: object) -> str:
    curve = SampledCurve(label, lambda: iter([np.array([[0.0, 0.0], [1.0, 2.0]])]), np.zeros((2, 2)), 2)
    stream = io.BytesIO()
    write_svg(stream, [curve], SvgOptions(y_up=False))
    text = stream.getvalue().decode()
    start = text.index("  <polyline")
    return text[start : text.index("</polyline>") + len("</polyline>\n")]


@settings(max_examples=200, deadline=None)
@given(st.one_of(st.text(), st.integers(),
                 st.sampled_from(["", " ", "a&b", '"<x>"', "\r\n", "a\rb", "\x00\x1b", "\ufffe"])))
def test_a_curves_element_is_what_svgwrite_wrote_for_any_id(label):
    written = written_element(label)
    points = written.split('points="', 1)[1].split('"', 1)[0]
    stroke_width = written.split('stroke-width="', 1)[1].split('"', 1)[0]
    assert written == svgwrite_element(label, points, "#1f77b4", stroke_width, "  ")


def writer_peak(count: int, fmt: str = "svg") -> int:
    """The largest memory the writer allocates beyond the sampled curves it is given, in bytes."""
    rng = np.random.default_rng(count)
    curves = [ControlCurve(rng.standard_normal((3, 2)), curve_id=f"track {index}") for index in range(count)]
    options = ConvertOptions()
    sampled = sample_curves(curves, options)

    class Discard:
        def write(self, data):
            return len(data)

        def flush(self):
            pass

    tracemalloc.start()
    try:
        write_sampled(Discard(), sampled, fmt, options)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_many_curves_to_one_svg_cost_the_writer_about_a_hundred_bytes_each(monkeypatch):
    """svgwrite's element and document cost about 7 KB a curve; the text of a
    curve's element is written as it is made, so what remains is each curve's
    place in the spool (a file past SPOOL_BYTES, here made small)."""
    monkeypatch.setattr(svg, "SPOOL_BYTES", 1 << 16)
    small, large = writer_peak(2_000), writer_peak(8_000)
    assert (large - small) / 6_000 < 300


def test_a_spool_that_moved_to_a_file_gives_the_same_document(monkeypatch, tmp_path):
    """The point lists' spool is memory up to SPOOL_BYTES, then a temporary
    file (tempfile imported only then): the same bytes either way, and the
    file is used when the lists outgrow the limit."""
    from click.testing import CliRunner

    from spline_cli.cli.app import cli

    rng = np.random.default_rng(7)
    rows = []
    for curve in range(30):
        points = np.cumsum(rng.normal(size=(12, 2)), axis=0)
        rows += [f"c{curve},{x!r},{y!r}" for x, y in points.tolist()]
    (tmp_path / "in.csv").write_text("id,x,y\n" + "\n".join(rows) + "\n")

    def drawn(spool_bytes: int) -> tuple[bytes, bool]:
        monkeypatch.setattr(svg, "SPOOL_BYTES", spool_bytes)
        rolled = []
        original = svg._Spool.write

        def write(self, data):
            original(self, data)
            rolled.append(self.rolled)

        monkeypatch.setattr(svg._Spool, "write", write)
        out = tmp_path / f"out-{spool_bytes}.svg"
        result = CliRunner().invoke(cli, ["convert", str(tmp_path / "in.csv"), "--spacing", "0.05", "-o", str(out)])
        assert result.exit_code == 0, result.output
        return out.read_bytes(), any(rolled)

    in_memory, rolled_small = drawn(1 << 23)
    in_a_file, rolled_tiny = drawn(1 << 10)
    assert not rolled_small and rolled_tiny
    assert in_a_file == in_memory and in_memory.rstrip().endswith(b"</svg>")
