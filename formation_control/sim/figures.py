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
The paper's three figures (section 5) from a run's pose history, and what a map adds.

Arrays: ``t`` (T,) sample times, ``poses`` (T, N, 3) the robots', ``goals`` (N, 3),
``intruders`` (T, K, 3) or None, ``obstacles`` an OccupancyMap or None.
"""
from dataclasses import dataclass
import os

import matplotlib

matplotlib.use('Agg')
from matplotlib.collections import LineCollection  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..core.metrics import (  # noqa: E402
    CAPTURE_DISTANCE, COLLISION_DISTANCE, nearest_distances)

PAIRWISE_LIMIT = 16  # above this, Fig. 3 shows each robot's nearest-neighbour distance


@dataclass(frozen=True)
class SlotTrace:
    """
    A moving formation along a run, for the figures and the animation.

    ``centre`` (M, 2) the centre's path; ``slots`` (T, N, 3) each robot's slot at each
    sample of the pose history, ``moving`` (T,) whether the centre moved then; the slot
    errors as the run measured them (metrics.SlotErrors: where the supervisor heard each
    robot was, against its slot then), ``error_t`` (K,) [s] and ``errors`` (K, N) [m]; the
    capture time [s] (None: never) and distance [m] of the summary's formation_error.
    """

    centre: np.ndarray
    slots: np.ndarray
    moving: np.ndarray
    error_t: np.ndarray
    errors: np.ndarray
    capture_time: float = None
    capture_distance: float = CAPTURE_DISTANCE

    @classmethod
    def of(cls, path, offsets, t, measured, error):
        """
        Return the trace of FormationPath ``path`` at times ``t``.

        ``measured``: the run's (sample times, slot errors) (SlotErrors.errors); ``error``
        the summary's formation_error.
        """
        slots, moving = path.trace(t, offsets)
        return cls(path.polyline(), slots, moving, *measured, error and error['capture_time'],
                   error['capture_distance'] if error else CAPTURE_DISTANCE)


def draw_map(ax, obstacles):
    if obstacles is not None:
        ax.imshow(obstacles.obstacle, cmap='Greys', vmin=0, vmax=1.5, extent=obstacles.extent(),
                  interpolation='nearest', zorder=0)


def lines(ax, x, y, colours=None, lw=1.0):
    """
    Draw the curves (x[:, i], y[:, i]) as one LineCollection; x, y (T, M) or x (T,).

    One artist for all M curves, as fast for a thousand robots as for eight; ``colours``
    (M, 4), default the axes' colour cycle, as ax.plot would give them.
    """
    x = np.broadcast_to(np.asarray(x, dtype=float).reshape(len(y), -1), np.shape(y))
    if colours is None:
        cycle = plt.rcParams['axes.prop_cycle'].by_key()['color']
        colours = [cycle[i % len(cycle)] for i in range(y.shape[1])]
    ax.add_collection(LineCollection(np.stack([x.T, np.asarray(y).T], axis=-1),
                                     colors=colours, linewidths=lw))
    ax.autoscale_view()


def trajectories(ax, poses, goals, obstacles=None, intruders=None, body=None):
    """
    Fig. 2: paths from the start (o) to the goal poses (arrows), over the map's obstacles.

    With a ``body`` (footprint.Body) its outline at every goal and at every final pose.
    """
    n = poses.shape[1]
    draw_map(ax, obstacles)
    if intruders is not None:
        for k in range(intruders.shape[1]):
            ax.plot(intruders[:, k, 0], intruders[:, k, 1], 'r--', lw=1,
                    label='intruder' if k == 0 else None)
    colours = plt.cm.viridis(np.linspace(0, 1, n))
    lines(ax, poses[:, :, 0], poses[:, :, 1], colours)
    ax.scatter(poses[0, :, 0], poses[0, :, 1], s=9, color=colours, zorder=2)
    ax.quiver(goals[:, 0], goals[:, 1], np.cos(goals[:, 2]), np.sin(goals[:, 2]),
              color='k', scale=25, width=0.004, label='goal pose')
    ax.quiver(poses[-1, :, 0], poses[-1, :, 1], np.cos(poses[-1, :, 2]), np.sin(poses[-1, :, 2]),
              color='r', scale=35, width=0.003, label='final pose')
    if body is not None and not body.is_point:
        ax.add_collection(LineCollection(body.closed_outlines(goals[:, :3]), colors='k',
                                         linewidths=0.5, linestyles='dotted'))
        ax.add_collection(LineCollection(body.closed_outlines(poses[-1]), colors='r',
                                         linewidths=0.7))
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_title('Trajectories (Fig. 2)')
    ax.legend(loc='upper right', fontsize=7)


def team_on_path(ax, t, poses, trace, instants=4):
    """
    Fig. 2 of a moving formation: the centre's path and the team at a few instants.

    ``trace`` a SlotTrace; the team (dots joined in id order) and its slots (x) at ``instants``
    samples spread over the centre's drive.
    """
    ax.plot(*trace.centre.T, color='0.5', ls='--', lw=1, label="the centre's path")
    driving = np.flatnonzero(trace.moving)
    if not len(driving):
        return
    for j, k in enumerate(driving[np.linspace(0, len(driving) - 1, instants).astype(int)]):
        ax.plot(*poses[k, :, :2].T, color='tab:blue', lw=0.6, marker='o', ms=2.5,
                label='the team' if j == 0 else None)
        ax.plot(*trace.slots[k, :, :2].T, 'kx', ms=4, label='slots' if j == 0 else None)
        ax.annotate(f'{t[k]:.0f} s', poses[k, 0, :2], fontsize=6, xytext=(3, 3),
                    textcoords='offset points')


def formation_error(ax, trace):
    """Fig. 6: each robot's distance to its moving slot while the centre moves, as measured."""
    if len(trace.error_t):
        lines(ax, trace.error_t, trace.errors, lw=0.8)
    ax.axhline(trace.capture_distance, color='orange', ls=':', lw=1,
               label=f'capture distance ({trace.capture_distance:g} m)')
    if trace.capture_time is not None:
        ax.axvline(trace.capture_time, color='k', ls='--', lw=0.8,
                   label=f'captured ({trace.capture_time:.1f} s)')
    ax.set_yscale('symlog', linthresh=0.01)
    ax.set_ylim(bottom=0.0)
    ax.set_xlabel('t [s]')
    ax.set_ylabel('distance to the slot [m]')
    ax.set_title('Slot errors of a moving formation (Fig. 6)')
    ax.legend(fontsize=7)


