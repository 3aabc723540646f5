"""`python -m greenflux table1`: the GPUFlux paper's shader test (its Figures 12-13 and Table 1).

A soybean leaf (the PROSPECT-D preset ``soybean``) divides a closed black enclosure
(:func:`greenflux.scenes.paper.shader_test_scene`: square boxes stand in for the paper's two
cylinders, which changes no photon's fate); a 1000 W spot at the bottom of the lower half, 5°
half-angle, points up at the leaf. The leaf absorbs A = 1 - R - T of the light reaching it, the
black lower half absorbs what it reflects, the upper half what it transmits.

How each figure is measured, and why it is exact (not an estimate of something nearby):

- reaching the leaf: the lamp's emitted power per bucket (``ledger_spectral["emitted"]``). The
  cone is 79 mm in radius at the leaf, well inside it, and nothing stands between lamp and leaf,
  so every photon's first hit is the leaf (tests/gpu/test_table1.py traces a black leaf: the halves
  then absorb exactly 0 W).
- absorbed: the leaf's own tally.
- reflected, transmitted: the lower and upper halves' absorption. Black (R = T = 0) takes a
  photon's whole power in one deposit and the leaf is the only other surface, so every path is
  lamp → leaf → black wall: the lower half's integer tally is the sum of the power the leaf sent
  down, bit for bit, and the upward beam never enters it. (A one-sided sensor just below the leaf,
  facing up, reads the same bit for bit; see the sensor tests in tests/gpu/test_table1.py.)

The leaf's input R and T are the bucket means of its Material on the side the spot lights
(:meth:`Material.bucket_optics`), as the tracer uses them. Wavelengths: 400-800 nm in the paper's
5 nm buckets (the paper: 380-780 nm). PROSPECT-D's coefficients start at 400 nm, so this range
needs no extension into the UV (which would be an assumption: R and T held at their 400 nm values).
Lamps: the paper's case a (constant spectrum) and case b (simulated sunlight, here ASTM G173-03
global tilt), each 1000 W within 400-800 nm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .. import Spectrum, trace
from ..core.plant.action_spectra import mccree_rqe
from ..core.daylight.daylight_spectra import daylight_spectrum
from ..core.optics.leaf_presets import leaf_preset
from ..core.results.result import TraceResult
from ..scenes.paper import shader_test_scene
from .report import machine_line, table

WAVELENGTHS = (400, 800, 5)
POWER_W = 1000.0
QUANTITIES = ("absorbed", "reflected", "transmitted")
TALLY_OF = {"absorbed": "shader", "reflected": "lower", "transmitted": "upper"}
# The GPU holds the optics in float32 and rounds each deposit to an integer unit: a relative
# floor under the error where the batch error is ~0 (the leaf's expected-value absorption).
OPTICS_REL_TOL = 1e-6
FAMILY_ALPHA = 1e-3  # family-wise false-alarm rate of the per-bucket |z| bound
BATCHES = 32
# GPUFlux (GroIMP), Table 1, 1 M rays: simulated / original. Case b divides the sunlight run by the
# constant-spectrum original, so it mixes the change of lamp into the ratio.
PAPER_RATIOS = {
    "a": {"absorbed": 0.995, "reflected": 0.992, "transmitted": 0.981, "McCree-weighted absorbed": 0.994},
    "b": {"absorbed": 1.058, "reflected": 0.895, "transmitted": 0.876, "McCree-weighted absorbed": 1.070},
}


def soybean_leaf():
    """The soybean PROSPECT-D leaf, its own 400-2500 nm range only (no UV extension)."""
    return leaf_preset("soybean").material("soybean leaf", extend_below_400_nm=False)


def lamp_cases(grid=WAVELENGTHS) -> dict:
    """Case key → (description, lamp Spectrum or None for equal energy), defined on the grid's
    range only, so the lamp's 1000 W all fall into traced buckets."""
    lo, hi = float(grid[0]), float(grid[1])
    sun = daylight_spectrum("astm_g173_global")
    w = sun.wavelengths_nm
    nm = np.union1d([lo, hi], w[(w > lo) & (w < hi)])
    return {"a": ("constant spectrum", None),
            "b": ("sunlight, ASTM G173-03 global", Spectrum(nm, sun(nm), name="ASTM G173-03 global"))}


