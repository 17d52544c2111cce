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

"""What every command line of the project shares: argument errors as one line."""
import argparse


class OneLineParser(argparse.ArgumentParser):
    """Argument errors as one line naming the problem (exit status 2)."""

    def error(self, message):
        self.exit(2, f'{self.prog}: error: {message}\n')


def numbers(option):
    """Return an argparse type: numbers separated by commas; a bad one names ``option``."""
    def parse(text):
        try:
            return [float(v) for v in text.split(',')]
        except ValueError:
            raise argparse.ArgumentTypeError(f'{option} {text!r} is invalid: allowed numbers '
                                             'separated by commas') from None
    return parse


def waypoints(option):
    """Return an argparse type: points "x0,y0;x1,y1;..." flattened; a bad one names ``option``."""
    def parse(text):
        try:
            points = [[float(v) for v in point.split(',')] for point in text.split(';')]
        except ValueError:
            points = []
        if not points or any(len(point) != 2 for point in points):
            raise argparse.ArgumentTypeError(f'{option} {text!r} is invalid: allowed points '
                                             '"x0,y0;x1,y1;..." [m]')
        return [v for point in points for v in point]
    return parse


def add_formation_path(parser, start_help):
    """Add --formation-path, --formation-speed and --formation-start to ``parser``."""
    parser.add_argument('--formation-path', type=waypoints('--formation-path'),
                        metavar='X0,Y0;X1,Y1;...', help="the formation centre's waypoints "
                        '[m]: the team drives them in formation, then docks (docs/math.md '
                        'S4.6)')
    parser.add_argument('--formation-speed', type=float, help="the centre's speed along the "
                        'path [m/s] (default 0.5)')
    parser.add_argument('--formation-start', type=float, help=start_help)
