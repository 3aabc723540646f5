"""The speed-accuracy study: its error-versus-photons curve follows 1/sqrt(N) within the stated
tolerance, the truncation sweep is paired (bias shrinks with depth to exactly zero), and the
report is written with its tables and plots."""

import numpy as np

from greenflux.benchmarks import study
from greenflux.core.trace_presets import TRACE_PRESETS, trace_preset
from greenflux.scenes.greenhouse import greenhouse_scene


def test_error_falls_as_one_over_sqrt_n_and_report_is_written(gl, tmp_path):
    scene = greenhouse_scene()
    rows, slope, ref = study.photon_sweep(scene, "greenhouse", (3000, 30000, 300000), 3 * 10**6, "sampled")
    assert abs(slope + 0.5) <= study.SLOPE_TOLERANCE, slope
    # The runs' own error bars agree with their error against the reference (within 35 %: the
    # RMS over 88 figures of one run scatters by about 8 %, the subtraction of the reference's own).
    for r in rows:
        assert 0.65 < r["error"] / r["reported"] < 1.35, r
    trunc = study.truncation_sweep(scene, 20000, "greenhouse")
    depth = [r for r in trunc if r["cut"] == "depth"]
    assert all(a["energy_cut"] >= b["energy_cut"] for a, b in zip(depth, depth[1:]))
    assert depth[0]["mean_bias"] < 0 and abs(depth[-1]["mean_bias"]) < 1e-6
    text = study._photon_section({"greenhouse": (rows, slope, ref)}) + study._truncation_section(trunc)
    assert "fitted slope" in text and "largest bias" in text and text.count("\n|") >= 2 + 3 + 2 + len(trunc)
    study._plot_photons({"greenhouse": (rows, slope, ref)}, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000


def test_trace_presets_are_valid_settings():
    from greenflux.core.settings import TraceSettings
    for name in TRACE_PRESETS:
        kw = trace_preset(name)
        s = TraceSettings.make(**kw)
        assert s.target_error == kw["target_error"] and s.progressive
    assert trace_preset("preview")["target_error"] > trace_preset("design")["target_error"] > \
        trace_preset("final")["target_error"]
    assert np.isclose(TraceSettings.make(**trace_preset("final")).wavelengths.width_nm, 2.0)
