"""The bench's limits on the work one input may ask for, in one place.

A file a person wrote (a scenario, a device or patient file, a binding, a DBC) or a command-line
option must never make the bench hang, fill the disk or run out of memory. Each limit below is
checked where the input is read, and going over it is an input error (exit 2) that names the
file, the line and the limit. The README's "Limits and errors" section lists the same numbers.
"""

from __future__ import annotations

#: simulated seconds one scenario run may take (its ``timeout_s``); ``bench run --max-sim-s``
#: raises it for one run. The CAN log grows by about 1 MB per simulated second.
MAX_SIM_S = 600.0
#: combinations one scenario file's ``parametrize`` may expand to
MAX_COMBINATIONS = 256
#: bytes of one YAML file (scenario, device, patient, binding) or DBC
MAX_FILE_BYTES = 1_000_000
#: nesting levels of mappings and lists in one YAML document
MAX_DEPTH = 32
#: YAML aliases (``*name``) in one document
MAX_ALIASES = 64
#: values (mappings, lists and scalars) of one YAML document, aliases expanded
MAX_NODES = 100_000
#: characters of a scenario name (the id adds its parameters; file names are bounded apart)
MAX_NAME_CHARS = 200

__all__ = [
    "MAX_ALIASES",
    "MAX_COMBINATIONS",
    "MAX_DEPTH",
    "MAX_FILE_BYTES",
    "MAX_NAME_CHARS",
    "MAX_NODES",
    "MAX_SIM_S",
]
