"""Scene daylight in real (headless) Blender: a sun and a sky from place and time, traced as the light
components direct, diffuse and lamps, with the split stored on the meshes and in the result.

The analytic check: an upward-facing sensor that nothing shades receives the direct normal
irradiance times cos(zenith) from the sun and the diffuse horizontal irradiance from the sky
(core.daylight.sky_lamp delivers exactly that on an unobstructed horizontal plane), each turned into PPFD
by its spectrum's photons per watt in the traced buckets (the PAR part lies inside the traced range).
"""

import json
import math

import numpy as np
import pytest

from blender_helpers import black_plane, face_attribute, light, sensor_plane
from greenflux.core.daylight.daylight_spectra import daylight_spectrum
from greenflux.core.light.lamp_output import ppf_per_watt_umol_j
from greenflux.core.light.lamps import SunLamp
from greenflux.core.daylight.sky_lamp import SkyLamp
from greenflux.core.daylight.solar_position import solar_position, sun_direction_scene
from greenflux.bridge.light_model import scene_settings
from greenflux.core.plant.par import par_weights_umol_per_j
from greenflux.gpu.sensor_direct import RELATIVE_FLOOR


def export(bpy):
    from greenflux.bridge.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get(), bpy.context.scene)


def daylight(bpy, **settings):
    props = bpy.context.scene.greenflux.daylight
    props.use_daylight = True
    for key, value in settings.items():
        setattr(props, key, value)
    return props


def test_sun_and_sky_are_traced_as_components_and_stored(blender):
    from greenflux.bridge.daylight import daylight_state
    from greenflux.panels.result_light import component_rows, sensor_rows

    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons, scene.greenflux.seed = 120_000, 11
    ground, _, _ = black_plane(bpy)
    sensor, _, _ = sensor_plane(bpy, n=4, size=2.0, z=0.5)
    lamp = light(bpy, location=(0.0, 0.0, 2.0))
    lamp.data.greenflux.power_mode, lamp.data.greenflux.power_w = "RADIANT", 50.0
    props = daylight(bpy, latitude_deg=52.0, longitude_deg=5.0, month=6, day=21, hour=13, minute=30,
                     utc_offset_h=2.0, sky_model="cie_type_12", north_deg=20.0)
    state = daylight_state(props)
    assert state.sun_up and props.problem == ""
    assert props.computed_zenith_deg == pytest.approx(state.zenith_deg, abs=1e-4)  # stored for the panel
    assert props.computed_dni_w_m2 == pytest.approx(state.dni_w_m2, rel=1e-6)
    assert bpy.ops.greenflux.trace() == {"FINISHED"}

    document = json.loads(scene.greenflux.result_json)
    assert {c: v["lamps"] for c, v in document["components"].items()} == {
        "direct": ["sun"], "diffuse": ["sky"], "lamps": ["Lamp"]}
    entry = document["objects"]["Ground"]
    np.testing.assert_allclose(sum(c["absorbed_w"] for c in entry["components"].values()), entry["absorbed_w"],
                               rtol=1e-9)
    np.testing.assert_allclose(document["components"]["lamps"]["emitted_w"], 50.0, rtol=1e-9)
    mesh = ground.data
    split = sum(face_attribute(mesh, f"greenflux_absorbed_{c}") for c in ("direct", "diffuse", "lamps"))
    np.testing.assert_allclose(split, face_attribute(mesh, "greenflux_absorbed"), rtol=2e-5, atol=1e-9)
    for c in ("direct", "diffuse", "lamps"):
        assert face_attribute(mesh, f"greenflux_ppfd_absorbed_{c}").min() >= 0.0
        assert face_attribute(sensor.data, f"greenflux_ppfd_{c}").shape == (16,)

    readings = document["sensors"]["Sensor"]["components"]
    cos_z = math.cos(math.radians(state.zenith_deg))
    grid = scene_settings(scene).wavelengths
    for component, irradiance_w_m2, spd in (("direct", state.dni_w_m2 * cos_z, daylight_spectrum("astm_g173_direct")),
                                            ("diffuse", state.dhi_w_m2, daylight_spectrum("astm_g173_diffuse"))):
        # the traced model: the spectrum's share per bucket times each bucket's photons per joule
        # (flat within a bucket); from the continuous spectrum it differs by 2.6e-6 (direct) and
        # 1.3e-5 (diffuse) here
        modelled = irradiance_w_m2 * float(grid.bucket_integrals(spd) / spd.integral() @ par_weights_umol_per_j(grid))
        assert modelled == pytest.approx(irradiance_w_m2 * ppf_per_watt_umol_j(spd), rel=1e-4)
        got = readings[component]
        # shadow rays leave no noise in an unshaded beam: their float32 floor (gpu/sensor_direct.py) counts
        tolerance = 5.0 * got["ppfd_stderr_umol_m2_s"] + RELATIVE_FLOOR * modelled
        assert abs(got["ppfd_umol_m2_s"] - modelled) < tolerance, (component, got, modelled)
    # the results panel shows the split for the active object and per sensor
    rows = dict(component_rows(scene.greenflux.result_json, "Ground"))
    assert set(rows) == {"Direct (sun)", "Diffuse (sky)", "Lamps"} and rows["Lamps"].endswith("%)")
    (name, sensor_figures), = sensor_rows(scene.greenflux.result_json, 16.0)
    assert name == "Sensor" and "PPFD direct (sun)" in dict(sensor_figures)


