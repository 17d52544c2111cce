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
The project's parameters: one table, defaults from math S5, ranges, validation.

The simulator, the launcher and the ROS nodes all read this table, so a value
is checked by the same rule wherever it enters. YAML files may be flat or
ROS-style (``/**: ros__parameters: {...}``).
"""
from dataclasses import dataclass, field
import functools
import math
import warnings

import yaml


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


class RenamedValue(FutureWarning):
    """A parameter value given by its old name (shown to users by default)."""


FORMATIONS = ('polygon', 'line', 'grid', 'poses')
SAFETY_FILTER = ('auto', 'on', 'off')
STAGE_PATHS = ('polar', 'reeds_shepp')
PLANTS = ('internal', 'external')

TABLE = (
    Param('num_robots', 8, int, 'number of robots in the team', 2, 10000),
    Param('controller', 'pose', str, 'control law (math S4)', choices=CONTROLLERS),
    Param('model', 'car', str, 'robot model: car (eq. 23) or n-state chained system (eq. 9)',
          choices=('car', 'chained')),
    Param('chain_states', 4, int, 'states n of a chained-system agent (eq. 9)', 3, 32),
    Param('stage_path', 'reeds_shepp', str, 'pose law, no map: how STAGE drives onto the '
          'docking path: reeds_shepp (tracking the shortest car path, M18) or polar (the polar '
          'law, M10)',
          choices=STAGE_PATHS),
    Param('gain_c', 2.0, float, 'input bound c: |V|, |omega| <= c (math S3)', 0.0, 100.0, True),
    Param('bump_p', 2, int, 'smoothness p of the bump function h (eq. 6-7)', 2, 20),
    Param('bump_a', 1.0, float, 'bump inner radius a [m]: h = 1 below', 0.0, 100.0, True),
    Param('bump_b', 1.5, float, 'bump outer radius b [m]: h = 0 above', 0.0, 100.0, True),
    Param('sensing_radius', 2.0, float, 'sensing radius R [m]', 0.0, 1e4, True),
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
    Param('collision_distance', 0.1, float, 'the measures count two bodies closer than this [m] '
          'as a collision, a body this close to an obstacle as a contact', 0.0, 10.0),
    Param('safety_filter', 'auto', str, 'sample-time safety filter (math S4.4): auto = on for '
          'the pose law, off for paper and chained (their equations kept exactly)',
          choices=SAFETY_FILTER),
    Param('safety_margin', 0.12, float, 'safety filter: no two robots come closer than this '
          '[m]', 0.0, 100.0),
    Param('hold_limit', 1.5, float, 'an input is held at most this many control periods '
          '(but at least hold_min_time), then the car stops until the next one (math S4.4)',
          1.0, 10.0),
    Param('hold_min_time', 0.06, float, 'an input is held at least this long [s] before the '
          'car stops, whatever the rate: a late tick is late by a time, not by a number of '
          'periods (math S4.4)', 0.0, 1.0),
    Param('hold_jitter', 1.0, float, 'simulator: each input held a time drawn uniformly from '
          '1 to this many control periods (seeded by seed), as late ticks do; 1: every hold '
          'one period', 1.0, 100.0),
    Param('rate_hz', 50.0, float, 'control rate [Hz]: input held between samples', 0.0, 1000.0,
          True),
    Param('integration_step', 0.005, float, 'largest integration sub-interval [s]', 0.0, 0.01,
          True),
    Param('formation', 'polygon', str, 'goal formation', choices=FORMATIONS),
    Param('formation_radius', 10.0, float, 'polygon radius R_f [m]', 0.0, 1e5, True),
    Param('formation_spacing', 3.0, float, 'line and grid spacing [m]', 0.0, 1e4, True),
    Param('formation_poses', [], list, 'goal poses, flattened [x0, y0, th0, x1, ...]'),
    Param('initial_poses', [], list,
          'start poses, flattened [x0, y0, th0, ...]; empty: the seeded scenario (S5)'),
    Param('init_radius', 1.0, float, 'initial positions uniform in a disc of this radius [m]',
          0.0, 1e5, True),
    Param('init_min_separation', 0.2, float, 'initial pairwise separation [m]', 0.0, 100.0),
    Param('seed', 0, int, 'random seed of the initial poses', 0, 2 ** 32 - 1),
    Param('duration', 60.0, float, 'run length [s]', 0.0, 1e6, True),
    Param('plant', 'internal', str, 'agent: the robot it drives: internal (its own bicycle) or '
          'external (odometry in on odom, a TwistStamped out on cmd_vel; math S1.1)',
          choices=PLANTS),
    Param('lockstep', False, bool, 'external plant: the world steps only once every robot '
          "sent its command for the step, agents step on the world's odometry: a deterministic "
          'run (math S1.1)'),
    Param('odom_blend', 1.0, float, 'agent, external plant: the share of each new odometry '
          'in the pose estimate (1: odometry as it is; lower filters its noise, math S1.1)',
          0.0, 1.0, True),
    Param('odom_timeout', 0.5, float, 'agent, external plant: odometry silent this long [s] '
          'stops the robot (zero velocity) until it returns', 0.0, 60.0, True),
    Param('map', '', str, 'nav2 map YAML of static obstacles (config/maps/); empty: none. '
          'The safety filter keeps every robot safety_margin from them (math S4.4)'),
    Param('intruder', [], list, 'a robot that ignores the team: [x0, y0, heading, speed] '
          '(a straight line) or [.., turn_radius] (a circle, + to the left) [m, rad, m/s]; '
          'empty: none (simulator; formation-intruder takes the same)'),
    Param('intruders', 0, int, 'agent: how many /intruder_<k>/pose topics it senses like '
          'neighbours that never yield', 0, 16),
    Param('peer_timeout', 10.0, float, 'agent: a neighbour silent this long [s] is forgotten; '
          'until then its last pose is kept as an obstacle', 0.0, 3600.0, True),
    Param('debug_drop_fraction', 0.0, float,
          'agent, test harness: fraction of neighbour pose messages dropped', 0.0, 1.0),
    Param('debug_delay', 0.0, float,
          'agent, test harness: delay [s] added to every neighbour pose message', 0.0, 10.0),
)
BY_NAME = {p.name: p for p in TABLE}


@dataclass
class Config:
    """A validated set of parameters; attribute access by name."""

    values: dict = field(default_factory=lambda: {p.name: p.default for p in TABLE})

    def __getattr__(self, name):
        try:
            return self.__dict__['values'][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def bump(self):
        return self.bump_a, self.bump_b, self.bump_p

    @property
    def obstacle_bump(self):
        """Return the obstacle barrier's (a, b, p) (M15): h = 1 below a / 2, 0 above a = bump_a."""
        return 0.5 * self.bump_a, self.bump_a, self.bump_p

    @property
    def turning_radius(self):
        """Return the car's least turning radius r = d / tan(phi_max) [m]."""
        return self.wheelbase / math.tan(self.max_steering)

    @property
    def max_curvature(self):
        """Return the car's largest path curvature tan(phi_max) / d [1/m]."""
        return math.tan(self.max_steering) / self.wheelbase

    @functools.cached_property
    def body(self):
        """Return the robot's body, a footprint.Body of parameters footprint, robot_radius."""
        from .footprint import Body      # footprint imports this module's ConfigError
        return Body.of(self.footprint, self.robot_radius)

    @property
    def acceleration_limits(self):
        """Return (a, b) [m/s^2] of (M1c): max_acceleration, max_deceleration, inf for 0."""
        return tuple(x if x > 0.0 else math.inf
                     for x in (self.max_acceleration, self.max_deceleration))

    @property
    def period(self):
        return 1.0 / self.rate_hz

    @property
    def hold_horizon(self):
        """Return the longest hold [s] of an input: H = max(hold_limit T, hold_min_time) (S4.4)."""
        return max(self.hold_limit * self.period, self.hold_min_time)

    @property
    def safety_on(self):
        """Whether the safety filter cuts the speeds (``safety_filter``, 'auto' resolved)."""
        if self.safety_filter == 'auto':
            return self.controller == 'pose'
        return self.safety_filter == 'on'


def validate(overrides=None, base=None):
    """Merge ``overrides`` into ``base`` (defaults), check each value and the cross rules."""
    values = dict((base or Config()).values)
    for name, value in (overrides or {}).items():
        if name not in BY_NAME:
            raise ConfigError(f"unknown parameter '{name}' (known: {', '.join(BY_NAME)})")
        values[name] = BY_NAME[name].check(_new_name(name, value))
    if values['bump_a'] >= values['bump_b']:
        raise ConfigError(f"parameter 'bump_a' = {values['bump_a']} is invalid: allowed "
                          f"< bump_b = {values['bump_b']}")
    if values['model'] == 'chained' and values['controller'] != 'chained':
        raise ConfigError(f"parameter 'controller' = {values['controller']!r} is invalid for "
                          "model 'chained': allowed chained")
    _check_safety_filter(values)
    Config(values).body                     # a bad footprint, or two bodies: refused here
    if values['lockstep'] and values['plant'] != 'external':
        raise ConfigError("parameter 'lockstep' = True is invalid with plant "
                          f"{values['plant']!r}: allowed with plant 'external'")
    poses = values['formation_poses']
    if len(poses) % 3:
        raise ConfigError(f"parameter 'formation_poses' has {len(poses)} numbers: allowed a "
                          'multiple of 3 (x, y, theta per robot)')
    if values['formation'] == 'poses' and len(poses) // 3 < values['num_robots']:
        raise ConfigError(f"parameter 'formation_poses' has {len(poses) // 3} poses: allowed at "
                          f"least num_robots = {values['num_robots']}")
    path = values['intruder']
    if path and not (len(path) in (4, 5) and path[3] >= 0.0
                     and (len(path) == 4 or path[4] != 0.0)):
        raise ConfigError(f"parameter 'intruder' = {path} is invalid: allowed [x0, y0, heading, "
                          'speed >= 0] or [x0, y0, heading, speed >= 0, turn_radius != 0]')
    starts = values['initial_poses']
    if starts and len(starts) != 3 * values['num_robots']:
        raise ConfigError(f"parameter 'initial_poses' has {len(starts)} numbers: allowed "
                          f"3 * num_robots = {3 * values['num_robots']} (or none)")
    return Config(values)


def _check_safety_filter(values):
    """
    Refuse what the safety filter cannot keep (S4.4).

    It needs the car, and a robot out of sensing range must not reach the margin within one
    hold and its braking: R - m - 2 rho - 2 |c| >= 2 lambda (c H + D(c)) (M13b).
    """
    cfg = Config(values)
    if not cfg.safety_on:
        return
    if cfg.model != 'car':
        raise ConfigError(f"parameter 'safety_filter' = {cfg.safety_filter!r} is invalid for "
                          "model 'chained': allowed off (the filter bounds a car's motion)")
    body = cfg.body
    lam = body.centre_motion(cfg.max_curvature)[0]
    cover = body.cover_span
    reach = cfg.sensing_radius - cfg.safety_margin - cover
    rule = ('R >= safety_margin + 2 gain_c H' if body.is_point else
            f'R >= safety_margin + {cover:.4g} m of the body + 2 lambda gain_c H, lambda = '
            f'{lam:.4g}')
    if reach <= 0.0:
        raise ConfigError(f"parameter 'safety_margin' = {cfg.safety_margin:g} is invalid with "
                          f'the safety filter: allowed < sensing_radius = '
                          f'{cfg.sensing_radius:g}'
                          + ('' if body.is_point else f' - {cover:.4g} m of the body'))
    braking = lam * cfg.gain_c ** 2 / cfg.acceleration_limits[1]    # 2 lambda D(c)
    holds = 2.0 * lam * cfg.gain_c * cfg.hold_horizon
    if braking > 0.0 and holds < reach < holds + braking:
        raise ConfigError(
            f"parameter 'max_deceleration' = {cfg.max_deceleration:g} is invalid with the "
            f'safety filter and sensing_radius = {cfg.sensing_radius:g}: allowed >= '
            f'{lam * cfg.gain_c ** 2 / (reach - holds):.6g} m/s^2, or sensing_radius >= '
            f'{cfg.sensing_radius - reach + holds + braking:.6g} m (a robot out of sensing '
            'range must be able to stop short of the margin: R >= safety_margin + the body + '
            '2 lambda (gain_c H + gain_c^2 / (2 max_deceleration)))')
    room = reach - braking                  # what is left for the holds
    if 2.0 * lam * cfg.gain_c * cfg.hold_min_time > room:
        raise ConfigError(
            f"parameter 'hold_min_time' = {cfg.hold_min_time:g} is invalid with the safety "
            f'filter: allowed <= {room / (2.0 * lam * cfg.gain_c):.6g} s (a robot out of '
            f'sensing_radius = {cfg.sensing_radius:g} m must not reach safety_margin = '
            f'{cfg.safety_margin:g} m within one hold: {rule})')
    lowest = 2.0 * lam * cfg.gain_c * cfg.hold_limit / room
    if cfg.rate_hz < lowest:
        raise ConfigError(
            f"parameter 'rate_hz' = {cfg.rate_hz:g} is invalid with the safety filter: allowed "
            f'>= {lowest:.6g} (a robot out of sensing_radius = {cfg.sensing_radius:g} m must '
            f'not reach safety_margin = {cfg.safety_margin:g} m within one hold: '
            f'{rule.replace(" H", " hold_limit / rate_hz")})')


def _new_name(name, value):
    """``value``, or its new name with a warning if it is a renamed one."""
    new = RENAMED.get((name, value)) if isinstance(value, str) else None
    if new is None:
        return value
    warnings.warn(f"{name} '{value}' is now called '{new}'; the old name will be removed in "
                  'the next release', RenamedValue, stacklevel=3)
    return new


def parse_range(option, text):
    """Parse a command-line range 'A:B' (A included, B excluded, 0 <= A < B) into range(A, B)."""
    try:
        a, b = (int(x) for x in text.split(':'))
    except ValueError:
        a = b = -1
    if not 0 <= a < b:
        raise ConfigError(f'{option} {text!r} is invalid: allowed A:B, integers with '
                          '0 <= A < B')
    return range(a, b)


def _read(kind, path, parse, language, malformed):
    """Return ``parse(file)`` of ``path``; a missing or malformed file is a ConfigError."""
    try:
        with open(path, encoding='utf-8') as fh:
            return parse(fh)
    except OSError as exc:
        raise ConfigError(f'{kind} file {path}: {exc.strerror}') from None
    except malformed as exc:
        raise ConfigError(f'{kind} file {path}: malformed {language} ({_first_line(exc)})') \
            from None


def read_pose_file(path):
    """{robot id: [x, y, theta]} from a JSON file {"<id>": [x, y, theta], ...}."""
    import json
    data = _read('pose', path, json.load, 'JSON', ValueError)
    try:
        poses = {int(k): [float(v) for v in p] for k, p in data.items()}
    except (AttributeError, TypeError, ValueError):
        poses = None
    if poses is None or any(len(p) != 3 or not all(map(math.isfinite, p))
                            for p in poses.values()):
        raise ConfigError(f'pose file {path}: allowed a JSON object '
                          '{"<robot id>": [x, y, theta], ...} of finite numbers')
    return poses


def read_yaml(path):
    """Parameter overrides from a YAML file (flat or ``/**: ros__parameters:``)."""
    data = _read('config', path, yaml.safe_load, 'YAML', yaml.YAMLError)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f'config file {path}: expected a mapping of parameters')
    for scope in ('/**', '**'):
        if isinstance(data.get(scope), dict):
            data = data[scope].get('ros__parameters', {})
            break
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path}: 'ros__parameters' must be a mapping")
    return {k: v for k, v in data.items() if k != 'use_sim_time'}


def _first_line(exc):
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def load(path=None, overrides=None):
    """Defaults, then the YAML file, then ``overrides``; validated."""
    merged = read_yaml(path) if path else {}
    merged.update(overrides or {})
    return validate(merged)
