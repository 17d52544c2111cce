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
The `pose` law's gains and thresholds (math S4.3; controller.md), in one frozen record.

Symbols as in controller.md: lam_d the docking line potential's gain, kappa_max the docking
curvature limit, g the speed function's gain per mode, k_phi the steering actuator's gain.
Distances in m, times in s, angles in rad. GAINS are tuned for the reference car (wheelbase
1 m, max_steering 0.55 rad: turning radius 1.63 m; bump_b 1.5 m, R 2 m); ``for_car`` scales
them to the configured car and barrier.
"""
from dataclasses import dataclass, replace

import numpy as np

from ...core import acceleration


@dataclass(frozen=True)
class PoseGains:
    # STAGE: the staging pose, L behind the goal on its path, moved back when stuck
    staging_distance: float = 3.0       # L
    push_back: float = 2.0              # how far a push-back moves the staging pose
    max_push_backs: int = 3
    no_progress_s: float = 4.0          # no progress this long near the staging pose: push back
    staging_near: float = 1.5           # "near the staging pose"
    route_lookahead: float = 1.5        # a route's target runs this far ahead (M16)
    approach_distance: float = 3.0      # a route ends this far behind the staging pose
    # STAGE's shortest car path joins the docking path this far behind the goal: a straight
    # run for DOCK's line tracking (look-ahead 0.25 + 0.2 |V| m), which the car does not scale
    join_distance: float = 2.0
    # the STAGE -> DOCK funnel, in docking path coordinates xi = sigma s, y, th_m
    funnel_far: float = 6.0             # -(funnel_far + 2 L_add) < xi
    funnel_near: float = 0.5            # xi < -funnel_near
    funnel_slope: float = 0.12          # |y| < funnel_slope |xi|
    funnel_turn: float = np.radians(20.0)      # |th_m| < min(funnel_turn, funnel_turn_per_m |xi|)
    funnel_turn_per_m: float = np.radians(7.0)
    # DOCK and BACKUP: the path potential lam_d (s - s*)^2 / 2 and its tracking
    lam_dock: float = 0.5               # lam_d
    # a tracked stretch's path potential lam_t s^2 / 2 (M18): its pull, lam_t |s|, outweighs
    # the barrier's push (~16 / d^5 within bump_a) from ~0.4 m of a neighbour on (d = 0.44 m
    # at |s| = 10 m): a start crowd drives its paths instead of trading places
    lam_track: float = 100.0            # lam_t
    kappa_max: float = 0.58             # 1/m
    lane_shift: float = 1.5             # m per unit right-hand weight of neighbours ahead
    off_path: float = 1.0               # |y| > max(off_path, off_path_slope |xi|): pushed off
    off_path_slope: float = 0.3
    off_path_turn: float = np.radians(60.0)
    # the cusp: at rest on the goal but not within tolerance -> BACKUP
    along_tol: float = 0.02             # |s| below this: "on the goal" along the path
    # docked: within these (tighter than the 1 cm / 1 deg of metrics.within_tolerance)
    dock_position_tol: float = 0.006
    dock_heading_tol: float = np.radians(0.6)
    backup_distance: float = 1.5        # s* = -sigma backup_distance in BACKUP
    max_backups: int = 6
    backup_max_offset: float = 0.15     # a larger |y| (or turn) stages again instead
    backup_max_turn: float = np.radians(10.0)
    backup_reached: float = 0.05        # BACKUP -> DOCK within this of s*
    backup_rest_s: float = 0.5          # ... or at rest after this long
    # speed
    g_polar: float = 1.0                # g in STAGE and YIELD
    g_line: float = 10.0                # g in DOCK and BACKUP
    g_route: float = 3.0                # g in STAGE along a route (its target runs ahead)
    rest_speed: float = 0.01            # |V| below this: at rest
    # YIELD, the deadlock tie-break
    stuck_speed: float = 0.1            # |V| below this for stuck_s: stuck
    stuck_s: float = 1.0
    stuck_alone_s: float = 3.0          # stuck this long: yield even to a higher id
    creep_distance: float = 0.25        # by an obstacle, moved less than this for
    creep_s: float = 3.0                # creep_s + stuck_s: stuck, fast or not (rocking)
    stuck_min_distance: float = 0.3     # not stuck if this close to the mode's target
    near: float = 1.5                   # a neighbour this close counts for YIELD (bump_b)
    yield_chord: float = 3.0
    yield_chord_angle: float = np.radians(-35.0)
    yield_turn: float = np.radians(-70.0)
    yield_min_s: float = 2.0            # leave YIELD after this once no lower id is within R
    yield_max_s: float = 8.0            # ... or after this
    max_switches: int = 30              # mode switches per robot
    # steering actuator and chatter damper
    k_phi: float = 4.0                  # |omega| is cut to |phi_d - phi| / H at low rates
    rho_growth: float = 1.05            # rho recovers x rho_growth per rho_sample of time
    rho_sample: float = 0.02
    # the step limiter predicts over the longest recent hold (clipped to [T, H]), a hold
    # of dt counting for exp(-age / hold_memory) of its length
    hold_memory: float = 1.0            # s
    # on a path (DOCK, BACKUP, a tracked stretch) the speed shrinks while the wheels turn:
    # nu = max(ready_floor, 1 - |phi_d - phi| / phi_max)
    ready_floor: float = 0.05
    # on a path a sample moves the car at most line_step (|V| <= line_step / T, M9c): below
    # c / line_step (10 Hz at c = 2) the line's steering sees the car's steps as at that rate
    line_step: float = 0.2              # m
    # the right-hand rule's weight: 1 within the first radius, 0 from the second (bump_b, R)
    right_hand_radii: tuple = (1.5, 2.0)


GAINS = PoseGains()
REFERENCE_TURNING_RADIUS = 1.0 / np.tan(0.55)     # m, d / tan(phi_max) of the reference car
# the distances that a car's manoeuvres set: they scale with its turning radius
MANOEUVRE_LENGTHS = ('staging_distance', 'push_back', 'staging_near', 'route_lookahead',
                     'approach_distance', 'funnel_far', 'funnel_near', 'off_path',
                     'backup_distance', 'backup_max_offset', 'yield_chord', 'creep_distance')


def for_car(cfg):
    """
    Return GAINS for the configured car and barrier (unchanged for the reference car).

    Manoeuvre lengths scale with the turning radius r = d / tan(phi_max) (curvatures with
    1 / r); YIELD's "near" is the barrier's reach bump_b; the right-hand weight runs from
    bump_b (or 3/4 R if R is smaller) to the sensing radius R, where a neighbour is first heard.
    A car that brakes at b rocks past a barrier's edge by up to its braking distance from
    gain_c (M1c): creep_distance is at least that.
    """
    scale = cfg.turning_radius / REFERENCE_TURNING_RADIUS
    lengths = {name: getattr(GAINS, name) * scale for name in MANOEUVRE_LENGTHS}
    lengths['creep_distance'] = max(lengths['creep_distance'], float(
        acceleration.braking_distance(cfg.gain_c, cfg.acceleration_limits[1])))
    return replace(GAINS, **lengths, kappa_max=GAINS.kappa_max / scale,
                   funnel_turn_per_m=GAINS.funnel_turn_per_m / scale, near=cfg.bump_b,
                   right_hand_radii=(min(cfg.bump_b, 0.75 * cfg.sensing_radius),
                                     cfg.sensing_radius))
