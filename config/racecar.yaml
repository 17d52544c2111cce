# pybullet_data's racecar (racecar.urdf): wheelbase 0.325 m, steering to 0.8 rad used of its
# 1.0 rad hinges, body 0.46 x 0.29 m from 0.05 m behind the rear axle to 0.41 m ahead of it,
# braking and accelerating at 4 m/s^2. Use: formation-sim / formation-launch --config FILE,
# ros2 launch formation_control formation.launch.py config:=FILE, or --params-file FILE for
# one node. docs/controller.md, "Bodies and brakes", has its figures.
/**:
  ros__parameters:
    wheelbase: 0.325
    max_steering: 0.8
    footprint: "[[0.41, 0.15], [0.41, -0.15], [-0.05, -0.15], [-0.05, 0.15]]"
    max_acceleration: 4.0
    max_deceleration: 4.0
    # the filter's out-of-range bound with this body and braking: R >= 2.46 m (math S4.4)
    sensing_radius: 3.0
    # starts: axles 1 m apart in a 2.5 m disc (bodies >= 0.1 m apart at any headings)
    init_radius: 2.5
    init_min_separation: 1.0
