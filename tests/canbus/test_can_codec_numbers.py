"""Numbers of other types than float go through the codec as they do in plain Python."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from bench.canbus import default_codec

MSG = "LeftHandleX_Status"
VALUES: dict[str, Any] = {"State": 5, "Position": 0.5, "Velocity": 0.01, "FaultCode": 0}


@pytest.mark.parametrize("kind", [np.float64, np.float32, np.int64, str])
def test_numpy_scalars_and_numeric_strings_encode_as_their_float(kind: Any) -> None:
    codec = default_codec()
    given = {k: kind(v) for k, v in VALUES.items()}
    as_float = {k: float(v) for k, v in given.items()}
    assert codec.encode(MSG, given, 3) == codec.encode(MSG, as_float, 3)
    assert codec.clip(MSG, given) == codec.clip(MSG, as_float)


def test_a_value_that_is_no_number_is_refused() -> None:
    with pytest.raises(ValueError, match="far"):
        default_codec().encode(MSG, {"Position": "far"}, 0)