def inter_robot(ax, t, poses, body=None):
    """Fig. 3: inter-robot distances over time; with a ``body``, the gaps between bodies (M19)."""
    xy = poses[:, :, :2]
    n = xy.shape[1]
    if body is not None and not body.is_point and n <= PAIRWISE_LIMIT:
        i, j = np.triu_indices(n, 1)
        gaps = body.gaps(poses[:, i].reshape(-1, 3), poses[:, j].reshape(-1, 3))
        lines(ax, t, gaps.reshape(len(t), -1), lw=0.7)
        ax.set_title('Gaps between the bodies (Fig. 3)')
    elif n <= PAIRWISE_LIMIT:
        i, j = np.triu_indices(n, 1)
        lines(ax, t, np.linalg.norm(xy[:, i] - xy[:, j], axis=-1), lw=0.7)
        ax.set_title('Inter-robot distances (Fig. 3)')
    else:
        lines(ax, t, np.array([nearest_distances(p) for p in xy]), lw=0.5)
        ax.set_title('Nearest-neighbour distance of each robot (Fig. 3)')
    ax.axhline(COLLISION_DISTANCE, color='r', ls='--', lw=1, label='collision (0.1 m)')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('distance [m]')
    ax.legend(fontsize=7)


def goal_distance(ax, t, poses, goals):
    """Fig. 4: each robot's distance to its goal over time."""
    lines(ax, t, np.linalg.norm(poses[:, :, :2] - goals[None, :, :2], axis=-1), lw=0.8)
    ax.set_xlabel('t [s]')
    ax.set_ylabel('distance to goal [m]')
    ax.set_title('Distances to the goals (Fig. 4)')


def obstacle_clearance(ax, t, poses, obstacles, margin):
    """Each robot's distance to the nearest obstacle over time (with a map)."""
    n = poses.shape[1]
    clearance = obstacles.clearance(poses[:, :, :2].reshape(-1, 2)).reshape(len(t), n)
    lines(ax, t, clearance, lw=0.8)
    ax.axhline(COLLISION_DISTANCE, color='r', ls='--', lw=1, label='contact (0.1 m)')
    ax.axhline(margin, color='orange', ls=':', lw=1, label=f'safety margin ({margin:g} m)')
    ax.set_xlabel('t [s]')
    ax.set_ylabel('distance to the nearest obstacle [m]')
    ax.set_title('Obstacle clearance of each robot')
    ax.legend(fontsize=7)


def write_all(out_dir, t, poses, goals, title='', obstacles=None, intruders=None, margin=0.12,
              body=None, trace=None):
    """
    Write fig2_trajectories.png, fig3_inter_robot_distances.png, fig4_goal_distances.png.

    With a map also fig5_obstacle_clearance.png; with a ``body`` (footprint.Body) Fig. 2
    draws it and Fig. 3 shows the gaps between bodies; with a moving formation's ``trace``
    (SlotTrace) Fig. 2 draws its path and the team on it, and fig6_formation_error.png
    the slot errors. Returns the paths written.
    """
    def fig2(ax):
        trajectories(ax, poses, goals, obstacles, intruders, body)
        if trace is not None:
            team_on_path(ax, t, poses, trace)
            ax.legend(loc='upper right', fontsize=7)

    paths = []
    figures = [('fig2_trajectories.png', fig2),
               ('fig3_inter_robot_distances.png', lambda ax: inter_robot(ax, t, poses, body)),
               ('fig4_goal_distances.png', lambda ax: goal_distance(ax, t, poses, goals))]
    if obstacles is not None:
        figures.append(('fig5_obstacle_clearance.png',
                        lambda ax: obstacle_clearance(ax, t, poses, obstacles, margin)))
    if trace is not None:
        figures.append(('fig6_formation_error.png',
                        lambda ax: formation_error(ax, trace)))
    for name, draw in figures:
        fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=110)
        draw(ax)
        if title:
            fig.suptitle(title, fontsize=9)
        fig.tight_layout()
        path = f'{out_dir}/{name}'
        fig.savefig(f'{path}.part', format='png')    # whole or not at all, at any stop
        os.replace(f'{path}.part', path)
        plt.close(fig)
        paths.append(path)
    return paths
