# vse vehicle profile: Toyota RAV4 (XA50, 2019) on its powertrain CAN bus, decoded with
# opendbc's DBC. Format: docs/vehicle-profile.md. Parameters and their derivation:
# docs/real-data.md.
name = Toyota RAV4 2019 (powertrain bus)
dbc = toyota_new_mc_pt_generated.dbc

# Handwheel angle = STEER_ANGLE (1.5 deg steps) + STEER_FRACTION (0.1 deg), left positive.
[steering_wheel_angle]
message = STEER_ANGLE_SENSOR
signals = STEER_ANGLE + STEER_FRACTION
unit = deg
sign = +1

# KINEMATICS: yaw rate left positive (it follows the steering); the car's ACCEL_Y reads -u*r
# and its ACCEL_X is positive when braking, so both are turned to ISO 8855.
[yaw_rate]
message = KINEMATICS
signals = YAW_RATE
unit = deg/s
sign = +1

[lateral_accel]
message = KINEMATICS
signals = ACCEL_Y
unit = m/s^2
sign = -1

[longitudinal_accel]
message = KINEMATICS
signals = ACCEL_X
unit = m/s^2
sign = -1

# The ABS reference speed. The mean of the four wheel speeds would do as well:
#   message = WHEEL_SPEEDS
#   signals = 0.25*WHEEL_SPEED_FL + 0.25*WHEEL_SPEED_FR + 0.25*WHEEL_SPEED_RL + 0.25*WHEEL_SPEED_RR
[speed]
message = SPEED
signals = SPEED
unit = km/h
sign = +1

# The DBC gives no cycle times; these are the log's median periods (11.2 and 23.8 ms).
[message STEER_ANGLE_SENSOR]
protection = none
cycle_ms = 12

[message KINEMATICS]
protection = none
cycle_ms = 12

[message SPEED]
protection = toyota-checksum
cycle_ms = 24

# 1656 kg kerb + 136 kg cargo; CG at 0.44 of the 2.65 m wheelbase behind the front axle.
# Stiffness and yaw inertia scaled from a reference car (docs/real-data.md). cg_height is not
# published: 0.65 m is an assumption for a compact SUV.
[vehicle]
mass = 1792
lf = 1.166
lr = 1.484
yaw_inertia = 2951.9
cf = 121627
cr = 151067
cg_height = 0.65
steering_ratio = 16.88
mu = 0.8

[offsets]
enabled = yes

# The cornering stiffnesses above are scaled from another car, not measured: counted as known to
# 10 % (docs/real-data.md). Without it the filters' sideslip sigma leaves out the tire model's
# error, which the innovations do not show (docs/results-commentary.md). A road car meets wet
# roads: the filters allow for one as slippery as 0.4, so that the sigma stays honest near the
# grip limit there (errs on the safe side on a dry road).
[filter]
stiffness_uncertainty = 0.1
lowest_friction = 0.4
