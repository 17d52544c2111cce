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
An animation of a run, drawn from its pose history: an MP4 if ffmpeg is present, else a GIF.

Arrays as in figures.py: ``t`` (T,), ``poses`` (T, N, 3), ``goals`` (N, 3), ``intruders``
(T, K, 3) or None; ``obstacles`` an OccupancyMap or None.
"""
import matplotlib

matplotlib.use('Agg')
from matplotlib import animation  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .figures import draw_map  # noqa: E402

FPS = 10
SPEEDUP = 2.0       # simulated seconds per second of the animation
TRAIL = 3.0         # s of path drawn behind each robot


def frames(t, speedup=SPEEDUP, fps=FPS):
    """Return the sample indices (F,) of the frames: one per speedup / fps seconds of run."""
    wanted = np.arange(0.0, t[-1] + 1e-9, speedup / fps)
    return np.unique(np.minimum(np.searchsorted(t, wanted), len(t) - 1))


def animate(out_dir, t, poses, goals, obstacles=None, intruders=None, title='', body=None,
            trace=None):
    """
    Write run.mp4 (ffmpeg) or run.gif (Pillow) into ``out_dir``; return its path.

    With a ``body`` (footprint.Body, not a point) each car is drawn as its outline too; with
    a moving formation's ``trace`` (figures.SlotTrace) its path and the moving slots (x).
    """
    fig, ax = plt.subplots(figsize=(5.6, 5.2), dpi=80)
    draw_map(ax, obstacles)
    everything = np.concatenate([poses[:, :, :2].reshape(-1, 2), goals[:, :2]]
                                + ([] if trace is None else [trace.centre]))
    low, high = everything.min(axis=0) - 1.5, everything.max(axis=0) + 1.5
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_aspect('equal')
    ax.quiver(goals[:, 0], goals[:, 1], np.cos(goals[:, 2]), np.sin(goals[:, 2]), color='k',
              scale=25, width=0.004)
    n = poses.shape[1]
    colours = plt.cm.viridis(np.linspace(0, 1, n))
    trails = [ax.plot([], [], color=colours[i], lw=1)[0] for i in range(n)]
    cars = ax.quiver(poses[0, :, 0], poses[0, :, 1], np.cos(poses[0, :, 2]),
                     np.sin(poses[0, :, 2]), color=colours, scale=30, width=0.006)
    intruder = ax.plot([], [], 'rs', ms=6, label='intruder')[0] if intruders is not None else None
    bodies = None
    if body is not None and not body.is_point:
        bodies = ax.add_collection(LineCollection(body.closed_outlines(poses[0]), colors=colours,
                                                  linewidths=0.8))
    slots = None
    if trace is not None:
        ax.plot(*trace.centre.T, color='0.6', ls='--', lw=0.8)
        slots = ax.plot([], [], 'kx', ms=4)[0]
    clock = ax.text(0.02, 0.97, '', transform=ax.transAxes, va='top', fontsize=8)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    fig.tight_layout()
    trail_samples = max(1, int(TRAIL / max(np.median(np.diff(t)), 1e-9))) if len(t) > 1 else 1

    def draw(k):
        for i, line in enumerate(trails):
            line.set_data(poses[max(0, k - trail_samples):k + 1, i, 0],
                          poses[max(0, k - trail_samples):k + 1, i, 1])
        cars.set_offsets(poses[k, :, :2])
        cars.set_UVC(np.cos(poses[k, :, 2]), np.sin(poses[k, :, 2]))
        if intruder is not None:
            intruder.set_data(intruders[k, :, 0], intruders[k, :, 1])
        if bodies is not None:
            bodies.set_segments(body.closed_outlines(poses[k]))
        if slots is not None:
            slots.set_data(trace.slots[k, :, 0], trace.slots[k, :, 1])
        clock.set_text(f't = {t[k]:5.1f} s')
        return trails + [cars, clock]

    movie = animation.FuncAnimation(fig, draw, frames=frames(t), blit=False)
    mp4 = animation.FFMpegWriter.isAvailable()
    path = f"{out_dir}/run.{'mp4' if mp4 else 'gif'}"
    movie.save(path, writer=animation.FFMpegWriter(fps=FPS) if mp4
               else animation.PillowWriter(fps=FPS))
    plt.close(fig)
    return path
