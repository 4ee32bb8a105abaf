"""The firmware under test: one interface, picked by a spec string from one registry.

from bench.firmware import make_firmware, FirmwareContext
fw = make_firmware("sil:build/libtrainer_fw.so", ctx)   # or reference, faulty:KIND, ...
"""

from __future__ import annotations

from bench.firmware.api import (
    FEATURES,
    Firmware,
    FirmwareContext,
    FirmwareDied,
    FirmwareError,
    FirmwareFactory,
)
from bench.firmware.registry import (
    DEFAULT,
    KINDS,
    firmware_names,
    is_lockstep,
    make_firmware,
    parse_spec,
    spec_problem,
)

__all__ = [
    "DEFAULT",
    "FEATURES",
    "KINDS",
    "Firmware",
    "FirmwareContext",
    "FirmwareDied",
    "FirmwareError",
    "FirmwareFactory",
    "firmware_names",
    "is_lockstep",
    "make_firmware",
    "parse_spec",
    "spec_problem",
]
