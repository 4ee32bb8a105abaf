"""Differential test: the example C firmware and the reference controller, fed the same frames
step for step by a small echo machine with random commands and protocol faults, send the same
frames back (id and payload, in order) at every step.

The echo machine answers each firmware with what that firmware asked for (drive positions are
the last setpoints, the setup axes their targets), so the two see the same inputs as long as
they agree; the HMI sends random commands with random parameters, the e-stop is pressed now and
then, and a few frames are broken on purpose: flipped bits, wrong lengths, values outside their
range with a good CRC, repeated and skipped counters, extended, remote and unknown frames.
Faults are followed by RESET and SETUP again, so the recovery paths are compared as well; one
more episode has a patient too tall for the machine, so that its setup approach faults range.
"""

from __future__ import annotations

import math
import random
from collections import defaultdict
from pathlib import Path
from typing import Any

import can
import pytest
from conftest import ROOT

from bench.canbus import BenchClock, open_bus
from bench.canbus.binding import load_binding
from bench.canbus.codec import Codec, default_codec
from bench.canbus.crc import e2e_crc
from bench.device import load_device
from bench.firmware import FirmwareContext, make_firmware
from bench.rig import unique_virtual_channel
from bench.scenario import load_scenario
from bench.scenario.runner import ScenarioRun

AXES = ("LeftHandleX", "LeftHandleZ", "LeftHandlePhi", "RightHandleX", "RightHandleZ",
        "RightHandlePhi")  # fmt: skip
#: where the echo machine's handles are before the first setpoint (inside the travel)
START = {"X": 1.2, "Z": 0.5, "Phi": 2.0}
NODES = (*AXES, "TailStepper", "SetupActuators", "LeftForceSensor", "RightForceSensor",
         "SafetyNode", "HMI")  # fmt: skip


