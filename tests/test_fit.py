"""spline-cli fit (issue 14): the fewest cubic pieces within a tolerance.

The tolerance is measured here, independently of the fit's own error
bound: every input point's distance to the fitted curve, from the written
control points, by dense sampling and then scipy's bounded minimisation on
the nearest piece.  The piece counts are compared with a plain Schneider
(Graphics Gems 1990) written below, and with what the Bézier circle
approximation's known error predicts for a circle.
"""

from __future__ import annotations

import json
import math
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from spline_cli.cli import cli
from spline_cli.fitting import pieces
from spline_cli.fitting.pieces import fit_curve

SAMPLES = Path(__file__).resolve().parent.parent / "samples"
#: The measured distance may exceed E by rounding only.
SLACK = 1e-9


def run(*args: str, stdin: str | None = None, code: int = 0):
    result = CliRunner().invoke(cli, list(args), input=stdin, catch_exceptions=False, prog_name="spline-cli")
    assert result.exit_code == code, (result.exit_code, result.stderr)
    return result


def fit_json(tmp_path: Path, *args: str) -> list[dict]:
    """The curves of ``fit ... --to points -o fit.json``, as json.loads reads them."""
    target = tmp_path / "fit.json"
    run("fit", *args, "--to", "points", "-o", str(target))
    return json.loads(target.read_text())["curves"]


def bezier_of(curve: dict) -> np.ndarray:
    """The Bézier controls (pieces, 4, dims) of a hermite curve with leaving
    and arriving tangents: P1 = p_k + D_k / 3, P2 = p_k+1 - D_k+1^in / 3."""
    points = np.array(curve["points"], dtype=float)
    leaving = np.array(curve["tangents"], dtype=float)
    arriving = np.array(curve["tangents_in"], dtype=float)
    if curve["ends"] == "closed":
        following, incoming = np.roll(points, -1, axis=0), np.roll(arriving, -1, axis=0)
        starts, outgoing = points, leaving
    else:
        following, incoming, starts, outgoing = points[1:], arriving[1:], points[:-1], leaving[:-1]
    return np.stack([starts, starts + outgoing / 3, following - incoming / 3, following], axis=1)


