"""Report files (results.json, results.csv, spectrum charts) of a real small trace; bpy-free."""

import csv
import json

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.results.report_files import chart_file_names, write_reports
from greenflux.core.results.result_document import FORMAT_VERSION, result_document
from greenflux.scenes.primitives import grid_plane

NAMES = ("Plant/leaf #1", "plant/leaf #1", "CON", "Blätter")


@pytest.fixture(scope="module")
def small_result(gl_context):
    """Four objects with awkward names: a black plane and three non-grey leaves above it."""
    nm = np.array([400.0, 550.0, 700.0])
    leaf = gf.Material("leaf", reflectance=gf.Spectrum(nm, [0.05, 0.2, 0.1]), transmittance=0.05)
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh(NAMES[0], v, f, gf.Material("black", reflectance=0.0), per_face=True)
    for i, name in enumerate(NAMES[1:], start=1):
        lv, lf = grid_plane(0.5, 0.5, 1, 1, z_m=0.3 * i, centre=(0.6 * i - 1.2, 0.0))
        scene.add_mesh(name, lv, lf, leaf)
    scene.add_lamp(gf.PointLamp((0.0, 0.0, 2.0), power=100.0))
    with gl_context:
        result = gf.trace(scene, photons=40_000, seed=5, wavelengths=(400, 700, 10), batches=4)
    objects = [(n, n.split("/")[0], i == 1) for i, n in enumerate(NAMES)]
    return result, objects


def test_json_holds_every_figure_with_its_error(small_result, tmp_path):
    result, objects = small_result
    document = result_document(result, objects, source={"blend_file": "x.blend"})
    paths = write_reports(tmp_path, result, document)
    doc = json.loads(paths["json"].read_text(encoding="utf-8"))
    assert doc == document  # results.json is the document, word for word
    assert doc["format"] == "greenflux-results" and doc["format_version"] == FORMAT_VERSION == 2
    assert set(doc["objects"]) == set(NAMES)
    for name, object_name, is_instance in objects:
        entry = doc["objects"][name]
        assert entry["absorbed_w"] == result.total(name)  # float64 survives JSON exactly
        assert entry["absorbed_stderr_w"] == result.total_stderr(name)
        assert entry["spectrum_w"] == result.absorbed(name).tolist()
        assert entry["spectrum_stderr_w"] == result.stderr(name).tolist()
        assert (entry["object_name"], entry["is_instance"]) == (object_name, is_instance)
        assert (tmp_path / entry["chart"]).is_file()
        assert entry["absorbed_par_umol_s"] == result.ppf_umol_s(name)
        assert entry["absorbed_par_umol_s_stderr"] == result.ppf_umol_s(name, stderr=True)
        assert entry["per_face"] is (name == NAMES[0])
    assert doc["wavelengths_nm"] == result.wavelengths.tolist()
    assert len(doc["bucket_edges_nm"]) == len(doc["wavelengths_nm"]) + 1 == 31
    assert doc["ledger"] == result.ledger and doc["ledger_stderr"] == result.ledger_stderr
    assert doc["settings"]["photons"] == 40_000 and doc["settings"]["seed"] == 5
    assert doc["settings"]["wavelengths_nm"] == {"start": 400.0, "end": 700.0, "width": 10.0}
    assert doc["photons"] == 40_000 and doc["partial"] is False
    assert doc["timings"]["trace_s"] > 0 and isinstance(doc["device"], str)
    assert doc["memory_bytes"]["gpu"]["total"] > 0 and doc["memory_bytes"]["host"]["total"] > 0
    assert doc["target"]["target_error"] is None and doc["stop_reason"] == "photons"
    assert doc["source"] == {"blend_file": "x.blend"}
    # The spectrum is not grey: the report keeps its shape.
    assert np.ptp(doc["objects"][NAMES[1]]["spectrum_w"]) > 0


def test_csv_has_a_row_per_object_and_a_column_per_bucket(small_result, tmp_path):
    result, objects = small_result
    paths = write_reports(tmp_path, result, result_document(result, objects, charts=False))
    with paths["csv"].open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header[:7] == ["name", "absorbed_w", "stderr_w", "ppf_absorbed_umol_s", "ppf_absorbed_stderr_umol_s",
                          "ypf_absorbed_umol_s", "ypf_absorbed_stderr_umol_s"]
    assert header[7] == "w_400-410nm" and header[-1] == "w_690-700nm" and len(header) == 7 + 30
    assert [r[0] for r in body] == list(NAMES)
    for row in body:
        name = row[0]
        assert float(row[1]) == result.total(name) and float(row[2]) == result.total_stderr(name)
        assert [float(x) for x in row[3:7]] == [result.ppf_umol_s(name), result.ppf_umol_s(name, stderr=True),
                                               result.ypf_umol_s(name), result.ypf_umol_s(name, stderr=True)]
        assert [float(x) for x in row[7:]] == result.absorbed(name).tolist()
    assert paths["charts"] == {} and not list(tmp_path.glob("*.png"))
    assert "sensor_csv" not in paths and not (tmp_path / "sensors.csv").exists()  # no sensors, no file


