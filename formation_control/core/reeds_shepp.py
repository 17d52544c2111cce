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
The length of the shortest path a car can drive between two poses (Reeds and Shepp 1990).

A car that drives forwards and in reverse at bounded curvature 1/r: its shortest path is one
of the Reeds-Shepp words, arcs of radius r (C) and straight segments (S) with at most two
cusps: CSC, CCC, CCCC, CCSC, CCSCC (math S6, M17). In the start's frame, lengths in units of
r, each family's segment lengths (t, u, v) are closed forms of the goal pose (x, y, phi);
the other words of a family follow by the symmetries of the plane: timeflip (-x, y, -phi),
reflect (x, -y, -phi) and, for CCC and CCSC, backwards (the word read from its end).
Vectorised over pose pairs: shapes (N, 3) in, (N,) out.
"""
import numpy as np

TOL = 1e-10       # a segment length this far on the wrong side of 0 still counts as 0
# planned paths turn no tighter than PLAN_FACTOR r: the rest of the steering is for tracking
PLAN_FACTOR = 1.5


def shortest_length(start, goal, radius):
    """
    Return the length [m] of the shortest Reeds-Shepp path from each start to its goal.

    ``start``, ``goal``: (N, 3) poses (x, y, theta) or one (3,); ``radius``: the car's least
    turning radius r = d / tan(phi_max) [m], > 0.
    """
    return radius * _candidates(start, goal, radius)[0].min(axis=0)


def shortest_path(start, goal, radius):
    """
    Return the shortest Reeds-Shepp path from ``start`` to ``goal`` (3,) as its segments.

    A list of (turn, length): turn +1 an arc to the left, -1 to the right, 0 straight;
    length [m] signed, > 0 forwards, < 0 in reverse; zero-length segments left out.
    """
    return shortest_paths(start, goal, radius)[0]


def shortest_paths(start, goal, radius):
    """
    Return the shortest Reeds-Shepp path of each start (N, 3) to its goal (N, 3): N lists.

    Each as shortest_path gives it, all computed in one vectorised pass (the same values:
    numpy's elementwise results do not depend on the array's length).
    """
    lengths, words = _candidates(start, goal, radius)
    paths = []
    for i, best in enumerate(np.argmin(lengths, axis=0)):
        turns, segments = words[best]
        paths.append([(turn, radius * float(seg[i])) for turn, seg in zip(turns, segments)
                      if abs(seg[i]) > TOL])
    return paths


def drive(pose, curvature, s):
    """
    Return the poses after driving signed distances ``s`` at ``curvature`` from ``pose``.

    Broadcast over the leading axes: ``pose`` (..., 3), ``curvature`` and ``s`` (...);
    curvature 1/r > 0 turns left, 0 is straight; s < 0 in reverse. Returns (..., 3).
    """
    pose = np.asarray(pose, dtype=float)
    x, y, th = pose[..., 0], pose[..., 1], pose[..., 2]
    k, s = np.asarray(curvature, dtype=float), np.asarray(s, dtype=float)
    heading = th + k * s
    bent = k != 0.0
    kk = np.where(bent, k, 1.0)
    dx = np.where(bent, (np.sin(heading) - np.sin(th)) / kk, s * np.cos(th))
    dy = np.where(bent, (np.cos(th) - np.cos(heading)) / kk, s * np.sin(th))
    out = np.empty(np.broadcast_shapes(np.shape(x), np.shape(dx), np.shape(heading)) + (3,))
    out[..., 0], out[..., 1], out[..., 2] = x + dx, y + dy, heading
    return out


def _candidates(start, goal, radius):
    """
    Return every word's length (W, N) and the words: (turns, signed segment lengths) each.

    Lengths in units of r, inf where a word does not reach the goal.
    """
    start, goal = np.atleast_2d(start).astype(float), np.atleast_2d(goal).astype(float)
    dx, dy = (goal[:, :2] - start[:, :2]).T / radius
    c, s = np.cos(start[:, 2]), np.sin(start[:, 2])
    x, y = c * dx + s * dy, -s * dx + c * dy
    phi = goal[:, 2] - start[:, 2]
    back_x, back_y = x * np.cos(phi) + y * np.sin(phi), x * np.sin(phi) - y * np.cos(phi)
    ahead, behind = _readings(x, y, phi), _readings(back_x, back_y, phi)
    plain = (_csc_same, _csc_opposite, _cccc_equal, _cccc_opposite, _ccscc)
    found = [_symmetric(word, ahead, False) for word in plain]
    for word in (_ccc, _ccsc_same, _ccsc_opposite):
        found += [_symmetric(word, ahead, False), _symmetric(word, behind, True)]
    return (np.concatenate([lengths for lengths, _ in found]),
            [each for _, words in found for each in words])


SYMMETRIES = ((1.0, 1), (-1.0, 1), (1.0, -1), (-1.0, -1))     # (flip, mirror)
FLIP, MIRROR = np.array(SYMMETRIES).T


def _readings(x, y, phi):
    """Return the goal (x, y, phi) (N,) each and its timeflip, reflection and both: (4N,)."""
    n = len(x)
    flips, mirrors = np.repeat(FLIP, n), np.repeat(MIRROR, n)
    return flips * np.tile(x, 4), mirrors * np.tile(y, 4), flips * mirrors * np.tile(phi, 4)


def _symmetric(word, readings, backwards):
    """
    Return ``word`` of the goal and of its timeflip, reflection and both.

    ``readings`` the four as _readings gives them, through ``word`` in one pass. Returns
    their lengths (4, N) in units of r (inf where the word does not reach the goal) and
    the four (turns, signed segments). Timeflip drives every segment the other way (lengths
    negated), reflection turns the other way (turns negated); ``backwards`` (the goal's
    backward reading) reverses the order.
    """
    valid, turns, segments = word(*readings)
    if backwards:
        turns, segments = turns[::-1], segments[::-1]
    lengths = np.where(valid, sum(np.abs(seg) for seg in segments), np.inf).reshape(4, -1)
    signed = np.reshape(segments, (len(segments), *lengths.shape)) * FLIP[:, None]
    return lengths, [([mirror * turn for turn in turns], signed[:, k])
                     for k, (_, mirror) in enumerate(SYMMETRIES)]


def _mod2pi(a):
    """Wrap to [-pi, pi] (a segment's signed turn)."""
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def _polar(x, y):
    return np.hypot(x, y), np.arctan2(y, x)


def _csc_same(x, y, phi):
    """L+ S+ L+: (t, u, v)."""
    u, t = _polar(x - np.sin(phi), y - 1.0 + np.cos(phi))
    v = _mod2pi(phi - t)
    return (t >= -TOL) & (v >= -TOL), (1, 0, 1), (t, u, v)


def _csc_opposite(x, y, phi):
    """L+ S+ R+: (t, u, v)."""
    u1, t1 = _polar(x + np.sin(phi), y - 1.0 - np.cos(phi))
    ok = u1 * u1 >= 4.0
    u = np.sqrt(np.where(ok, u1 * u1 - 4.0, 0.0))
    t = _mod2pi(t1 + np.arctan2(2.0, u))
    v = _mod2pi(t - phi)
    return ok & (t >= -TOL) & (v >= -TOL), (1, 0, -1), (t, u, v)


def _ccc(x, y, phi):
    """L+ R- L+: (t, u, v), u <= 0."""
    u1, theta = _polar(x - np.sin(phi), y - 1.0 + np.cos(phi))
    ok = u1 <= 4.0
    u = -2.0 * np.arcsin(np.minimum(0.25 * u1, 1.0))
    t = _mod2pi(theta + 0.5 * u + np.pi)
    v = _mod2pi(phi - t + u)
    return ok & (t >= -TOL) & (u <= TOL), (1, -1, 1), (t, u, v)


def _tau_omega(u, v, xi, eta, phi):
    """Return the first and last turns (t, v) of a CCCC word with middle turns u and v."""
    delta = _mod2pi(u - v)
    a, b = np.sin(u) - np.sin(delta), np.cos(u) - np.cos(delta) - 1.0
    t1 = np.arctan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (np.cos(delta) - np.cos(v) - np.cos(u)) + 3.0
    tau = np.where(t2 < 0.0, _mod2pi(t1 + np.pi), _mod2pi(t1))
    return tau, _mod2pi(tau - u + v - phi)


def _cccc_equal(x, y, phi):
    """L+ R+ L- R-: (t, u, -u, v), the middle turns equal in size."""
    xi, eta = x + np.sin(phi), y - 1.0 - np.cos(phi)
    rho = 0.25 * (2.0 + np.hypot(xi, eta))
    ok = rho <= 1.0
    u = np.arccos(np.minimum(rho, 1.0))
    t, v = _tau_omega(u, -u, xi, eta, phi)
    return ok & (t >= -TOL) & (v <= TOL), (1, -1, 1, -1), (t, u, -u, v)


def _cccc_opposite(x, y, phi):
    """L+ R- L- R+: (t, u, u, v), u in [-pi/2, 0]."""
    xi, eta = x + np.sin(phi), y - 1.0 - np.cos(phi)
    rho = (20.0 - xi * xi - eta * eta) / 16.0
    ok = (rho >= 0.0) & (rho <= 1.0)
    u = -np.arccos(np.clip(rho, 0.0, 1.0))
    ok = ok & (u >= -0.5 * np.pi)
    t, v = _tau_omega(u, u, xi, eta, phi)
    return ok & (t >= -TOL) & (v >= -TOL), (1, -1, 1, -1), (t, u, u, v)


def _ccsc_same(x, y, phi):
    """L+ R-(pi/2) S- L-: (t, -pi/2, u, v)."""
    rho, theta = _polar(x - np.sin(phi), y - 1.0 + np.cos(phi))
    ok = rho >= 2.0
    r = np.sqrt(np.where(ok, rho * rho - 4.0, 0.0))
    u = 2.0 - r
    t = _mod2pi(theta + np.arctan2(r, -2.0))
    v = _mod2pi(phi - 0.5 * np.pi - t)
    return (ok & (t >= -TOL) & (u <= TOL) & (v <= TOL), (1, -1, 0, 1),
            (t, np.full_like(t, -0.5 * np.pi), u, v))


def _ccsc_opposite(x, y, phi):
    """L+ R-(pi/2) S- R-: (t, -pi/2, u, v)."""
    xi, eta = x + np.sin(phi), y - 1.0 - np.cos(phi)
    rho, t = _polar(-eta, xi)
    ok = rho >= 2.0
    u = 2.0 - rho
    v = _mod2pi(t + 0.5 * np.pi - phi)
    return (ok & (t >= -TOL) & (u <= TOL) & (v <= TOL), (1, -1, 0, -1),
            (t, np.full_like(t, -0.5 * np.pi), u, v))


def _ccscc(x, y, phi):
    """L+ R-(pi/2) S- L-(pi/2) R+: (t, -pi/2, u, -pi/2, v)."""
    xi, eta = x + np.sin(phi), y - 1.0 - np.cos(phi)
    rho = np.hypot(xi, eta)
    ok = rho >= 2.0
    u = 4.0 - np.sqrt(np.where(ok, rho * rho - 4.0, 0.0))
    ok = ok & (u <= TOL)
    t = _mod2pi(np.arctan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = _mod2pi(t - phi)
    half = np.full_like(t, -0.5 * np.pi)
    return ok & (t >= -TOL) & (v >= -TOL), (1, -1, 0, 1, -1), (t, half, u, half, v)
