"""``sil:PATH``: a C firmware built as a shared library with ``bench_fw.h``, stepped in lockstep.

(The loader is being written; until then only the include directory is here.)
"""

from __future__ import annotations

from pathlib import Path

from bench.firmware.api import Firmware, FirmwareContext, FirmwareError


def include_dir() -> Path:
    """The directory that holds ``bench_fw.h``."""
    return Path(__file__).resolve().parent / "include"


def make_sil(arg: str, ctx: FirmwareContext) -> Firmware:
    raise FirmwareError(f"firmware 'sil:{arg}': the sil loader is not built yet")
