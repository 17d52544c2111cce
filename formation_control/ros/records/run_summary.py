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
A distributed run's summary.json.

Its one-line verdict, and the summary rebuilt from the run's CSVs when the supervisor ended
without writing one (killed, or crashed).
"""
import csv
import os

import numpy as np

from ...core.metrics import within_tolerance

REBUILT = 'formation-launch, from the CSVs, after the supervisor ended without a summary'


def _gaps(events):
    """Say which robots went silent and which of them were heard again after their last."""
    last = {rid: change for _, rid, change in events}
    lost, back = sorted(last), [rid for rid in sorted(last) if last[rid] == 'back']
    if back == lost:
        return f"{_robots(lost)} went silent and {'all ' * (len(lost) > 1)}came back"
    return f"{_robots(lost)} went silent, {_robots(back) if back else 'none'} came back"


def _robots(ids):
    return f"robot{'s' * (len(ids) > 1)} {', '.join(map(str, ids))}"


def verdict(summary):
    """One line of a run's summary."""
    t_conv = 'none' if summary['t_conv'] is None else f"{summary['t_conv']:.2f} s"
    sep = summary['min_separation']
    sep = 'none' if sep is None else f'{sep:.3f} m'
    events = summary.get('lost_events') or []
    gaps = ''
    if events:
        gaps = f' (during the run: {_gaps(events)}; lost_events in summary.json)'
    clear = summary.get('min_obstacle_clearance')
    obstacles = ('' if clear is None else f', min obstacle clearance {clear:.3f} m, '
                 f"obstacle contacts {summary['obstacle_contacts']}")
    near = summary.get('min_intruder_distance')
    if near is not None:
        obstacles += (f', min intruder distance {near:.3f} m, intruder contacts '
                      f"{summary['intruder_contacts']}")
    return (f"converged {summary['converged']}, t_conv {t_conv}, min separation {sep}, "
            f"collisions {summary['collisions']}{obstacles}, lost {summary['lost_robots']}"
            f'{gaps}')


def of_run(measures, cfg, status, end):
    """
    Return the summary.json the supervisor writes at the run's ``end`` (why it ended).

    ``measures``: Metrics.summary(); ``status``: the supervisor's last status (its lost
    robots and their events, duplicate ids, whether it started, the run time t).
    """
    return {**measures, 'controller': cfg.controller, 'seed': cfg.seed,
            'num_robots': cfg.num_robots, 'duration': cfg.duration,
            'lost_robots': status['lost'], 'lost_events': status['lost_events'],
            'duplicate_ids': status['duplicate_ids'], 'formation': cfg.formation,
            'started': status['started'], 't_end': status['t'], 'end': end,
            'map': cfg.map or None, 'written_by': 'supervisor'}


def passed(summary):
    """Whether the run succeeded: converged, no collision, no contact, no robot lost at the end."""
    return bool(summary['converged']) and summary['collisions'] == 0 and \
        not summary.get('obstacle_contacts') and not summary.get('intruder_contacts') and \
        not summary.get('lost_robots')


def exit_status(summary):
    """
    Return the supervisor's exit status for the run of ``summary``.

    0 for a run that passed, or one stopped on request (by a signal); 1 otherwise.
    """
    return 0 if summary['end'].startswith('stopped by') or passed(summary) else 1


def _table(path, width):
    """
    Return the rows (T, C) of a CSV the supervisor wrote; a torn last line is dropped.

    A file it never wrote: no row, (0, ``width``).
    """
    if not os.path.exists(path):
        return np.zeros((0, width))
    with open(path, newline='', encoding='utf-8') as fh:
        lines = list(csv.reader(fh))
    rows = [r for r in lines[1:] if len(r) == width]
    try:
        return np.array(rows, dtype=float).reshape(-1, width)
    except ValueError:          # a last row cut inside a number
        return np.array(rows[:-1], dtype=float).reshape(-1, width)


def from_csvs(folder, cfg, status):
    """
    Rebuild the summary of the run in ``folder`` from its CSVs.

    From distances.csv and goal_errors.csv; the input bounds, known only from telemetry, are
    None. ``status``: the last status.json, or None.
    """
    n = cfg.num_robots
    dist = _table(os.path.join(folder, 'distances.csv'), 1 + n * (n - 1) // 2)
    err = _table(os.path.join(folder, 'goal_errors.csv'), 1 + 2 * n)
    t = err[:, 0]
    inside = within_tolerance(err[:, 1:1 + n], err[:, 1 + n:])
    outside = np.flatnonzero(~inside.all(axis=1))
    first_in = outside[-1] + 1 if len(outside) else 0
    seen = len(t) > 0
    converged = seen and first_in < len(t)
    status = status or {}
    return {
        'converged': bool(converged),
        't_conv': float(t[first_in]) if converged else None,
        'min_separation': float(dist[:, 1:].min()) if seen else None,
        'collisions': int((dist[:, 1:] < cfg.collision_distance).any(axis=0).sum()),
        'max_position_error': float(err[-1, 1:1 + n].max()) if seen else None,
        'max_heading_error_deg': float(err[-1, 1 + n:].max()) if seen else None,
        'max_abs_v': None, 'max_abs_omega': None, 'max_abs_phi': None,
        'controller': cfg.controller, 'seed': cfg.seed, 'num_robots': n,
        'duration': cfg.duration, 'lost_robots': status.get('lost', []),
        'lost_events': status.get('lost_events', []),
        'duplicate_ids': status.get('duplicate_ids', []), 'formation': cfg.formation,
        'started': bool(status.get('started', seen)), 't_end': float(t[-1]) if seen else 0.0,
        'end': 'the supervisor ended before the run did', 'written_by': REBUILT,
    }
