# formation_control parameters: the paper's 8-robot scenario (math S5).
# Read by every node (ros2 run ... --ros-args --params-file), the launcher and formation-sim.
/**:
  ros__parameters:
    num_robots: 8
    controller: pose          # paper | chained | pose
    stage_path: reeds_shepp   # pose law, no map: reeds_shepp (STAGE along the shortest car path) | polar
    model: car                # car | chained (chained agents: simulator only)
    chain_states: 4
    gain_c: 2.0               # |V|, |omega| <= c
    bump_p: 2
    bump_a: 1.0               # m
    bump_b: 1.5               # m
    sensing_radius: 2.0       # m
    wheelbase: 1.0            # m
    max_steering: 0.55        # rad
    safety_filter: auto       # auto | on | off (auto: on for the pose law)
    safety_margin: 0.12       # m, the filter keeps every pair at least this far apart
    hold_limit: 1.5           # control periods an input is held at most; then the car stops
    hold_min_time: 0.06       # s, but at least this long: at 50 Hz 3 periods (late ticks)
    hold_jitter: 1.0          # simulator: holds drawn from 1 to this many periods (late ticks)
    rate_hz: 50.0             # control rate, input held between samples
    integration_step: 0.005   # s, largest integration sub-interval
    formation: polygon        # polygon | line | grid | poses
    formation_radius: 10.0    # m
    formation_spacing: 3.0    # m
    # formation_poses: [x0, y0, th0, x1, y1, th1, ...]  # goals for formation: poses
    # initial_poses: [x0, y0, th0, ...]  # start poses; none: the seeded scenario
    init_radius: 1.0          # m
    init_min_separation: 0.2  # m
    seed: 0
    duration: 60.0            # s
    plant: internal           # agent: internal (its own bicycle) | external (odom in, cmd_vel out)
    lockstep: false           # external plant: deterministic steps with formation-world
    odom_blend: 1.0           # external plant: share of each new odometry in the estimate
    odom_timeout: 0.5         # s, agent, external plant: silent odometry stops the robot
    map: ''                   # nav2 map YAML of static obstacles (e.g. config/maps/pillars.yaml)
    peer_timeout: 10.0        # s, agent: a silent neighbour is kept as an obstacle this long
    debug_drop_fraction: 0.0  # agent, test harness: fraction of neighbour poses dropped
    debug_delay: 0.0          # s, agent, test harness: delay added to neighbour poses
