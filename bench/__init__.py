"""Hardware-in-the-loop test bench for a prone crawling spine-rehabilitation trainer."""

from bench.errors import BenchError

__all__ = ["BenchError", "__version__"]
__version__ = "0.1.0"
