"""Dem: D1 geometry (cell centres, origin, non-square cells), the four frames
(cells, CRS, the core's local metres, the plot frame) and input validation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from offroad import Dem, InvalidInputError


def test_geometry_pins_d1_numbers() -> None:
    dem = Dem(np.arange(12.0).reshape(3, 4), cell_size_m=(2.0, 0.5), origin=(100.0, 50.0))
    assert dem.shape == (3, 4)
    assert dem.cell_size_m == (2.0, 0.5)
    assert dem.origin == (100.0, 50.0)
    assert dem.transform == (2.0, 0.0, 100.0, 0.0, -0.5, 50.0)
    assert dem.bounds == (100.0, 48.5, 108.0, 50.0)
    # Centre of (r, c): x = x0 + (c + 0.5)·dx, y = y0 − (r + 0.5)·dy.
    xy = dem.cell_to_xy([[0, 0], [2, 3], [1, 2]])
    np.testing.assert_array_equal(xy, [[101.0, 49.75], [107.0, 48.75], [105.0, 49.25]])
    np.testing.assert_array_equal(dem.cell_to_xy((2, 3)), [107.0, 48.75])


def test_scalar_cell_size_is_square_and_defaults() -> None:
    dem = Dem([[1.0, 2.0], [3.0, 4.0]], cell_size_m=30)
    assert dem.cell_size_m == (30.0, 30.0)
    assert dem.crs_cell_size == (30.0, 30.0)
    assert dem.origin == (0.0, 0.0)
    assert dem.crs is None
    assert Dem([[1, 2], [3, 4]]).cell_size_m == (1.0, 1.0)


def test_elevation_is_a_readonly_float64_copy() -> None:
    src = np.asfortranarray(np.arange(6, dtype=np.int32).reshape(2, 3))
    dem = Dem(src)
    assert dem.elevation.dtype == np.float64
    assert dem.elevation.flags.c_contiguous
    assert not dem.elevation.flags.writeable
    src[0, 0] = 99
    assert dem.elevation[0, 0] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        dem.elevation[0, 0] = 1.0


def test_xy_to_cell_floors_and_owns_top_left_edges() -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=(2.0, 1.0), origin=(10.0, 3.0))
    pts = [[10.0, 3.0], [11.999, 2.001], [12.0, 2.0], [17.999, 0.0001]]
    np.testing.assert_array_equal(dem.xy_to_cell(pts), [[0, 0], [0, 0], [1, 1], [2, 3]])
    assert dem.xy_to_cell(pts).dtype == np.int64
    np.testing.assert_array_equal(dem.xy_to_cell((11.0, 2.5)), [0, 0])


@pytest.mark.parametrize("pt", [(18.0, 1.0), (9.99, 1.0), (11.0, 3.01), (11.0, 0.0)])
def test_xy_outside_raises_unless_clipped(pt: tuple[float, float]) -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=(2.0, 1.0), origin=(10.0, 3.0))
    with pytest.raises(InvalidInputError, match="outside the DEM"):
        dem.xy_to_cell([pt])
    cell = dem.xy_to_cell([pt], clip=True)[0]
    assert 0 <= cell[0] < 3 and 0 <= cell[1] < 4


def test_clip_snaps_to_nearest_border_cell() -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=1.0, origin=(0.0, 3.0))
    got = dem.xy_to_cell([[-5.0, 10.0], [100.0, -100.0], [2.5, 10.0]], clip=True)
    np.testing.assert_array_equal(got, [[0, 0], [2, 3], [0, 2]])


@settings(max_examples=60, deadline=None)
@given(
    rows=st.integers(2, 40),
    cols=st.integers(2, 40),
    dx=st.floats(0.01, 500.0),
    dy=st.floats(0.01, 500.0),
    x0=st.floats(-1e6, 1e6),
    y0=st.floats(-1e6, 1e6),
    data=st.data(),
)
def test_cell_xy_round_trip(
    rows: int, cols: int, dx: float, dy: float, x0: float, y0: float, data: st.DataObject
) -> None:
    dem = Dem(np.zeros((rows, cols)), cell_size_m=(dx, dy), origin=(x0, y0))
    r = data.draw(st.lists(st.integers(0, rows - 1), min_size=1, max_size=20))
    c = data.draw(st.lists(st.integers(0, cols - 1), min_size=len(r), max_size=len(r)))
    cells = np.stack([r, c], axis=1)
    xy = dem.cell_to_xy(cells)
    np.testing.assert_array_equal(dem.xy_to_cell(xy), cells)
    left, bottom, right, top = dem.bounds
    assert np.all((xy[:, 0] > left) & (xy[:, 0] < right))
    assert np.all((xy[:, 1] > bottom) & (xy[:, 1] < top))


def test_crs_cell_size_drives_world_coordinates() -> None:
    # A geographic DEM: metres for slopes, degrees for coordinates.
    dem = Dem(
        np.zeros((2, 2)),
        cell_size_m=(74.4, 92.6),
        origin=(-84.0, 36.0),
        crs="EPSG:4326",
        crs_cell_size=1 / 1200,
    )
    assert dem.cell_size_m == (74.4, 92.6)
    assert dem.transform == (1 / 1200, 0.0, -84.0, 0.0, -1 / 1200, 36.0)
    np.testing.assert_allclose(dem.cell_to_xy((1, 1)), [-84.0 + 1.5 / 1200, 36.0 - 1.5 / 1200])


def test_repr_names_shape_cell_and_range() -> None:
    dem = Dem([[1.0, np.nan], [3.0, 4.5]], cell_size_m=(2, 3), crs="EPSG:32614")
    assert repr(dem) == (
        "Dem(2×2, cell_size_m=(2, 3), origin=(0.0, 0.0), crs='EPSG:32614', elevation 1…4.5 m)"
    )


def test_nan_is_nodata_and_allowed() -> None:
    dem = Dem([[np.nan, 1.0], [2.0, 3.0]])
    assert math.isnan(dem.elevation[0, 0])


@pytest.mark.parametrize(
    ("elevation", "kwargs", "match"),
    [
        (np.zeros(5), {}, "must be 2-D, got 1-D"),
        (np.zeros((2, 2, 2)), {}, "must be 2-D, got 3-D"),
        (np.zeros((0, 3)), {}, "empty"),
        (np.zeros((1, 5)), {}, "at least 2 rows and 2 columns"),
        (np.zeros((5, 1)), {}, "at least 2 rows and 2 columns"),
        (np.full((3, 3), np.nan), {}, "all NaN"),
        (np.array([[0.0, np.inf], [0.0, 0.0]]), {}, "±inf"),
        (np.array([[0.0, -np.inf], [0.0, 0.0]]), {}, "±inf"),
        ([["a", "b"], ["c", "d"]], {}, "numeric 2-D array"),
        (np.zeros((2, 2)), {"cell_size_m": 0.0}, "cell_size_m must be finite and positive"),
        (np.zeros((2, 2)), {"cell_size_m": (1.0, -2.0)}, "cell_size_m must be finite"),
        (np.zeros((2, 2)), {"cell_size_m": math.nan}, "cell_size_m must be finite"),
        (np.zeros((2, 2)), {"cell_size_m": math.inf}, "cell_size_m must be finite"),
        (np.zeros((2, 2)), {"cell_size_m": (1.0, 2.0, 3.0)}, "cell_size_m must be a number"),
        (np.zeros((2, 2)), {"cell_size_m": "big"}, "cell_size_m must be a number"),
        (np.zeros((2, 2)), {"origin": (0.0, math.nan)}, "origin must be a finite pair"),
        (np.zeros((2, 2)), {"origin": (math.inf, 0.0)}, "origin must be a finite pair"),
        (np.zeros((2, 2)), {"origin": 5.0}, "origin must be a pair"),
        (np.zeros((2, 2)), {"crs": 4326}, "crs must be a string"),
        (np.zeros((2, 2)), {"crs_cell_size": 0.0}, "crs_cell_size must be finite"),
    ],
)
def test_validation_errors(elevation: object, kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(InvalidInputError, match=match) as info:
        Dem(elevation, **kwargs)  # type: ignore[arg-type]
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("arg", "match"),
    [
        ([[1.0, 2.0, 3.0]], r"shape \(n, 2\)"),
        ([[np.nan, 1.0]], "non-finite"),
        ("xy", "numeric"),
    ],
)
def test_coordinate_arguments_are_checked(arg: object, match: str) -> None:
    dem = Dem(np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match=match):
        dem.xy_to_cell(arg)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match=match):
        dem.cell_to_xy(arg)  # type: ignore[arg-type]
    for convert in (dem.xy_to_local, dem.local_to_xy, dem.cell_to_plot, dem.xy_to_plot):
        with pytest.raises(InvalidInputError, match=match):
            convert(arg)  # type: ignore[arg-type]


def _geographic() -> Dem:
    """3 × 4 cells of 1/1000° (74.4 m east, 92.6 m north) with the top-left corner at
    (-84°, 36°)."""
    return Dem(
        np.zeros((3, 4)),
        cell_size_m=(74.4, 92.6),
        origin=(-84.0, 36.0),
        crs="EPSG:4326",
        crs_cell_size=0.001,
    )


def test_local_frame_is_metres_from_the_top_left_corner() -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=(2.0, 0.5), origin=(100.0, 50.0))
    # Cell centres: u = (c + 0.5)·dx, v = −(r + 0.5)·dy, whatever the origin.
    local = dem.xy_to_local(dem.cell_to_xy([[0, 0], [2, 3]]))
    np.testing.assert_array_equal(local, [[1.0, -0.25], [7.0, -1.25]])
    assert local.dtype == np.float64 and local.flags.c_contiguous
    np.testing.assert_array_equal(
        dem.local_to_xy([[0.0, 0.0], [8.0, -1.5]]), [[100, 50], [108, 48.5]]
    )
    np.testing.assert_array_equal(dem.xy_to_local((108.0, 48.5)), [8.0, -1.5])


def test_local_frame_is_metres_on_a_geographic_dem() -> None:
    dem = _geographic()
    # The bottom-right corner is 4 × 74.4 m east and 3 × 92.6 m south of the origin.
    # Degrees near 84° carry ~1e-14° of rounding, ~1e-9 m: compare to a micrometre.
    um, nano_deg = {"rtol": 0, "atol": 1e-6}, {"rtol": 0, "atol": 1e-9}
    np.testing.assert_allclose(dem.xy_to_local([[-83.996, 35.997]]), [[297.6, -277.8]], **um)
    np.testing.assert_allclose(
        dem.local_to_xy([[74.4 * 1.5, -92.6 * 0.5]]), [[-83.9985, 35.9995]], **nano_deg
    )


def test_plot_frame_is_cells_without_a_crs() -> None:
    """No CRS: the plot frame is (column, row), so a point read off a figure is a cell."""
    dem = Dem(np.zeros((3, 4)), cell_size_m=(2.0, 0.5), origin=(100.0, 50.0))
    assert dem.plot_extent == (-0.5, 3.5, 2.5, -0.5)
    assert dem.plot_labels == ("column", "row") and dem.plot_aspect == 0.25
    cells = np.array([[0, 0], [2, 3], [1, 2]])
    plot = dem.cell_to_plot(cells)
    np.testing.assert_array_equal(plot, [[0.0, 0.0], [3.0, 2.0], [2.0, 1.0]])
    np.testing.assert_array_equal(dem.xy_to_plot(dem.cell_to_xy(cells)), plot)
    np.testing.assert_array_equal(dem.cell_to_plot((2, 3)), [3.0, 2.0])
    # The bottom-left corner of the grid is the corner of cell (2, 0).
    np.testing.assert_array_equal(dem.xy_to_plot([[100.0, 48.5]]), [[-0.5, 2.5]])


def test_plot_frame_is_the_crs_on_a_projected_dem() -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=2.0, origin=(500000.0, 4100000.0), crs="EPSG:32614")
    assert dem.plot_extent == (500000.0, 500008.0, 4099994.0, 4100000.0)
    assert dem.plot_labels == ("x (EPSG:32614)", "y (EPSG:32614)") and dem.plot_aspect == 1.0
    cells = np.array([[0, 0], [2, 3]])
    np.testing.assert_array_equal(dem.cell_to_plot(cells), dem.cell_to_xy(cells))
    np.testing.assert_array_equal(dem.xy_to_plot([[500001.5, 4099999.0]]), [[500001.5, 4099999.0]])


def test_plot_frame_is_lon_lat_on_a_geographic_dem() -> None:
    dem = _geographic()
    assert dem.plot_extent == pytest.approx((-84.0, -83.996, 35.997, 36.0))
    assert dem.plot_labels == ("longitude (°)", "latitude (°)")
    assert dem.plot_aspect == pytest.approx(92.6 / 74.4)  # true to scale
    cells = np.array([[0, 0], [2, 3]])
    np.testing.assert_allclose(
        dem.cell_to_plot(cells), [[-83.9995, 35.9995], [-83.9965, 35.9975]], rtol=0, atol=1e-12
    )


def test_contains_xy_matches_xy_to_cell() -> None:
    dem = Dem(np.zeros((3, 4)), cell_size_m=2.0, origin=(10.0, 6.0))
    pts = np.array([[10.0, 6.0], [17.999, 0.001], [18.0, 3.0], [12.0, 0.0], [9.99, 3.0]])
    assert dem.contains_xy(pts).tolist() == [True, True, False, False, False]
    assert dem.xy_to_cell(pts[:2]).tolist() == [[0, 0], [2, 3]]
    assert not bool(dem.contains_xy((np.nan, 3.0)))


@settings(max_examples=60, deadline=None)
@given(
    dx=st.floats(0.01, 500.0),
    dy=st.floats(0.01, 500.0),
    sx=st.floats(1e-5, 500.0),
    sy=st.floats(1e-5, 500.0),
    x0=st.floats(-1e6, 1e6),
    y0=st.floats(-1e6, 1e6),
    u=st.floats(-1e4, 1e4),
    v=st.floats(-1e4, 1e4),
)
def test_local_xy_round_trip(
    dx: float, dy: float, sx: float, sy: float, x0: float, y0: float, u: float, v: float
) -> None:
    dem = Dem(np.zeros((2, 2)), cell_size_m=(dx, dy), origin=(x0, y0), crs_cell_size=(sx, sy))
    back = dem.xy_to_local(dem.local_to_xy([[u, v]]))
    scale = max(abs(u), abs(v), 1.0) + max(abs(x0) * dx / sx, abs(y0) * dy / sy)
    np.testing.assert_allclose(back, [[u, v]], rtol=0, atol=1e-9 * scale)
