# Copyright 2026 formation_control developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.


"""
The parameter tables, one per layer, and what one parameter is (Param): its type and range.

A layer's table lists the parameters of one part of the system; each node declares the
layers it uses (NODE_LAYERS) and its own table, so that ``ros2 param list`` shows a node's
real parameters. params.py validates a set of them (the cross rules) into a Config;
config/formation.yaml is written from these tables (scripts/parameter_file.py).
"""
from dataclasses import dataclass
import math


class ConfigError(ValueError):
    """A parameter or configuration file that cannot be used; the message names it."""


@dataclass(frozen=True)
class Param:
    name: str
    default: object
    kind: type
    description: str
    low: float = None           # inclusive lower bound
    high: float = None          # inclusive upper bound
    low_open: bool = False      # lower bound exclusive
    choices: tuple = ()

    def allowed(self):
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.kind is list:
            return 'a list of finite numbers'
        if self.kind is bool:
            return 'true or false'
        lo = '' if self.low is None else f"{'>' if self.low_open else '>='} {self.low}"
        hi = '' if self.high is None else f'<= {self.high}'
        kind = {int: 'an integer', float: 'a number', str: 'a string'}[self.kind]
        return ' '.join(x for x in (kind, lo, 'and' if lo and hi else '', hi) if x)

    def check(self, value):
        """Return ``value`` coerced to this parameter's type, or raise ConfigError."""
        try:
            v = self._coerce(value)
        except (TypeError, ValueError):
            raise self.error(value) from None
        if self.choices and v not in self.choices:
            raise self.error(value)
        if self.kind is list and not all(map(math.isfinite, v)):
            raise self.error(value)
        if self.kind in (int, float):
            if not math.isfinite(v):
                raise self.error(value)
            if self.low is not None and (v < self.low or (self.low_open and v == self.low)):
                raise self.error(value)
            if self.high is not None and v > self.high:
                raise self.error(value)
        return v

    def error(self, value):
        return ConfigError(f"parameter '{self.name}' = {value!r} is invalid: allowed "
                           f'{self.allowed()}')

    def _coerce(self, value):
        if self.kind is bool:
            if not isinstance(value, bool):
                raise ValueError
            return value
        if self.kind is int:
            if isinstance(value, bool) or float(value) != int(float(value)):
                raise ValueError
            return int(float(value))
        if self.kind is float:
            if isinstance(value, bool):
                raise ValueError
            return float(value)
        if self.kind is list:
            if not isinstance(value, (list, tuple)):
                raise ValueError
            return [float(x) for x in value]
        if not isinstance(value, str):
            raise ValueError
        return value


CONTROLLERS = ('paper', 'chained', 'pose')
# old names still accepted for one release, with a warning
RENAMED = {('controller', 'seed'): 'paper'}
CONTROLLER_CHOICES = CONTROLLERS + tuple(old for (name, old) in RENAMED if name == 'controller')
FORMATIONS = ('polygon', 'line', 'grid', 'poses')
SAFETY_FILTER = ('auto', 'on', 'off')
STAGE_PATHS = ('polar', 'reeds_shepp')
PLANTS = ('internal', 'external')

TEAM = (
    Param('num_robots', 8, int, 'number of robots in the team', 2, 10000),
    Param('seed', 0, int, 'random seed of the initial poses', 0, 2 ** 32 - 1),
    Param('initial_poses', [], list,
          'start poses, flattened [x0, y0, th0, ...]; empty: the seeded scenario (S5)'),
    Param('init_radius', 1.0, float, 'initial positions uniform in a disc of this radius [m]',
          0.0, 1e5, True),
    Param('init_min_separation', 0.2, float, 'initial pairwise separation [m]', 0.0, 100.0),
    Param('collision_distance', 0.1, float, 'the measures count two bodies closer than this [m] '
          'as a collision, a body this close to an obstacle as a contact', 0.0, 10.0),
    Param('map', '', str, 'nav2 map YAML of static obstacles (config/maps/); empty: none. '
          'The safety filter keeps every robot safety_margin from them (math S4.4)'),
    Param('intruders', 0, int, 'agent: how many /intruder_<k>/pose topics it senses like '
          'neighbours that never yield', 0, 16),
)

FORMATION = (
    Param('formation', 'polygon', str, 'goal formation', choices=FORMATIONS),
    Param('formation_radius', 10.0, float, 'polygon radius R_f [m]', 0.0, 1e5, True),
    Param('formation_spacing', 3.0, float, 'line and grid spacing [m]', 0.0, 1e4, True),
    Param('formation_poses', [], list, 'goal poses, flattened [x0, y0, th0, x1, ...]'),
    Param('formation_path', [], list, "the formation centre's waypoints, flattened [x0, y0, "
          "x1, y1, ...] [m]: the shape drives along it in the path's frame, then docks at its "
          'end (math S4.6); empty: fixed goals'),
    Param('formation_speed', 0.5, float, "the formation centre's speed along formation_path "
          '[m/s]', 0.0, 100.0, True),
    Param('formation_start', 15.0, float, 'how long after the run starts the centre sets off '
          'along formation_path [s]: the team first docks at its first slots', 0.0, 1e5),
)

