"""The realistic patient: a shoulder girdle that moves, a hand that shifts on the grip, joints
that resist being taken past their anatomical range.

The rigid patient (the default) is the chain the firmware is told about: a fixed shoulder pivot,
the hand glued to the grip, stiff end stops at the patient's joint limits. The realistic one
(``patient_model="realistic"``, parameters in the patient file's ``realistic`` section) adds:

- **Shoulder rhythm and girdle compliance.** The glenohumeral (GH) centre sits on a rigid lever
  from the sternoclavicular joint, turned by the clavicle's protraction and elevation, which
  follow the humerus's elevation by de Groot & Brand's (2001) linear regressions. Two slides per
  side in the machine's tree (``<side>_girdle_x`` along M.X, ``<side>_girdle_z`` along M.Z) carry
  the glenoid point the shoulder's ball joint holds; a stiff spring-damper pulls them to the
  rhythm's position for the arm's current elevation, so the chain's l1 is no longer constant.
- **Grip compliance.** Two slides between the grip and the hand (``<side>_hand_shift_x`` and
  ``_z``, along the grip's axes) with a linear spring-damper: the hand keeps its orientation on
  the grip (the constraint that must stay rigid) and shifts a few millimetres under load.
- **Passive joint moments.** The end stops of the shoulder, elbow and wrist become the
  double-exponential passive moment of Riener & Edrich (1999) about the anatomical range
  (joint_limits_deg), continued linearly where it would be stiffer than the rigid stop (which
  keeps the explicit step stable), with the rigid stop's damping past the ends.

Frames: the chain frame P (x headward = M.X, y to the floor = -M.Z). The elevation of the humerus
is pi - q1 (q1 = 90 deg: the arm hangs to the floor, 90 deg of forward flexion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bench.device.model import PassiveMoment, ShoulderGirdle

GIRDLE_AXES = ("girdle_x", "girdle_z")
SHIFT_AXES = ("hand_shift_x", "hand_shift_z")


def elevation_rad(q1: float) -> float:
    """Humerus elevation for the chain's shoulder angle q1 (both rad)."""
    return math.pi - q1


@dataclass(frozen=True)
class Rhythm:
    """The girdle's rhythm as the loop evaluates it: clavicle angles a + b * elevation (rad)."""

    lever_m: float  # the lever times the passive fraction: the excursion scales with it
    protraction_a: float
    protraction_b: float
    elevation_a: float
    elevation_b: float
    ref_superior: float  # sin(elevation angle of the clavicle) at the reference elevation
    ref_anterior: float  # cos(elev) sin(protraction) at the reference elevation

    @classmethod
    def of(cls, g: ShoulderGirdle) -> Rhythm:
        plane = g.plane_of_elevation_rad
        pr, el = g.clavicle_protraction, g.clavicle_elevation
        pa = pr.at(plane, 0.0)
        ea = el.at(plane, 0.0)
        pb, eb = pr.per_elevation, el.per_elevation
        ref = g.reference_elevation_rad
        beta, gamma = pa + pb * ref, ea + eb * ref
        return cls(
            g.sc_to_gh_m * g.passive_fraction,
            pa,
            pb,
            ea,
            eb,
            math.sin(gamma),
            math.cos(gamma) * math.sin(beta),
        )

    def offset(self, q1: float) -> tuple[float, float]:
        """The GH centre's offset from its reference position in P (x headward, y to the
        floor), m, for shoulder angle ``q1``: superior and anterior moves of the clavicle's end."""
        e = math.pi - q1
        beta = self.protraction_a + self.protraction_b * e
        gamma = self.elevation_a + self.elevation_b * e
        lev = self.lever_m
        return (
            lev * (math.sin(gamma) - self.ref_superior),
            lev * (math.cos(gamma) * math.sin(beta) - self.ref_anterior),
        )


