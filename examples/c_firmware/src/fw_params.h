/*
 * fw_params.h - the controller's own tuning: periods, deadlines, limits and motion gains.
 *
 * These are the firmware's requirements (the numbers the bench's scenarios hold it to), not
 * the machine's dimensions: those come from device.yaml through the generated fw_device.h.
 * They equal the bench's reference controller's ControllerConfig, and a bench test
 * (tests/firmware/test_sil_example.py) fails if the two drift apart.
 */
#ifndef FW_PARAMS_H
#define FW_PARAMS_H

#define FW_PERIOD_US 5000            /* control period */
#define FW_PERIOD_S 0.005
#define FW_HMI_TIMEOUT_S 0.3         /* HMI heartbeat missing: controlled stop, FAULT */
#define FW_NODE_TIMEOUT_S 0.3        /* a node's heartbeat missing: the same */
#define FW_STATUS_TIMEOUT_S 0.05     /* a drive's status missing while moving: the same */
#define FW_FORCE_CAP_N 150.0         /* handle force above it while moving: the same */
#define FW_E2E_MAX_IN_ROW 3          /* bad frames of one message in a row: FAULT at once */
#define FW_RAMP_S 2.0                /* crawl start ramp, and the stop ramp after STOP */
#define FW_SAFETY_RAMP_S 0.5         /* the stop ramp of a safety stop */
#define FW_SETUP_TOLERANCE_M 1e-3    /* setup axes "in place" */
#define FW_STILL_SPEED 2e-3          /* m/s (rad/s): an axis slower than this is still */
#define FW_APPROACH_SPEED 0.1        /* m/s, peak speed of an approach move (linear axes) */
#define FW_APPROACH_ACCEL 0.2        /* m/s^2 */
#define FW_APPROACH_SPEED_ROT 0.5    /* rad/s (grip rotation, and joints in joint space) */
#define FW_APPROACH_ACCEL_ROT 1.0    /* rad/s^2 */
#define FW_STOP_RISE_S 0.05          /* an approach's stop reaches its deceleration bound in this */
#define FW_SETUP_SPEED_SHARE 0.9     /* share of a setup axis's top speed its SETUP path asks */
#define FW_SETUP_PATH_MIN_M 0.005    /* setup moves up to this (m) are left to the actuator */
#define FW_TRAVEL_STEP_S 0.01        /* START samples the crawl's path this often (s) */
#define FW_JOINT_SPEED_LIMIT_RAD_S 1.5 /* patient joints, on every crawl setpoint */
#define FW_MAX_ACCEL_M_S2 5.0        /* handle axes, setpoint to setpoint */
#define FW_MAX_ACCEL_RAD_S2 30.0
#define FW_RESISTANCE_DAMPING_NS_PER_LEVEL 8.0 /* active mode: path damping per level */
#define FW_ACTIVE_MASS_KG 4.0        /* active mode: virtual mass along the path */
#define FW_ACTIVE_DEAD_BAND_N 5.0
#define FW_FAULT_RESET_CYCLES 4      /* cycles of FAULT_RESET to the nodes after RESET */
#define FW_FAULT_RESET_TIMEOUT_S 0.5 /* SETUP after RESET: how long a drive may stay in FAULT */
#define FW_TORQUE_LIMIT_PCT 100.0    /* setpoint torque limit */
#define FW_STEPPER_MAX_VELOCITY 10.0 /* asked of the tail stepper (clipped to the DBC's max) */
#define FW_DEFAULT_REPETITIONS 10000 /* a session with Repetitions = 0 runs until STOP */

#endif /* FW_PARAMS_H */
