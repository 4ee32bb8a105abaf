"""One exception root for the bench, with a subclass per phase.

Every message names what is at fault: a file and line, a CAN message and signal, or an axis.
"""

from __future__ import annotations


class BenchError(Exception):
    """Root of every error the bench raises on purpose."""


class InputError(BenchError):
    """A file the user wrote (device, patient, scenario, binding) is invalid.

    ``path`` and ``line`` (1-based, or None) say where; ``key`` is the dotted key path at fault.
    """

    def __init__(
        self, message: str, path: str | None = None, line: int | None = None, key: str | None = None
    ) -> None:
        self.path = path
        self.line = line
        self.key = key
        self.detail = message
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        what = f"{key}: " if key else ""
        super().__init__(f"{where}{what}{message}")


class DeviceError(InputError):
    """The device description or a patient file is invalid or missing."""


class ScenarioError(InputError):
    """A scenario file is invalid."""


class PlantError(BenchError):
    """The simulated machine could not be built or stepped."""


class BusError(BenchError):
    """A CAN bus could not be opened, or a frame could not be encoded or decoded."""


class BenchTimeout(BenchError):
    """Something expected on the bus or in the plant did not happen in time."""
