"""The PDF report (core/results/report_pdf.py) of a real small trace: it exists, has its
sections and pages, and the figures it prints are the result's (text read back with pypdf)."""

import re

import numpy as np
import pytest
from pypdf import PdfReader

import greenflux as gf
from greenflux.core.results.report_files import write_reports
from greenflux.core.results.report_pdf import lamp_schedule
from greenflux.core.results.result_document import result_document
from greenflux.scenes.primitives import grid_plane


@pytest.fixture(scope="module")
def traced(gl_context):
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh("floor", v, f, gf.Material("grey", reflectance=0.3), per_face=True)
    lv, lf = grid_plane(0.6, 0.6, 1, 1, z_m=0.5)
    scene.add_mesh("leaf", lv, lf, gf.Material("leaf", reflectance=0.1, transmittance=0.1))
    scene.add_sensor("bench", *gf.sensor_grid(2.0, 1.0, 4, 2, height_m=0.8))
    scene.add_sensor("aisle", *gf.sensor_grid(1.0, 1.0, 2, 2, height_m=0.3, centre=(1.2, 1.2)))
    for i, x in enumerate((-0.5, 0.5), start=1):
        scene.add_lamp(gf.SpotLamp((x, 0.0, 2.0), (0, 0, -1), 50.0, power=40.0, name=f"LED spot {i}"))
    with gl_context:
        result = gf.trace(scene, photons=40_000, seed=3, wavelengths=(400, 800, 10), batches=8)
    return scene, result


def test_the_report_has_its_pages_and_the_results_figures(traced, tmp_path):
    scene, result = traced
    document = result_document(result, [(n, n, False) for n in result.objects], charts=False,
                               warnings=["object 'floor' has no material: traced as grey"])
    paths = write_reports(tmp_path, result, document, report={"scene": scene, "photoperiod_h": 14.0,
                                                               "source": "test scene"})
    reader = PdfReader(paths["report"])
    pages = [page.extract_text() for page in reader.pages]
    assert len(pages) == 1 + 2 + 1 + 1  # summary, a page per sensor, lamps, spectra
    text = "\n".join(pages)
    for section in ("GreenFlux lighting report", "Light model and run", "Energy ledger", "Checklist",
                    "bench: PPFD per cell", "aisle: PPFD per cell", "Lamp schedule", "Absorbed spectra"):
        assert section in text, section
    assert "object 'floor' has no material" in pages[0] and "test scene" in pages[0]
    assert f"{result.photons:,}" in pages[0] and f"{result.ledger['emitted']:.6g} W" in pages[0]
    for page, name in zip(pages[1:3], ("bench", "aisle")):
        cells = np.asarray(result.ppfd(name))
        mean, se = float(result.ppfd(name, per_face=False)), float(result.ppfd_stderr(name, per_face=False))
        u_avg, u_max = result.uniformity(name)
        for shown in (f"{mean:.4g} ± {se:.2g}", f"{cells.min():.4g} / {cells.max():.4g}",
                      f"min/avg {u_avg:.3f}, min/max {u_max:.3f}", f"{mean * 14 * 3600e-6:.3g} mol",
                      f"{float(result.ypf(name, per_face=False)):.4g}", "14 h photoperiod"):
            assert shown.replace(" ", "") in page.replace(" ", ""), (name, shown)
    (group,) = lamp_schedule(scene, result.grid)  # two equal spots: one row of two
    assert group["count"] == 2 and group["name"] == "LED spot"
    # equal energy over the traced 400-800 nm: 3/4 of it is PAR, at a mean wavelength of 550 nm
    h, c, n_a = 6.62607015e-34, 299792458.0, 6.02214076e23
    assert group["ppf_umol_s"] == pytest.approx(0.75 * group["radiant_w"] * 550e-9 / (h * c) / n_a * 1e6, rel=1e-9)
    assert re.search(r"2\s*×\s*LED spot", pages[3]) and f"PPF {group['ppf_umol_s']:.4g}" in pages[3]
    for name in result.objects:
        assert f"{result.total(name):.4g} ± {result.total_stderr(name):.2g} W" in pages[4]
