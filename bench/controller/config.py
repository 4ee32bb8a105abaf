"""The reference controller's settings: its deadlines, limits and motion parameters.

These are the firmware model's own numbers. The bench judges every firmware, this one included,
by the requirements (``assets/requirements.yaml``), never by these: a faulty firmware with one
of them wrong is judged by the right one.
"""

from __future__ import annotations

from dataclasses import dataclass

from bench.protocol import Mode

#: the training modes a START may ask for
MODES = {
    Mode.PASSIVE_SYNC,
    Mode.PASSIVE_ALTERNATING,
    Mode.LATERAL_BEND,
    Mode.ACTIVE,
}


@dataclass
class ControllerConfig:
    period_s: float = 0.005
    hmi_timeout_s: float = 0.3
    node_timeout_s: float = 0.3
    status_timeout_s: float = 0.05
    boot_timeout_s: float = 5.0
    force_cap_N: float = 150.0
    e2e_max_in_row: int = 3
    ramp_s: float = 2.0  # start ramp and the stop ramp after STOP or the last repetition
    safety_ramp_s: float = 0.5  # stop ramp after a force cap or a heartbeat loss
    setup_tolerance_m: float = 1e-3
    still_speed: float = 2e-3  # m/s (or rad/s) below which an axis counts as still
    approach_speed: float = 0.1  # m/s, peak speed of an approach move (linear axes)
    approach_accel: float = 0.2  # m/s^2
    approach_speed_rot: float = 0.5  # rad/s (grip rotation)
    approach_accel_rot: float = 1.0  # rad/s^2
    fault_reset_timeout_s: float = 0.5  # SETUP after RESET: how long a drive may stay in FAULT
    joint_speed_limit_rad_s: float = 1.5  # patient joints, on every crawl setpoint
    max_accel_m_s2: float = 5.0  # handle axes, setpoint to setpoint
    max_accel_rad_s2: float = 30.0
    resistance_damping_Ns_per_level: float = 8.0  # active mode: path damping per level
    active_mass_kg: float = 4.0  # active mode: virtual mass along the path
    active_dead_band_N: float = 5.0
    # REQ-SAFE-013: in a passive crawl the handle force may depart from its value at the
    # crawl's start by this much for no longer than plausible_force_s (see _force_plausibility)
    plausible_force_N: float = 25.0
    plausible_force_s: float = 0.2