CAR = (
    Param('model', 'car', str, 'robot model: car (eq. 23) or n-state chained system (eq. 9)',
          choices=('car', 'chained')),
    Param('chain_states', 4, int, 'states n of a chained-system agent (eq. 9)', 3, 32),
    Param('wheelbase', 1.0, float, 'wheelbase d [m]', 0.0, 100.0, True),
    Param('max_steering', 0.55, float, 'steering limit phi_max [rad] (pose law)', 0.0, 1.5, True),
    Param('footprint', '', str, "the robot's body as nav2's footprint string "
          '"[[x0, y0], [x1, y1], ...]" in base_link (the rear axle\'s centre, x forward) [m]; '
          'empty: a disc of robot_radius, or a point (docs/math.md, Bodies)'),
    Param('robot_radius', 0.0, float, "the robot's body as a disc about base_link [m] "
          "(nav2's robot_radius), without a footprint; 0: a point", 0.0, 100.0),
    Param('max_acceleration', 0.0, float, 'the most |V| of the car grows per second '
          '[m/s^2] (math S1.2); 0: no limit, the speed changes at once', 0.0, 1e4),
    Param('max_deceleration', 0.0, float, 'the most |V| of the car shrinks per second, its '
          'braking [m/s^2] (math S1.2); 0: no limit, the car stops at once', 0.0, 1e4),
)

LAW = (
    Param('controller', 'pose', str, 'control law (math S4)', choices=CONTROLLERS),
    Param('stage_path', 'reeds_shepp', str, 'pose law, no map: how STAGE drives onto the '
          'docking path: reeds_shepp (tracking the shortest car path, M18) or polar (the polar '
          'law, M10)',
          choices=STAGE_PATHS),
    Param('gain_c', 2.0, float, 'input bound c: |V|, |omega| <= c (math S3)', 0.0, 100.0, True),
    Param('bump_p', 2, int, 'smoothness p of the bump function h (eq. 6-7)', 2, 20),
    Param('bump_a', 1.0, float, 'bump inner radius a [m]: h = 1 below', 0.0, 100.0, True),
    Param('bump_b', 1.5, float, 'bump outer radius b [m]: h = 0 above', 0.0, 100.0, True),
    Param('sensing_radius', 2.0, float, 'sensing radius R [m]', 0.0, 1e4, True),
    Param('safety_filter', 'auto', str, 'sample-time safety filter (math S4.4): auto = on for '
          'the pose law, off for paper and chained (their equations kept exactly)',
          choices=SAFETY_FILTER),
    Param('safety_margin', 0.12, float, 'safety filter: no two robots come closer than this '
          '[m]', 0.0, 100.0),
)

SAMPLING = (
    Param('rate_hz', 50.0, float, 'control rate [Hz]: input held between samples', 0.0, 1000.0,
          True),
    Param('hold_limit', 1.5, float, 'an input is held at most this many control periods '
          '(but at least hold_min_time), then the car stops until the next one (math S4.4)',
          1.0, 10.0),
    Param('hold_min_time', 0.06, float, 'an input is held at least this long [s] before the '
          'car stops, whatever the rate: a late tick is late by a time, not by a number of '
          'periods (math S4.4)', 0.0, 1.0),
    Param('integration_step', 0.005, float, 'largest integration sub-interval [s]', 0.0, 0.01,
          True),
)

PLANT = (
    Param('plant', 'internal', str, 'agent: the robot it drives: internal (its own bicycle) or '
          'external (odometry in on odom, a TwistStamped out on cmd_vel; math S1.1)',
          choices=PLANTS),
    Param('lockstep', False, bool, 'external plant: the world steps only once every robot '
          "sent its command for the step, agents step on the world's odometry: a deterministic "
          'run (math S1.1)'),
)

MESSAGES = (
    Param('odom_blend', 1.0, float, 'agent, external plant: the share of each new odometry '
          'in the pose estimate (1: odometry as it is; lower filters its noise, math S1.1)',
          0.0, 1.0, True),
    Param('odom_timeout', 0.5, float, 'agent, external plant: odometry silent this long [s] '
          'stops the robot (zero velocity) until it returns', 0.0, 60.0, True),
    Param('peer_timeout', 10.0, float, 'agent: a neighbour silent this long [s] is forgotten; '
          'until then its last pose is kept as an obstacle', 0.0, 3600.0, True),
    Param('telemetry_rate_hz', 10.0, float, 'agent: how often [Hz] it publishes its '
          '/robot_<i>/telemetry, on its clock (at most once a control tick)', 0.0, 1000.0,
          True),
    Param('debug_drop_fraction', 0.0, float,
          'agent, test harness: fraction of neighbour pose messages dropped', 0.0, 1.0),
    Param('debug_delay', 0.0, float,
          'agent, test harness: delay [s] added to every neighbour pose message', 0.0, 10.0),
)

