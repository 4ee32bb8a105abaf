"""Shared by every test directory: puts tests/ on sys.path for helper modules such as
``firmware_process``."""

import os

# bench run's own runs go one after the other in the test process (and in the subprocesses the
# tests start) unless a test asks for -j: pytest-xdist already keeps the cores busy
os.environ.setdefault("BENCH_JOBS", "1")
