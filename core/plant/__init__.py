"""Plant-facing figures: PAR, PPFD, YPF, R:FR, PSS, DLI, action spectra and photosynthesis."""
