"""The demo greenhouse compartment as a bpy-free spectral scene (for the trade-off study).

Geometry as ``python -m greenflux demo`` (apps/demo_greenhouse.py: 6 × 4 m floor, two benches with
two rows of six plants each, four 1.0 × 0.2 m LED bars 1.6 m above the benches), with spectral
optics where the demo uses grey constants: PROSPECT-D tomato leaves (presets/leaves), stems as a
thicker leaf, a grey floor and bench tops, and LED bars with blue (450 nm), red (660 nm) and
far-red (730 nm) peaks from colour-science's Ohno (2005) LED model (photon shares stated in
:func:`led_spectrum`). A sensor grid of 8 × 4 cells 0.1 m above each bench's canopy measures PPFD.
"""

from __future__ import annotations

import math

import colour
import numpy as np

from . import greenhouse_geometry as geometry
from ..core.optics.leaf_presets import leaf_preset
from ..core.light.lamps import AreaLamp
from ..core.optics.material import Material
from ..core.light.photometric_lamp import PhotometricLamp
from ..core.optics.prospect import prospect_d
from ..core.geometry.scene import Scene
from ..core.geometry.sensor import sensor_grid
from ..core.spectra.spectrum import Spectrum

SENSOR_HEIGHT_M = geometry.BENCH_HEIGHT_M + geometry.PLANT_HEIGHT_M + 0.1


def led_spectrum() -> Spectrum:
    """Blue 450 nm (FWHM 20 nm), red 660 nm (20 nm), far-red 730 nm (25 nm) in the ratio 1 : 4 : 0.6
    of peak power (Ohno 2005 model through colour-science), 360-780 nm at 1 nm."""
    shape = colour.SpectralShape(360, 780, 1)
    sd = colour.sd_multi_leds([450, 660, 730], half_spectral_widths=[20, 20, 25], peak_power_ratios=[1.0, 4.0, 0.6],
                              shape=shape)
    return Spectrum(sd.wavelengths, sd.values, name="LED 450/660/730 nm (Ohno 2005)")


def _triangulate(faces):
    """Quads → triangles (fan), with the index of the source polygon for each triangle."""
    tris, poly = [], []
    for i, f in enumerate(faces):
        for k in range(1, len(f) - 1):
            tris.append((f[0], f[k], f[k + 1]))
            poly.append(i)
    return np.array(tris, dtype=np.int64), np.array(poly, dtype=np.int64)


def toplight_photometry(exponent=1.5, step_deg=5.0):
    """A rotationally symmetric LED toplight distribution, I(γ) ∝ cos^m γ below the horizon."""
    from ..core.light.photometry import Photometry
    gamma = np.arange(0.0, 180.0 + step_deg / 2, step_deg)
    cd = np.where(gamma <= 90.0, np.cos(np.radians(np.minimum(gamma, 90.0))) ** exponent, 0.0) * 1000.0
    return Photometry.from_table([0.0], gamma, cd[None, :], name=f"LED toplight cos^{exponent:g}")


def greenhouse_scene(seed=1, lamp_power_w=geometry.LAMP_POWER_W, sensors=True, lamps="bars") -> Scene:
    """The compartment (module docstring); plants and the floor measured per polygon. ``lamps``:
    "bars" (the demo's 1.0 × 0.2 m Lambertian area lights) or "toplights" (point-like
    photometric luminaires, I ∝ cos^1.5 γ, at the same places and power)."""
    scene = Scene()
    leaf = leaf_preset("tomato").material("tomato leaf")
    stem = prospect_d(n=2.5, cab=30, car=6, cw=0.03, cm=0.02, extend_below_400_nm=True).material("stem")
    floor = Material("concrete floor", reflectance=geometry.FLOOR_R)
    bench = Material("bench top", reflectance=geometry.BENCH_R)
    v, f = geometry.floor_grid()
    tri, poly = _triangulate(f)
    scene.add_mesh("Floor", np.array(v), tri, floor, per_face=True, face_groups=poly)
    rng = np.random.default_rng(seed)
    for b, y in enumerate(geometry.BENCH_Y_M, start=1):
        v, f = geometry.bench(y)
        scene.add_mesh(f"Bench {b}", np.array(v), _triangulate(f)[0], bench)
        for row in range(geometry.ROWS_PER_BENCH):
            row_y = y + (row - (geometry.ROWS_PER_BENCH - 1) / 2) * 0.5
            for p in range(geometry.PLANTS_PER_ROW):
                x = (p - (geometry.PLANTS_PER_ROW - 1) / 2) * (geometry.BENCH_SIZE_M[0] / geometry.PLANTS_PER_ROW)
                v, f, kinds = geometry.plant(rng)
                turn = float(rng.uniform(0.0, 2.0 * math.pi))
                c, s = math.cos(turn), math.sin(turn)
                v = np.array(v) @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]) + (x, row_y, geometry.BENCH_HEIGHT_M)
                tri, poly = _triangulate(f)
                scene.add_mesh(f"Plant B{b}R{row + 1}P{p + 1}", v, tri, [stem, leaf], per_face=True,
                               face_materials=np.array(kinds)[poly], face_groups=poly)
        if sensors:
            scene.add_sensor(f"PAR grid {b}", *sensor_grid(geometry.BENCH_SIZE_M[0], geometry.BENCH_SIZE_M[1], 8, 4,
                                                           height_m=SENSOR_HEIGHT_M, centre=(0.0, y)))
    spectrum = led_spectrum()
    for i, (x, y) in enumerate(geometry.LAMP_XY_M, start=1):
        if lamps == "toplights":
            scene.add_lamp(PhotometricLamp(toplight_photometry(), (x, y, geometry.LAMP_HEIGHT_M), spectrum=spectrum,
                                           power=lamp_power_w, name=f"LED toplight {i}"))
        else:
            scene.add_lamp(AreaLamp((x, y, geometry.LAMP_HEIGHT_M), (0, 0, -1), lamp_power_w, size=geometry.LAMP_SIZE_M,
                                    spectrum=spectrum, name=f"LED bar {i}"))
    return scene
