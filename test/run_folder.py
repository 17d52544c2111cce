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
What a finished run folder must hold, checked independently of the recorder.

Clean logs, a complete bag read message by message with the mcap reader, summary.json and
whole CSV rows. Shared by test_shutdown.py and benchmarks/stop_signals.py.
"""
import csv
import json
from pathlib import Path

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import yaml

# what a clean stop never prints: Python or rclpy tracebacks, an aborted interpreter, logging
# into a context that was already shut down
LOG_ERRORS = ('Traceback', 'FATAL', 'Fatal Python error', 'Failed to publish log message',
              'context is invalid', 'Segmentation fault')


def log_problems(text):
    """Return the lines of a log that show an unclean stop."""
    return [line for line in text.splitlines() if any(e in line for e in LOG_ERRORS)]


def bag_messages(bag):
    """{topic: messages} of a rosbag2 MCAP folder, every message decoded; its metadata."""
    bag = Path(bag)
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {}
    for name in meta['relative_file_paths']:
        with open(bag / name, 'rb') as fh:
            reader = make_reader(fh, decoder_factories=[DecoderFactory()])
            for _, channel, message, decoded in reader.iter_decoded_messages():
                counts.setdefault(channel.topic, []).append((message.log_time, decoded))
    return counts, meta


def check(folder, logs=()):
    """
    Return the problems of the run ``folder`` (an empty list if none).

    ``logs``: texts of process outputs not in folder/logs.
    """
    folder = Path(folder)
    problems = []
    texts = [(p.name, p.read_text(errors='replace')) for p in (folder / 'logs').glob('*.log')]
    for name, text in texts + [(f'output {k}', t) for k, t in enumerate(logs)]:
        problems += [f'{name}: {line}' for line in log_problems(text)]
    if (folder / 'bag.parts').exists():
        problems.append('bag.parts left: the bag was never merged')
    if not (folder / 'bag' / 'metadata.yaml').exists():
        return problems + ['no bag/metadata.yaml']
    messages, meta = bag_messages(folder / 'bag')
    total = sum(len(m) for m in messages.values())
    if total != meta['message_count']:
        problems.append(f"bag: {total} messages read, metadata says {meta['message_count']}")
    if meta['ros_distro'] != 'jazzy':
        problems.append(f"bag: ros_distro {meta['ros_distro']}")
    try:
        summary = json.loads((folder / 'summary.json').read_text())
        if 'converged' not in summary or 'end' not in summary:
            problems.append(f'summary.json without a verdict: {summary}')
    except (OSError, ValueError) as exc:
        problems.append(f'summary.json: {exc}')
        summary = {'started': True}
    for name in ('distances.csv', 'goal_errors.csv'):
        if not (folder / name).exists():
            if 'formation-launch' not in summary.get('written_by', '') or summary['started']:
                problems.append(f'no {name}')       # only a supervisor killed at its start
            continue
        with open(folder / name, newline='', encoding='utf-8') as fh:
            rows = list(csv.reader(fh))
        if any(len(r) != len(rows[0]) for r in rows):
            problems.append(f'{name}: a row of another length than the header')
    return problems