class EchoMachine:
    """The frames of one 5 ms step, built from what the firmware sent in the last one."""

    def __init__(self, codec: Codec, seed: int, tall: bool = False) -> None:
        self.codec = codec
        self.rng = random.Random(seed)
        #: the patient's abdomen-to-shoulder length and the support's fore-aft target; a tall
        #: patient's start pose is beyond the handle travel, and the handles start near its
        #: end, so that the setup approach soon faults range
        self.abdomen_to_shoulder, self.fore_aft = (0.8, 1.05) if tall else (0.45, 0.9)
        self.start = dict(START, X=1.59) if tall else START
        self.counter: dict[str, int] = defaultdict(int)
        self.setpoint: dict[str, dict[str, float]] = {}
        self.setup = {"BedLift": 0.55, "SupportHeight": 0.25, "SupportForeAft": 0.9}
        self.stepper = 0.0
        self.estop = 0  # steps the e-stop stays pressed
        self.force = [(0.0, 0.0), (0.0, 0.0)]
        self.force_left = 0
        self.session: dict[str, float] = {"Command": 0, "Mode": 0, "SpeedPercent": 100,
                                          "Repetitions": 1, "BendAngle": 0.0, "HoldTime": 0,
                                          "Resistance": 0}  # fmt: skip
        self.hold = 0
        self.silent_hmi = 0
        self.no_status: dict[str, int] = {}  # axis -> steps its status stays away
        self.bad_burst: dict[str, int] = {}  # message -> broken frames still to come
        self.state = 0  # the controller's, from its Controller_State

    def heard(self, frames: list[tuple[int, bytes]]) -> None:
        for frame_id, data in frames:
            spec = self.codec.by_id(frame_id)
            if spec is None:
                continue
            v = self.codec.decode(frame_id, data).values
            if spec.name.endswith("_Setpoint"):
                self.setpoint[spec.name[: -len("_Setpoint")]] = v
            elif spec.name == "Setup_Command" and int(v["Command"]) == 1:
                self.setup = {k: v[k] for k in self.setup}
            elif spec.name == "TailStepper_Command" and int(v["Command"]) == 1:
                self.stepper = v["TargetAngle"]
            elif spec.name == "Controller_State":
                self.state = int(v["State"])

    def _frame(self, name: str, values: dict[str, Any]) -> tuple[int, bytes]:
        c = self.counter[name]
        self.counter[name] = (c + 1) % 16
        spec = self.codec.spec(name)
        return spec.frame_id, self.codec.encode(name, self.codec.clip(name, values), c)

    def _hmi_command(self) -> None:
        """Mostly what a therapist would do next in this state; sometimes anything."""
        r = self.rng
        usual = {1: 1, 3: 2, 4: 3, 6: 4, 7: 4}.get(self.state)
        if usual is None or r.random() < 0.15:
            cmd = r.choice([1, 2, 3, 4])
        elif usual == 3 and r.random() < 0.8:
            return  # let a session run for a while
        else:
            cmd = usual
        self.session.update(Command=cmd, Mode=r.choice([0, 1, 1, 2, 2, 3, 4]),
                            SpeedPercent=r.choice([10, 50, 100, 150, 200]),
                            Repetitions=r.choice([0, 1, 2]),
                            BendAngle=r.choice([0.0, 0.1, -0.2, 0.29]),
                            HoldTime=r.choice([0, 1, 2]), Resistance=r.choice([0, 3]))  # fmt: skip
        self.hold = 3

    def step(self, k: int) -> list[tuple[int, bytes]]:
        r = self.rng
        out: list[tuple[int, bytes]] = []
        if r.random() < 0.001:  # a drive's status missing for about the 50 ms deadline
            self.no_status[r.choice(AXES)] = r.choice([8, 9, 10, 11, 12])
        if r.random() < 0.001:  # two or three broken frames in a row of one message
            self.bad_burst[r.choice([*(f"{a}_Status" for a in AXES), "Safety_Status",
                                     "LeftHandleForce"])] = r.choice([2, 3])  # fmt: skip
        for axis in AXES:
            if self.no_status.get(axis, 0) > 0:
                self.no_status[axis] -= 1
                continue
            sp = self.setpoint.get(axis)
            enabled = sp is not None and int(sp["Command"]) == 3
            state = 4 if enabled else (1 if sp is None or int(sp["Command"]) == 0 else 2)
            if r.random() < 0.00004:
                state = 7  # a drive fault now and then
            pos = sp["Position"] if sp is not None else self.start[axis.split("Handle")[1]]
            vel = sp["VelocityFF"] if enabled and sp is not None else 0.0
            out.append(self._frame(f"{axis}_Status", {"State": state, "Position": pos,
                                                      "Velocity": vel}))  # fmt: skip
        if k % 2 == 0:
            if self.estop > 0:
                self.estop -= 1
            elif r.random() < 0.0004:
                self.estop = r.randrange(50, 200)  # pressed for 1 to 4 s
            out.append(self._frame("Safety_Status", {"EStopPressed": int(self.estop > 0)}))
            if self.force_left > 0:
                self.force_left -= 1
            elif r.random() < 0.001:  # a pull on one handle for 0.2 to 2 s, near the cap
                pull = r.choice([100.0, 149.7, 150.3, 250.0])
                angle = r.uniform(-math.pi, math.pi)
                self.force[r.randrange(2)] = (pull * math.cos(angle), pull * math.sin(angle))
                self.force_left = r.randrange(20, 200)
            else:
                self.force = [(0.0, 0.0), (0.0, 0.0)]
            for i, name in enumerate(("LeftHandleForce", "RightHandleForce")):
                out.append(self._frame(name, {"Fx": self.force[i][0], "Fz": self.force[i][1]}))
            out.append(self._frame("TailStepper_Status", {"Position": self.stepper}))
        if k % 10 == 0:
            out.append(self._frame("Setup_Status", dict(self.setup)))
        if self.silent_hmi > 0:
            self.silent_hmi -= 1
        elif r.random() < 0.0003:  # the HMI misses 1, 2 (0.3 s, the deadline) or 3 heartbeats
            self.silent_hmi = 20 * r.choice([1, 2, 3])
        if k % 20 == 0:
            for node in NODES:
                if node == "HMI" and self.silent_hmi:
                    continue
                out.append(self._frame(f"{node}_Heartbeat", {"NodeState": 5, "ProtocolMajor": 1}))
            if not self.silent_hmi:
                if self.hold == 0 and r.random() < 0.2:
                    self._hmi_command()
                out.append(self._frame("Hmi_SessionCommand", dict(self.session)))
                if self.hold > 0:
                    self.hold -= 1
                    if self.hold == 0:
                        self.session["Command"] = 0
                out.append(self._frame("Hmi_RomShoulder", {"Min": 0.95, "Max": 2.3}))
                out.append(self._frame("Hmi_RomElbow", {"Min": 0.6, "Max": 1.5}))
                out.append(self._frame("Hmi_RomWrist", {"Min": 0.05, "Max": 0.75}))
                out.append(self._frame("Hmi_PatientSetup", {"AbdomenToShoulder":
                                                            self.abdomen_to_shoulder,
                                                            "UpperArm": 0.333, "Forearm": 0.253,
                                                            "WristToGrip": 0.0772}))  # fmt: skip
                out.append(self._frame("Hmi_SetupTargets", {"BedLift": 0.55,
                                                            "SupportHeight": 0.24,
                                                            "SupportForeAft":
                                                            self.fore_aft}))  # fmt: skip
        broken = []
        for f in out:
            spec = self.codec.by_id(f[0])
            name = spec.name if spec is not None else ""
            if self.bad_burst.get(name, 0) > 0:
                self.bad_burst[name] -= 1
                broken.append(self._break(f, "flip"))
            else:
                broken.append(self._break(f) if r.random() < 0.001 else f)
        return broken

    def _break(self, frame: tuple[int, bytes], how: str | None = None) -> tuple[int, bytes]:
        r = self.rng
        frame_id, data = frame
        spec = self.codec.by_id(frame_id)
        assert spec is not None
        how = how or r.choice(["flip", "short", "range", "repeat", "skip"])
        if how == "flip":
            b = bytearray(data)
            i = r.randrange(len(b))
            b[i] ^= 1 << r.randrange(8)
            return frame_id, bytes(b)
        if how == "short":
            return frame_id, data[:-1]
        if how == "range" and spec.layout is not None:
            sigs = [s for s in spec.layout.signals if s.name not in (spec.crc, spec.counter)]
            lay = r.choice(sigs)
            word = int.from_bytes(data, "little")
            word = (word & ~(lay.mask << lay.start)) | ((lay.raw_max & lay.mask) << lay.start)
            b = bytearray(word.to_bytes(len(data), "little"))
            if spec.crc_byte is not None:
                b[spec.crc_byte] = e2e_crc(frame_id, b, spec.crc_byte)
            return frame_id, bytes(b)
        if how in ("repeat", "skip") and spec.counter is not None:
            step = 0 if how == "repeat" else 2
            self.counter[spec.name] = (self.counter[spec.name] + step - 1) % 16
        return frame


