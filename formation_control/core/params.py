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
The project's configuration: the parameters (param_tables.py) validated into one Config.

Defaults from math S5, each value checked against its range and the cross rules (the
safety filter's, the lockstep's, the formation's). The simulator, the launcher and the ROS
nodes all validate here, so a value is checked by the same rule wherever it enters. YAML
files may be flat or ROS-style (``/**: ros__parameters: {...}``).
"""
from dataclasses import dataclass, field
import functools
import math
import warnings

import yaml

from .param_tables import BY_NAME, ConfigError, RENAMED, TABLE


class RenamedValue(FutureWarning):
    """A parameter value given by its old name (shown to users by default)."""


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
    if values['formation_path'] and values['controller'] != 'pose':
        raise ConfigError(f"parameter 'formation_path' is invalid for controller "
                          f"{values['controller']!r}: allowed with controller 'pose' (or empty)")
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
