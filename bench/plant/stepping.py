"""The hot path: one torque per moving joint per physics step, then Bullet's step.

Every step each joint gets the sum of its drive (bench.plant.drives), the terms linear in the
state (viscous friction, the knee-pad belts, the patient's shoulder damping, disturbances), the
end stops (stiff spring-dampers computed here, not Bullet joint limits: see
bench.plant.urdf.render) and, on the tail, the stepper's field torque. Compiled with mypyc (see
bench/_compiled.py): plain floats and lists, no numpy, in the loop. The realistic patient adds
its passive moments and girdle springs (bench.plant.person) after the stops.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from bench.plant._pybullet import pb
from bench.plant.drives import DriveBank, Stepper
from bench.plant.params import CombinedStop, JointStop
from bench.plant.person import PersonLoop
from bench.plant.world import Where

#: per joint: the (column, gain) pairs of its row of A (on q) and of B (on qd)
LinearRows = list[tuple[list[tuple[int, float]], list[tuple[int, float]]]]


def linear_rows(a: np.ndarray, b: np.ndarray) -> LinearRows:
    """The sparse rows of tau = c0 + A q + B qd (+ disturbances) for the hot path."""
    return [
        (
            [(int(c), float(a[j, c])) for c in np.flatnonzero(a[j])],
            [(int(c), float(b[j, c])) for c in np.flatnonzero(b[j])],
        )
        for j in range(a.shape[0])
    ]


def read_states(client: int, blocks: list[tuple[int, list[int], int, int]]) -> tuple[Any, ...]:
    """Bullet's joint states of every body's block, in joint-vector order."""
    st: tuple[Any, ...] = ()
    for body, idx, _, _ in blocks:
        st += tuple(pb.getJointStates(body, idx, physicsClientId=client))
    return st


class TorqueLoop:
    """The per-step torques and Bullet's step, for the two bodies of the plant's world.

    ``base`` is c0 plus the disturbances (the plant replaces it when they change); ``efforts``
    are the patient's pulls on the grips, per side, in the machine frame.
    """

    def __init__(
        self,
        client: int,
        blocks: list[tuple[int, list[int], int, int]],
        bank: DriveBank,
        stepper: Stepper,
        rows: LinearRows,
        base: list[float],
        tail: int,
        joint_stops: list[JointStop],
        shoulder_stops: list[CombinedStop],
        effort_links: dict[str, Where],
        person: PersonLoop | None = None,
    ) -> None:
        self.client = client
        self.blocks = blocks
        self.bank = bank
        self.stepper = stepper
        self.rows = rows
        self.base = base
        self.tail = tail
        self.joint_stops = joint_stops
        self.shoulder_stops = shoulder_stops
        self.effort_links = effort_links  # side -> where the patient's pull acts
        self.person = person
        self.efforts: dict[str, tuple[float, float]] = {}
        self.effort_on = False

    def run(
        self, n: int, q: list[float], qd: list[float], st: tuple[Any, ...]
    ) -> tuple[list[float], list[float], tuple[Any, ...]]:
        """``n`` steps from joint positions ``q``, velocities ``qd`` and Bullet's states ``st``;
        returns the three after the last step."""
        c = self.client
        torque_mode = pb.TORQUE_CONTROL
        set_torques, step_sim, get_states = (
            pb.setJointMotorControlArray,
            pb.stepSimulation,
            pb.getJointStates,
        )
        update, step_ctrl = self.bank.update, self.stepper.control
        blocks = self.blocks
        rows, base, tail = self.rows, self.base, self.tail
        stops, shoulder_stops = self.joint_stops, self.shoulder_stops
        person = self.person
        for _ in range(n):
            tau: list[float] = update(q, qd)
            # everything linear in the state: viscous friction, belts, shoulder damping, efforts
            for j, (row_q, row_v) in enumerate(rows):
                t = base[j]
                for col, g in row_q:
                    t += g * q[col]
                for col, g in row_v:
                    t += g * qd[col]
                tau[j] += t
            # end stops: a stiff spring-damper past either end (joints, then the shoulders)
            for j, lo, hi, k, cs in stops:
                x = q[j]
                if x < lo:
                    tau[j] += k * (lo - x) - cs * qd[j]
                elif x > hi:
                    tau[j] += k * (hi - x) - cs * qd[j]
            for cols, lo, hi, k, cs in shoulder_stops:
                x = 0.0
                v = 0.0
                for col, g in cols:
                    x += g * q[col]
                    v += g * qd[col]
                pen = lo - x if x < lo else (hi - x if x > hi else 0.0)
                if pen != 0.0:
                    f = k * pen - cs * v
                    for col, g in cols:
                        tau[col] += g * f
            if person is not None:
                person.add(q, qd, tau)
            js = st[tail]
            tau[tail] += step_ctrl(js[0], js[1])
            for body, idx, start, end in blocks:
                set_torques(body, idx, torque_mode, forces=tau[start:end], physicsClientId=c)
            if self.effort_on:
                self.apply_efforts()
            step_sim(physicsClientId=c)
            st = ()
            for body, idx, _, _ in blocks:
                st += get_states(body, idx, physicsClientId=c)
            q = [float(y[0]) for y in st]
            qd = [float(y[1]) for y in st]
        return q, qd, st

    def apply_efforts(self) -> None:
        """The patient's pulls, as external forces at the grips' (or the hands') origins."""
        c = self.client
        for side, (fx, fz) in self.efforts.items():
            body, link = self.effort_links[side]
            pos = pb.getLinkState(body, link, physicsClientId=c)[0]
            pb.applyExternalForce(body, link, (fx, 0.0, fz), pos, pb.WORLD_FRAME, physicsClientId=c)
