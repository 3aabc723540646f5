"""Lights with a measured distribution in real (headless) Blender: an IES file and a lamp preset,
end to end; the output modes; previews; bad photometric files that stop the trace by name.

The analytic check: a luminaire over a black ground absorbs, per face, the integral of its radiant
intensity over the face's solid angle, I(C, γ) dΩ. The expected figure is integrated here on a fine
grid of points with the luminaire frame built by hand (nadir along the light's −Z, C0 along its
+X), so a wrong turn or a lost scale shows up face by face.
"""

import json
import math

import numpy as np
import pytest

from blender_helpers import (OperatorSelf, assert_calibrated, black_plane, face_attribute, ies_file, light,
                             photometry, scene_state)
from greenflux.core.light.lamp_output import radiant_power_w
from greenflux.core.light.lamp_presets import lamp_preset
from greenflux.core.light.photometric_lamp import PhotometricLamp
from greenflux.core.spectra.spectrum import SpectralGrid, Spectrum

PRESET = "led_white_toplight"
POWER_W = 100.0


def export(bpy):
    from greenflux.bridge.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get(), bpy.context.scene)


def ies_light(bpy, tmp_path, kind="POINT", rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0)):
    obj = light(bpy, kind=kind, location=(0.2, -0.1, 2.0), rotation=rotation)
    obj.scale = scale
    props = obj.data.greenflux
    props.photometry_file = str(ies_file(tmp_path))
    props.distribution = "FILE"
    props.power_mode, props.power_w = "RADIANT", POWER_W
    return obj


def expected_face_absorption(vertices, faces, position, rotation, samples=12):
    """Σ over each quad of I(C, γ) dΩ (W), I from the fixture's candela table scaled to POWER_W."""
    lamp = PhotometricLamp(photometry(), position, rotation, power=POWER_W)
    grid = SpectralGrid(300, 800, 5)
    out = []
    u = (np.arange(samples) + 0.5) / samples
    for quad in vertices[faces]:
        a, b, d = quad[0], quad[1], quad[3]
        points = a + (b - a) * u[:, None, None] + (d - a) * u[None, :, None]
        area = np.linalg.norm(np.cross(b - a, d - a)) / samples**2
        ray = points.reshape(-1, 3) - position
        r = np.linalg.norm(ray, axis=1)
        local = (ray / r[:, None]) @ rotation  # world → luminaire frame
        c = np.degrees(np.arctan2(local[:, 1], local[:, 0])) % 360.0
        gamma = np.degrees(np.arccos(np.clip(-local[:, 2], -1.0, 1.0)))
        d_omega = area * np.abs(ray[:, 2]) / r**3
        out.append(float(np.sum(lamp.intensity_w_sr(c, gamma, grid) * d_omega)))
    return np.array(out)


def test_ies_light_over_a_black_ground_follows_its_turned_distribution(blender, tmp_path):
    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons, scene.greenflux.seed = 150_000, 3
    ground, vertices, faces = black_plane(bpy)
    # turned 90° about Z and scaled: C0 must point along world +Y, the scale must not matter
    lamp = ies_light(bpy, tmp_path, rotation=(0.0, 0.0, math.radians(90.0)), scale=(2.0, 3.0, 0.5))
    core_lamp, = export(bpy).scene.lamps
    assert isinstance(core_lamp, PhotometricLamp)
    rz90 = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(core_lamp.orientation, rz90, atol=1e-6)
    np.testing.assert_allclose(core_lamp.position, (0.2, -0.1, 2.0), atol=1e-6)

    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    absorbed = face_attribute(ground.data, "greenflux_absorbed")
    stderr = face_attribute(ground.data, "greenflux_absorbed_stderr")
    expected = expected_face_absorption(vertices, faces, np.array([0.2, -0.1, 2.0]), rz90, samples=48)
    assert_calibrated(absorbed, stderr, expected, scene.greenflux.batches)
    north = vertices[faces].mean(axis=1)[:, 1] > 0.0
    assert absorbed[north].sum() > 1.05 * absorbed[~north].sum()  # C0, the bright side, faces +Y
    document = json.loads(scene.greenflux.result_json)
    np.testing.assert_allclose(document["ledger"]["emitted"], POWER_W, rtol=1e-9)
    # the light's preview (polar curves) was drawn when its file was chosen
    assert lamp.data["greenflux_preview"] == "GreenFlux distribution: Lamp"
    assert bpy.data.images["GreenFlux distribution: Lamp"].packed_file is not None


