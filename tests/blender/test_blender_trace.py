"""The Trace Light operator in real (headless) Blender: analytic per-face results, save/reload, bad
input that leaves the .blend unharmed, false colour and the cancel path.

The analytic scene: an isotropic point lamp of 100 W (intensity I = 100/4π W/sr) over a black plane
of 8 × 8 quads. Every photon reaching the plane is absorbed at its first hit, so a quad absorbs
I·Ω, Ω its solid angle seen from the lamp (exact: core.geometry.triangles.triangle_solid_angle_sr), and the
count of photons it absorbs is binomial: the chi-square test uses that exact variance.
"""

import json
import re

import numpy as np
import pytest
from scipy import stats

from blender_helpers import add_object as _add_object, face_attribute as _face_attribute, \
    grid_mesh as _grid_mesh, polygon_areas as _polygon_areas
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.core.spectra.units import umol_per_joule

LAMP_AT = (0.3, -0.2, 2.0)
POWER_W = 100.0
PHOTONS = 200_000
GREENFLUX_ATTRIBUTES = ("greenflux_absorbed", "greenflux_absorbed_stderr", "greenflux_absorbed_density",
                        "greenflux_ppfd_absorbed", "greenflux_false_colour")


def _black_plane(bpy, name="Ground"):
    mesh, vertices, faces = _grid_mesh(bpy, name)
    black = bpy.data.materials.new("black")
    black.greenflux.reflectance = 0.0
    black.greenflux.transmittance = 0.0
    mesh.materials.append(black)
    obj = _add_object(bpy, name, mesh)
    obj.greenflux.measure = "FACE"
    return obj, vertices, faces


def _point_light(bpy, name="Lamp", power_w=POWER_W, spectrum_file=None):
    light = bpy.data.lights.new(name, "POINT")
    light.greenflux.power_mode = "RADIANT"
    light.greenflux.power_w = power_w
    if spectrum_file is not None:
        light.greenflux.spectrum_source = "FILE"
        light.greenflux.spectrum_file = str(spectrum_file)
    obj = _add_object(bpy, name, light)
    obj.location = LAMP_AT
    return obj


def _blue_lamp_csv(tmp_path):
    """Flat from 350 to 450 nm, zero outside: half its power is PAR (400-450 nm), at a mean of
    425 nm (photons per joule are linear in wavelength)."""
    path = tmp_path / "blue_lamp.csv"
    path.write_text("# relative spectral power\nwavelength_nm,value\n350,1\n450,1\n")
    return path


def _traced_scene(bpy, tmp_path):
    scene = bpy.context.scene
    scene.greenflux.photons = PHOTONS
    scene.greenflux.seed = 7
    # plain Monte Carlo emission: the test below compares with the exact binomial variance
    scene.greenflux.stratified = False
    plane, vertices, faces = _black_plane(bpy)
    _point_light(bpy, spectrum_file=_blue_lamp_csv(tmp_path))
    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    return scene, plane, vertices, faces


def _no_greenflux_attributes(bpy):
    for mesh in bpy.data.meshes:
        left = [a.name for a in mesh.attributes if a.name.startswith("greenflux")]
        assert not left, f"mesh {mesh.name!r} kept {left}"


def _no_greenflux_data(bpy):
    _no_greenflux_attributes(bpy)
    for scene in bpy.data.scenes:
        assert scene.greenflux.result_json == ""
    assert [o.name for o in bpy.data.objects if "greenflux_chart" in o] == []
    assert [i.name for i in bpy.data.images if i.name.startswith("GreenFlux chart")] == []


