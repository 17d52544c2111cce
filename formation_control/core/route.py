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

CELL = 0.25           # m, the planning grid's cell, at least the map's resolution
STEPS = (1, 0), (0, 1), (1, 1), (1, -1)
COARSE = 16           # a segment's samples looked up first (_judge)
SLOPE = np.sqrt(2.0)  # the clearance field's steepest slope: bilinear on a distance field


def segments_clear(obstacles, starts, ends, clearance):
    """
    Return whether each segment starts[m] -> ends[m] keeps ``clearance`` [m]: (M,) bool.

    Each is judged at evenly spaced samples (its ends included), at most half a map cell
    apart; _judge rules on most from a few of them. ``starts`` and ``ends``: (M, 2), or
    one of them (2,) for all.
    """
    segments = _segments(obstacles, starts, ends)
    clear, unsure = _judge(obstacles, segments, clearance)
    clear[unsure] = _lowest(obstacles, [v[unsure] for v in segments], 1) >= clearance
    return clear


def _segments(obstacles, starts, ends):
    """Return the segments' starts (M, 2), ends - starts (M, 2) and sample counts (M,)."""
    starts, ends = (np.atleast_2d(v) for v in np.broadcast_arrays(
        np.asarray(starts, dtype=float), np.asarray(ends, dtype=float)))
    delta = ends - starts
    count = np.maximum(2, np.ceil(np.hypot(delta[:, 0], delta[:, 1])
                                  / (0.5 * obstacles.resolution)).astype(int) + 1)
    return starts, delta, count


def _judge(obstacles, segments, clearance):
    """
    Return (clear, unsure), (M,) bool each: what every COARSE-th sample and the end tell.

    A segment fails if one of them lacks the clearance, and keeps it at every sample if
    each of them has SLOPE * COARSE / 2 sample spacings more (the clearance changes by at
    most SLOPE per m, and every sample is that near one of them); else it is unsure.
    """
    _, delta, count = segments
    low = _lowest(obstacles, segments, COARSE)
    spacing = np.hypot(delta[:, 0], delta[:, 1]) / (count - 1)
    clear = low >= clearance + SLOPE * 0.5 * COARSE * spacing
    return clear, ~clear & (low >= clearance)


def _lowest(obstacles, segments, every):
    """Return the least clearance (M,) of samples 0, every, 2 every, ... and the end of each."""
    starts, delta, count = segments
    if not len(count):
        return np.zeros(0)
    taken = (count - 2) // every + 2
    first = np.cumsum(taken) - taken
    segment = np.repeat(np.arange(len(count)), taken)
    k = every * (np.arange(segment.size) - first[segment])
    k[first + taken - 1] = count - 1
    f = k * (1.0 / (count - 1))[segment]                    # 0 ... 1 along each segment
    f[first + taken - 1] = 1.0
    return np.minimum.reduceat(obstacles.clearance(starts[segment] + f[:, None]
                                                   * delta[segment]), first)


def segment_clear(obstacles, a, b, clearance):
    """Return whether the segment a -> b keeps ``clearance`` [m] everywhere (segments_clear)."""
    return bool(segments_clear(obstacles, a, b, clearance)[0])


class Router:
    """
    Routes on one OccupancyMap; the planning graph of each clearance is built once.

    ``cell`` [m]: the planning grid's cell (rounded to whole map cells).
    """

    def __init__(self, obstacles, cell=CELL):
        self.map = obstacles
        self.stride = max(1, int(round(cell / obstacles.resolution)))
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

    def graph(self, clearance):
        """Return the 8-connected graph of the free cells, their flat indices and the mask."""
        if clearance not in self._graphs:
            from scipy.sparse import coo_matrix     # only with a map: ~0.1 s to import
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
            index = np.flatnonzero(free)
            self._graphs[clearance] = graph, index, free.reshape(self.shape)
        return self._graphs[clearance]

    def nearest(self, point, clearance):
        """
        Return the flat index of the free cell whose middle is nearest ``point`` (2,).

        The first in flat order among equals, as an argmin over all free cells gives it; the
        cells looked at are a window round the point, grown until no cell outside it can be
        as near.
        """
        mask = self.graph(clearance)[2]
        point = np.asarray(point, dtype=float)[:2]
        shape = np.array(self.shape)
        at = ((point - self.map.origin) / self.map.resolution - 0.5) / self.stride
        centre = np.minimum(np.maximum(np.rint(at).astype(int), 0), shape - 1)
        width = 2
        while True:
            lo, hi = np.maximum(centre - width, 0), np.minimum(centre + width + 1, shape)
            i, j = np.nonzero(mask[lo[0]:hi[0], lo[1]:hi[1]])
            index = (lo[0] + i) * self.shape[1] + lo[1] + j         # ascending flat order
            outside = [k for a in (0, 1) for k in ((a, lo[a] - 1), (a, hi[a])) if
                       0 <= k[1] < shape[a]]
            if index.size:
                gap = np.sum((self.centres(index) - point) ** 2, axis=1)
                best = int(np.argmin(gap))
                if all(gap[best] < self._line_gap(point, a, k) for a, k in outside):
                    return int(index[best])
            if not outside:
                raise ValueError('the planning grid has no free cell')
            width *= 2

    def _line_gap(self, point, axis, k):
        """Return the squared distance from ``point`` to the middles of grid line ``k``."""
        middle = self.map.origin[axis] + (k * self.stride + 0.5) * self.map.resolution
        return (middle - point[axis]) ** 2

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
        graph, free, _ = self.graph(clearance)
        if not free.size:
            return None
        a, b = (self.nearest(p, clearance) for p in (start, end))
        from scipy.sparse.csgraph import dijkstra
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
            clear, unsure = _judge(self.map, segments, clearance)
            j = i + 1
            for m in np.flatnonzero(clear | unsure)[::-1]:      # the farthest first
                if clear[m] or _lowest(self.map, [v[m:m + 1] for v in segments],
                                       1)[0] >= clearance:
                    j = ends[m]
                    break
            kept.append(path[j])
            i = j
        return np.array(kept)


def pad(polylines, k=None):
    """
    Return polylines (each (K_i, 2), K_i >= 2) as one array (N, K, 2), ends repeated.

    K: the longest K_i unless given.
    """
    k = max(len(p) for p in polylines) if k is None else k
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