def test_preset_light_brings_its_spectrum_and_rating(blender):
    from greenflux.core.light.distribution_views import cached_lines
    from greenflux.bridge.previews import distribution_key

    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons = 20_000
    black_plane(bpy)
    obj = light(bpy, kind="SPOT")
    props = obj.data.greenflux
    props.lamp_preset = PRESET
    props.distribution = "PRESET"
    assert (props.spectrum_source, props.power_mode) == ("LAMP", "PRESET")  # brought along by the preset
    assert cached_lines(distribution_key(obj.data)) is not None and "greenflux_preview" in obj.data
    preset = lamp_preset(PRESET)
    core_lamp, = export(bpy).scene.lamps
    assert isinstance(core_lamp, PhotometricLamp) and core_lamp.output == {"ppf_umol_s": preset.ppf_umol_s}
    assert core_lamp.spectrum is preset.spectrum
    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    emitted = json.loads(scene.greenflux.result_json)["ledger"]["emitted"]
    # the whole SPD (380-780 nm) lies inside the traced 300-800 nm
    np.testing.assert_allclose(emitted, radiant_power_w(preset.spectrum, "x", ppf_umol_s=preset.ppf_umol_s), rtol=1e-9)
    np.testing.assert_allclose(emitted, preset.metadata["radiant_power_w"], rtol=5e-3)


@pytest.mark.parametrize("mode, settings, output", [
    ("ELECTRICAL", {"electrical_w": 600.0, "efficacy_umol_j": 2.5}, {"electrical_w": 600.0, "efficacy_umol_j": 2.5}),
    ("LUMINOUS", {"luminous_flux_lm": 5000.0}, {"luminous_flux_lm": 5000.0}),
    ("PPF", {"ppf_umol_s": 800.0}, {"ppf_umol_s": 800.0}),
    ("TABLE", {}, None),
])
def test_output_modes_of_a_measured_light(blender, tmp_path, mode, settings, output):
    bpy = blender
    black_plane(bpy)
    props = ies_light(bpy, tmp_path).data.greenflux
    props.power_mode = mode
    for key, value in settings.items():
        setattr(props, key, value)
    core_lamp, = export(bpy).scene.lamps
    expected = output or {"luminous_flux_lm": photometry().luminous_flux_lm}
    assert core_lamp.output.keys() == expected.keys()
    for key, value in expected.items():
        assert core_lamp.output[key] == pytest.approx(value, rel=1e-6)


def test_blender_shapes_convert_photometric_outputs_to_watts(blender):
    bpy = blender
    black_plane(bpy)
    props = light(bpy).data.greenflux
    props.power_mode, props.ppf_umol_s = "PPF", 500.0
    lamp, = export(bpy).scene.lamps
    flat = Spectrum([300.0, 800.0], [1.0, 1.0])  # equal energy over the traced range
    assert lamp.power == pytest.approx(radiant_power_w(flat, "x", ppf_umol_s=500.0), rel=1e-9)
    props.power_mode = "TABLE"
    from greenflux.bridge.export import ExportError
    with pytest.raises(ExportError, match="'Lamp': Candela table output needs a measured distribution"):
        export(bpy)


