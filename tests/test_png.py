"""PNG output (issue 11): ``-o curve.png`` or ``--to png`` renders the SVG
drawing with resvg (resvg-py) at --width x --height, atomically, also in a
batch; never onto a terminal; resvg is loaded only for PNG
(docs/reference.md section 6).

The pixels are checked against resvg's own rendering of the SVG output, and
the curve's position against the view rule worked out by hand.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import spline_cli
from spline_cli.cli.app import cli

MISSING = "{} (the test extra) is not installed: pip install -e '.[test]'"
resvg_py = pytest.importorskip("resvg_py", reason=MISSING.format("resvg-py"))
Image = pytest.importorskip("PIL.Image", reason=MISSING.format("pillow"))

CONSOLE_SCRIPT = Path(sys.executable).with_name("spline-cli")
POINTS = "x,y\n0,0\n1,3\n2,2.5\n3,4\n5,1\n6,3.5\n"
#: A straight diagonal from (0, 0) to (10, 10): extent 10, margin 0.5, so on
#: 220 x 220 pixels the view -0.5 .. 10.5 is 20 px a unit: (x, y) is at
#: column 10 + 20 x, and at row 10 + 20 y (y down) or 210 - 20 y (y up).
DIAGONAL = "0,0\n10,10\n"
SIGNATURE = b"\x89PNG\r\n\x1a\n"


def run(*args: str, stdin: str = POINTS, code: int = 0):
    result = CliRunner().invoke(cli, ["convert", *args], input=stdin, catch_exceptions=False)
    assert result.exit_code == code, result.output
    return result


def pixels(png: bytes) -> np.ndarray:
    """RGBA pixels (height, width, 4) of a PNG, decoded by pillow."""
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG"
    return np.asarray(image.convert("RGBA"), dtype=int)


def test_png_has_the_requested_size(tmp_path):
    target = tmp_path / "curve.png"
    run("--width", "400", "--height", "300", "-o", str(target))
    assert target.read_bytes().startswith(SIGNATURE)
    assert pixels(target.read_bytes()).shape == (300, 400, 4)


def test_png_is_resvgs_rendering_of_the_svg_output():
    args = ("--show", "control,points,tangents", "--background", "#fafafa", "--width", "500", "--height", "250")
    svg = run("--to", "svg", *args).stdout_bytes
    png = run("--to", "png", *args).stdout_bytes
    reference = resvg_py.svg_to_bytes(svg_string=svg.decode())
    assert np.array_equal(pixels(png), pixels(reference))


def test_png_size_without_width_and_height_is_the_svgs():
    svg = run("--to", "svg").stdout.split(">", 2)[1]
    width = int(svg.split('width="')[1].split("px")[0])
    height = int(svg.split('height="')[1].split("px")[0])
    assert max(width, height) == 800
    assert pixels(run("--to", "png").stdout_bytes).shape == (height, width, 4)


@pytest.mark.parametrize(("orientation", "row_of"), [("--y-up", lambda y: 210 - 20 * y),
                                                     ("--y-down", lambda y: 10 + 20 * y)])
def test_png_draws_the_curve_where_the_view_rule_puts_it(orientation, row_of):
    png = run("--to", "png", "-t", "linear", "-n", "1", "--width", "220", "--height", "220", "--stroke", "black",
              "--background", "white", orientation, stdin=DIAGONAL).stdout_bytes
    ink = pixels(png)[:, :, :3].mean(axis=2) < 128
    rows, columns = np.nonzero(ink)
    x = (columns + 0.5 - 10) / 20  # the data x of each dark pixel's centre
    assert np.abs(rows + 0.5 - row_of(x)).max() < 2.5  # on the line, within the stroke (10/300 * 20 px wide)
    # and all along it, end to end
    assert columns.min() <= 11 and columns.max() >= 209
    for y in (0.0, 2.5, 5.0, 7.5, 10.0):
        column, row = int(10 + 20 * y), int(row_of(y))
        assert ink[max(0, row - 2) : row + 3, max(0, column - 2) : column + 3].any()


def test_png_is_transparent_without_a_background():
    alpha = pixels(run("--to", "png", "--width", "400", "--height", "300").stdout_bytes)[:, :, 3]
    assert alpha[0, 0] == 0 and alpha.max() > 128  # clear around the curve
    assert (alpha > 0).mean() < 0.1


def test_png_of_a_fill_chart_fills_it():
    png = run("--to", "png", "-t", "linear", "-n", "1", "--aspect", "fill", "--width", "600", "--height", "100",
              "--stroke", "black", stdin="0,315\n68,432\n").stdout_bytes
    rows, columns = np.nonzero(pixels(png)[:, :, 3] > 128)
    assert np.ptp(columns) == pytest.approx(600 / 1.1, abs=4) and np.ptp(rows) == pytest.approx(100 / 1.1, abs=4)


def test_to_png_beats_the_extension(tmp_path):
    target = tmp_path / "picture.svg"
    run("--to", "png", "-o", str(target))
    assert target.read_bytes().startswith(SIGNATURE)


def test_png_batch_writes_one_png_per_input(tmp_path):
    for name in ("a", "b"):
        (tmp_path / f"{name}.csv").write_text(POINTS)
    out = tmp_path / "out"
    run(str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "--out-dir", str(out), "--to", "png", "--width", "120",
        "-j", "1")
    assert sorted(os.listdir(out)) == ["a.png", "b.png"]
    for name in ("a.png", "b.png"):
        assert pixels((out / name).read_bytes()).shape[1] == 120


def test_failed_png_leaves_the_existing_file_alone(tmp_path):
    target = tmp_path / "curve.png"
    target.write_bytes(b"the old picture")
    result = run("-o", str(target), stdin="0,0\n1,oops\n", code=1)
    assert result.stderr.startswith("spline-cli: error: <stdin>:2:")
    assert target.read_bytes() == b"the old picture"
    assert os.listdir(tmp_path) == ["curve.png"]


def test_png_too_large_is_refused_before_rendering(tmp_path):
    target = tmp_path / "huge.png"
    result = run("--width", "20000", "--height", "20000", "-o", str(target), code=1)
    assert result.stderr == ("spline-cli: error: a PNG of 20000 x 20000 pixels is too large (at most 100,000,000"
                             " pixels; choose a smaller --width/--height)\n")
    assert os.listdir(tmp_path) == []


def test_png_with_fields_is_a_usage_error():
    assert "not PNG" in run("--to", "png", "--fields", "x,y", code=2).output


def test_png_onto_a_terminal_is_refused(tmp_path):
    """stdout a terminal (a pseudo-terminal here): exit 2, nothing written to it."""
    import pty

    leader, follower = pty.openpty()
    try:
        completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "--to", "png"], input=POINTS.encode(),
                                   stdout=follower, stderr=subprocess.PIPE, timeout=60)
        os.set_blocking(leader, False)
        try:
            shown = os.read(leader, 1 << 16)
        except BlockingIOError:
            shown = b""
    finally:
        os.close(leader)
        os.close(follower)
    assert completed.returncode == 2
    assert b"refusing to write PNG to a terminal" in completed.stderr
    assert SIGNATURE not in shown


def test_png_onto_a_pipe_is_written(tmp_path):
    completed = subprocess.run([str(CONSOLE_SCRIPT), "convert", "--to", "png", "--width", "64"],
                               input=POINTS.encode(), capture_output=True, timeout=60)
    assert completed.returncode == 0 and completed.stdout.startswith(SIGNATURE)


def test_resvg_is_imported_only_for_png(tmp_path):
    code = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from spline_cli.cli.app import cli\n"
        "for fmt in ('csv', 'svg', 'json'):\n"
        "    assert CliRunner().invoke(cli, ['convert', '--to', fmt], input='0 0\\n1 1\\n').exit_code == 0\n"
        "assert 'resvg_py' not in sys.modules, 'resvg loaded for text output'\n"
        "assert CliRunner().invoke(cli, ['convert', '--to', 'png'], input='0 0\\n1 1\\n').exit_code == 0\n"
        "assert 'resvg_py' in sys.modules\n"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                               env={**os.environ, "PYTHONPATH": str(Path(spline_cli.__file__).parents[1])})
    assert completed.returncode == 0, completed.stderr


def test_api_writes_png_as_convert_does(tmp_path):
    expected = run("--to", "png", "-n", "4", "--width", "300", "--y-down").stdout_bytes
    spline = spline_cli.build([[0, 0], [1, 3], [2, 2.5], [3, 4], [5, 1], [6, 3.5]])
    target = tmp_path / "curve.png"
    spline_cli.write(target, spline, n=4, width=300, y_up=False)
    assert target.read_bytes() == expected