def bonferroni_z(n_tests: int, batches: int, alpha: float = FAMILY_ALPHA) -> float:
    """|z| bound that n_tests z-scores stay below together with probability >= 1 - alpha (Bonferroni).
    A batch-means error has ``batches`` - 1 degrees of freedom, so z follows Student's t, not the normal."""
    return float(stats.t.isf(alpha / (2 * n_tests), batches - 1))


def lit_side_optics(scene, grid, leaf_name="shader"):
    """(R, T) per bucket of the leaf's side that faces the scene's first lamp."""
    mesh = scene.mesh(leaf_name)
    t = mesh.vertices[mesh.faces[0]]
    normal = np.cross(t[1] - t[0], t[2] - t[0])
    front = np.dot(normal, scene.lamps[0].direction) < 0.0  # light travels against the front normal
    optics = mesh.material.bucket_optics(grid)
    return (optics[:, 0], optics[:, 1]) if front else (optics[:, 2], optics[:, 3])


@dataclass(frozen=True)
class ShaderTest:
    """One traced shader test: measured and input spectra (W per bucket) and their ratios."""

    result: TraceResult
    reaching_w: np.ndarray      # (buckets,) light reaching the leaf, W
    input_fraction: dict        # quantity → (buckets,) leaf's A, R or T (lit side)

    def measured_w(self, quantity):
        return self.result.absorbed(TALLY_OF[quantity])

    def measured_stderr_w(self, quantity):
        return self.result.stderr(TALLY_OF[quantity])

    def input_w(self, quantity):
        return self.reaching_w * self.input_fraction[quantity]

    def fraction(self, quantity):
        """Measured fraction of the light reaching the leaf, per bucket."""
        return self.measured_w(quantity) / self.reaching_w

    def fraction_stderr(self, quantity):
        """1σ of :meth:`fraction`. "full": the light reaching the leaf is exact. "sampled": it is the
        run's own count, and the tally's error, which includes that count's noise, overstates it."""
        return self.measured_stderr_w(quantity) / self.reaching_w

    def z(self, quantity):
        """Per-bucket (measured - input) / error, with the float32 floor OPTICS_REL_TOL."""
        f, truth = self.fraction(quantity), self.input_fraction[quantity]
        return (f - truth) / np.sqrt(self.fraction_stderr(quantity) ** 2 + (OPTICS_REL_TOL * truth) ** 2 + 1e-300)

    def integral_w(self, quantity):
        return self.result.total(TALLY_OF[quantity])

    def integral_stderr_w(self, quantity):
        return self.result.total_stderr(TALLY_OF[quantity])

    def input_integral_w(self, quantity):
        return float(self.input_w(quantity).sum())

    def ratio(self, quantity):
        """Simulated / input integral, as the paper's Table 1."""
        return self.integral_w(quantity) / self.input_integral_w(quantity)

    def ratio_stderr(self, quantity):
        return self.integral_stderr_w(quantity) / self.input_integral_w(quantity)

    def mccree_absorbed(self):
        """(input W, simulated W, 1σ bound W) of the absorbed spectrum weighted by McCree's RQE
        (field, at bucket centres): the paper's "corrected absorption". The error is the fully
        correlated bound Σ w σ, as buckets of one photon are correlated."""
        w = mccree_rqe()(self.result.grid.centres_nm)
        return (float(w @ self.input_w("absorbed")), float(w @ self.measured_w("absorbed")),
                float(w @ self.measured_stderr_w("absorbed")))


def measure(photons=10**6, spectrum=None, seed=1, spectral="full", batches=BATCHES, leaf=None) -> ShaderTest:
    """Trace the shader test with ``leaf`` (default the soybean leaf) under a 1000 W spot of
    ``spectrum`` (None: equal energy) and return its :class:`ShaderTest`."""
    scene = shader_test_scene(leaf or soybean_leaf(), power_w=POWER_W, spectrum=spectrum)
    res = trace(scene, photons=photons, seed=seed, wavelengths=WAVELENGTHS, spectral=spectral, batches=batches)
    r, t = lit_side_optics(scene, res.grid)
    return ShaderTest(res, res.ledger_spectral["emitted"].copy(),
                      {"absorbed": 1.0 - r - t, "reflected": r, "transmitted": t})