def test_point_lamp_over_black_plane_gives_intensity_times_solid_angle(blender, tmp_path):
    bpy = blender
    scene, plane, vertices, faces = _traced_scene(bpy, tmp_path)
    mesh = plane.data
    absorbed = _face_attribute(mesh, "greenflux_absorbed")
    stderr = _face_attribute(mesh, "greenflux_absorbed_stderr")

    quads = vertices[faces]  # (64, 4, 3); a planar quad's solid angle is that of either triangulation
    omega = (triangle_solid_angle_sr(quads[:, [0, 1, 2]], LAMP_AT) + triangle_solid_angle_sr(quads[:, [0, 2, 3]], LAMP_AT))
    expected = POWER_W / (4 * np.pi) * omega
    z = (absorbed - expected) / stderr
    assert np.all(np.abs(z) < 4.5), f"worst |z| = {np.abs(z).max():.2f}"

    # Exact binomial error: every photon carries POWER_W / PHOTONS and is absorbed where it lands.
    p = omega / (4 * np.pi)
    sigma = POWER_W / PHOTONS * np.sqrt(PHOTONS * p * (1 - p))
    chi2 = float(np.sum(((absorbed - expected) / sigma) ** 2))
    dof = len(faces)
    assert stats.chi2.sf(chi2, dof) > 1e-4 and stats.chi2.cdf(chi2, dof) > 1e-4, f"chi2 = {chi2:.1f} for {dof} dof"
    # The reported (batch-means) errors estimate that variance: over 64 faces with 15 dof each,
    # their mean square lies within ±25 % of the exact one with overwhelming probability.
    assert 0.75 < np.mean(stderr ** 2) / np.mean(sigma ** 2) < 1.25

    document = json.loads(scene.greenflux.result_json)
    entry = document["objects"]["Ground"]
    assert entry["object_name"] == "Ground" and entry["is_instance"] is False
    # float32 attributes (Blender has no float64 ones) against the float64 JSON
    np.testing.assert_allclose(absorbed.sum(), entry["absorbed_w"], rtol=1e-6)
    np.testing.assert_allclose(sum(entry["spectrum_w"]), entry["absorbed_w"], rtol=1e-9)
    np.testing.assert_allclose(document["ledger"]["absorbed"], entry["absorbed_w"], rtol=1e-9)
    np.testing.assert_allclose(document["ledger"]["emitted"], POWER_W, rtol=1e-9)
    assert len(entry["spectrum_stderr_w"]) == len(document["wavelengths_nm"]) == len(entry["spectrum_w"])
    assert document["photons"] == PHOTONS and document["partial"] is False and not scene.greenflux.result_partial
    assert document["settings"]["seed"] == 7 and isinstance(document["device"], str) and "trace_s" in document["timings"]

    density = _face_attribute(mesh, "greenflux_absorbed_density")
    area = _polygon_areas(mesh)
    np.testing.assert_allclose(density, absorbed / area, rtol=1e-6)
    ppfd = _face_attribute(mesh, "greenflux_ppfd_absorbed")
    np.testing.assert_allclose(ppfd, density * 0.5 * float(umol_per_joule(425.0)), rtol=1e-5)
    # Net assimilation per polygon from its absorbed YPF (default leaf parameters), and the
    # object's area-weighted mean in the JSON.
    from greenflux.core.plant.photosynthesis import assimilation_umol_co2_m2_s
    from greenflux.core.plant.plant_figures_buckets import ypf_from_buckets
    from greenflux.core.spectra.spectrum import SpectralGrid
    edges = np.array(document["bucket_edges_nm"])
    grid = SpectralGrid(edges[0], edges[-1], edges[1] - edges[0])
    ypf = np.array([ypf_from_buckets(grid, _face_spectrum) for _face_spectrum in
                    np.outer(absorbed / area, np.array(entry["spectrum_w"]) / entry["absorbed_w"])])
    assimilation = _face_attribute(mesh, "greenflux_assimilation")
    np.testing.assert_allclose(assimilation, assimilation_umol_co2_m2_s(ypf), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(entry["assimilation_umol_co2_m2_s"], np.sum(assimilation * area) / area.sum(),
                               rtol=1e-5)


def test_results_survive_save_and_reload(blender, tmp_path):
    bpy = blender
    scene, plane, _, _ = _traced_scene(bpy, tmp_path)
    assert bpy.ops.greenflux.show_attribute() == {"FINISHED"}
    before = {name: _face_attribute(plane.data, name) for name in GREENFLUX_ATTRIBUTES[:4]}
    text = scene.greenflux.result_json
    path = tmp_path / "traced.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    _no_greenflux_data(bpy)
    bpy.ops.wm.open_mainfile(filepath=str(path))
    mesh = bpy.data.objects["Ground"].data
    for name, values in before.items():
        np.testing.assert_array_equal(_face_attribute(mesh, name), values)
    assert bpy.context.scene.greenflux.result_json == text
    assert mesh.color_attributes.active_color_name == "greenflux_false_colour"


def test_false_colour_maps_the_range_through_viridis(blender, tmp_path):
    import matplotlib

    bpy = blender
    scene, plane, _, _ = _traced_scene(bpy, tmp_path)
    scene.greenflux.display_attribute = "greenflux_absorbed_density"
    assert bpy.ops.greenflux.show_attribute() == {"FINISHED"}
    mesh = plane.data
    colour = mesh.color_attributes["greenflux_false_colour"]
    assert (colour.domain, colour.data_type) == ("CORNER", "BYTE_COLOR")
    assert mesh.color_attributes.active_color_name == "greenflux_false_colour"
    rgba = np.empty(len(mesh.loops) * 4, dtype=np.float32)
    colour.data.foreach_get("color_srgb", rgba)
    rgba = rgba.reshape(len(mesh.polygons), 4, 4)  # quads: four corners each, in face order
    density = _face_attribute(mesh, "greenflux_absorbed_density")
    lo, hi = density.min(), density.max()
    expected = matplotlib.colormaps["viridis"]((density - lo) / (hi - lo))
    np.testing.assert_allclose(rgba, np.repeat(expected[:, None, :], 4, axis=1), atol=1.5 / 255)
    legend = json.loads(scene.greenflux.result_json)["blender"]["legend"]
    assert legend["attribute"] == "greenflux_absorbed_density" and legend["units"] == "W/m²"
    np.testing.assert_allclose((legend["lo"], legend["hi"]), (lo, hi), rtol=1e-6)
    viewports = [s for a in bpy.context.screen.areas for s in a.spaces if s.type == "VIEW_3D"]
    assert viewports and all(s.shading.color_type == "VERTEX" for s in viewports)


def test_clear_results_removes_attributes_and_json(blender, tmp_path):
    bpy = blender
    _traced_scene(bpy, tmp_path)
    assert bpy.ops.greenflux.show_attribute() == {"FINISHED"}
    assert bpy.ops.greenflux.clear_results() == {"FINISHED"}
    _no_greenflux_data(bpy)
    assert not bpy.ops.greenflux.show_attribute.poll()


def _empty_mesh(bpy, tmp_path):
    _add_object(bpy, "Nothing", bpy.data.meshes.new("Nothing"))
    return "Nothing"


def _missing_lamp_file(bpy, tmp_path):
    bpy.data.objects["Lamp"].data.greenflux.spectrum_source = "FILE"
    bpy.data.objects["Lamp"].data.greenflux.spectrum_file = str(tmp_path / "no_such_lamp.csv")
    return "no_such_lamp.csv"


def _malformed_material_csv(bpy, tmp_path):
    path = tmp_path / "broken_leaf.csv"
    path.write_text("wavelength_nm,value\n400,0.1\n500,zero point two\n")
    settings = bpy.data.materials["black"].greenflux
    settings.source = "FILE"
    settings.reflectance_file = str(path)
    return "broken_leaf.csv"


def _zero_power_lamp(bpy, tmp_path):
    bpy.data.objects["Lamp"].data.greenflux.power_w = 0.0
    return "Lamp"


@pytest.mark.parametrize("spoil", [_empty_mesh, _missing_lamp_file, _malformed_material_csv, _zero_power_lamp],
                         ids=["empty mesh", "missing spectrum file", "malformed CSV", "zero-power lamp"])
def test_bad_input_is_reported_by_name_and_leaves_the_blend_unharmed(blender, tmp_path, spoil):
    bpy = blender
    bpy.context.scene.greenflux.photons = 10_000
    _black_plane(bpy)
    _point_light(bpy)
    culprit = spoil(bpy, tmp_path)
    with pytest.raises(RuntimeError) as failure:  # background bpy.ops: an ERROR report + CANCELLED
        bpy.ops.greenflux.trace()
    assert culprit in str(failure.value)
    _no_greenflux_data(bpy)


def test_cancelled_run_frees_the_gpu_and_writes_nothing(blender, tmp_path):
    """The modal operator's Esc path is ``TraceRun.cancel`` plus ``end_progress``: both run here
    on real objects (a background session still has a window manager and a workspace)."""
    from greenflux.operators.trace import TraceRun, begin_progress, end_progress

    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons = PHOTONS
    _black_plane(bpy)
    _point_light(bpy)
    run = TraceRun(bpy.context.evaluated_depsgraph_get(), scene)
    timer = begin_progress(bpy.context)
    run.step(budget_s=0.0)  # exactly one batch
    assert run.job.batches_done == 1 and not run.done
    assert re.fullmatch(r"GreenFlux: \d+ % · error – · ETA [\d.]+ (s|min)", run.status_text()), run.status_text()
    run.step(budget_s=0.0)
    assert re.fullmatch(r"GreenFlux: \d+ % · error [\d.]+ % · ETA [\d.]+ (s|min)", run.status_text()), run.status_text()
    bpy.context.workspace.status_text_set(run.status_text())
    run.cancel()
    end_progress(bpy.context, timer)
    assert run.job.tracer.released  # TraceJob.release() dropped every GPU buffer
    _no_greenflux_data(bpy)
    run.cancel()  # a second cancel (Blender's own cancel after Esc) is harmless


def test_trace_operator_polls_and_show_needs_a_result(blender):
    from greenflux.operators.trace import GREENFLUX_OT_trace

    bpy = blender
    assert bpy.ops.greenflux.trace.poll()
    assert bpy.ops.greenflux.clear_results.poll()
    assert not bpy.ops.greenflux.show_attribute.poll()
    GREENFLUX_OT_trace._running = True  # what invoke() sets while a modal trace runs
    try:
        assert not bpy.ops.greenflux.trace.poll()
    finally:
        GREENFLUX_OT_trace._running = False


def test_a_background_trace_prints_progress_lines(blender, monkeypatch, capsys):
    """Background mode (as `blender --background` and the PyPI bpy run): progress lines on stdout
    (issue 14: a 22 s trace printed nothing), here one after every batch."""
    from greenflux.operators import trace as trace_operator
    bpy = blender
    assert bpy.app.background
    monkeypatch.setattr(trace_operator, "PROGRESS_EVERY_S", 0.0)
    monkeypatch.setattr(trace_operator, "BATCH_BUDGET_S", 0.0)  # one batch per step
    bpy.context.scene.greenflux.photons = 200_000
    bpy.context.scene.greenflux.batches = 8
    _black_plane(bpy)
    _point_light(bpy)
    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    lines = [line for line in capsys.readouterr().out.splitlines() if line.startswith("GreenFlux: ")]
    assert lines, "no progress line"
    assert all(re.fullmatch(r"GreenFlux: \d+ % · error (\S+ %|–) · ETA \S+( s| min)?", line) for line in lines), lines
    percents = [int(line.split()[1]) for line in lines]
    assert percents == sorted(percents) and percents[-1] < 100 and len(lines) == 7  # 8 batches, the last silent


def test_invoke_in_background_runs_to_completion(blender):
    bpy = blender
    bpy.context.scene.greenflux.photons = 10_000
    _black_plane(bpy)
    _point_light(bpy)
    assert bpy.ops.greenflux.trace("INVOKE_DEFAULT") == {"FINISHED"}
    assert "Ground" in json.loads(bpy.context.scene.greenflux.result_json)["objects"]


def test_per_face_results_that_do_not_fit_the_mesh_are_kept_as_totals_with_a_warning(blender):
    """A modifier that changes the topology, and an instance: per-face figures cannot go onto the
    original mesh, so only their JSON entries are written, with a warning naming each."""
    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons = 20_000
    plane, _, _ = _black_plane(bpy)
    plane.modifiers.new("Subdivide", "SUBSURF").levels = 1
    leaf_mesh, _, _ = _grid_mesh(bpy, "Leaf", n=2, size=0.5)
    leaf = bpy.data.objects.new("Leaf", leaf_mesh)
    leaf.greenflux.measure = "FACE"
    plants = bpy.data.collections.new("Plants")  # not in the scene: seen only through the instancer
    plants.objects.link(leaf)
    instancer = _add_object(bpy, "Bench", None)
    instancer.instance_type, instancer.instance_collection = "COLLECTION", plants
    instancer.location = (0.0, 0.0, 0.5)
    _point_light(bpy)
    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    document = json.loads(scene.greenflux.result_json)
    assert set(document["objects"]) == {"Ground", "Bench/Leaf#0"}
    assert document["objects"]["Bench/Leaf#0"]["is_instance"] is True
    assert document["objects"]["Bench/Leaf#0"]["object_name"] == "Leaf"
    assert document["objects"]["Bench/Leaf#0"]["absorbed_w"] > 0.0
    for name in ("'Ground'", "'Bench/Leaf#0'"):  # the write-back's warnings, in the Blender addition
        assert any(name in w and "not written" in w for w in document["blender"]["warnings"]), document["blender"]
    assert document["blender"]["meshes"] == {}
    _no_greenflux_attributes(bpy)


def test_the_last_trace_estimates_the_next_and_a_long_one_asks_first(blender, monkeypatch):
    """After a trace the stored result holds its GPU and host memory and its speed; the Trace
    operator asks before a trace that speed projects above a few minutes (invoke_confirm; a
    background session, which has no window, never asks), and a running trace that turns out
    long says so once."""
    from greenflux.operators import trace as trace_operator

    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons = 10_000
    _black_plane(bpy)
    _point_light(bpy)
    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    document = json.loads(scene.greenflux.result_json)
    gpu, host = document["memory_bytes"]["gpu"], document["memory_bytes"]["host"]
    assert gpu["total"] > 0 and host["total"] > 0
    assert host["statistics"] > 0 and gpu["face_tallies"] == 64 * 8
    # A last trace of 10 000 photons in 100 s (100 photons/s): 10^4 photons ≈ 100 s, no question;
    # 10^6 ≈ 2.8 h asks, a target-error run "up to", a 60 s time limit does not ask.
    document["timings"]["trace_s"] = 100.0
    scene.greenflux.result_json = json.dumps(document)
    assert trace_operator.long_trace_question(scene) is None
    assert bpy.ops.greenflux.trace.get_rna_type().properties["asked"].is_hidden  # set by invoke before asking
    scene.greenflux.photons = 1_000_000
    question = trace_operator.long_trace_question(scene)
    assert question.startswith("≈ 2.78 h at the last trace's 1e+02 photons/s (rough). Trace anyway?")
    scene.greenflux.use_target_error = True
    assert trace_operator.long_trace_question(scene).startswith("up to 2.78 h")
    scene.greenflux.time_limit_s = 60.0
    assert trace_operator.long_trace_question(scene) is None
    # The running trace's own notice, once (any projection is "long" with the threshold at 0 s).
    monkeypatch.setattr(trace_operator, "LONG_TRACE_S", 0.0)
    scene.greenflux.use_target_error, scene.greenflux.time_limit_s, scene.greenflux.photons = False, 0.0, PHOTONS
    run = trace_operator.TraceRun(bpy.context.evaluated_depsgraph_get(), scene)
    try:
        assert run.long_trace_notice() is None  # nothing measured yet
        run.step(budget_s=0.0)
        notice = run.long_trace_notice()
        assert re.match(r"GreenFlux: this trace is projected to take about [\d.]+ (s|min) at the speed measured; "
                        r"Esc cancels", notice), notice
        run.step(budget_s=0.0)
        assert run.long_trace_notice() is None
    finally:
        run.cancel()
