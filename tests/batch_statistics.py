"""What honest batch-means errors imply for the z-scores of a trace: shared by the statistical tests.

With B batches, z = (estimate - truth) / reported error is Student-t with B - 1 degrees of freedom
(not normal): its bounds and the distribution of a sum of z² over independent figures follow.
"""

import numpy as np
from scipy import stats


def chi2_statistic(measured_w, stderr_w, expected_w):
    """Σ z² over the faces, z = (measured - expected) / reported standard error."""
    return float(np.sum(((measured_w - expected_w) / stderr_w) ** 2))


def chi2_bounds(faces, batches, alpha):
    """Two-sided acceptance interval of :func:`chi2_statistic` at level ``alpha`` for ``faces``
    faces with batch-means errors from ``batches`` batches. Each z is then Student-t with
    ν = batches - 1 (mean of z² ν/(ν-2), variance 2ν²(ν-1)/((ν-2)²(ν-4))); the sum over
    (nearly independent) faces is matched in mean and variance by a scaled chi-square
    c·χ²_d (Satterthwaite 1946) whose quantiles give the interval."""
    nu = batches - 1
    mean = faces * nu / (nu - 2)
    var = faces * 2 * nu**2 * (nu - 1) / ((nu - 2) ** 2 * (nu - 4))
    c, d = var / (2 * mean), 2 * mean**2 / var
    return c * stats.chi2.ppf(alpha / 2, d), c * stats.chi2.ppf(1 - alpha / 2, d)


def max_abs_z_bound(figures, batches, alpha):
    """The largest |z| among ``figures`` t-distributed z-scores (ν = batches - 1) stays below this
    with probability at least 1 - alpha (Bonferroni)."""
    return float(stats.t.isf(alpha / (2 * figures), batches - 1))
