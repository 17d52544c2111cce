# formation_control parameters, every one with its default: the paper's 8-robot scenario
# (docs/math.md S5). Written by scripts/parameter_file.py from the parameter tables; edit
# the tables, not this file. Use: ros2 run formation_control <node> --ros-args
# --params-file config/formation.yaml; formation-sim and formation-launch --config read the
# /** section.

# the team, layer by layer (formation-sim and formation-launch read every layer)
/**:
  ros__parameters:
    # -- team: the team and its world: who is in it, where they start, what counts as a
    #    collision; read by the agent, supervisor and world
    # number of robots in the team; allowed an integer >= 2 and <= 10000
    num_robots: 8
    # random seed of the initial poses; allowed an integer >= 0 and <= 4294967295
    seed: 0
    # start poses, flattened [x0, y0, th0, ...]; empty: the seeded scenario (S5); allowed a list
    #   of finite numbers
    # initial_poses: [...]    (default: empty; leave out, or give values)
    # initial positions uniform in a disc of this radius [m]; allowed a number > 0.0 and <=
    #   100000.0
    init_radius: 1.0
    # initial pairwise separation [m]; allowed a number >= 0.0 and <= 100.0
    init_min_separation: 0.2
    # the measures count two bodies closer than this [m] as a collision, a body this close to an
    #   obstacle as a contact; allowed a number >= 0.0 and <= 10.0
    collision_distance: 0.1
    # nav2 map YAML of static obstacles (config/maps/); empty: none. The safety filter keeps
    #   every robot safety_margin from them (math S4.4); allowed a string
    map: ''
    # agent: how many /intruder_<k>/pose topics it senses like neighbours that never yield;
    #   allowed an integer >= 0 and <= 16
    intruders: 0
    # -- formation: the goals the supervisor (or the simulator) gives the team; read by the
    #    supervisor
    # goal formation; allowed one of polygon, line, grid, poses
    formation: polygon
    # polygon radius R_f [m]; allowed a number > 0.0 and <= 100000.0
    formation_radius: 10.0
    # line and grid spacing [m]; allowed a number > 0.0 and <= 10000.0
    formation_spacing: 3.0
    # goal poses, flattened [x0, y0, th0, x1, ...]; allowed a list of finite numbers
    # formation_poses: [...]    (default: empty; leave out, or give values)
    # the formation centre's waypoints, flattened [x0, y0, x1, y1, ...] [m]: the shape drives
    #   along it in the path's frame, then docks at its end (math S4.6); empty: fixed goals;
    #   allowed a list of finite numbers
    # formation_path: [...]    (default: empty; leave out, or give values)
    # the formation centre's speed along formation_path [m/s]; allowed a number > 0.0 and <=
    #   100.0
    formation_speed: 0.5
    # how long after the run starts the centre sets off along formation_path [s]: the team first
    #   docks at its first slots; allowed a number >= 0.0 and <= 100000.0
    formation_start: 15.0
    # -- car: the robot: its kinematics, body and brakes; read by the agent, supervisor and world
    # robot model: car (eq. 23) or n-state chained system (eq. 9); allowed one of car, chained
    model: car
    # states n of a chained-system agent (eq. 9); allowed an integer >= 3 and <= 32
    chain_states: 4
    # wheelbase d [m]; allowed a number > 0.0 and <= 100.0
    wheelbase: 1.0
    # steering limit phi_max [rad] (pose law); allowed a number > 0.0 and <= 1.5
    max_steering: 0.55
    # the robot's body as nav2's footprint string "[[x0, y0], [x1, y1], ...]" in base_link (the
    #   rear axle's centre, x forward) [m]; empty: a disc of robot_radius, or a point
    #   (docs/math.md, Bodies); allowed a string
    footprint: ''
    # the robot's body as a disc about base_link [m] (nav2's robot_radius), without a footprint;
    #   0: a point; allowed a number >= 0.0 and <= 100.0
    robot_radius: 0.0
    # the most |V| of the car grows per second [m/s^2] (math S1.2); 0: no limit, the speed
    #   changes at once; allowed a number >= 0.0 and <= 10000.0
    max_acceleration: 0.0
    # the most |V| of the car shrinks per second, its braking [m/s^2] (math S1.2); 0: no limit,
    #   the car stops at once; allowed a number >= 0.0 and <= 10000.0
    max_deceleration: 0.0
    # -- law: the control law and its safety filter; read by the agent, supervisor and world
    # control law (math S4); allowed one of paper, chained, pose
    controller: pose
    # pose law, no map: how STAGE drives onto the docking path: reeds_shepp (tracking the
    #   shortest car path, M18) or polar (the polar law, M10); allowed one of polar, reeds_shepp
    stage_path: reeds_shepp
    # input bound c: |V|, |omega| <= c (math S3); allowed a number > 0.0 and <= 100.0
    gain_c: 2.0
    # smoothness p of the bump function h (eq. 6-7); allowed an integer >= 2 and <= 20
    bump_p: 2
    # bump inner radius a [m]: h = 1 below; allowed a number > 0.0 and <= 100.0
    bump_a: 1.0
    # bump outer radius b [m]: h = 0 above; allowed a number > 0.0 and <= 100.0
    bump_b: 1.5
    # sensing radius R [m]; allowed a number > 0.0 and <= 10000.0
    sensing_radius: 2.0
    # sample-time safety filter (math S4.4): auto = on for the pose law, off for paper and
    #   chained (their equations kept exactly); allowed one of auto, on, off
    safety_filter: auto
    # safety filter: no two robots come closer than this [m]; allowed a number >= 0.0 and <=
    #   100.0
    safety_margin: 0.12
    # -- sampling: the sampled-data loop: the rate, the hold, the integrator; read by the agent,
    #    supervisor and world
    # control rate [Hz]: input held between samples; allowed a number > 0.0 and <= 1000.0
    rate_hz: 50.0
    # an input is held at most this many control periods (but at least hold_min_time), then the
    #   car stops until the next one (math S4.4); allowed a number >= 1.0 and <= 10.0
    hold_limit: 1.5
    # an input is held at least this long [s] before the car stops, whatever the rate: a late
    #   tick is late by a time, not by a number of periods (math S4.4); allowed a number >= 0.0
    #   and <= 1.0
    hold_min_time: 0.06
    # largest integration sub-interval [s]; allowed a number > 0.0 and <= 0.01
    integration_step: 0.005
    # -- plant: how each car is driven: by the agent itself, or through a twist interface; read
    #    by the agent, supervisor and world
    # agent: the robot it drives: internal (its own bicycle) or external (odometry in on odom, a
    #   TwistStamped out on cmd_vel; math S1.1); allowed one of internal, external
    plant: internal
    # external plant: the world steps only once every robot sent its command for the step, agents
    #   step on the world's odometry: a deterministic run (math S1.1); allowed true or false
    lockstep: false
    # -- messages: an agent's messages: odometry, neighbours, the test harness; read by the agent
    # agent, external plant: the share of each new odometry in the pose estimate (1: odometry as
    #   it is; lower filters its noise, math S1.1); allowed a number > 0.0 and <= 1.0
    odom_blend: 1.0
    # agent, external plant: odometry silent this long [s] stops the robot (zero velocity) until
    #   it returns; allowed a number > 0.0 and <= 60.0
    odom_timeout: 0.5
    # agent: a neighbour silent this long [s] is forgotten; until then its last pose is kept as
    #   an obstacle; allowed a number > 0.0 and <= 3600.0
    peer_timeout: 10.0
    # agent: how often [Hz] it publishes its /robot_<i>/telemetry, on its clock (at most once a
    #   control tick); allowed a number > 0.0 and <= 1000.0
    telemetry_rate_hz: 10.0
    # agent, test harness: fraction of neighbour pose messages dropped; allowed a number >= 0.0
    #   and <= 1.0
    debug_drop_fraction: 0.0
    # agent, test harness: delay [s] added to every neighbour pose message; allowed a number >=
    #   0.0 and <= 10.0
    debug_delay: 0.0
    # -- run: the run; read by the supervisor
    # run length [s]: the longest a run lasts; allowed a number > 0.0 and <= 1000000.0
    duration: 60.0
    # end the run once every robot has held its goal (within 1 cm and 1 degree) this long [s]
    #   (summary.json's end: converged); 0: run the whole duration; allowed a number >= 0.0 and
    #   <= 1000000.0
    settle_time: 0.0
    # -- simulator: the in-process simulator (formation-sim) alone; read by no node (formation-
    #    sim only)
    # simulator: each input held a time drawn uniformly from 1 to this many control periods
    #   (seeded by seed), as late ticks do; 1: every hold one period; allowed a number >= 1.0 and
    #   <= 100.0
    hold_jitter: 1.0
    # a robot that ignores the team: [x0, y0, heading, speed] (a straight line) or [..,
    #   turn_radius] (a circle, + to the left) [m, rad, m/s]; empty: none (simulator; formation-
    #   intruder takes the same); allowed a list of finite numbers
    # intruder: [...]    (default: empty; leave out, or give values)

# each agent node (/robot_<i>/agent), alone or in an agent group: its own parameters, at their
# defaults (uncomment to set one for every such node; the section then overrides -p and the launch
# file)
# /**/agent:
#   ros__parameters:
#     # this robot's id i (topics /robot_<i>/...); allowed an integer >= 0 and <= 4095
#     robot_id: 0
#     # [x, y, theta] at start; empty: robot_id's pose in the seeded scenario (S5); allowed a list
#     #   of finite numbers
#     # initial_pose: [...]    (default: empty; leave out, or give values)

