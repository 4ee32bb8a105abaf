"""Write ``bench/protocol/enums.py`` from the value tables (``VAL_``) of the shipped DBC.

The DBC is the only home of the protocol's enumerated values; the enums are generated from it so
that code reads them as words and type checkers (and mypyc) see them as classes.

    python -m bench.protocol.generate           # rewrite enums.py
    python -m bench.protocol.generate --check   # exit 1 when enums.py and the DBC disagree

Member names are the value descriptions split at each lower-to-upper case step and upper-cased
(``EStopLatched`` -> ``ESTOP_LATCHED``, ``PassiveSync`` -> ``PASSIVE_SYNC``, ``E2E`` -> ``E2E``).
Where several messages carry a table (every drive's ``Setpoint.Command``), they must agree.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

#: enum name -> (doc, the (message, signal) pairs whose value table it is; the first is named)
TABLES: dict[str, tuple[str, tuple[tuple[str, str], ...]]] = {
    "State": (
        "The controller's session state (``Controller_State.State``).",
        (("Controller_State", "State"),),
    ),
    "Mode": (
        "Training modes (``Hmi_SessionCommand.Mode``, ``Controller_State.Mode``).",
        (("Hmi_SessionCommand", "Mode"), ("Controller_State", "Mode")),
    ),
    "Command": (
        "HMI session commands (``Hmi_SessionCommand.Command``, echoed in the reply).",
        (("Hmi_SessionCommand", "Command"), ("Controller_CommandReply", "Command")),
    ),
    "Reject": (
        "Why the controller refused a command (``Controller_CommandReply.Reason``).",
        (("Controller_CommandReply", "Reason"),),
    ),
    "FaultCode": (
        "The controller's fault (``Controller_State.FaultCode``).",
        (("Controller_State", "FaultCode"),),
    ),
    "DriveCommand": (
        "Servo setpoint ``Command``: the CiA 402 controlword commands.",
        tuple(
            (f"{d}_Setpoint", "Command")
            for d in (
                "LeftHandleX",
                "LeftHandleZ",
                "LeftHandlePhi",
                "RightHandleX",
                "RightHandleZ",
                "RightHandlePhi",
            )
        ),
    ),
    "DriveState": (
        "Servo status ``State``: the CiA 402 statusword states.",
        tuple(
            (f"{d}_Status", "State")
            for d in (
                "LeftHandleX",
                "LeftHandleZ",
                "LeftHandlePhi",
                "RightHandleX",
                "RightHandleZ",
                "RightHandlePhi",
            )
        ),
    ),
    "NodeFault": (
        "Drive and stepper fault codes (``*_Status.FaultCode``).",
        (
            *(
                (f"{d}_Status", "FaultCode")
                for d in (
                    "LeftHandleX",
                    "LeftHandleZ",
                    "LeftHandlePhi",
                    "RightHandleX",
                    "RightHandleZ",
                    "RightHandlePhi",
                )
            ),
            ("TailStepper_Status", "FaultCode"),
        ),
    ),
    "NodeState": (
        "Heartbeat ``NodeState`` (CANopen NMT style).",
        (("LeftHandleX_Heartbeat", "NodeState"), ("Controller_Heartbeat", "NodeState")),
    ),
    "StepperCommand": ("``TailStepper_Command.Command``.", (("TailStepper_Command", "Command"),)),
    "StepperState": ("``TailStepper_Status.State``.", (("TailStepper_Status", "State"),)),
    "SetupCommand": ("``Setup_Command.Command``.", (("Setup_Command", "Command"),)),
    "SetupState": ("``Setup_Status.State``.", (("Setup_Status", "State"),)),
    "ForceStatus": (
        "Handle force sensor ``Status``.",
        (("LeftHandleForce", "Status"), ("RightHandleForce", "Status")),
    ),
    "SafetyState": ("``Safety_Status.SafetyState``.", (("Safety_Status", "SafetyState"),)),
    "SafetyReason": ("``Safety_Status.Reason``.", (("Safety_Status", "Reason"),)),
}

OUT = Path(__file__).resolve().parent / "enums.py"


def member_name(description: str) -> str:
    """``EStopLatched`` -> ``ESTOP_LATCHED`` (split only where a lower-case letter precedes)."""
    name = re.sub(r"(?<=[a-z])(?=[A-Z])", "_", description.strip()).upper()
    name = re.sub(r"\W+", "_", name)
    if not name or name[0].isdigit():
        raise ValueError(f"value description {description!r} is no Python name")
    return name


def tables(dbc_path: Path | None = None) -> dict[str, dict[int, str]]:
    """Enum name -> {value: member name}, checked to agree across the messages that share it."""
    from bench.canbus.codec import Codec

    codec = Codec(dbc_path) if dbc_path is not None else Codec()
    out: dict[str, dict[int, str]] = {}
    for enum_name, (_, pairs) in TABLES.items():
        seen: dict[int, str] | None = None
        for message, signal in pairs:
            choices = codec.spec(message).signals[signal].choices
            if not choices:
                raise ValueError(f"{message}.{signal} has no value table (VAL_) for {enum_name}")
            table = {int(k): member_name(v) for k, v in sorted(choices.items())}
            if seen is not None and table != seen:
                first = f"{pairs[0][0]}.{pairs[0][1]}"
                raise ValueError(f"{message}.{signal} differs from {first} ({enum_name})")
            seen = table
        assert seen is not None
        out[enum_name] = seen
    return out


def render(dbc_path: Path | None = None) -> str:
    lines = [
        '"""The protocol\'s enumerated values: the value tables of ``assets/trainer.dbc``.',
        "",
        "Generated by ``python -m bench.protocol.generate`` from the DBC; do not edit (a test",
        "fails when this file and the DBC disagree).",
        '"""',
        "",
        "from __future__ import annotations",
        "",
        "import enum",
        "",
    ]
    for enum_name, table in tables(dbc_path).items():
        doc, pairs = TABLES[enum_name]
        lines += ["", f"class {enum_name}(enum.IntEnum):", f'    """{doc}"""', ""]
        lines += [f"    {name} = {value}" for value, name in table.items()]
        lines.append("")
    lines += [
        "",
        "#: each enum's (message, signal) in the DBC",
        "DBC_TABLES: dict[type[enum.IntEnum], tuple[str, str]] = {",
    ]
    lines += [f'    {n}: ("{TABLES[n][1][0][0]}", "{TABLES[n][1][0][1]}"),' for n in TABLES]
    lines += ["}", "", "__all__ = ["]
    lines += [f'    "{n}",' for n in sorted([*TABLES, "DBC_TABLES"])]
    lines += ["]", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    from bench.generated import main as generated_main

    return generated_main(
        argv,
        "python -m bench.protocol.generate",
        __doc__,
        lambda: {OUT: render()},
        "the DBC's value tables",
    )


if __name__ == "__main__":
    sys.exit(main())
