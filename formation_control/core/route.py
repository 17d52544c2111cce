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
Routes round a map's obstacles: waypoints whose straight segments keep a clearance (M16).

The map's distance field is sampled on a planning grid of cells about ``CELL`` wide; a cell
is free where its clearance is at least the wanted one. The shortest 8-connected path of
free cells (Dijkstra, scipy.sparse.csgraph) from the start to the end is then shortened:
from each waypoint, the farthest later point of the path that a straight segment reaches
with the clearance kept. Points are (x, y) in m, arrays (K, 2).
"""
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

CELL = 0.25           # m, the planning grid's cell, at least the map's resolution
STEPS = (1, 0), (0, 1), (1, 1), (1, -1)
COARSE = 16           # a segment's samples looked up first, to rule it out


def segments_clear(obstacles, starts, ends, clearance):
    """
    Return whether each segment starts[m] -> ends[m] keeps ``clearance`` [m]: (M,) bool.

    Each is sampled at evenly spaced points (its ends included), at most half a map cell
    apart. Every COARSE-th sample of all segments is looked up first: a segment that fails
    at one of them fails, the others are looked up in full. ``starts`` and ``ends``: (M, 2),
    or one of them (2,) for all.
    """
    segments = _segments(obstacles, starts, ends)
    clear = _samples_clear(obstacles, segments, clearance, COARSE)
    rest = np.flatnonzero(clear)
    clear[rest] = _samples_clear(obstacles, [v[rest] for v in segments], clearance, 1)
    return clear


def _segments(obstacles, starts, ends):
    """Return the segments' starts (M, 2), ends - starts (M, 2) and sample counts (M,)."""
    ends = np.atleast_2d(np.asarray(ends, dtype=float))
    starts = np.broadcast_to(np.asarray(starts, dtype=float), ends.shape)
    delta = np.broadcast_to(ends, starts.shape) - starts
    count = np.maximum(2, np.ceil(np.hypot(delta[:, 0], delta[:, 1])
                                  / (0.5 * obstacles.resolution)).astype(int) + 1)
    return starts, delta, count


def _samples_clear(obstacles, segments, clearance, every):
    """Return whether samples 0, every, 2 every, ... along each of _segments' keep it, (M,)."""
    starts, delta, count = segments
    taken = (count - 1) // every + 1
    first = np.cumsum(taken) - taken
    segment = np.repeat(np.arange(len(count)), taken)
    k = every * (np.arange(segment.size) - first[segment])
    f = k * (1.0 / (count - 1))[segment]                    # 0 ... 1 along each segment
    f[k == count[segment] - 1] = 1.0
    ok = obstacles.clearance(starts[segment] + f[:, None] * delta[segment]) >= clearance
    return np.logical_and.reduceat(ok, first) if len(count) else np.zeros(0, dtype=bool)


def segment_clear(obstacles, a, b, clearance):
    """Return whether the segment a -> b keeps ``clearance`` [m] everywhere (segments_clear)."""
    return bool(segments_clear(obstacles, a, b, clearance)[0])


