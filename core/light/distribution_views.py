"""A luminaire's light distribution as pictures (bpy-free): polar curves and viewport lines.

The photometric frame (CIE 121 type C: γ = 0 towards −z, C = 0 towards +x, C = 90 towards +y;
core.light.photometry) is the Blender light's own frame (bridge.luminaires), so the lines below, given
in it, only need the light's rotation and position to be drawn.

- :func:`polar_planes` and :func:`write_polar_chart`: the C0-C180 and C90-C270 planes in cd/klm
  (candela per 1000 lm of the table's flux, as photometric data sheets draw them), nadir down,
  C0 and C90 to the right.
- :func:`distribution_lines`: the photometric solid as line segments, after the GPUFlux paper's
  Figure 4: spokes from the luminaire's centre, each as long as the intensity in its direction
  (``size`` for the brightest), and the outline joining their tips in each C half-plane.

Lines are remembered per distribution source (:func:`remember_lines`), so that the viewport's
draw handler only looks them up.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from .photometry import direction

PLANES = {"C0-C180": (0.0, 180.0), "C90-C270": (90.0, 270.0)}


class DistributionLines(NamedTuple):
    """Segments (n, 2, 3) in the luminaire frame: ``spokes`` from the centre (lengths ∝
    intensity), ``outline`` joining neighbouring spoke tips in each C half-plane."""

    spokes: np.ndarray
    outline: np.ndarray

    def segments(self) -> np.ndarray:
        return np.concatenate([self.spokes, self.outline])


def distribution_lines(photometry, size=1.0, c_step_deg=30.0, gamma_step_deg=5.0) -> DistributionLines:
    """The photometric solid of ``photometry`` as lines (module docstring): half-planes every
    ``c_step_deg`` from C0, directions every ``gamma_step_deg`` from nadir to zenith; the
    brightest direction's spoke is ``size`` long. A table of zeros gives zero-length lines."""
    c = np.arange(0.0, 360.0 - 1e-9, c_step_deg)
    g = np.linspace(0.0, 180.0, int(round(180.0 / gamma_step_deg)) + 1)
    cc, gg = np.meshgrid(c, g, indexing="ij")
    cd = photometry.candela(cc, gg)
    peak = float(np.max(photometry.candela_table))
    length = size * cd / peak if peak > 0.0 else np.zeros_like(cd)
    tips = direction(cc, gg) * length[..., None]  # (C, γ, 3)
    centre = np.zeros_like(tips)
    spokes = np.stack([centre, tips], axis=-2).reshape(-1, 2, 3)
    outline = np.stack([tips[:, :-1], tips[:, 1:]], axis=-2).reshape(-1, 2, 3)
    return DistributionLines(spokes, outline)


def polar_planes(photometry, step_deg=1.0) -> dict:
    """``{plane: (theta_rad, cd_per_klm)}`` for the C0-C180 and C90-C270 planes: theta is the
    angle from nadir, positive towards C0 (C90), negative towards C180 (C270), −180..180°."""
    gamma = np.linspace(0.0, 180.0, int(round(180.0 / step_deg)) + 1)
    flux = photometry.luminous_flux_lm
    scale = 1000.0 / flux if flux > 0.0 else 1.0
    planes = {}
    for plane, (right, left) in PLANES.items():
        theta = np.concatenate([-gamma[::-1], gamma[1:]])
        cd = np.concatenate([photometry.candela(left, gamma[::-1]), photometry.candela(right, gamma[1:])])
        planes[plane] = (np.radians(theta), cd * scale)
    return planes


def write_polar_chart(path, photometry, title) -> Path:
    """A PNG of :func:`polar_planes`: nadir at the bottom, C0-C180 solid, C90-C270 dashed."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    figure = Figure(figsize=(4.8, 4.8), dpi=100)
    axes = figure.add_subplot(projection="polar")
    axes.set_theta_zero_location("S")  # nadir down, C0 to the right
    for (plane, (theta, cd)), style in zip(polar_planes(photometry).items(), ("-", "--")):
        axes.plot(theta, cd, style, label=plane)
    axes.set_thetagrids(range(0, 360, 30), ["0°", "30°", "60°", "90°", "120°", "150°", "180°",
                                           "150°", "120°", "90°", "60°", "30°"])
    axes.set_title(f"{title}\ncd/klm", fontsize=9)
    axes.legend(loc="lower right", bbox_to_anchor=(1.12, -0.08), fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    return Path(path)


_LINES: dict = {}


def remember_lines(key, photometry):
    """Keep the unit-size lines of ``photometry`` for the distribution source ``key``."""
    _LINES[key] = distribution_lines(photometry).segments()


def cached_lines(key):
    """The remembered unit-size segments (n, 2, 3) of ``key``, or None."""
    return _LINES.get(key)


def forget_lines():
    _LINES.clear()


def placed_segments(segments, matrix, size) -> np.ndarray:
    """Unit-size ``segments`` (n, 2, 3) in the luminaire frame as world points (2n, 3) float32 for
    a LINES batch: scaled to ``size`` and placed by the rotation and position of the light's 4 × 4
    world ``matrix`` (its scale is not applied, as the trace does not apply it)."""
    from ...bridge.luminaires import rotation_of

    m = np.asarray(matrix, dtype=np.float64)
    rotation = rotation_of(m, "", [])
    points = np.asarray(segments, dtype=np.float64).reshape(-1, 3) * float(size)
    return (points @ rotation.T + m[:3, 3]).astype(np.float32)
