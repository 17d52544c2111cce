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
A car's speed under acceleration limits (math S1.2).

Symbols: v the car's speed (signed, + forwards), V the commanded speed (the target), a the
largest rate at which |v| grows (``max_acceleration``), b the largest rate at which it
shrinks (``max_deceleration``). The speed moves towards V at those rates (M1c): first
towards 0 at rate b if V has the other sign (or towards V if |V| < |v|), then towards V at
rate a; it then stays at V. a = b = inf is the car without inertia: v = V at once.

    (M1c)  D(v) = v^2 / (2 b)       the braking distance from speed v

Arrays (N,) per car; times in s.
"""
import numpy as np


def braking_distance(v, decel):
    """Return D(v) of (M1c) [m]: the path a car at speed ``v`` drives braking at ``decel``."""
    return np.square(v) / (2.0 * decel)


def ramp(v, target, t, accel, decel):
    """
    Return the speed at time ``t`` (M1c), the displacement along the path and its length.

    ``v`` the speed at 0, ``target`` the commanded speed. The displacement is the signed
    integral of the speed; the length of the path is the integral of |speed| (the two
    differ where the speed changes sign).
    """
    v, target = np.asarray(v, dtype=float), np.asarray(target, dtype=float)
    opposite = v * target < 0.0
    slower = opposite | (np.abs(target) < np.abs(v))
    first = np.where(opposite, 0.0, target)
    v1, s1, t1 = _piece(v, first, np.where(slower, decel, accel), t)
    v2, s2, t2 = _piece(first, target, accel, np.maximum(t - t1, 0.0))
    rest = target * np.maximum(t - t1 - t2, 0.0)
    return (np.where(t > t1, v2, v1), s1 + s2 + rest,
            np.abs(s1) + np.abs(s2) + np.abs(rest))


def _piece(start, end, rate, t):
    """
    Return v, s and the duration of a change from ``start`` to ``end`` at ``rate``.

    v and s at min(t, duration): the speed and the displacement of the change alone.
    """
    duration = np.abs(end - start) / rate
    tt = np.minimum(t, duration)
    some = duration > 0.0
    speed = np.where(some, start + (end - start) * tt / np.where(some, duration, 1.0), end)
    return speed, 0.5 * (start + speed) * tt, duration