class Router:
    """Routes on one OccupancyMap; the planning graph of each clearance is built once."""

    def __init__(self, obstacles):
        self.map = obstacles
        self.stride = max(1, int(round(CELL / obstacles.resolution)))
        field = obstacles.field[::self.stride, ::self.stride]
        self.shape = field.shape
        self.clearance = field - 0.5 * obstacles.resolution      # at the coarse cell centres
        self.cell = self.stride * obstacles.resolution
        self._graphs = {}

    def centres(self, index):
        """Return the middle points, (K, 2), of planning-grid cells given by flat index."""
        i, j = np.unravel_index(index, self.shape)
        step = np.column_stack([i, j]) * self.stride + 0.5
        return self.map.origin + step * self.map.resolution

    def _graph(self, clearance):
        """Return the 8-connected graph of the free cells and their flat indices."""
        if clearance not in self._graphs:
            free = (self.clearance >= clearance).ravel()
            i, j = np.indices(self.shape).reshape(2, -1)
            rows, cols, weights = [], [], []
            for di, dj in STEPS:
                i2, j2 = i + di, j + dj
                inside = (i2 >= 0) & (i2 < self.shape[0]) & (j2 >= 0) & (j2 < self.shape[1])
                src = np.ravel_multi_index((i[inside], j[inside]), self.shape)
                dst = np.ravel_multi_index((i2[inside], j2[inside]), self.shape)
                both = free[src] & free[dst]
                rows.append(src[both])
                cols.append(dst[both])
                weights.append(np.full(both.sum(), np.hypot(di, dj) * self.cell))
            graph = coo_matrix((np.concatenate(weights),
                                (np.concatenate(rows), np.concatenate(cols))),
                               shape=(free.size, free.size))
            graph = (graph + graph.T).tocsr()            # both ways, once
            self._graphs[clearance] = (graph, np.flatnonzero(free))
        return self._graphs[clearance]

    def _nearest_free(self, point, clearance, free_index):
        """Return the flat index of the free planning cell whose middle is nearest ``point``."""
        # near the point's own cell first: a free cell nearer than (reach + 1/2) cells is
        # nearer than any outside the window; ties go to the lowest index, as in a search of all
        u = ((point - self.map.origin) / self.map.resolution - 0.5) / self.stride
        i, j = np.round(u).astype(int)
        for reach in (2, 8):
            rows = np.arange(max(0, i - reach), min(self.shape[0], i + reach + 1))
            cols = np.arange(max(0, j - reach), min(self.shape[1], j + reach + 1))
            window = (rows[:, None] * self.shape[1] + cols[None, :]).ravel()
            window = window[self.clearance.ravel()[window] >= clearance]
            if window.size:
                gap = np.sum((self.centres(window) - point) ** 2, axis=1)
                best = np.argmin(gap)
                if gap[best] < ((reach + 0.5) * self.cell) ** 2:
                    return window[best]
        return free_index[np.argmin(np.sum((self.centres(free_index) - point) ** 2, axis=1))]

    def route(self, start, end, clearance):
        """
        Return waypoints (K, 2) from ``start`` to ``end`` (its last row), or None.

        Every segment keeps ``clearance`` except where ``start`` or ``end`` themselves have
        less (then the segment from or to them keeps theirs); None: no route keeps it.
        """
        start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        own = min(clearance, *self.map.clearance(np.array([start, end])))
        if segment_clear(self.map, start, end, own):
            return end[None, :]
        graph, free_index = self._graph(clearance)
        if not free_index.size:
            return None
        a = self._nearest_free(start, clearance, free_index)
        b = self._nearest_free(end, clearance, free_index)
        dist, pred = dijkstra(graph, indices=a, return_predecessors=True)
        if not np.isfinite(dist[b]):
            return None
        cells = [b]
        while cells[-1] != a:
            cells.append(pred[cells[-1]])
        path = np.vstack([start, self.centres(np.array(cells[::-1])), end])
        return self._shorten(path, own)

    def _shorten(self, path, clearance):
        """Keep, from each kept point, the farthest later point a clear segment reaches."""
        kept, i, last = [], 0, len(path) - 1
        while i < last:
            ends = np.arange(i + 2, last + 1)
            segments = _segments(self.map, path[i], path[ends])
            j = i + 1
            # those clear at every COARSE-th sample, the farthest first, looked up in full
            for m in np.flatnonzero(_samples_clear(self.map, segments, clearance, COARSE))[::-1]:
                if _samples_clear(self.map, [v[m:m + 1] for v in segments], clearance, 1)[0]:
                    j = ends[m]
                    break
            kept.append(path[j])
            i = j
        return np.array(kept)


def pad(polylines):
    """Return polylines (each (K_i, 2), K_i >= 2) as one array (N, K, 2), ends repeated."""
    k = max(len(p) for p in polylines)
    out = np.empty((len(polylines), k, 2))
    for i, p in enumerate(polylines):
        out[i, :len(p)], out[i, len(p):] = p, p[-1]
    return out


def arc_lengths(polylines):
    """Return the arc length (N, K) at each vertex of polylines (N, K, 2), 0 at the first."""
    step = np.hypot(*np.moveaxis(np.diff(polylines, axis=1), -1, 0))
    return np.concatenate([np.zeros((len(polylines), 1)), np.cumsum(step, axis=1)], axis=1)


def project(polylines, points):
    """Return the arc length (N,) of each polyline's point closest to its point (N, 2)."""
    a, ab = polylines[:, :-1], np.diff(polylines, axis=1)
    length2 = np.maximum(np.sum(ab * ab, axis=-1), 1e-18)
    f = np.clip(np.sum((points[:, None, :] - a) * ab, axis=-1) / length2, 0.0, 1.0)
    gap = np.hypot(*np.moveaxis(a + f[..., None] * ab - points[:, None, :], -1, 0))
    rows, k = np.arange(len(points)), np.argmin(gap, axis=1)
    return arc_lengths(polylines)[rows, k] + f[rows, k] * np.sqrt(length2[rows, k])


def point_at(polylines, s):
    """Return the point (N, 2) at arc length s (N,) along each polyline, clipped to its ends."""
    lengths = arc_lengths(polylines)
    rows = np.arange(len(s))
    k = np.clip(np.sum(lengths <= s[:, None], axis=1) - 1, 0, polylines.shape[1] - 2)
    a, b = polylines[rows, k], polylines[rows, k + 1]
    span = np.maximum(lengths[rows, k + 1] - lengths[rows, k], 1e-12)
    return a + np.clip((s - lengths[rows, k]) / span, 0.0, 1.0)[:, None] * (b - a)