def on_bezier(controls: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points of one cubic Bézier (4, dims) at u (m,), in Bernstein form."""
    u = np.asarray(u, dtype=float)[:, None]
    v = 1 - u
    return v**3 * controls[0] + 3 * u * v**2 * controls[1] + 3 * u**2 * v * controls[2] + u**3 * controls[3]


def distances(points: np.ndarray, controls: np.ndarray, dense: int = 400) -> np.ndarray:
    """Each point's distance to the curve of pieces ``controls``: the
    nearest of ``dense`` samples per piece, then minimised over that piece
    around it where the nearest sample is not already within 1e-9 of the
    point."""
    grid = np.linspace(0.0, 1.0, dense + 1)
    samples = np.concatenate([on_bezier(piece, grid) for piece in controls])  # (pieces * (dense+1), dims)
    result = np.empty(len(points))
    for first in range(0, len(points), 256):
        block = points[first : first + 256]
        squared = ((samples[None, :, :] - block[:, None, :]) ** 2).sum(axis=2)
        nearest = np.argmin(squared, axis=1)
        result[first : first + 256] = np.sqrt(squared[np.arange(len(block)), nearest])
        for i, index in enumerate(nearest.tolist()):
            if result[first + i] <= 1e-9:
                continue
            piece, at = divmod(index, dense + 1)
            def squared_distance(u, c=controls[piece], p=block[i]):
                return float(((on_bezier(c, [u])[0] - p) ** 2).sum())

            found = minimize_scalar(squared_distance,
                                    bounds=(max(0.0, grid[at] - 1.0 / dense), min(1.0, grid[at] + 1.0 / dense)),
                                    method="bounded", options={"xatol": 1e-12})
            result[first + i] = min(result[first + i], math.sqrt(max(found.fun, 0.0)))
    return result


# ---------------------------------------------------------------- a plain Schneider, for the piece counts


def schneider_count(points: np.ndarray, tolerance: float) -> int:
    """The pieces of Schneider's FitCurve (Graphics Gems 1990), as published:
    end tangents from the neighbouring points, chord-length parameters,
    least squares with fixed tangents, up to 4 Newton reparameterisations
    (kept in [0, 1]) when the error is within 4 E, else a split at the worst
    point with the tangent of its neighbours."""
    def unit(v):
        n = np.linalg.norm(v)
        return v / n if n > 0 else v

    def generate(d, u, t1, t2):
        a1, a2 = np.outer(3 * u * (1 - u) ** 2, t1), np.outer(3 * u**2 * (1 - u), t2)
        c = np.array([[np.sum(a1 * a1), np.sum(a1 * a2)], [np.sum(a1 * a2), np.sum(a2 * a2)]])
        rest = d - np.outer((1 - u) ** 3 + 3 * u * (1 - u) ** 2, d[0]) - np.outer(3 * u**2 * (1 - u) + u**3, d[-1])
        x = np.array([np.sum(a1 * rest), np.sum(a2 * rest)])
        det = c[0, 0] * c[1, 1] - c[0, 1] ** 2
        chord = np.linalg.norm(d[-1] - d[0])
        alpha = (x[0] * c[1, 1] - x[1] * c[0, 1]) / det if det != 0 else 0
        beta = (c[0, 0] * x[1] - c[0, 1] * x[0]) / det if det != 0 else 0
        if alpha < 1e-6 * chord or beta < 1e-6 * chord:
            alpha = beta = chord / 3
        return np.array([d[0], d[0] + alpha * t1, d[-1] + beta * t2, d[-1]])

    def errors(d, bez, u):
        return np.sqrt(((np.array([on_bezier(bez, [x])[0] for x in u]) - d) ** 2).sum(axis=1))

    def newton(d, bez, u):
        q1 = 3 * (bez[1:] - bez[:-1])
        q2 = 2 * (q1[1:] - q1[:-1])
        out = []
        for x, p in zip(u, d, strict=True):
            b = on_bezier(bez, [x])[0]
            v = 1 - x
            b1 = v * v * q1[0] + 2 * v * x * q1[1] + x * x * q1[2]
            b2 = v * q2[0] + x * q2[1]
            den = b1 @ b1 + (b - p) @ b2
            out.append(x - ((b - p) @ b1) / den if den != 0 else x)
        # kept on the curve: a parameter outside [0, 1] measures the distance to the cubic's
        # extension beyond its end points, which is not drawn (the Graphics Gems code lets it wander)
        return np.clip(out, 0.0, 1.0)

    def fit(d, t1, t2):
        if len(d) == 2:
            return 1
        s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(d, axis=0), axis=1))])
        u = s / s[-1]
        bez = generate(d, u, t1, t2)
        err = errors(d, bez, u)
        if err.max() <= tolerance:
            return 1
        if err.max() <= 4 * tolerance:
            for _ in range(4):
                u = newton(d, bez, u)
                bez = generate(d, u, t1, t2)
                err = errors(d, bez, u)
                if err.max() <= tolerance:
                    return 1
        split = int(np.argmax(err[1:-1])) + 1
        centre = unit(d[split - 1] - d[split + 1])
        return fit(d[: split + 1], t1, centre) + fit(d[split:], -centre, t2)

    return fit(points, unit(points[1] - points[0]), unit(points[-2] - points[-1]))


# ---------------------------------------------------------------- known answers


def test_points_from_one_cubic_fit_in_one_piece(tmp_path):
    controls = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, -1.0], [4.0, 1.0]])
    u = np.sort(np.random.default_rng(3).random(60))
    points = on_bezier(controls, np.concatenate([[0.0], u, [1.0]]))
    source = tmp_path / "cubic.csv"
    np.savetxt(source, points, delimiter=",", header="x,y", comments="")
    (curve,) = fit_json(tmp_path, str(source), "--tolerance", "1e-4")
    fitted_controls = bezier_of(curve)
    assert fitted_controls.shape[0] == 1
    assert distances(points, fitted_controls).max() <= 1e-4 * (1 + SLACK)
    # the one piece is the cubic itself, up to the tolerance's effect on its controls
    assert np.abs(fitted_controls[0] - controls).max() < 0.05


def bezier_circle_error(pieces_count: int) -> float:
    """The largest radial error (radius 1) of the standard n-arc Bézier circle:
    each arc of angle a with its controls at k = 4/3 tan(a/4) along the
    tangents, measured densely here."""
    angle = 2 * math.pi / pieces_count
    k = 4 / 3 * math.tan(angle / 4)
    controls = np.array([[1, 0], [1, k], [math.cos(angle) + k * math.sin(angle), math.sin(angle) - k * math.cos(angle)],
                         [math.cos(angle), math.sin(angle)]])
    return float(np.abs(np.linalg.norm(on_bezier(controls, np.linspace(0, 1, 4001)), axis=1) - 1).max())


@pytest.mark.parametrize("tolerance", [1e-2, 1e-3])
def test_a_circle_needs_the_pieces_the_bezier_circle_error_predicts(tmp_path, tolerance):
    radius = 3.0
    angles = np.linspace(0, 2 * math.pi, 360, endpoint=False)
    points = radius * np.c_[np.cos(angles), np.sin(angles)]
    source = tmp_path / "circle.csv"
    np.savetxt(source, points, delimiter=",", header="x,y", comments="")
    (curve,) = fit_json(tmp_path, str(source), "--tolerance", str(tolerance), "--closed")
    controls = bezier_of(curve)
    # the standard construction within E is possible; even one twice as good would not manage with fewer
    enough = next(n for n in range(2, 100) if radius * bezier_circle_error(n) <= tolerance)
    too_few = next(n for n in range(2, 100) if radius * bezier_circle_error(n) / 2 <= tolerance)
    assert too_few <= controls.shape[0] <= enough, (controls.shape[0], too_few, enough)
    assert distances(points, controls).max() <= tolerance * (1 + SLACK)
    assert curve["ends"] == "closed"


# ---------------------------------------------------------------- real samples and the reference method


def sample_points(name: str) -> list[np.ndarray]:
    """The curves of a sample file as points (read as fit reads them)."""
    from spline_cli.readers.files import read_curves

    return [np.asarray(curve.points, dtype=float) for curve in read_curves(str(SAMPLES / name))]


REAL = [("gps-track.csv", 2.0), ("gps-track.csv", 8.0), ("hand-drawn.svg", 0.5), ("hand-drawn.svg", 3.0),
        ("pen-stroke.json", 0.05), ("pen-stroke.json", 0.3), ("gps-hike.csv", 2.0), ("gps-hike.csv", 5.0),
        ("pen-hey.csv", 1.0), ("pen-hey.csv", 3.0)]
#: Where the greedy search found less than Schneider does (none since its retry with Schneider's own tangents).
BEHIND_SCHNEIDER: dict[tuple[str, float], str] = {}


@pytest.mark.parametrize("name, tolerance", REAL)
def test_the_tolerance_holds_on_the_real_samples(tmp_path, name, tolerance):
    curves = fit_json(tmp_path, str(SAMPLES / name), "--tolerance", str(tolerance))
    for points, curve in zip(sample_points(name), curves, strict=True):
        assert distances(points, bezier_of(curve)).max() <= tolerance * (1 + SLACK)


@pytest.mark.parametrize("name, tolerance", [
    pytest.param(*case, marks=pytest.mark.xfail(strict=True, reason=BEHIND_SCHNEIDER[case]))
    if case in BEHIND_SCHNEIDER else case for case in REAL])
def test_never_more_pieces_than_plain_schneider_on_the_real_samples(name, tolerance):
    for points in sample_points(name):
        assert fit_curve(points, tolerance).piece_count <= schneider_count(points, tolerance)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), noise=st.floats(0.0, 0.05), waves=st.floats(0.5, 3.0),
       count=st.integers(8, 60), tolerance=st.floats(0.02, 0.3))
def test_never_more_pieces_than_plain_schneider_on_noisy_curves(seed, noise, waves, count, tolerance):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.random(count)) * waves * 2 * math.pi
    points = np.c_[t, np.sin(t)] + rng.normal(scale=noise, size=(count, 2))
    fit = fit_curve(points, tolerance)
    assert fit.piece_count <= schneider_count(points, tolerance)
    assert distances(points, fit.bezier(), dense=200).max() <= tolerance * (1 + SLACK)


# ---------------------------------------------------------------- closed, corners, G1


def test_a_closed_input_fits_a_closed_loop(tmp_path):
    (outline, _) = fit_json(tmp_path, str(SAMPLES / "hand-drawn.svg"), "--tolerance", "0.5")
    assert outline["ends"] == "closed"
    controls = bezier_of(outline)
    np.testing.assert_array_equal(controls[-1, 3], controls[0, 0])
    # G1 at every joint, the closing one too: leaving and arriving tangents point the same way
    leaving, arriving = np.array(outline["tangents"]), np.array(outline["tangents_in"])
    cross = leaving[:, 0] * arriving[:, 1] - leaving[:, 1] * arriving[:, 0]
    scale = np.linalg.norm(leaving, axis=1) * np.linalg.norm(arriving, axis=1)
    assert np.all(np.abs(cross) <= 1e-9 * scale) and np.all((leaving * arriving).sum(axis=1) > 0)


def test_corners_are_kept_and_every_other_joint_is_g1(tmp_path):
    side = np.linspace(0, 1, 40, endpoint=False)
    square = np.concatenate([np.c_[side, 0 * side], np.c_[1 + 0 * side, side], np.c_[1 - side, 1 + 0 * side],
                             np.c_[0 * side, 1 - side]])
    wavy = square + 0.002 * np.sin(np.arange(len(square)))[:, None]
    source = tmp_path / "square.csv"
    np.savetxt(source, wavy, delimiter=",", header="x,y", comments="")
    (curve,) = fit_json(tmp_path, str(source), "--tolerance", "0.02", "--closed", "--corner", "60")
    joints = np.array(curve["points"])
    corners = wavy[[0, 40, 80, 120]]
    leaving, arriving = np.array(curve["tangents"]), np.array(curve["tangents_in"])
    cosine = (leaving * arriving).sum(axis=1) / np.linalg.norm(leaving, axis=1) / np.linalg.norm(arriving, axis=1)
    sharp = np.abs(cosine) < 0.5  # about a right angle
    assert sharp.sum() == 4
    # each of the square's corners has a corner joint at most two points away
    assert np.all(np.min(np.linalg.norm(joints[sharp][:, None] - corners[None], axis=2), axis=0) < 0.06)
    assert np.all(cosine[~sharp] > 1 - 1e-12)
    assert distances(wavy, bezier_of(curve)).max() <= 0.02 * (1 + SLACK)


def test_no_corners_with_a_corner_angle_of_180_nor_between_sparse_points():
    step = np.linspace(0, 1, 21)
    corner = np.concatenate([np.c_[step, 0 * step], np.c_[1 + 0 * step[1:], step[1:]]])  # dense: a corner at 20
    assert list(fit_curve(corner, 0.1).corners) == [1]
    assert fit_curve(corner, 0.1).joints[1].tolist() == [1.0, 0.0]
    assert len(fit_curve(corner, 0.1, corner_angle=180.0).corners) == 0
    sparse = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]], dtype=float)  # a bend between the points?
    assert len(fit_curve(sparse, 0.1).corners) == 0


# ---------------------------------------------------------------- outputs that compose


def test_fit_to_points_then_convert_hermite_is_the_same_curve(tmp_path):
    source = str(SAMPLES / "pen-stroke.json")
    direct = run("fit", source, "--tolerance", "0.05", "-n", "8").stdout
    points = run("fit", source, "--tolerance", "0.05", "--to", "points").stdout
    assert run("convert", "-t", "hermite", "-n", "8", stdin=points).stdout == direct
    drawn = run("fit", source, "--tolerance", "0.05", "--svg-style", "path", "--to", "svg").stdout
    again = run("convert", "-t", "hermite", "--svg-style", "path", "--to", "svg", stdin=points).stdout
    numbers = [np.array([float(x) for x in text.split('d="')[1].split('"')[0].replace("M", " ").replace("C", " ")
                         .replace(",", " ").split()]) for text in (drawn, again)]
    np.testing.assert_array_max_ulp(numbers[0], numbers[1], maxulp=2)


def test_fit_to_points_as_json_reads_back_closed_without_options(tmp_path):
    curves = fit_json(tmp_path, str(SAMPLES / "hand-drawn.svg"), "--tolerance", "0.5")
    sampled = run("convert", str(tmp_path / "fit.json"), "-n", "4", "--to", "json").stdout
    direct = run("fit", str(SAMPLES / "hand-drawn.svg"), "--tolerance", "0.5", "-n", "4", "--to", "json").stdout
    assert sampled == direct
    assert [curve["ends"] for curve in curves] == ["closed", "clamped"]


def test_info_reports_a_fit_g1_at_its_joints(tmp_path):
    points = run("fit", str(SAMPLES / "pen-stroke.json"), "--tolerance", "0.05", "--corner", "180",
                 "--to", "points").stdout
    report = run("info", "-t", "hermite", stdin=points).stdout
    assert "G1" in report and "C1 at every joint" not in report


def test_hermite_reads_arriving_tangents_and_defaults_to_the_leaving_ones():
    two_sided = "x,y,dx,dy,dx_in,dy_in\n0,0,1,0,1,0\n1,1,0,1,0,3\n2,0,1,0,1,-1\n"
    one_sided = "x,y,dx,dy\n0,0,1,0\n1,1,0,1\n2,0,1,0\n"
    same = "x,y,dx,dy,dx_in,dy_in\n0,0,1,0,1,0\n1,1,0,1,0,1\n2,0,1,0,1,0\n"
    assert run("convert", "-t", "hermite", stdin=same).stdout == run("convert", "-t", "hermite", stdin=one_sided).stdout
    # segment 0 arrives at (1, 1) with (0, 3): P2 = (1, 1) - (0, 3)/3 = (1, 0); at u = 1/2 the Bézier gives
    # (0 + 3 (1/3) + 3 (1) + 1) / 8 = 0.625 in x and (0 + 0 + 0 + 1) / 8 = 0.125 in y
    rows = run("convert", "-t", "hermite", "-n", "2", stdin=two_sided).stdout.splitlines()
    assert rows[2] == "0.625,0.125"
    assert "C0 G1" in run("info", "-t", "hermite", stdin=two_sided).stdout
    both = run("convert", "-t", "hermite", "--tangent-columns", "dx,dy,dx_in,dy_in", stdin=two_sided).stdout
    assert both == run("convert", "-t", "hermite", stdin=two_sided).stdout


@pytest.mark.parametrize("fmt", ["csv", "json", "svg", "png"])
def test_a_fit_is_written_in_every_format_of_convert(tmp_path, fmt):
    target = tmp_path / f"fit.{fmt}"
    run("fit", str(SAMPLES / "gps-track.csv"), "--tolerance", "3", "--draw-input", "--show", "points,joints",
        "-o", str(target)) if fmt in ("svg", "png") else run("fit", str(SAMPLES / "gps-track.csv"), "--tolerance",
                                                            "3", "-o", str(target))
    assert target.stat().st_size > 0
    spaced = run("fit", str(SAMPLES / "gps-track.csv"), "--tolerance", "3", "--spacing", "10",
                 "--fields", "x,y,s").stdout.splitlines()
    assert spaced[0] == "x,y,s" and len(spaced) > 20


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize("args, stdin, code, words", [
    (["--tolerance", "0.1"], "x,y\n1,2\n", 1, "at least 2 points"),
    (["--tolerance", "0.1", "--closed"], "x,y\n1,2\n3,4\n", 1, "at least 3 points"),
    (["--tolerance", "0"], "x,y\n1,2\n3,4\n", 2, "--tolerance"),
    (["--tolerance", "-1"], "x,y\n1,2\n3,4\n", 2, "--tolerance"),
    (["--tolerance", "nan"], "x,y\n1,2\n3,4\n", 2, "not a finite number"),
    (["--tolerance", "0.1"], "x,y\n1,2\nnan,4\n", 1, "error"),
    ([], "x,y\n1,2\n3,4\n", 2, "--tolerance"),
])
def test_bad_input_is_one_line_and_its_exit_code(args, stdin, code, words):
    result = run("fit", *args, stdin=stdin, code=code)
    assert words in result.stderr
    assert "Traceback" not in result.stderr and "np.float64" not in result.stderr
    if code == 1:
        assert len(result.stderr.strip().splitlines()) == 1


def test_a_failed_fit_leaves_an_existing_output_alone(tmp_path):
    target = tmp_path / "out.csv"
    target.write_text("keep\n")
    run("fit", "--tolerance", "0.1", "-o", str(target), stdin="x,y\n1,2\n", code=1)
    assert target.read_text() == "keep\n"


# ---------------------------------------------------------------- streaming


def test_chunk_seams_keep_the_tolerance_and_g1(monkeypatch):
    monkeypatch.setattr(pieces, "CHUNK", 300)
    monkeypatch.setattr(pieces, "GROUP", 3)
    t = np.linspace(0, 24, 1200)
    points = np.c_[t, np.sin(t)] + 0.003 * np.sin(7.3 * np.arange(1200))[:, None]
    fit = fit_curve(points, 0.02)
    joints = fit.joints
    for seam in range(300, 1200, 300):
        assert np.min(np.linalg.norm(joints - points[seam], axis=1)) == 0.0  # a joint at every seam
    cross = fit.leaving[:, 0] * fit.arriving[:, 1] - fit.leaving[:, 1] * fit.arriving[:, 0]
    scale = np.linalg.norm(fit.leaving, axis=1) * np.linalg.norm(fit.arriving, axis=1)
    assert np.all(np.abs(cross) <= 1e-9 * scale)
    assert distances(points, fit.bezier()).max() <= 0.02 * (1 + SLACK)
    # the grouping of chunks changes nothing
    monkeypatch.setattr(pieces, "GROUP", 1)
    np.testing.assert_array_equal(fit_curve(points, 0.02).joints, joints)


def test_a_runs_fit_does_not_depend_on_the_runs_batched_with_it():
    from spline_cli.fitting.schneider import fit_run_batches, fit_runs

    rng = np.random.default_rng(5)
    t = np.linspace(0, 6, 400)
    points = np.c_[t, np.sin(t)] + rng.normal(scale=0.01, size=(400, 2))
    lengths = np.array([2, 5, 17, 40, 64, 90, 150, 200, 31, 120])
    starts = rng.integers(0, 400 - lengths)
    free = np.full(2, np.nan)

    def batch(chosen):
        width = int(lengths[chosen].max())
        rows = np.minimum(starts[chosen][:, None] + np.arange(width)[None, :], 399)
        tangents = np.array([free if k % 3 == 0 else [1.0, 0.0] for k in chosen])
        return points[rows], lengths[chosen], tangents, np.tile(free, (len(chosen), 1))

    # each run alone, against all of them in three batches iterated together (small ones joined)
    def alone_fit(k):
        data, run_lengths, start_tangents, end_tangents = batch([k])
        return fit_runs(data, run_lengths, 0.02, start_tangents, end_tangents, retry=False)

    alone = [alone_fit(k) for k in range(len(lengths))]
    groups = [[0, 1, 8], [2, 3, 4], [5, 6, 7, 9]]
    together = fit_run_batches([batch(group) for group in groups], 0.02)
    for group, fits in zip(groups, together, strict=True):
        for row, k in enumerate(group):
            assert fits.ok[row] == alone[k].ok[0]
            np.testing.assert_array_equal(fits.controls[row], alone[k].controls[0])
            assert fits.error[row] == alone[k].error[0]
    assert 0 < sum(fits.ok.sum() for fits in together) < len(lengths)  # some fit within E, some do not


def fit_peak(count: int) -> int:
    """The traced peak of fitting ``count`` points of a wavy line read from a spilled PointStore."""
    from spline_cli.readers.store import PointStore

    t = np.linspace(0, count / 100, count)
    store = PointStore(2, spill_rows=1 << 10)  # on disk, as a large input is: read a window at a time
    for first in range(0, count, 1 << 12):
        part = t[first : first + (1 << 12)]
        store.append(np.c_[part, np.sin(part)] + 0.001 * np.sin(37.0 * part)[:, None])
    tracemalloc.start()
    try:
        fit_curve(store, 0.01)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_a_long_input_is_fitted_in_flat_memory(monkeypatch):
    from spline_cli.fitting import corners

    monkeypatch.setattr(pieces, "CHUNK", 256)
    monkeypatch.setattr(pieces, "GROUP", 2)
    monkeypatch.setattr(corners, "BLOCK", 1024)
    short, long = fit_peak(1_500), fit_peak(6_000)
    # four times the points, not four times the memory: only the pieces found (a few hundred bytes each)
    # grow; the rest is the window of rows and the batch of fits, a few MB whatever the input's length
    assert long < 1.5 * short, (short, long)


# ---------------------------------------------------------------- --smooth (fitting.smoothing through the command)


def test_smooth_over_x_is_scipys_smoothing_spline_written_as_hermite_points(tmp_path):
    """fit --smooth LAMBDA --knots x: the written joints are scipy's
    make_smoothing_spline at the x's, and the hermite curve they make reads
    back as that spline between them (midpoints of each piece)."""
    from scipy.interpolate import make_smoothing_spline

    rng = np.random.default_rng(14)
    x = np.sort(rng.uniform(0, 10, 40))
    y = np.sin(x) + rng.normal(0, 0.2, x.size)
    source = tmp_path / "noisy.csv"
    source.write_text("x,y\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(x.tolist(), y.tolist(), strict=True)))
    reference = make_smoothing_spline(x, y, lam=0.5)
    (curve,) = fit_json(tmp_path, str(source), "--smooth", "0.5", "--knots", "x")
    joints = np.array(curve["points"])
    np.testing.assert_array_equal(joints[:, 0], x)
    np.testing.assert_allclose(joints[:, 1], reference(x), rtol=0, atol=1e-10)
    controls = bezier_of(curve)
    middles = np.array([on_bezier(piece, [0.5])[0] for piece in controls])
    np.testing.assert_allclose(middles[:, 0], (x[:-1] + x[1:]) / 2, rtol=1e-14)
    np.testing.assert_allclose(middles[:, 1], reference(middles[:, 0]), rtol=0, atol=1e-10)


def test_smooth_of_a_closed_outline_keeps_every_point_and_the_closing_piece(tmp_path):
    """A polygon's repeated first point is dropped by the reader; the smoothing
    of the closed outline must still have one joint per corner and a piece
    back to the start.  With lam = 0 it interpolates every point."""
    corners = [(0, 0), (4, 0), (5, 3), (2, 5), (-1, 3)]
    drawing = tmp_path / "loop.svg"
    drawing.write_text('<svg xmlns="http://www.w3.org/2000/svg"><polygon points="'
                       + " ".join(f"{a},{b}" for a, b in corners) + '"/></svg>')
    (curve,) = fit_json(tmp_path, str(drawing), "--smooth", "0")
    assert curve["ends"] == "closed"
    np.testing.assert_allclose(np.array(curve["points"]), np.array(corners, dtype=float), atol=1e-12)
    controls = bezier_of(curve)
    assert len(controls) == len(corners)
    # one piece from every corner, the last one back to the first corner
    np.testing.assert_allclose(controls[:, 0], np.array(corners, dtype=float), atol=1e-12)


def test_smooth_bad_data_is_one_line_and_exit_1(tmp_path):
    source = tmp_path / "two.csv"
    source.write_text("x,y\n0,0\n1,1\n")
    result = run("fit", str(source), "--smooth", code=1)
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("spline-cli: error:"), result.stderr
    backwards = tmp_path / "backwards.csv"
    backwards.write_text("x,y\n0,0\n2,1\n1,3\n3,0\n")
    result = run("fit", str(backwards), "--smooth", "1", "--knots", "x", code=1)
    assert result.stderr.count("\n") == 1 and "increas" in result.stderr, result.stderr

