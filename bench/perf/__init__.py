"""Benchmark commands: ``bench perf NAME`` runs ``bench.perf.NAME.main`` and prints figures."""