def case_table(test: ShaderTest, case: str) -> str:
    """The paper's Table 1 layout for one lamp case, with per-bucket max |z| and the paper's ratios.
    In "full" mode one reflect-or-transmit choice reweights every bucket of a photon alike, so the
    buckets' R and T errors move together and max |z| stays near the integral's |z|."""
    paper = PAPER_RATIOS[case]
    rows = []
    for q in QUANTITIES:
        rows.append([q, f"{test.input_integral_w(q):.4f}", f"{test.integral_w(q):.4f}",
                     f"{test.integral_stderr_w(q):.2g}", f"{test.ratio(q):.5f}", f"{test.ratio_stderr(q):.2g}",
                     f"{np.abs(test.z(q)).max():.2f}", f"{paper[q]:.3f}"])
    m_in, m_sim, m_err = test.mccree_absorbed()
    name = "McCree-weighted absorbed"
    rows.append([name, f"{m_in:.4f}", f"{m_sim:.4f}", f"≤ {m_err:.2g}", f"{m_sim / m_in:.5f}",
                 f"≤ {m_err / m_in:.2g}", "-", f"{paper[name]:.3f}"])
    head = ["", "input W", "simulated W", "± 1σ W", "ratio", "± 1σ", "max |z| per bucket", "paper ratio"]
    return table(head, rows)


def spectra_table(test: ShaderTest) -> str:
    """Per bucket: light reaching the leaf, input and measured A, R, T fractions, and z."""
    rows = []
    for i, nm in enumerate(test.result.grid.centres_nm):
        row = [f"{nm:.1f}", f"{test.reaching_w[i]:.4f}"]
        for q in QUANTITIES:
            row += [f"{test.input_fraction[q][i]:.5f}", f"{test.fraction(q)[i]:.5f}", f"{test.z(q)[i]:+.2f}"]
        rows.append(row)
    head = ["nm", "reaching W"] + [f"{q[0].upper()} {s}" for q in QUANTITIES for s in ("input", "sim", "z")]
    return table(head, rows)


def run(photons=(10**6,), spectral="full", spectra=False, seed=1) -> str:
    """Table 1 for both lamp cases at each photon count in ``photons``; ``spectra`` adds the
    per-bucket spectra."""
    measure(photons=2000, spectral=spectral)  # compile + JIT warm-up, not timed
    n_buckets = len(soybean_leaf().bucket_optics(WAVELENGTHS))
    bound = bonferroni_z(len(QUANTITIES) * n_buckets, BATCHES)
    out, device = [], None
    for case, (description, spectrum) in lamp_cases().items():
        for n in photons:
            test = measure(photons=n, spectrum=spectrum, seed=seed, spectral=spectral)
            res = test.result
            device = device or machine_line(res)
            out.append(f"case {case}: {description}, {n:.3g} photons, spectral {res.spectral_strategy}, "
                       f"traced in {res.timings['trace_s']:.2f} s; ledger: emitted {res.ledger['emitted']:.4f} W, "
                       f"escaped {res.ledger['escaped']:.3g} W, residual {res.ledger_residual():.1e}\n"
                       + case_table(test, case))
            if spectra:
                out.append(spectra_table(test))
    head = (f"GPUFlux shader test (Figs. 12-13, Table 1): soybean PROSPECT-D leaf, {POWER_W:g} W spot, "
            f"{WAVELENGTHS[0]}-{WAVELENGTHS[1]} nm at {WAVELENGTHS[2]} nm ({n_buckets} buckets)\n{device}\n"
            "input: the leaf's bucket-mean A, R, T × the light reaching it; simulated: leaf, lower and upper "
            "tallies; paper ratio: GPUFlux at 1 M rays (its case b is divided by the constant-spectrum "
            f"original)\nper-bucket |z| bound (Bonferroni, family-wise alpha {FAMILY_ALPHA:g} over "
            f"{len(QUANTITIES)} × {n_buckets} buckets, Student t with {BATCHES - 1} dof): {bound:.2f}")
    return "\n\n".join([head] + out)
