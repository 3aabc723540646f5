"""The paper's virtual goniophotometer: a black sphere around a photometric lamp recovers its
candela, with an MSE that falls as 1/N and face errors that match the reported standard errors."""

import numpy as np

from greenflux.benchmarks.goniophotometer import measure
from test_photometric_lamp import asymmetric_photometry


def test_mse_falls_as_one_over_n(gl):
    counts = (25_000, 100_000, 400_000)
    rows, peak, res = measure(asymmetric_photometry(), counts, seed=3, subdivisions=3)
    n = np.array([r[0] for r in rows], dtype=float)
    mse = np.array([r[1] for r in rows])
    slope = np.polyfit(np.log(n), np.log(mse), 1)[0]
    # ~640 lit faces: each MSE has a relative spread of about sqrt(2/640) = 6 %, so the fitted
    # slope over 1.2 decades has a standard error near 0.04; 0.15 is about 4 of them.
    assert abs(slope + 1.0) < 0.15, slope
    # The face errors are what the trace reports: with batch-means errors from B batches each
    # z is Student-t with B-1 degrees of freedom, so z² has mean ν/(ν-2) and variance
    # 2ν²(ν-1)/((ν-2)²(ν-4)); the mean over the lit faces must lie within 4 of its standard errors.
    lit = int(np.sum(res.total_stderr("goniophotometer", per_face=True) > 0))
    nu = res.settings.batches - 1
    mean = nu / (nu - 2)
    sd = np.sqrt(2 * nu**2 * (nu - 1) / ((nu - 2) ** 2 * (nu - 4)) / lit)
    for *_, z2 in rows:
        assert abs(z2 - mean) < 4 * sd, (z2, mean, sd)
    assert rows[-1][2] < 0.03 * peak  # 400k photons: RMS within 3 % of the peak candela