@dataclass(frozen=True)
class RangeModel:
    """One joint's passive elastic moment about its anatomical range, as the loop evaluates it."""

    lo: float
    hi: float
    k1: float
    k2: float
    k3: float
    k4: float
    lo_lin: float  # below this the moment continues linearly (stiffness k_lin)
    hi_lin: float
    m_lo: float  # the moment at lo_lin and hi_lin
    m_hi: float
    k_lin: float
    damping: float  # past either end, - damping * velocity

    @classmethod
    def of(
        cls, pm: PassiveMoment, lo: float, hi: float, k_lin: float, damping: float
    ) -> RangeModel:
        """``k_lin``: the stiffest the moment may get (the rigid stop's stiffness)."""
        k1, k2, k3, k4 = pm.k1_Nm, pm.k2_per_rad, pm.k3_Nm, pm.k4_per_rad
        p_lo = _past(k1 * k2, k2, k_lin)
        p_hi = _past(k3 * k4, k4, k_lin)
        m = cls(lo, hi, k1, k2, k3, k4, lo - p_lo, hi + p_hi, 0.0, 0.0, k_lin, damping)
        return cls(lo, hi, k1, k2, k3, k4, m.lo_lin, m.hi_lin,
                   _exp2(m, m.lo_lin), _exp2(m, m.hi_lin), k_lin, damping)  # fmt: skip

    def elastic(self, q: float) -> float:
        """The elastic moment (N m, + raises q) at joint angle ``q``."""
        if q < self.lo_lin:
            return self.m_lo + self.k_lin * (self.lo_lin - q)
        if q > self.hi_lin:
            return self.m_hi - self.k_lin * (q - self.hi_lin)
        return _exp2(self, q)

    def torque(self, q: float, qd: float) -> float:
        """Elastic moment plus the damping past the range's ends."""
        m = self.elastic(q)
        if q < self.lo or q > self.hi:
            m -= self.damping * qd
        return m

    def excursion(self, q: float) -> float:
        """How far ``q`` is outside [lo, hi] (rad; - below, + above, 0 inside)."""
        return q - self.lo if q < self.lo else (q - self.hi if q > self.hi else 0.0)


def _exp2(m: RangeModel, q: float) -> float:
    return m.k1 * math.exp(-m.k2 * (q - m.lo)) - m.k3 * math.exp(-m.k4 * (m.hi - q))


def _past(k_end: float, rate: float, k_lin: float) -> float:
    """How far past the end the exponential's stiffness k_end exp(rate p) reaches k_lin."""
    if k_end <= 0.0:
        return math.inf
    return max(math.log(k_lin / k_end), 0.0) / rate


@dataclass(frozen=True)
class ArmTerms:
    """One side's realistic terms: joint indices and models."""

    phi: int
    wrist: int
    elbow: int
    girdle_x: int
    girdle_z: int
    shoulder: RangeModel
    elbow_range: RangeModel
    wrist_range: RangeModel


class PersonLoop:
    """The realistic patient's per-step torques (passive moments, the girdle's spring)."""

    def __init__(
        self, arms: list[ArmTerms], rhythm: Rhythm, stiffness: float, damping: float
    ) -> None:
        self.arms = arms
        self.rhythm = rhythm
        self.k = stiffness
        self.c = damping

    def add(self, q: list[float], qd: list[float], tau: list[float]) -> None:
        k, c, rhythm = self.k, self.c, self.rhythm
        for a in self.arms:
            ip, iw, ie = a.phi, a.wrist, a.elbow
            q1 = q[ip] - q[iw] - q[ie]
            v1 = qd[ip] - qd[iw] - qd[ie]
            m = a.shoulder.torque(q1, v1)
            tau[ip] += m
            tau[iw] -= m
            tau[ie] -= m
            tau[ie] += a.elbow_range.torque(q[ie], qd[ie])
            tau[iw] += a.wrist_range.torque(q[iw], qd[iw])
            dx, dy = rhythm.offset(q1)
            gx, gz = a.girdle_x, a.girdle_z
            tau[gx] += k * (dx - q[gx]) - c * qd[gx]
            tau[gz] += k * (-dy - q[gz]) - c * qd[gz]  # M.Z = -P.y
