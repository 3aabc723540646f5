"""Spectra and the wavelength grid, spectrum files and named spectra, exact band integrals, photon and energy units."""
