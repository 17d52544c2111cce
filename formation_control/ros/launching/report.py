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
What the launcher says of a run: progress, the records' completion, the verdict.

The progress line while it runs; at the end the records a dead supervisor left undone (the
bag from its parts, summary.json from the CSVs), the verdict and the exit status.
"""
import json
import os
import sys
import time

SUPERVISOR_GRACE = 60.0   # s the supervisor gets to stop: it closes the bag, draws the figures


def read_json(path):
    try:
        with open(path, encoding='utf-8') as fh:
            return json.load(fh)
    except (OSError, ValueError):
        return None


def agents_line(units, lost):
    ids = [i for name, unit in units.items() if name not in lost for i in unit]
    return (f'agents of robots {ids[0]}..{ids[-1]} running, the supervisor elsewhere '
            '(Ctrl-C to stop)') if ids else 'no agent running'


def progress_line(status):
    if not status or not status.get('started'):
        return 'waiting for every agent to hear every other ...'
    lost = f", LOST {status['lost']}" if status['lost'] else ''
    return (f"t = {status['t']:6.1f} s  at goal {status['converged_robots']}/"
            f"{status['num_robots']}  min separation {status['min_separation']:.3f} m  "
            f"collisions {status['collisions']}{lost}")


def supervisor_finished(status, folder):
    """Tell whether the supervisor ended its run: status 0, or 1 (a failed run) and its summary."""
    summary = read_json(os.path.join(folder, 'summary.json')) or {}
    return status == 0 or (status == 1 and summary.get('written_by') == 'supervisor')


def finish(processes, reason, lost, folder, cfg, log_dir, start, sig):
    """Stop the processes with ``sig``, complete the records, report; returns the exit status."""
    processes.stop(['supervisor'], SUPERVISOR_GRACE, sig)   # first, so that it records the end
    processes.stop(sig=sig)
    wall = time.monotonic() - start
    print()
    if reason == 'supervisor failed':
        status = processes.children['supervisor'].returncode
        print(f'formation-launch: the supervisor exited with status {status}: '
              f"{last_error(log_dir, 'supervisor')}", file=sys.stderr)
    complete_records(folder, cfg)
    return report(reason, lost, folder, wall)


def last_error(log_dir, name):
    """Return the last line of a child's log that says what went wrong (else its last line)."""
    try:
        with open(os.path.join(log_dir, f'{name}.log'), encoding='utf-8',
                  errors='replace') as fh:
            lines = [line.strip() for line in fh if line.strip()]
    except OSError:
        return '(no log)'
    marked = [line for line in lines
              if any(k in line for k in ('Error', 'error', 'ERROR', 'FATAL', 'Exception'))]
    return (marked or lines or ['(empty log)'])[-1]


def complete_records(folder, cfg):
    """
    Finish what a supervisor that died left undone, and say so.

    The bag from its complete 2 s parts, summary.json from the CSVs (marked as such); a
    supervisor that died before it recorded anything leaves an empty bag and a summary of
    no sample (``started`` false).
    """
    from ..records.bag_recorder import recover_bag
    from ..records.run_records import write_json
    from ..records.run_summary import from_csvs
    bag = os.path.join(folder, 'bag')
    if not os.path.exists(bag):
        os.makedirs(bag + '.parts', exist_ok=True)
    if recover_bag(bag):
        print(f'formation-launch: {folder}/bag rebuilt from its complete parts',
              file=sys.stderr)
    path = os.path.join(folder, 'summary.json')
    if os.path.exists(path):
        return
    summary = from_csvs(folder, cfg, read_json(os.path.join(folder, 'status.json')))
    write_json(path, summary)
    print(f'formation-launch: the supervisor left no summary: {path} written from the CSVs',
          file=sys.stderr)


def report(reason, lost, folder, wall):
    from ..records.run_summary import passed, verdict
    summary = read_json(os.path.join(folder, 'summary.json'))
    for name in lost:
        print(f'formation-launch: {name} was lost; see {folder}/logs/{name}.log', file=sys.stderr)
    if summary is None:
        print(f'formation-launch: {reason}, no summary written ({folder})', file=sys.stderr)
        return 0 if reason.startswith('stop requested') else 1
    print(f'formation-launch: {reason} after {wall:.1f} s wall: {verdict(summary)}; {folder}')
    if reason.startswith('stop requested'):
        return 0
    return 0 if not lost and reason == 'finished' and passed(summary) else 1
