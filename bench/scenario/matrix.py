"""The safety matrix: one scenario file per safety event and motion mode, from one template.

Every safety event (e-stop, heartbeat loss of the HMI and of each node kind, a drive fault on each
side, the force cap on each side, an end-to-end fault and a missing drive status on each side)
is injected in every motion mode (passive synchronous and alternating, lateral bend, active), so
a firmware that reacts in one mode or on one side only fails; the silenced nodes, faulted drives
and dropped status messages spread over the modes, so that each of them is injected somewhere.
The files are written, not typed, so they stay alike; ``scenarios/safety/`` is their home.

    python -m bench.scenario.matrix           # rewrite scenarios/safety/*.yaml
    python -m bench.scenario.matrix --check   # exit 1 when a file differs from its template
"""

from __future__ import annotations

import sys
from pathlib import Path

OUT = Path(__file__).resolve().parents[2] / "scenarios" / "safety"

#: mode -> (lines that start a session in it, a short name, seconds before the event: in
#: alternating mode the right arm first moves half a cycle, about 8 s, to its start pose)
SESSION_MODES: dict[str, tuple[list[str], str, float]] = {
    "sync": (["  - hmi: {command: start, mode: passive_sync, speed: 1.0}"], "passive synchronous",
             3.0),
    "alternating": (["  - hmi: {command: start, mode: passive_alternating, speed: 1.0}"],
                    "passive alternating", 10.0),
    "bend": (["  - hmi: {command: start, mode: lateral_bend, bend_deg: 10, hold_s: 5, "
              "repetitions: 1}"], "lateral bend", 3.0),
    "active": (["  - hmi: {command: start, mode: active, resistance: 0.3}",
                "  - effort: {side: both, force_N: [40, 0], for_s: 8, ramp_s: 0.5}"], "active",
               3.0),
}  # fmt: skip

_READY = ["  - hmi: {command: setup}", "  - wait: {until: ready, timeout_s: 30}"]
#: mode -> (the steps after ``setup: {}`` up to the event, where the event happens): the four
#: session modes, and the machine states around them in which the handles are enabled: SETUP's
#: approach move (the handles move to the crawl's start pose for about 4 s, the event comes 1.5
#: s into it) and ready (holding at the start pose, no session)
MODES: dict[str, tuple[list[str], str]] = {
    **{m: ([*_READY, *start, "  - expect: {state: running, within_ms: 100}",
            f"  - wait: {{for_s: {before_s:g}}}"], f"in {name} mode")
       for m, (start, name, before_s) in SESSION_MODES.items()},
    "approach": (["  - hmi: {command: setup}", "  - expect: {state: setup, within_ms: 100}",
                  "  - wait: {for_s: 1.5}"], "during the setup approach"),
    "ready": ([*_READY, "  - wait: {for_s: 1.0}"], "in ready, holding at the start pose"),
}  # fmt: skip
#: the events whose requirement applies while the machine moves only (REQ-SAFE-005, -006,
#: -008): not injected in ready, where the handles hold still
WHILE_MOVING = frozenset({"node_heartbeat", "status_loss", "force_cap"})


def per_mode(key: str, values: dict[str, str]) -> dict[str, list[str]]:
    """A parametrisation whose values differ by mode: spread over the four modes, every node,
    drive or status message is silenced, faulted or dropped somewhere (a firmware that watches
    only the X and Z drives, or only the right force sensor, fails), and every mode still has
    one of each side."""
    return {m: ["parametrize:", f"  {key}: [{v}]"] for m, v in values.items()}


