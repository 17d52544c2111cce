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
An intruder: a robot that ignores the team, on a straight line or a circle (math S4.5).

Symbols: (x0, y0, h0) its pose at t = 0, v its speed, r its signed turn radius (+ to the
left; none: a straight line). Poses are (x, y, theta).
"""
from dataclasses import dataclass
import math


@dataclass(frozen=True)
class Path:
    x0: float
    y0: float
    heading: float
    speed: float
    radius: float = math.inf        # inf: a straight line

    @classmethod
    def of(cls, values):
        """Return the path of a parameter value [x0, y0, heading, speed(, radius)]."""
        return cls(*(float(v) for v in values))

    def pose(self, t):
        """Return (x, y, theta) at time t [s]: the line's or the circle's closed form."""
        s = self.speed * t
        if math.isinf(self.radius):
            return (self.x0 + s * math.cos(self.heading), self.y0 + s * math.sin(self.heading),
                    self.heading)
        h = self.heading + s / self.radius
        r = self.radius
        return (self.x0 + r * (math.sin(h) - math.sin(self.heading)),
                self.y0 - r * (math.cos(h) - math.cos(self.heading)),
                math.atan2(math.sin(h), math.cos(h)))
