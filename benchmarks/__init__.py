"""Benchmark scripts: they print tables; nothing here asserts a time."""