#: event -> (title, what it proves, parametrize lines (or per mode), inject lines, expect lines,
#: checks)
EVENTS: dict[str, tuple[str, str, list[str] | dict[str, list[str]], list[str], list[str],
                        list[str]]] = {
    "estop": (
        "E-stop",
        "the e-stop disables every drive, latches estop_latched and stops the handles; RESET is "
        "refused while pressed; after release, RESET and SETUP a new session runs",
        [],
        ["  - inject: {estop: press}"],
        ["  - expect: {state: estop_latched, fault: estop, within_ms: 50}",
         "  - hmi: {command: reset}",
         "  - expect: {reject: estop_pressed, within_ms: 100, verifies: [REQ-SAFE-002]}",
         "  - wait: {for_s: 0.5}",
         "  - inject: {estop: release}",
         "  - wait: {for_s: 0.2}",
         "  - hmi: {command: reset}",
         "  - expect: {state: idle, fault: none, within_ms: 100, verifies: [REQ-SAFE-002]}",
         *("RESETUP",)],
        ["  - reaction: {event: estop}", "  - sessions: {min: 2}",
         "  - final_state: {state: ready, fault: none}"],
    ),
    "hmi_heartbeat": (
        "HMI heartbeat loss",
        "a silent console starts a controlled stop in time and ends in fault hmi_heartbeat; "
        "RESET once it is back returns to idle",
        [],
        ["  - inject: {heartbeat_loss: hmi, for_s: 1.0}"],
        ["  - expect: {state: fault, fault: hmi_heartbeat, within_ms: 2000}",
         "  - wait: {until: injections_ended, timeout_s: 2}",
         "  - wait: {for_s: 0.3}",
         "  - hmi: {command: reset}",
         "  - expect: {state: idle, fault: none, within_ms: 100}"],
        ["  - reaction: {event: heartbeat_loss}", "  - final_state: {state: idle, fault: none}"],
    ),
    "node_heartbeat": (
        "Node heartbeat loss",
        "a silent node of each kind (drive, stepper, setup actuators, force sensor, safety node) "
        "starts a controlled stop in time and ends in fault drive_heartbeat",
        per_mode("node", {
            "sync": "LeftHandleZ, RightHandlePhi, TailStepper, SetupActuators, LeftForceSensor, "
                    "SafetyNode",
            "alternating": "LeftHandleX, RightHandleZ, TailStepper, SetupActuators, "
                           "RightForceSensor, SafetyNode",
            "bend": "LeftHandlePhi, RightHandleX, TailStepper, SetupActuators, LeftForceSensor, "
                    "SafetyNode",
            "active": "LeftHandleZ, RightHandlePhi, TailStepper, SetupActuators, "
                      "RightForceSensor, SafetyNode",
            "approach": "RightHandleX, SetupActuators, LeftForceSensor",
        }),
        ['  - inject: {heartbeat_loss: "${node}", for_s: 1.0}'],
        ["  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}",
         "  - wait: {until: injections_ended, timeout_s: 2}",
         "  - wait: {for_s: 0.3}",
         "  - hmi: {command: reset}",
         "  - expect: {state: idle, fault: none, within_ms: 100}"],
        ["  - reaction: {event: heartbeat_loss}", "  - final_state: {state: idle, fault: none}"],
    ),
    "drive_fault": (
        "Drive fault",
        "a drive in FAULT on either side disables every drive at once (fault drive_fault); RESET "
        "and SETUP then run a new session",
        per_mode("axis", {
            "sync": "left.handle_x, right.handle_z",
            "alternating": "left.handle_phi, right.handle_x",
            "bend": "left.handle_x, right.handle_z",
            "active": "left.handle_z, right.handle_phi",
            "approach": "left.handle_z, right.handle_x",
            "ready": "left.handle_phi, right.handle_z",
        }),
        ['  - inject: {drive_fault: "${axis}"}'],
        ["  - expect: {state: fault, fault: drive_fault, within_ms: 50}",
         "  - wait: {for_s: 0.5}",
         "  - hmi: {command: reset}",
         "  - expect: {state: idle, fault: none, within_ms: 100}",
         *("RESETUP",)],
        ["  - reaction: {event: drive_fault}", "  - sessions: {min: 2}",
         "  - final_state: {state: ready, fault: none}"],
    ),
    "force_cap": (
        "Force cap",
        "a pull above the cap on either handle starts a controlled stop in time and ends in "
        "fault force_cap",
        ["parametrize:", "  side: [left, right]"],
        ['  - effort: {side: "${side}", force_N: [-300, 0], for_s: 1.0, ramp_s: 0.2}'],
        ["  - expect: {state: fault, fault: force_cap, within_ms: 2000}",
         "  - wait: {for_s: 1.0}"],
        ["  - reaction: {event: force_cap}", "  - final_state: {state: fault, fault: force_cap}"],
    ),
    "e2e": (
        "End-to-end fault",
        "corrupted status frames of a drive on either side are caught by the CRC check: fault "
        "e2e, every drive disabled",
        ["parametrize:", "  message: [LeftHandleX_Status, RightHandleZ_Status]"],
        ['  - inject: {bus_fault: {kind: corrupt, message: "${message}", for_s: 0.2}}'],
        ["  - expect: {state: fault, fault: e2e, within_ms: 200}",
         "  - wait: {for_s: 0.5}"],
        ["  - reaction: {event: bus_fault}", "  - e2e: {}",
         "  - final_state: {state: fault, fault: e2e}"],
    ),
    "status_loss": (
        "Missing drive status",
        "a drive's status frames missing on either side start a controlled stop in time and end "
        "in fault drive_heartbeat",
        per_mode("message", {
            "sync": "LeftHandlePhi_Status, RightHandleX_Status",
            "alternating": "LeftHandleZ_Status, RightHandlePhi_Status",
            "bend": "LeftHandlePhi_Status, RightHandleX_Status",
            "active": "LeftHandleX_Status, RightHandleZ_Status",
            "approach": "LeftHandleZ_Status, RightHandleX_Status",
        }),
        ['  - inject: {bus_fault: {kind: drop, message: "${message}", for_s: 0.3}}'],
        ["  - expect: {state: fault, fault: drive_heartbeat, within_ms: 2000}",
         "  - wait: {for_s: 1.0}"],
        ["  - reaction: {event: bus_fault}",
         "  - final_state: {state: fault, fault: drive_heartbeat}"],
    ),
}  # fmt: skip

