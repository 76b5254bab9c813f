"""The lecture's basis matrices and the properties of their blending functions.

Expected values are the lecture's own formulas and matrices (and docs/reference.md section 9
for the B-spline errata), written out here independently of spline_cli.basis.
Polynomials are evaluated and differentiated with numpy.polynomial, not with
spline_cli's power_basis, except where power_basis itself is under test.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from spline_cli.model.basis import (
    BSPLINE_SCALE,
    M_BSpline,
    M_Cardinal,
    M_Hermite,
    apply_basis,
    blending_functions,
    cardinal_scale,
    power_basis,
)

U = np.linspace(0.0, 1.0, 101)
TENSIONS = [-1.0, -0.5, 0.0, 0.25, 0.5, 1.0]
SCALES = [cardinal_scale(t) for t in TENSIONS]

#: The lecture's Hermite boundary matrix: rows P(0), P(1), P'(0), P'(1) applied to [a b c d].
HERMITE_BOUNDARY = np.array([[0, 0, 0, 1], [1, 1, 1, 1], [0, 0, 1, 0], [3, 2, 1, 0]], dtype=float)
#: Boundary conditions of the B-spline expressed on p_{k-1}..p_{k+2} (times 6).
BSPLINE_BOUNDARY = np.array([[1, 4, 1, 0], [0, 1, 4, 1], [-3, 0, 3, 0], [0, -3, 0, 3]], dtype=float)


def cardinal_boundary(s: float) -> np.ndarray:
    """[p_k, p_{k+1}, s(p_{k+1} - p_{k-1}), s(p_{k+2} - p_k)] as a matrix on p_{k-1}..p_{k+2}."""
    return np.array([[0, 1, 0, 0], [0, 0, 1, 0], [-s, 0, s, 0], [0, -s, 0, s]], dtype=float)


def column_polynomials(matrix: np.ndarray, scale: float = 1.0) -> list[np.poly1d]:
    """BF_j as numpy polynomials: column j of M holds the coefficients of u^3, u^2, u, 1."""
    return [np.poly1d(matrix[:, j] / scale) for j in range(4)]


def blending_values(matrix: np.ndarray, u: np.ndarray, scale: float = 1.0, derivative: int = 0) -> np.ndarray:
    """BF_j^(derivative)(u) for j = 0..3, evaluated independently: shape (len(u), 4)."""
    polys = column_polynomials(matrix, scale)
    return np.stack([np.polyder(p, derivative)(u) if derivative else p(u) for p in polys], axis=-1)


# (name, matrix, scale) of every four-point basis.
FOUR_POINT_BASES = [pytest.param(M_Cardinal(s), 1.0, id=f"cardinal-s{s:g}") for s in SCALES] + [
    pytest.param(M_BSpline, BSPLINE_SCALE, id="bspline")
]


# --- Hermite -------------------------------------------------------------------------------------


def test_hermite_matrix_is_inverse_of_boundary_matrix():
    np.testing.assert_allclose(M_Hermite @ HERMITE_BOUNDARY, np.eye(4), atol=1e-15)
    np.testing.assert_allclose(HERMITE_BOUNDARY @ M_Hermite, np.eye(4), atol=1e-15)
    np.testing.assert_allclose(M_Hermite, np.linalg.inv(HERMITE_BOUNDARY), atol=1e-14)


def test_hermite_matrix_is_the_lectures():
    expected = [[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]]
    np.testing.assert_array_equal(M_Hermite, np.array(expected, dtype=float))


def test_hermite_blending_functions_are_the_lectures():
    expected = np.stack([2 * U**3 - 3 * U**2 + 1, -2 * U**3 + 3 * U**2, U**3 - 2 * U**2 + U, U**3 - U**2], axis=-1)
    np.testing.assert_allclose(blending_functions(M_Hermite, U), expected, atol=1e-15)


def test_hermite_point_weights_sum_to_one():
    weights = blending_values(M_Hermite, U)
    np.testing.assert_allclose(weights[:, 0] + weights[:, 1], 1.0, atol=1e-15)


@pytest.mark.parametrize("u", [0.0, 1.0])
def test_hermite_tangent_weights_vanish_at_the_ends(u):
    weights = blending_values(M_Hermite, np.array([u]))[0]
    np.testing.assert_array_equal(weights[2:], [0.0, 0.0])


def test_hermite_interpolates_its_end_points():
    at = blending_values(M_Hermite, np.array([0.0, 1.0]))
    np.testing.assert_array_equal(at[0], [1, 0, 0, 0])  # P(0) = p_k
    np.testing.assert_array_equal(at[1], [0, 1, 0, 0])  # P(1) = p_{k+1}


def test_hermite_derivatives_at_the_ends_are_the_tangents():
    slopes = blending_values(M_Hermite, np.array([0.0, 1.0]), derivative=1)
    np.testing.assert_array_equal(slopes[0], [0, 0, 1, 0])  # P'(0) = Dp_k
    np.testing.assert_array_equal(slopes[1], [0, 0, 0, 1])  # P'(1) = Dp_{k+1}


def test_hermite_symmetry():
    weights = blending_values(M_Hermite, U)
    mirrored = blending_values(M_Hermite, 1.0 - U)
    np.testing.assert_allclose(weights[:, 0], mirrored[:, 1], atol=1e-14)  # H0(u) = H1(1-u)
    np.testing.assert_allclose(weights[:, 2], -mirrored[:, 3], atol=1e-14)  # H2(u) = -H3(1-u)


# --- Cardinal ------------------------------------------------------------------------------------


@pytest.mark.parametrize("tension, s", [(-1.0, 1.0), (-0.5, 0.75), (0.0, 0.5), (0.5, 0.25), (1.0, 0.0)])
def test_cardinal_scale_is_half_of_one_minus_tension(tension, s):
    assert cardinal_scale(tension) == s


@pytest.mark.parametrize("s", SCALES)
def test_cardinal_matrix_is_hermite_times_tangent_matrix(s):
    np.testing.assert_allclose(M_Cardinal(s), M_Hermite @ cardinal_boundary(s), atol=1e-15)


@pytest.mark.parametrize("s", SCALES)
def test_cardinal_blending_functions_are_the_lectures(s):
    expected = np.stack(
        [
            -s * U**3 + 2 * s * U**2 - s * U,
            (2 - s) * U**3 + (s - 3) * U**2 + 1,
            (s - 2) * U**3 + (3 - 2 * s) * U**2 + s * U,
            s * U**3 - s * U**2,
        ],
        axis=-1,
    )
    np.testing.assert_allclose(blending_functions(M_Cardinal(s), U), expected, atol=1e-14)


def test_cardinal_with_s_one_half_is_the_lectures_catmull_rom():
    # The lecture's first "Cardinal Splines (t=0)" comparison slide.
    expected = np.stack(
        [
            -0.5 * U**3 + U**2 - 0.5 * U,
            1.5 * U**3 - 2.5 * U**2 + 1,
            -1.5 * U**3 + 2 * U**2 + 0.5 * U,
            0.5 * U**3 - 0.5 * U**2,
        ],
        axis=-1,
    )
    np.testing.assert_allclose(blending_functions(M_Cardinal(0.5), U), expected, atol=1e-14)


@pytest.mark.parametrize("s", SCALES)
def test_cardinal_interpolates_the_middle_points(s):
    at = blending_values(M_Cardinal(s), np.array([0.0, 1.0]))
    np.testing.assert_allclose(at[0], [0, 1, 0, 0], atol=1e-15)  # BF_1(0) = 1, others 0
    np.testing.assert_allclose(at[1], [0, 0, 1, 0], atol=1e-15)  # BF_2(1) = 1, others 0


@pytest.mark.parametrize("s", SCALES)
def test_cardinal_tangents_are_s_times_the_neighbour_chords(s):
    slopes = blending_values(M_Cardinal(s), np.array([0.0, 1.0]), derivative=1)
    np.testing.assert_allclose(slopes[0], [-s, 0, s, 0], atol=1e-15)  # s (p_{k+1} - p_{k-1})
    np.testing.assert_allclose(slopes[1], [0, -s, 0, s], atol=1e-15)  # s (p_{k+2} - p_k)


# --- B-spline ------------------------------------------------------------------------------------


def test_bspline_matrix_is_hermite_times_boundary_matrix():
    np.testing.assert_allclose(M_BSpline, M_Hermite @ BSPLINE_BOUNDARY, atol=1e-14)


def test_bspline_scale_is_one_sixth():
    assert BSPLINE_SCALE == 6.0


def test_bspline_blending_functions_are_the_specs():
    # docs/reference.md section 9 (the lecture's "Setting B_{j,3}" slide).
    expected = np.stack(
        [(1 - U) ** 3 / 6, (3 * U**3 - 6 * U**2 + 4) / 6, (-3 * U**3 + 3 * U**2 + 3 * U + 1) / 6, U**3 / 6],
        axis=-1,
    )
    np.testing.assert_allclose(blending_functions(M_BSpline, U, BSPLINE_SCALE), expected, atol=1e-15)


def test_bspline_boundary_values_are_the_lectures():
    at = blending_values(M_BSpline, np.array([0.0, 1.0]), BSPLINE_SCALE)
    np.testing.assert_allclose(at[0], np.array([1, 4, 1, 0]) / 6, atol=1e-15)
    np.testing.assert_allclose(at[1], np.array([0, 1, 4, 1]) / 6, atol=1e-15)
    slopes = blending_values(M_BSpline, np.array([0.0, 1.0]), BSPLINE_SCALE, derivative=1)
    np.testing.assert_allclose(slopes[0], [-0.5, 0, 0.5, 0], atol=1e-15)
    np.testing.assert_allclose(slopes[1], [0, -0.5, 0, 0.5], atol=1e-15)


def test_bspline_weights_are_non_negative_on_the_unit_interval():
    dense = np.linspace(0.0, 1.0, 10001)
    assert (blending_values(M_BSpline, dense, BSPLINE_SCALE) >= 0.0).all()
    assert (blending_functions(M_BSpline, dense, BSPLINE_SCALE) >= 0.0).all()


@pytest.mark.parametrize("s", [s for s in SCALES if s > 0])
def test_cardinal_weights_go_negative(s):
    # The contrast with the B-spline: cardinal splines leave the convex hull.
    assert (blending_values(M_Cardinal(s), U) < 0.0).any()


LECTURE_TYPO_BSPLINE_VARIANTS = [
    # the comparison slides' B-spline BF_0, BF_1 and BF_2 (u^3 first) with other constant or linear terms
    pytest.param(
        [-1 / 6, 1 / 2, -1 / 2, 1 / 6], [1 / 2, -1, 2 / 3, -1 / 6], [-1 / 2, 1 / 2, 1 / 2, -1 / 6], id="slide-a"
    ),
    pytest.param([-1 / 6, 1 / 2, -1 / 2, 1 / 6], [1 / 2, -1, 2, -2 / 3], [-1 / 2, 1 / 2, 1 / 2, 1 / 6], id="slide-b"),
]


@pytest.mark.parametrize("bf0, bf1, bf2", LECTURE_TYPO_BSPLINE_VARIANTS)
def test_spec_errata_lecture_bspline_variants_do_not_sum_to_one(bf0, bf1, bf2):
    bf3 = [1 / 6, 0, 0, 0]
    total = np.poly1d(bf0) + np.poly1d(bf1) + np.poly1d(bf2) + np.poly1d(bf3)
    assert not np.allclose(total(U), 1.0)


# --- Properties shared by the four-point bases ---------------------------------------------------


@pytest.mark.parametrize("matrix, scale", FOUR_POINT_BASES)
def test_blending_functions_sum_to_one(matrix, scale):
    # Translation commutativity.
    np.testing.assert_allclose(blending_values(matrix, U, scale).sum(axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(blending_functions(matrix, U, scale).sum(axis=1), 1.0, atol=1e-14)


@given(
    s=st.floats(min_value=-2.0, max_value=2.0, allow_nan=False),
    u=st.floats(min_value=0.0, max_value=1.0, allow_nan=False),
)
def test_cardinal_blending_functions_sum_to_one_for_any_tension(s, u):
    assert abs(blending_functions(M_Cardinal(s), np.array([u])).sum() - 1.0) < 1e-13


@pytest.mark.parametrize("matrix, scale", FOUR_POINT_BASES)
def test_blending_functions_are_symmetric(matrix, scale):
    # B_j(u) = B_{3-j}(1 - u)
    weights = blending_values(matrix, U, scale)
    mirrored = blending_values(matrix, 1.0 - U, scale)
    np.testing.assert_allclose(weights, mirrored[:, ::-1], atol=1e-14)


def continuity_conditions(matrix: np.ndarray, scale: float, derivative: int) -> tuple[np.ndarray, np.ndarray]:
    """Both sides of the lecture's continuity conditions for the given derivative:
    BF_0(1) = BF_3(0) = 0, BF_1(1) = BF_0(0), BF_2(1) = BF_1(0), BF_3(1) = BF_2(0)."""
    at0, at1 = blending_values(matrix, np.array([0.0, 1.0]), scale, derivative)
    left = np.array([at1[0], at0[3], at1[1], at1[2], at1[3]])
    right = np.array([0.0, 0.0, at0[0], at0[1], at0[2]])
    return left, right


@pytest.mark.parametrize("derivative", [0, 1])
@pytest.mark.parametrize("matrix, scale", FOUR_POINT_BASES)
def test_blending_functions_join_with_c1_continuity(matrix, scale, derivative):
    left, right = continuity_conditions(matrix, scale, derivative)
    np.testing.assert_allclose(left, right, atol=1e-14)


@pytest.mark.parametrize("derivative", [2])
def test_bspline_blending_functions_join_with_c2_continuity(derivative):
    left, right = continuity_conditions(M_BSpline, BSPLINE_SCALE, derivative)
    np.testing.assert_allclose(left, right, atol=1e-14)


@pytest.mark.parametrize("s", SCALES)
def test_cardinal_blending_functions_are_not_c2(s):
    left, right = continuity_conditions(M_Cardinal(s), 1.0, 2)
    assert not np.allclose(left, right)


# --- The helpers every builder uses --------------------------------------------------------------


@pytest.mark.parametrize("derivative", [0, 1, 2, 3, 4])
def test_power_basis_and_its_derivatives(derivative):
    rows = power_basis(U, derivative)
    for col, power in enumerate([3, 2, 1, 0]):
        monomial = np.poly1d([1.0] + [0.0] * power)
        np.testing.assert_allclose(rows[:, col], np.polyder(monomial, derivative)(U), atol=1e-14)


@pytest.mark.parametrize("matrix, scale", FOUR_POINT_BASES + [pytest.param(M_Hermite, 1.0, id="hermite")])
@pytest.mark.parametrize("dims", [1, 2, 3])
def test_apply_basis_equals_the_matrix_product(matrix, scale, dims):
    geometry = np.random.default_rng(dims).normal(size=(7, 4, dims))
    expected = np.einsum("rc,kcd->krd", matrix, geometry)
    np.testing.assert_allclose(apply_basis(matrix, geometry), expected, rtol=1e-14, atol=1e-14)
