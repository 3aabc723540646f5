"""Leaf optics of a material's settings, and their chart (bpy-free).

``material.greenflux.source`` LEAF takes a leaf of the library (core.optics.leaf_presets), PROSPECT the
seven PROSPECT-D traits set on the material (``prospect_n`` ... ``prospect_cm``; Féret et al.
2017, core.optics.prospect). Both are extended below 400 nm with the 400 nm values (as the leaf library's
materials are), so that a trace from 300 nm does not see a black leaf in the UV. The chart shows
reflectance, transmittance and absorptance over 300-1000 nm with the PAR band marked.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.errors import InputError
from ..core.optics.leaf_presets import leaf_preset
from ..core.optics.prospect import ProspectParameters, prospect_d

PROSPECT_TRAITS = tuple(f"prospect_{name}" for name in ProspectParameters().as_dict())
CHART_RANGE_NM = (300.0, 1000.0)


def prospect_parameters(props) -> dict:
    """The material's PROSPECT-D traits as prospect_d keywords (n, cab, car, anth, cbrown, cw, cm)."""
    return {name[len("prospect_"):]: float(f"{getattr(props, name):.7g}") for name in PROSPECT_TRAITS}


def leaf_optics(props, owner):
    """LeafOptics (core.optics.prospect) of a LEAF or PROSPECT material; InputError naming ``owner``."""
    try:
        if props.source == "LEAF":
            if not props.leaf_preset:
                raise InputError("uses a leaf preset but none is chosen")
            return leaf_preset(props.leaf_preset).optics(extend_below_400_nm=True)
        return prospect_d(**prospect_parameters(props), extend_below_400_nm=True)
    except InputError as exc:
        raise InputError(f"{owner}: {exc}") from None


def optics_title(props) -> str:
    if props.source == "LEAF":
        return f"Leaf preset {props.leaf_preset}"
    p = prospect_parameters(props)
    return "PROSPECT-D  " + ", ".join(f"{k} {v:g}" for k, v in p.items())


def write_optics_chart(path, optics, title) -> Path:
    """A PNG of R, T and A = 1 - R - T over CHART_RANGE_NM (PAR band shaded)."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    nm = optics.wavelengths
    shown = (nm >= CHART_RANGE_NM[0]) & (nm <= CHART_RANGE_NM[1])
    figure = Figure(figsize=(6.4, 3.6), dpi=100)
    axes = figure.add_subplot()
    axes.axvspan(400.0, 700.0, color="0.93", label="PAR")
    for values, label, colour in ((optics.reflectance, "reflectance", "tab:green"),
                                  (optics.transmittance, "transmittance", "tab:orange"),
                                  (optics.absorptance, "absorptance", "tab:gray")):
        axes.plot(nm[shown], np.asarray(values)[shown], label=label, color=colour)
    axes.set(xlim=CHART_RANGE_NM, ylim=(0.0, 1.0), xlabel="wavelength (nm)", ylabel="fraction")
    axes.set_title(title, fontsize=9)
    axes.legend(loc="upper left", fontsize=8)
    figure.tight_layout()
    figure.savefig(path)
    return Path(path)