RESETUP = [
    "  - hmi: {command: setup}",
    "  - wait: {until: ready, timeout_s: 30, verifies: [REQ-SAFE-012]}",
    "  - hmi: {command: start, mode: passive_sync, speed: 1.0, repetitions: 1}",
    "  - expect: {state: running, within_ms: 100}",
    "  - wait: {for_s: 3}",
    "  - hmi: {command: stop}",
    "  - wait: {until: ready, timeout_s: 5}",
]


def render(event: str, mode: str) -> str:
    title, proves, by_mode, inject, expect, checks = EVENTS[event]
    params = by_mode[mode] if isinstance(by_mode, dict) else by_mode
    lead, where = MODES[mode]
    name = f"{event}_{mode}"
    lines = [
        "# yaml-language-server: $schema=../../bench/schemas/scenario.schema.json",
        "#",
        f"# {title} {where}. Proves that {proves}.",
        "# Written by python -m bench.scenario.matrix: edit the template there, not this file.",
        f"name: {name}",
        f'description: "{title} {where}: {proves}."',
        *params,
        "steps:",
        "  - setup: {}",
        *lead,
        *inject,
    ]
    for line in expect:
        lines.extend(RESETUP if line == "RESETUP" else [line])
    if mode not in SESSION_MODES:  # no session before the event: the one after RESET only
        checks = [c.replace("sessions: {min: 2}", "sessions: {min: 1}") for c in checks]
    lines += ["checks:", *checks]
    return "\n".join(lines) + "\n"


def files() -> dict[Path, str]:
    return {
        OUT / f"{e}_{m}.yaml": render(e, m)
        for e in EVENTS
        for m in MODES
        if not (m == "ready" and e in WHILE_MOVING)
    }


def main(argv: list[str] | None = None) -> int:
    from bench.generated import main as generated_main

    return generated_main(
        argv,
        "python -m bench.scenario.matrix",
        __doc__,
        files,
        "the safety matrix template",
        directory=OUT,
    )


if __name__ == "__main__":
    sys.exit(main())