def test_sensor_csv_has_a_row_per_cell_with_photon_figures_and_errors(gl, tmp_path):
    """Two sensors under a spectral lamp: per cell PPFD, YPF, R:FR and PAR irradiance with their
    errors, and the irradiance per bucket, as the result gives them."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 2, 2)
    scene.add_mesh("floor", v, f, gf.Material("grey", reflectance=0.3))
    scene.add_sensor("bench", *gf.sensor_grid(2.0, 1.0, 4, 2, height_m=0.8))
    scene.add_sensor("meter", *gf.par_meter((0.5, 0.0, 0.5), radius_m=0.05))
    led = gf.Spectrum([400, 450, 500, 640, 660, 680, 720, 730, 740], [0, 1, 0, 0, 2, 0, 0, 0.5, 0])
    scene.add_lamp(gf.PointLamp((0.0, 0.0, 2.0), power=50.0, spectrum=led))
    result = gf.trace(scene, photons=30_000, seed=2, wavelengths=(400, 800, 20), batches=4)
    paths = write_reports(tmp_path, result, result_document(result, [("floor", "floor", False)], charts=False))
    with paths["sensor_csv"].open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [(r["sensor"], int(r["cell"])) for r in rows] == [("bench", i) for i in range(8)] + [
        ("meter", i) for i in range(len(result.ppfd("meter")))]
    for name in ("bench", "meter"):
        mine = [r for r in rows if r["sensor"] == name]
        for column, values in (("area_m2", result.sensor_areas_m2(name)), ("ppfd_umol_m2_s", result.ppfd(name)),
                               ("ppfd_stderr_umol_m2_s", result.ppfd_stderr(name)), ("ypf_umol_m2_s", result.ypf(name)),
                               ("ypf_stderr_umol_m2_s", result.ypf_stderr(name)), ("eppfd_umol_m2_s", result.eppfd(name)),
                               ("red_far_red", result.red_far_red(name)), ("par_w_m2", result.par_w_m2(name)),
                               ("par_stderr_w_m2", result.par_w_m2_stderr(name)),
                               ("illuminance_lx", result.illuminance_lx(name)),
                               ("illuminance_stderr_lx", result.illuminance_stderr_lx(name)),
                               ("irradiance_w_m2", result.irradiance_total(name)),
                               ("irradiance_stderr_w_m2", result.irradiance_total_stderr(name))):
            assert [float(r[column]) for r in mine] == list(values), column
        spectra = np.array([[float(r[c]) for c in rows[0] if c.startswith("w_m2_")] for r in mine])
        assert np.array_equal(spectra, result.irradiance(name))
    assert 0.0 < float(rows[0]["red_far_red"]) < np.inf and float(rows[0]["ppfd_umol_m2_s"]) > 0.0


def test_one_png_chart_per_object(small_result, tmp_path):
    from PIL import Image

    result, objects = small_result
    paths = write_reports(tmp_path, result, result_document(result, objects))
    assert set(paths["charts"]) == set(NAMES)
    files = {p.name for p in paths["charts"].values()}
    assert len({f.lower() for f in files}) == len(NAMES)  # distinct even on case-blind file systems
    for path in paths["charts"].values():
        assert path.parent == tmp_path
        with Image.open(path) as image:
            assert image.format == "PNG" and image.size[0] >= 400 and image.size[1] >= 200


@pytest.mark.parametrize("names", [
    ["a/b", "a_b", "a b", "A_B"], ["..", ".", ""], ["CON", "con.txt", "nul", "LPT1"], ["x" * 300, "x" * 301],
    ["Blätter", "Bl_tter", "葉"], ["results", "../../etc/passwd", "C:\\temp\\leaf", "a\0b"]])
def test_chart_file_names_are_safe_and_unique(names):
    files = chart_file_names(names)
    assert list(files) == names
    lowered = [f.lower() for f in files.values()]
    assert len(set(lowered)) == len(names)
    for f in files.values():
        stem = f[:-4]
        assert f.endswith(".png") and stem and len(f) <= 100
        assert all(c.isascii() and (c.isalnum() or c in "._-") for c in f), f
        assert not f.startswith(".") and stem.split(".")[0].upper() not in {"CON", "NUL", "LPT1"}


def test_readable_names_are_kept():
    assert chart_file_names(["Plant B1R1P1", "Floor"]) == {"Plant B1R1P1": "Plant_B1R1P1.png", "Floor": "Floor.png"}


def test_result_document_of_some_objects_has_no_nan(small_result):
    result, objects = small_result
    doc = result_document(result, objects[:1])
    assert list(doc["objects"]) == [NAMES[0]] and doc["sensors"] == {} and doc["components"] == {}
    assert doc["source"] is None and doc["warnings"] == []
    json.dumps(doc, allow_nan=False)
    # without a list of objects: every measured object of the result, as itself
    assert {n: e["object_name"] for n, e in result_document(result)["objects"].items()} == {n: n for n in NAMES}
