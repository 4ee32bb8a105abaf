"""The node enums are the DBC's value tables, word for word."""

from __future__ import annotations

import re

import pytest

from bench.canbus import default_codec
from bench.nodes.codes import DBC_TABLES


def _words(name: str) -> str:
    return re.sub(r"(?<!^)(?=[A-Z])", "_", name).upper().replace("E_STOP", "ESTOP")


@pytest.mark.parametrize("enum_cls", list(DBC_TABLES), ids=lambda e: e.__name__)
def test_enum_matches_dbc_value_table(enum_cls: type) -> None:
    msg, sig = DBC_TABLES[enum_cls]
    choices = default_codec().spec(msg).signals[sig].choices
    assert choices is not None, f"{msg}.{sig} has no value table"
    ours = {int(m): m.name.replace("_", "") for m in enum_cls}  # type: ignore[attr-defined]
    theirs = {k: v.upper() for k, v in choices.items()}
    assert ours == theirs, f"{enum_cls.__name__} != {msg}.{sig}"
