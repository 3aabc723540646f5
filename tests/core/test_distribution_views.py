"""The viewport lines and polar curves of a light distribution (greenflux.core.light.distribution_views), bpy-free."""

import numpy as np
import pytest

from greenflux.core.light.distribution_views import (cached_lines, distribution_lines, forget_lines, placed_segments,
                                           polar_planes, remember_lines, write_polar_chart)
from greenflux.core.light.photometry import Photometry, direction

C = np.arange(0.0, 360.1, 10.0)
G = np.arange(0.0, 180.1, 5.0)


def table(f):
    cc, gg = np.meshgrid(C, G, indexing="ij")
    return Photometry.from_table(C, G, f(np.radians(cc), np.radians(gg)), name="analytic")


ASYMMETRIC = table(lambda c, g: 500.0 * np.clip(np.cos(g), 0, None) * (1.0 + 0.6 * np.cos(c) * np.sin(g)) + 5.0)


def test_spokes_are_as_long_as_the_intensity_in_their_direction():
    lines = distribution_lines(ASYMMETRIC, size=2.5, c_step_deg=30.0, gamma_step_deg=5.0)
    spokes = lines.spokes
    assert spokes.shape == (12 * 37, 2, 3)
    np.testing.assert_array_equal(spokes[:, 0], 0.0)  # from the luminaire's centre
    tips = spokes[:, 1]
    length = np.linalg.norm(tips, axis=1)
    unit = tips / length[:, None]
    c = np.degrees(np.arctan2(unit[:, 1], unit[:, 0])) % 360.0
    gamma = np.degrees(np.arccos(-unit[:, 2]))
    expected = 2.5 * ASYMMETRIC.candela(c, gamma) / ASYMMETRIC.candela_table.max()
    np.testing.assert_allclose(length, expected, rtol=1e-9, atol=1e-12)
    assert length.max() == pytest.approx(2.5, rel=1e-9)  # the brightest direction: the display size
    # the frame: nadir (γ = 0) is -z, C0 is +x
    np.testing.assert_allclose(unit[0], [0.0, 0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(direction(0.0, 90.0), [1.0, 0.0, 0.0], atol=1e-12)


def test_the_outline_joins_neighbouring_tips_of_each_half_plane():
    lines = distribution_lines(ASYMMETRIC, c_step_deg=90.0, gamma_step_deg=45.0)
    tips = lines.spokes[:, 1].reshape(4, 5, 3)
    np.testing.assert_allclose(lines.outline.reshape(4, 4, 2, 3)[:, :, 0], tips[:, :-1])
    np.testing.assert_allclose(lines.outline.reshape(4, 4, 2, 3)[:, :, 1], tips[:, 1:])
    assert lines.segments().shape == (20 + 16, 2, 3)


def test_a_dark_table_gives_zero_length_lines():
    dark = table(lambda c, g: 0.0 * c)
    assert np.all(distribution_lines(dark).segments() == 0.0)


def test_placed_segments_turn_and_move_without_the_scale():
    segments = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0]]])
    m = np.eye(4)
    m[:3, :3] = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]) * 3.0  # Rz(90°), scaled 3×
    m[:3, 3] = (1.0, 2.0, 3.0)
    points = placed_segments(segments, m, size=2.0)
    assert points.dtype == np.float32 and points.shape == (4, 3)
    np.testing.assert_allclose(points, [[1, 2, 3], [1, 4, 3], [1, 2, 3], [1, 2, 1]], atol=1e-6)


def test_polar_planes_in_cd_per_klm():
    planes = polar_planes(ASYMMETRIC, step_deg=5.0)
    assert set(planes) == {"C0-C180", "C90-C270"}
    theta, cd = planes["C0-C180"]
    k = 1000.0 / ASYMMETRIC.luminous_flux_lm
    assert theta[0] == pytest.approx(-np.pi) and theta[-1] == pytest.approx(np.pi)
    at = lambda deg: cd[np.argmin(np.abs(np.degrees(theta) - deg))]  # noqa: E731
    assert at(30.0) == pytest.approx(k * float(ASYMMETRIC.candela(0.0, 30.0)))   # C0 to the right
    assert at(-30.0) == pytest.approx(k * float(ASYMMETRIC.candela(180.0, 30.0)))  # C180 to the left
    assert at(30.0) > at(-30.0)
    theta90, cd90 = planes["C90-C270"]
    np.testing.assert_allclose(cd90, cd90[::-1])  # this distribution is symmetric about the C0 plane


def test_polar_chart_and_line_cache(tmp_path):
    path = write_polar_chart(tmp_path / "polar.png", ASYMMETRIC, "analytic")
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    forget_lines()
    assert cached_lines(("FILE", "/x.ies")) is None
    remember_lines(("FILE", "/x.ies"), ASYMMETRIC)
    assert cached_lines(("FILE", "/x.ies")).shape[1:] == (2, 3)
    forget_lines()
    assert cached_lines(("FILE", "/x.ies")) is None
