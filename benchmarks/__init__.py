"""Benchmarks and accuracy-cost studies (`make bench`): timings live here, never in unit tests."""