class Harness:
    """One firmware on its own virtual bus, with a raw bus connection to talk to it."""

    def __init__(self, spec: str) -> None:
        channel = unique_virtual_channel("diff")
        self.clock = BenchClock()
        ctx = FirmwareContext(channel, self.clock, load_binding(), load_device())
        self.fw = make_firmware(spec, ctx)
        controller = getattr(self.fw, "controller", None)
        if controller is not None:  # the C example declares no force_plausibility: compare
            controller.cfg.plausible_force_N = math.inf  # the reference without it
        self.bus = open_bus(channel)

    def step(
        self, now_s: float, frames: list[tuple[int, bytes]], extra: list[can.Message]
    ) -> list[tuple[int, bytes]]:
        for frame_id, data in frames:
            self.bus.send(can.Message(arbitration_id=frame_id, data=data, is_extended_id=False,
                                      timestamp=now_s - 0.001))  # fmt: skip
        for msg in extra:
            msg.timestamp = now_s - 0.001
            self.bus.send(msg)
        self.clock.advance_to(now_s)
        self.fw.step()
        out = []
        while (msg := self.bus.recv(timeout=0)) is not None:
            out.append((msg.arbitration_id, bytes(msg.data)))
        return out

    def close(self) -> None:
        self.fw.close()
        self.bus.shutdown()