def test_a_sun_keeps_its_beam_and_a_mirrored_light_is_warned_about(blender, tmp_path):
    from greenflux.core.light.lamps import SunLamp

    bpy = blender
    black_plane(bpy)
    sun = light(bpy, "Sun", kind="SUN")
    sun.data.greenflux.distribution = "FILE"
    sun.data.energy = 500.0
    ies_light(bpy, tmp_path, kind="AREA", scale=(-1.0, 1.0, 1.0))
    exp = export(bpy)
    kinds = {lamp.name: type(lamp) for lamp in exp.scene.lamps}
    assert kinds == {"Sun": SunLamp, "Lamp": PhotometricLamp}
    mirrored = exp.scene.lamps[[l.name for l in exp.scene.lamps].index("Lamp")]
    assert np.linalg.det(mirrored.orientation) == pytest.approx(1.0)
    assert any("'Sun'" in w and "parallel beam" in w for w in exp.warnings), exp.warnings
    assert any("'Lamp' is mirrored" in w for w in exp.warnings), exp.warnings


def _malformed(tmp_path):
    path = tmp_path / "broken.ies"
    path.write_text("IESNA:LM-63-2002\n[TEST] broken\nTILT=NONE\n1 1000 1 3 1 1 2 0 0 0\n1 1 10\n0 45 ninety\n0\n")
    return str(path), "broken.ies"


def _missing(tmp_path):
    return str(tmp_path / "no_such_luminaire.ldt"), "no_such_luminaire.ldt"


@pytest.mark.parametrize("spoil", [_malformed, _missing], ids=["malformed IES", "missing LDT"])
def test_a_bad_photometric_file_stops_the_trace_by_name_and_changes_nothing(blender, tmp_path, spoil):
    from greenflux.operators.trace import GREENFLUX_OT_trace

    bpy = blender
    bpy.context.scene.greenflux.photons = 10_000
    black_plane(bpy)
    lamp = ies_light(bpy, tmp_path)
    assert bpy.ops.greenflux.trace() == {"FINISHED"}  # a good result first: it must survive
    path, file_name = spoil(tmp_path)
    lamp.data.greenflux.photometry_file = path
    assert file_name in lamp.data.greenflux.distribution_problem  # the panel's warning, set on change
    before = scene_state(bpy)
    operator = OperatorSelf(GREENFLUX_OT_trace)
    assert GREENFLUX_OT_trace.execute(operator, bpy.context) == {"CANCELLED"}
    (kinds, text), = operator.reports
    assert kinds == {"ERROR"} and "light 'Lamp'" in text and file_name in text, text
    assert scene_state(bpy) == before
    with pytest.raises(RuntimeError, match=file_name):  # and so through bpy.ops
        bpy.ops.greenflux.trace()


def test_viewport_lines_follow_the_light(blender, tmp_path):
    """What the draw handler draws (it cannot draw headless): the remembered lines, placed by the
    light's rotation and position, ``distribution_size`` long towards the brightest direction."""
    from types import SimpleNamespace

    from greenflux.panels.viewport_distribution import draw_distributions, light_points

    bpy = blender
    obj = ies_light(bpy, tmp_path, kind="SPOT", rotation=(math.radians(90.0), 0.0, 0.0), scale=(4.0, 4.0, 4.0))
    obj.data.greenflux.distribution_size = 0.5
    bpy.context.view_layer.update()
    context = SimpleNamespace(scene=bpy.context.scene, visible_objects=[obj])
    points = light_points(context).reshape(-1, 2, 3)
    origin = np.array(obj.location)
    assert np.linalg.norm(points[:, 0] - origin, axis=1).min() < 1e-5  # spokes start at the light
    reach = np.linalg.norm(points[:, 1] - origin, axis=1)
    assert reach.max() == pytest.approx(0.5, rel=1e-5)  # the scale of the object does not count
    nadir = points[np.argmax(reach), 1] - origin
    # Rx(90°) turns the light's -Z (nadir; the brightest direction is 18° from it) to world +Y
    assert nadir[1] > 0.9 * np.linalg.norm(nadir)
    bpy.context.scene.greenflux.show_distributions = False
    assert light_points(context) is None
    draw_distributions()  # nothing to draw here: it returns before touching the GPU
