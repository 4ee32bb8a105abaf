"""Hardware-in-the-loop test bench for a prone crawling spine-rehabilitation trainer."""

from bench import _compiled

_compiled.guard()  # before any module of the compiled hot path is imported

from bench.errors import BenchError  # noqa: E402

__all__ = ["BenchError", "__version__"]
__version__ = "0.1.0"