def _odd_frames(rng: random.Random) -> list[can.Message]:
    """Frames no protocol message is: extended, remote, unknown id."""
    kind = rng.randrange(3)
    if kind == 0:
        return [can.Message(arbitration_id=0x010, is_extended_id=True, data=bytes(6))]
    if kind == 1:
        return [can.Message(arbitration_id=0x011, is_remote_frame=True, dlc=8)]
    return [can.Message(arbitration_id=0x555, data=b"\x01\x02")]


EPISODES = 8  # fresh firmwares each, so that every episode starts from boot
EPISODE_STEPS = 3000  # 15 s of bench time


def _episode(seed: int, lib: Path, seen: dict[str, set[int]], tall: bool = False) -> None:
    codec = default_codec()
    machine = EchoMachine(codec, seed, tall)
    odd = random.Random(seed + 100)
    c_fw, ref = Harness(f"sil:{lib}"), Harness("reference")
    state_id = codec.spec("Controller_State").frame_id
    try:
        for k in range(1, EPISODE_STEPS + 1):
            now = k * 0.005
            frames = machine.step(k)
            extra = _odd_frames(odd) if odd.random() < 0.01 else []
            a = c_fw.step(now, frames, list(extra))
            b = ref.step(now, frames, list(extra))
            if a != b:
                first = next(
                    (i for i, (x, y) in enumerate(zip(a, b, strict=False)) if x != y),
                    min(len(a), len(b)),
                )
                x = a[first] if first < len(a) else None
                y = b[first] if first < len(b) else None
                pytest.fail(
                    f"seed {seed}, t={now:.3f} s: frame {first} of the step differs: "
                    f"C {_show(codec, x)} vs reference {_show(codec, y)}"
                )
            machine.heard(a)
            for frame_id, data in a:
                if frame_id == state_id:
                    v = codec.decode(frame_id, data).values
                    seen["state"].add(int(v["State"]))
                    seen["mode"].add(int(v["Mode"]))
                    seen["fault"].add(int(v["FaultCode"]))
    finally:
        c_fw.close()
        ref.close()


def test_the_c_firmware_answers_every_step_as_the_reference_does(example_lib: Path) -> None:
    seen: dict[str, set[int]] = {"state": set(), "mode": set(), "fault": set()}
    for seed in range(EPISODES):
        _episode(seed, example_lib, seen)
    _episode(EPISODES, example_lib, seen, tall=True)
    # the inputs must have driven both through every state, mode and fault code
    assert seen["state"] == set(range(8)), seen
    assert seen["mode"] == set(range(5)), seen
    assert seen["fault"] == set(range(8)), seen


def _show(codec: Codec, frame: tuple[int, bytes] | None) -> str:
    if frame is None:
        return "(nothing)"
    frame_id, data = frame
    spec = codec.by_id(frame_id)
    if spec is None:
        return f"0x{frame_id:03X} {data.hex()}"
    values = codec.decode(frame_id, data).values
    shown = {k: (round(v, 6) if isinstance(v, float) and math.isfinite(v) else v)
             for k, v in values.items()}  # fmt: skip
    return f"{spec.name} {shown}"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["estop_sync", "drive_fault_sync"])
def test_after_a_fault_in_motion_the_c_firmware_recovers_with_the_references_can_log(
    name: str, example_lib: Path, tmp_path: Path
) -> None:
    """RESET, the nodes' fault reset, SETUP and a second session: the recovery paths, frame
    for frame the reference's (the first parametrisation of the scenario)."""
    scenario = load_scenario(ROOT / "scenarios" / "safety" / f"{name}.yaml")[0]
    logs = []
    for firmware, sub in ((f"sil:{example_lib}", "c"), ("reference", "ref")):
        out = ScenarioRun(scenario, firmware=firmware, report_dir=tmp_path / sub).run()
        failed = [c.describe() for c in out.result.failed_checks]
        assert out.result.passed, f"{firmware}: {failed} {out.result.error or ''}"
        assert out.log_path is not None
        logs.append(out.log_path.read_text().splitlines())
    c_log, ref_log = logs
    for i, (x, y) in enumerate(zip(c_log, ref_log, strict=False)):
        assert x == y, f"{name}: the C firmware's CAN log departs at line {i + 1}: {x!r} vs {y!r}"
    assert len(c_log) == len(ref_log), f"{name}: {len(c_log)} vs {len(ref_log)} frames"
