"""Sun and sky: solar position (NREL SPA), solar time, clear-sky irradiance (Bird), sky radiance, daylight spectra, and the sun and sky lamps."""
