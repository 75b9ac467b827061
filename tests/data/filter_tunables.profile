# firmware/profiles/vse.profile (the built-in default) with a [filter] section: a test replays
# tests/data/dlc_8s.candump with it and checks that the firmware takes these tunables, and that
# the command line's options override them (firmware_profile_tunables_reach_the_filter).
name = vse protocol, Prakash & Dheer (2023) car, with filter tunables
dbc = ../../firmware/protocol/vse.dbc

[steering_wheel_angle]
message = VSE_STEERING
signals = SteeringWheelAngle
unit = deg
sign = +1

[yaw_rate]
message = VSE_IMU
signals = YawRate
unit = deg/s
sign = +1

[lateral_accel]
message = VSE_IMU
signals = LateralAccel
unit = m/s^2
sign = +1

[longitudinal_accel]
message = VSE_IMU
signals = LongitudinalAccel
unit = m/s^2
sign = +1

[speed]
message = VSE_SPEED
signals = VehicleSpeed
unit = km/h
sign = +1

# The paper's table 3 (model/include/vse/model/vehicle_params.hpp); its Magic Formula tires.
[vehicle]
mass = 1420
yaw_inertia = 1660
lf = 1.01
lr = 1.56
cg_height = 0.709
steering_ratio = 16
mu = 1.0

[filter]
input_noise = 0,0
stiffness_uncertainty = 0.05