def test_sun_direction_and_irradiance_given(blender):
    import datetime

    bpy = blender
    black_plane(bpy)
    props = daylight(bpy, latitude_deg=40.0, longitude_deg=-105.0, month=3, day=20, hour=10, minute=0,
                     time_reference="ZONE", time_zone="America/Denver", irradiance_source="GIVEN",
                     dni_w_m2=700.0, dhi_w_m2=90.0, north_deg=90.0, sky_model="cie_overcast",
                     sun_spectrum="cie_d65")
    exp = export(bpy)
    sun, sky = exp.scene.lamps
    assert isinstance(sun, SunLamp) and isinstance(sky, SkyLamp) and (sun.name, sky.name) == ("sun", "sky")
    when = datetime.datetime(2025, 3, 20, 10, 0)
    position = solar_position(40.0, -105.0, when, tz="America/Denver")
    np.testing.assert_allclose(sun.direction, -sun_direction_scene(position, 90.0), atol=1e-9)
    assert sun.irradiance == 700.0 and sky.diffuse_horizontal_irradiance == 90.0
    assert sky.model == "cie_overcast" and sky.north_deg == 90.0
    assert sun.spectrum.name == daylight_spectrum("cie_d65").name
    assert exp.components == {"direct": ["sun"], "diffuse": ["sky"]}
    assert props.computed_dni_w_m2 == pytest.approx(700.0)


def test_at_night_only_the_lamps_remain(blender):
    from greenflux.bridge.export import ExportError

    bpy = blender
    black_plane(bpy)
    daylight(bpy, month=12, day=21, hour=1)
    with pytest.raises(ExportError, match="no lights with power.*'daylight'"):
        export(bpy)
    light(bpy).data.energy = 10.0
    exp = export(bpy)
    assert [lamp.name for lamp in exp.scene.lamps] == ["Lamp"] and exp.components is None
    assert any("below the horizon" in w for w in exp.warnings), exp.warnings


@pytest.mark.parametrize("spoil, message", [
    (lambda bpy: setattr(bpy.context.scene.greenflux.daylight, "month", 2) or
     setattr(bpy.context.scene.greenflux.daylight, "day", 30), "the date 2025-02-30 does not exist"),
    (lambda bpy: setattr(bpy.context.scene.greenflux.daylight, "time_reference", "ZONE") or
     setattr(bpy.context.scene.greenflux.daylight, "time_zone", "Mars/Olympus_Mons"), "Mars/Olympus_Mons"),
    (lambda bpy: light(bpy, "sun"), "light 'sun' has the name GreenFlux gives the daylight sun"),
], ids=["no such date", "unknown time zone", "a light named sun"])
def test_bad_daylight_settings_stop_the_trace_by_name(blender, spoil, message):
    bpy = blender
    bpy.context.scene.greenflux.photons = 10_000
    black_plane(bpy)
    daylight(bpy)
    spoil(bpy)
    with pytest.raises(RuntimeError, match=message):
        bpy.ops.greenflux.trace()
    assert bpy.context.scene.greenflux.result_json == ""
    if "light" not in message:
        assert message in bpy.context.scene.greenflux.daylight.problem  # the panel says so too