RUN = (
    Param('duration', 60.0, float, 'run length [s]: the longest a run lasts', 0.0, 1e6, True),
    Param('settle_time', 0.0, float, 'end the run once every robot has held its goal (within '
          "1 cm and 1 degree) this long [s] (summary.json's end: converged); 0: run the whole "
          'duration', 0.0, 1e6),
)

SIMULATOR = (
    Param('hold_jitter', 1.0, float, 'simulator: each input held a time drawn uniformly from '
          '1 to this many control periods (seeded by seed), as late ticks do; 1: every hold '
          'one period', 1.0, 100.0),
    Param('intruder', [], list, 'a robot that ignores the team: [x0, y0, heading, speed] '
          '(a straight line) or [.., turn_radius] (a circle, + to the left) [m, rad, m/s]; '
          'empty: none (simulator; formation-intruder takes the same)'),
)


# each node's own parameters, besides the layers it uses (NODE_LAYERS): an agent's
AGENT_TABLE = (
    Param('robot_id', 0, int, "this robot's id i (topics /robot_<i>/...)", 0, 4095),
    Param('initial_pose', [], list,
          "[x, y, theta] at start; empty: robot_id's pose in the seeded scenario (S5)"),
)
# the supervisor's
SUPERVISOR_TABLE = (
    Param('out_dir', '', str, "folder for the run's records (an existing run is never "
          'overwritten: DIR.2, ...); empty: $ROS_HOME/formation_control/'
          'run_<date>_<time>, ROS_HOME ~/.ros'),
    Param('record_rate_hz', 20.0, float, 'sampling rate of distances.csv, goal_errors.csv',
          0.0, 1000.0, True),
    Param('start_timeout', 30.0, float,
          'seconds to wait for every agent to hear every other before the goals go out',
          0.0, 3600.0),
    Param('lost_after', 0.5, float, 'a robot not heard from this long [s] is lost '
          '(checked every lost_after / 5)', 0.0, 3600.0, True),
)
# the world node's (formation-world, plant:=external)
WORLD_TABLE = (
    Param('publish_clock', False, bool, 'own the time: step on wall time and publish '
          '/clock (agents: use_sim_time:=true)'),
    Param('realtime_factor', 1.0, float, 'with publish_clock: simulated seconds per '
          'wall second', 0.0, 1000.0, True),
    Param('initial_poses_file', '', str, 'JSON {"<id>": [x, y, theta], ...} of the '
          "cars' start poses; empty: the seeded scenario (math S5)"),
    Param('command_latency', 0.0, float, 'a command applies this long [s] after its '
          'stamp', 0.0, 10.0),
    Param('command_timeout', 0.0, float, 'a command is driven this long [s] after its '
          'stamp (plus command_latency), then the car stops; 0: the hold horizon H = '
          'max(hold_limit / rate_hz, hold_min_time) the safety filter allows for (math '
          'S4.4)', 0.0, 60.0),
    Param('odom_noise_position', 0.0, float, 'standard deviation [m] of the noise on '
          "the odometry's x and y", 0.0, 10.0),
    Param('odom_noise_yaw', 0.0, float, 'standard deviation [rad] of the noise on the '
          "odometry's yaw", 0.0, 3.2),
    Param('noise_seed', 0, int, 'seed of the odometry noise', 0, 2 ** 31 - 1),
    Param('engine', 'kinematic', str, "the cars: kinematic (the project's bicycle, "
          "control/world.py) or bullet (pybullet's racecar, control/bullet_world.py; pip install "
          '".[physics]")', choices=('kinematic', 'bullet')),
)
# the intruder node's: its path and how long it runs (as the simulator's), its rate
INTRUDER_TABLE = (
    SIMULATOR[1],
    RUN[0],
    Param('rate_hz', 50.0, float, 'pose publishing rate [Hz]', 0.0, 1000.0, True),
    Param('start_on_goal', True, bool, "true: its time starts with robot 0's goal "
          '(the run); false: at once'),
)

# the layers each node declares (with its own table): what it reads, and the rules that tie
# them together (params.validate: the safety filter's needs law, car and sampling at once)
NODE_LAYERS = {
    'agent': TEAM + CAR + LAW + SAMPLING + PLANT + MESSAGES,
    'supervisor': TEAM + FORMATION + CAR + LAW + SAMPLING + PLANT + RUN,
    'world': TEAM + CAR + LAW + SAMPLING + PLANT,
}


LAYERS = (
    ('team', 'the team and its world: who is in it, where they start, what counts as a collision',
     TEAM),
    ('formation', 'the goals the supervisor (or the simulator) gives the team', FORMATION),
    ('car', 'the robot: its kinematics, body and brakes', CAR),
    ('law', 'the control law and its safety filter', LAW),
    ('sampling', 'the sampled-data loop: the rate, the hold, the integrator', SAMPLING),
    ('plant', 'how each car is driven: by the agent itself, or through a twist interface', PLANT),
    ('messages', "an agent's messages: odometry, neighbours, the test harness", MESSAGES),
    ('run', 'the run', RUN),
    ('simulator', 'the in-process simulator (formation-sim) alone', SIMULATOR),
)
TABLE = tuple(p for _, _, table in LAYERS for p in table)
BY_NAME = {p.name: p for p in TABLE}
