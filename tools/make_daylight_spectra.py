"""Write the bundled daylight spectra, presets/lamps/daylight/*.csv, from pvlib and colour-science.

    .venv/bin/python tools/make_daylight_spectra.py      # rewrites the CSV files

ASTM G173-03 comes from ``pvlib.spectrum.get_reference_spectra()`` (pvlib ships NREL's tables of
the standard) and CIE D65 from ``colour.SDS_ILLUMINANTS['D65']``. Each file states its standard,
conditions, unit, integral and the package and version it came from. The add-on only reads the
files (core/daylight/daylight_spectra.py); pvlib is a test and tool dependency, never a run-time one.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from scipy.integrate import trapezoid

from greenflux.core.daylight.daylight_spectra import DAYLIGHT_DIR
from greenflux.core.spectra.spectrum import Spectrum
from greenflux.core.spectra.spectrum_io import write_spectrum_csv

with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    import colour
    import pvlib

ROOT = Path(__file__).resolve().parent.parent
G173_STANDARD = ("Standard: ASTM G173-03 (reapproved 2012), Standard Tables for Reference Solar "
                 "Spectral Irradiances: Direct Normal and Hemispherical on 37 deg Tilted Surface")
G173_CONDITIONS = (
    "Conditions (Gueymard, Myers & Emery 2002, Solar Energy 73: 443-467): SMARTS2 v2.9.2, US\n"
    "Standard Atmosphere 1976, rural aerosol, aerosol optical depth 0.084 at 500 nm,\n"
    "precipitable water 1.42 cm, ozone 0.34 atm-cm, air mass 1.5 (sun zenith 48.2 deg), surface\n"
    "tilted 37 deg towards the sun (incidence about 11 deg), light-soil ground albedo.")
G173_SOURCE = (f"Source: pvlib {pvlib.__version__}, pvlib.spectrum.get_reference_spectra("
               "standard='ASTM G173-03') (pvlib/data/ASTMG173.csv, NREL's tables of the standard)")
G173_UNIT = ("Units: wavelength_nm in nm (280-4000 nm in steps of 0.5 to 5 nm); value = spectral "
             "irradiance in W m^-2 nm^-1")
TOOL = "Written by tools/make_daylight_spectra.py; do not edit by hand."

G173_PARTS = {
    "extraterrestrial": "ASTM G173-03 extraterrestrial spectral irradiance at 1 AU (top of the "
                        "atmosphere; standard integral 1348.0 W m^-2)",
    "global": "ASTM G173-03 global tilt: hemispherical spectral irradiance on the 37 deg "
              "tilted surface (standard integral 1000.4 W m^-2)",
    "direct": "ASTM G173-03 direct normal + circumsolar spectral irradiance (5.8 deg field of "
              "view; standard integral 900.1 W m^-2)",
}
DIFFUSE_NOTE = (
    "ASTM G173-03 diffuse, derived here as global tilt minus direct normal, clipped at 0.\n"
    "This is an approximation, not a table of the standard: the direct part on the tilted plane\n"
    "is DNI cos(about 11 deg) = 0.98 DNI, so the difference under-counts the tilted-plane diffuse\n"
    "by about 2 % of DNI (about 17 W m^-2 of some 117); it is diffuse on a 37 deg plane facing\n"
    "the sun (sky plus ground-reflected light), without the circumsolar sky within 2.9 deg of the\n"
    "sun (counted as direct). {n_clipped} samples where direct > global, all at {first_nm:g} nm\n"
    "and above where the diffuse light is negligible (by at most {worst:.3g} W m^-2 nm^-1),\n"
    "are set to 0. Use it for its spectral shape.")


def g173_files():
    table = pvlib.spectrum.get_reference_spectra(standard="ASTM G173-03")
    w = table.index.to_numpy(dtype=np.float64)
    files = {}
    for part, title in G173_PARTS.items():
        v = table[part].to_numpy(dtype=np.float64)
        files[f"astm_g173_{part}"] = (w, v, "\n".join([
            title, G173_STANDARD, G173_CONDITIONS, G173_UNIT, _integral_line(w, v), G173_SOURCE,
            TOOL]))
    difference = table["global"].to_numpy() - table["direct"].to_numpy()
    diffuse = np.clip(difference, 0.0, None)
    clipped = difference < 0
    note = DIFFUSE_NOTE.format(n_clipped=int(np.sum(clipped)), first_nm=float(w[clipped][0]),
                               worst=float(-difference.min()))
    files["astm_g173_diffuse"] = (w, diffuse, "\n".join([
        note, G173_STANDARD, G173_CONDITIONS, G173_UNIT, _integral_line(w, diffuse),
        G173_SOURCE, TOOL]))
    return files


def d65_file():
    sd = colour.SDS_ILLUMINANTS["D65"]
    w, v = np.asarray(sd.wavelengths, dtype=np.float64), np.asarray(sd.values, dtype=np.float64)
    header = "\n".join([
        "CIE standard illuminant D65 (average daylight, correlated colour temperature about "
        "6504 K), relative spectral power distribution",
        "Standard: CIE standard illuminant D65, ISO 11664-2:2007 / CIE S 014-2/E:2006",
        f"Units: wavelength_nm in nm ({w[0]:g}-{w[-1]:g} nm, 5 nm steps); value = relative "
        "spectral power, 100 at 560 nm (dimensionless)",
        f"Source: colour-science {colour.__version__}, colour.SDS_ILLUMINANTS['D65']",
        TOOL])
    return {"cie_d65": (w, v, header)}


def _integral_line(w, v):
    return f"Integral over {w[0]:g}-{w[-1]:g} nm (trapezoid): {trapezoid(v, w):.2f} W m^-2"


def main():
    DAYLIGHT_DIR.mkdir(parents=True, exist_ok=True)
    for name, (w, v, header) in {**g173_files(), **d65_file()}.items():
        path = DAYLIGHT_DIR / f"{name}.csv"
        write_spectrum_csv(path, Spectrum(w, v, name=name), header=header)
        print(f"wrote {path.relative_to(ROOT)} ({w.size} samples)")


if __name__ == "__main__":
    main()