# the supervisor node: its own parameters, at their defaults (uncomment to set one for every such
# node; the section then overrides -p and the launch file)
# /**/supervisor:
#   ros__parameters:
#     # folder for the run's records (an existing run is never overwritten: DIR.2, ...); empty:
#     #   $ROS_HOME/formation_control/run_<date>_<time>, ROS_HOME ~/.ros; allowed a string
#     out_dir: ''
#     # sampling rate of distances.csv, goal_errors.csv; allowed a number > 0.0 and <= 1000.0
#     record_rate_hz: 20.0
#     # seconds to wait for every agent to hear every other before the goals go out; allowed a
#     #   number >= 0.0 and <= 3600.0
#     start_timeout: 30.0
#     # a robot not heard from this long [s] is lost (checked every lost_after / 5); allowed a
#     #   number > 0.0 and <= 3600.0
#     lost_after: 0.5

# the world node (plant:=external): its own parameters, at their defaults (uncomment to set one for
# every such node; the section then overrides -p and the launch file)
# /**/world:
#   ros__parameters:
#     # own the time: step on wall time and publish /clock (agents: use_sim_time:=true); allowed
#     #   true or false
#     publish_clock: false
#     # with publish_clock: simulated seconds per wall second; allowed a number > 0.0 and <= 1000.0
#     realtime_factor: 1.0
#     # JSON {"<id>": [x, y, theta], ...} of the cars' start poses; empty: the seeded scenario
#     #   (math S5); allowed a string
#     initial_poses_file: ''
#     # a command applies this long [s] after its stamp; allowed a number >= 0.0 and <= 10.0
#     command_latency: 0.0
#     # a command is driven this long [s] after its stamp (plus command_latency), then the car
#     #   stops; 0: the hold horizon H = max(hold_limit / rate_hz, hold_min_time) the safety filter
#     #   allows for (math S4.4); allowed a number >= 0.0 and <= 60.0
#     command_timeout: 0.0
#     # standard deviation [m] of the noise on the odometry's x and y; allowed a number >= 0.0 and
#     #   <= 10.0
#     odom_noise_position: 0.0
#     # standard deviation [rad] of the noise on the odometry's yaw; allowed a number >= 0.0 and <=
#     #   3.2
#     odom_noise_yaw: 0.0
#     # seed of the odometry noise; allowed an integer >= 0 and <= 2147483647
#     noise_seed: 0
#     # the cars: kinematic (the project's bicycle, control/world.py) or bullet (pybullet's
#     #   racecar, control/bullet_world.py; pip install ".[physics]"); allowed one of kinematic,
#     #   bullet
#     engine: kinematic

# the intruder node (/intruder_0/intruder): its own parameters, at their defaults (uncomment to set
# one for every such node; the section then overrides -p and the launch file)
# /**/intruder:
#   ros__parameters:
#     # true: its time starts with robot 0's goal (the run); false: at once; allowed true or false
#     start_on_goal: true
