"""Sweep files (TOML), the registry of scene builders they may name, and the results table."""
