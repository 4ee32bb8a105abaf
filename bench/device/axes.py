"""The machine's sides and axis names: the one home of these names for every layer.

Two mirrored handle mechanisms (``left``, ``right``) with three servo axes each, the tail
stage's stepper and the three setup actuators. The plant, the protocol's views, the record,
the reports and the controller all name axes as ``<side>.<axis>`` from here.
"""

from __future__ import annotations

SIDES = ("left", "right")
HANDLE_AXES = ("handle_x", "handle_z", "handle_phi")
SERVO_AXES = tuple(f"{side}.{axis}" for side in SIDES for axis in HANDLE_AXES)
STEPPER_AXES = ("tail.bend",)
SETUP_AXES = ("setup.bed_lift", "setup.support_height", "setup.support_fore_aft")
ALL_AXES = SERVO_AXES + STEPPER_AXES + SETUP_AXES
