"""Lamps (where photons start), their output in data-sheet units, photometry (IES, EULUMDAT, candela tables) and the lamp library."""
