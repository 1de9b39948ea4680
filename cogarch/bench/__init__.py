"""Benchmarks: learning against reference controllers, and simulation speed."""
