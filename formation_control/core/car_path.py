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
Car paths round a map's obstacles: hybrid A* over Reeds-Shepp arcs (math M23).

A search over the poses a car reaches from its start by pieces of STEP m: arcs of the
planning radius r (turn -1 right, +1 left) and straight runs (turn 0), each driven forwards
or in reverse. Poses are binned into cells of BIN m and HEADINGS headings, with the
direction they were reached in. A piece costs its length, (1 + CROWD (prefer - c) / prefer)
times where its least clearance c is below ``prefer``, and CUSP m more where it changes the
direction of travel. The heuristic is WEIGHT times the shortest 8-connected route of a
planning grid of HEURISTIC_CELL that keeps ``least`` (Dijkstra from the goal, once per
plan, out to a reach and further only when looked up beyond it: _RouteField): a weighted
A*, trading a few per cent of length for far fewer expanded poses. From the start, then
from every SHOTS expanded poses together, the shortest Reeds-Shepp path to the goal (M17)
is tried: the cheapest that keeps the clearance ends the search. So where the shortest car
path from the start keeps it, it is the plan, as in the open plane.

A piece keeps the clearance when the body's cover keeps ``least`` at samples at most half
a map cell apart; starting closer than ``least`` (a robot pressed to a wall), a piece keeps
at least the clearance it starts with. Paths are lists of (turn, signed length [m]), as
reeds_shepp.shortest_path gives them.
"""
import heapq

import numpy as np

from . import reeds_shepp
from .route import Router

STEP = 1.0              # m, a search piece's length
BIN = 0.5               # m, the search's cell
HEADINGS = 72           # heading bins (5 degrees)
CROWD = 2.0             # a piece at no clearance costs 1 + CROWD times its length
CUSP = 1.0              # m, the cost of a change of direction
MAX_EXPANSIONS = 4000   # poses expanded before a plan is given up
SHOTS = 16              # the expanded poses whose Reeds-Shepp shots are tried together
HEURISTIC_CELL = 0.5    # m, the heuristic's grid
WEIGHT = 1.5            # the heuristic's weight (planning_cost.py: 3 % longer, 3x faster)
COARSE = 0.5            # m, a shot's samples looked up first
REACH = 1.2             # the heuristic's Dijkstra first reaches REACH times the straight
REACH_MARGIN = 2.0      # line start - goal, plus REACH_MARGIN m (further when looked up)
PIECES = [(turn, direction) for direction in (1.0, -1.0) for turn in (0, 1, -1)]


class CarPlanner:
    """
    Car paths on one OccupancyMap for a body (footprint.Body) at planning radius r [m].

    ``least``: the clearance [m] a path keeps; ``prefer``: the clearance from which a
    piece costs only its length (least <= prefer).
    """

    def __init__(self, obstacles, body, radius, least, prefer):
        self.map, self.body, self.radius = obstacles, body, radius
        self.least, self.prefer = least, prefer
        self.router = Router(obstacles, HEURISTIC_CELL)
        self.spacing = 0.5 * obstacles.resolution
        count = int(np.ceil(STEP / self.spacing))
        fraction = np.arange(1, count + 1) / count
        turns, directions = np.array(PIECES).T
        self.piece_k = np.repeat(turns / radius, len(fraction))
        self.piece_s = (directions[:, None] * STEP * fraction[None, :]).ravel()
        self.pieces = len(PIECES), len(fraction)

    def clearance(self, poses):
        """Return the body cover's clearance [m] at ``poses`` (..., 3), (...)."""
        poses = np.asarray(poses, dtype=float)
        flat = self.body.centres(poses.reshape(-1, 3))
        return (self.map.clearance(flat) - self.body.radius_cover).reshape(poses.shape[:-1])

    def plan(self, start, goal):
        """
        Return the path from ``start`` to ``goal`` (3,) that keeps the clearance, or None.

        None where the grid has no route from a start that keeps ``least``, or where no path
        is found within MAX_EXPANSIONS expanded poses.
        """
        start, goal = np.asarray(start, dtype=float)[:3], np.asarray(goal, dtype=float)[:3]
        reach = REACH * float(np.hypot(*(start[:2] - goal[:2]))) + REACH_MARGIN
        distance = _RouteField(self.router, self.least, goal, reach)
        floor = min(self.least, float(self.clearance(start)))
        if floor >= self.least and not np.isfinite(distance.lengths([start])[0]):
            return None
        tree = _Tree(start, floor)
        goal_floor = min(self.least, float(self.clearance(goal)))
        heap, closed, batch = [(_heuristic(distance, [start])[0], 0)], set(), []
        while heap and len(closed) < MAX_EXPANSIONS:
            _, node = heapq.heappop(heap)
            key = self._key(tree.poses[node], tree.moves[node])
            if key in closed:
                continue
            closed.add(key)
            batch.append(node)
            children = list(self._children(tree.poses[node], tree.moves[node],
                                           tree.floors[node]))
            ahead = _heuristic(distance, [pose for pose, *_ in children])
            for (pose, move, cost, low), h in zip(children, ahead):
                child = tree.add(node, pose, move, cost, low)
                heapq.heappush(heap, (tree.costs[child] + h, child))
            if len(batch) == 1 + SHOTS * (len(closed) > 1) or not heap:
                shot = self._shots(tree, batch, goal, goal_floor)
                if shot is not None:
                    return shot
                batch = []
        return None

    def _children(self, pose, move, floor):
        """Yield (pose, (turn, length), cost, floor) of each piece from ``pose`` that keeps it."""
        ends = reeds_shepp.drive(pose, self.piece_k, self.piece_s)
        clear = self.clearance(ends).reshape(self.pieces).min(axis=1)
        ends = ends.reshape(*self.pieces, 3)[:, -1]
        for (turn, direction), end, low in zip(PIECES, ends, clear):
            if low < floor:
                continue
            cost = STEP * (1.0 + CROWD * max(0.0, self.prefer - low) / self.prefer)
            if move is not None and move[1] * direction < 0.0:
                cost += CUSP
            yield end, (turn, direction * STEP), cost, min(self.least, max(floor, low))

    def _shots(self, tree, nodes, goal, goal_floor):
        """
        Return the cheapest path that ends in a Reeds-Shepp shot from one of ``nodes``.

        The shots of all of them are found and looked up every COARSE m in one vectorised
        pass, then those that pass are judged at every sample, cheapest first: a shot counts
        where it keeps its node's floor (and the goal's). None where none does.
        """
        poses = np.array([tree.poses[i] for i in nodes])
        paths = reeds_shepp.shortest_paths(poses, np.broadcast_to(goal, poses.shape),
                                           self.radius)
        floors = np.minimum([tree.floors[i] for i in nodes], goal_floor)
        costs = [tree.costs[node] + sum(abs(length) for _, length in path)
                 for node, path in zip(nodes, paths)]
        rough = self._lowest(poses, paths, COARSE) >= floors
        for m in sorted(np.flatnonzero(rough), key=lambda m: costs[m]):
            if self._lowest(poses[m:m + 1], paths[m:m + 1], self.spacing)[0] >= floors[m]:
                return _joined(tree.path_to(nodes[m]) + paths[m])
        return None

    def _lowest(self, poses, paths, spacing):
        """
        Return the least clearance (M,) of each path from its pose (M, 3), sampled.

        Samples at most ``spacing`` apart along each path (its end included; inf for a path
        of no length). The paths' pieces padded to one array, their starts driven together.
        """
        pieces = max(1, max(len(path) for path in paths))
        turn, length = np.zeros((len(paths), pieces)), np.zeros((len(paths), pieces))
        for m, path in enumerate(paths):
            for j, (k, v) in enumerate(path):
                turn[m, j], length[m, j] = k, v
        curvature = turn / self.radius
        starts = [np.asarray(poses, dtype=float)]
        for j in range(pieces - 1):
            starts.append(reeds_shepp.drive(starts[-1], curvature[:, j], length[:, j]))
        starts = np.stack(starts, axis=1)                                   # (M, P, 3)
        count = np.ceil(np.abs(length) / spacing).astype(int).ravel()
        piece = np.repeat(np.arange(count.size), count)
        if not piece.size:
            return np.full(len(paths), np.inf)
        first = np.cumsum(count) - count
        step = np.arange(piece.size) - first[piece] + 1
        s = length.ravel()[piece] * step / count[piece]
        samples = reeds_shepp.drive(starts.reshape(-1, 3)[piece], curvature.ravel()[piece], s)
        low = np.full(len(paths), np.inf)
        owner = piece // pieces
        np.minimum.at(low, owner, self.clearance(samples))
        return low

    def _key(self, pose, move):
        """Return the search bin of ``pose`` reached by ``move``."""
        heading = int(np.floor(pose[2] % (2.0 * np.pi) / (2.0 * np.pi) * HEADINGS)) % HEADINGS
        return (int(np.floor(pose[0] / BIN)), int(np.floor(pose[1] / BIN)), heading,
                0 if move is None else int(np.sign(move[1])))


def _heuristic(distance, poses):
    """Return WEIGHT times the route lengths (_RouteField) from ``poses``, 0 where none."""
    value = distance.lengths(poses)
    return np.where(np.isfinite(value), WEIGHT * value, 0.0)


class _RouteField:
    """
    The planning grid's route lengths to one goal: Dijkstra from it, out to a reach.

    A cell that is not free itself takes its best free neighbour's length plus the step to
    it: a pose that keeps ``least`` may lie in a cell whose middle does not (a door narrower
    than two cells), and its route starts next door. Lengths up to the reach [m] are those
    of the whole grid; a lookup that meets a longer one (or none) has the field found again
    without a limit, so every length looked up is the whole grid's.
    """

    def __init__(self, router, least, goal, reach):
        self.router, self.least, self.goal = router, least, goal
        self._search(reach)

    def _search(self, reach):
        """Find the grid's lengths to the goal up to ``reach`` [m] (inf beyond and cut off)."""
        from scipy.sparse.csgraph import dijkstra   # only with a map: ~0.1 s to import
        graph, free, _ = self.router.graph(self.least)
        if not free.size:
            self.grid, self.reach = np.full(int(np.prod(self.router.shape)), np.inf), np.inf
            return
        self.reach = reach
        nearest = self.router.nearest(self.goal, self.least)
        grid = dijkstra(graph, indices=nearest, limit=reach).reshape(self.router.shape)
        padded = np.pad(grid, 1, constant_values=np.inf)
        rows, cols = grid.shape
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                step = np.hypot(di, dj) * self.router.cell
                grid = np.minimum(grid, padded[1 + di:1 + di + rows, 1 + dj:1 + dj + cols] + step)
        self.grid = grid.ravel()

    def lengths(self, poses):
        """Return the route lengths [m] from ``poses`` (K, 3) to the goal (inf: none)."""
        router = self.router
        rows, cols = router.shape
        xy = np.asarray(poses, dtype=float).reshape(-1, 3)[:, :2]
        i, j = np.rint(((xy - router.map.origin) / router.map.resolution - 0.5)
                       / router.stride).astype(int).T
        # np.minimum / np.maximum: np.clip checks an int array's limits at every call
        value = self.grid[np.minimum(np.maximum(i, 0), rows - 1) * cols
                          + np.minimum(np.maximum(j, 0), cols - 1)]
        if value.size and value.max() > self.reach:
            self._search(np.inf)
            return self.lengths(poses)
        return value


class _Tree:
    """The search's poses (3,), their costs, parents, pieces and clearance floors."""

    def __init__(self, start, floor):
        self.poses, self.costs, self.parents = [start], [0.0], [-1]
        self.moves, self.floors = [None], [floor]

    def add(self, parent, pose, move, cost, floor):
        """Add ``pose``, reached from ``parent`` by ``move`` at ``cost``; return its index."""
        self.poses.append(pose)
        self.costs.append(self.costs[parent] + cost)
        self.parents.append(parent)
        self.moves.append(move)
        self.floors.append(floor)
        return len(self.poses) - 1

    def path_to(self, node):
        """Return the pieces from the start to ``node``."""
        path = []
        while self.parents[node] >= 0:
            path.append(self.moves[node])
            node = self.parents[node]
        return path[::-1]


def _joined(path):
    """Return ``path`` with consecutive pieces of the same turn and direction merged."""
    merged = []
    for turn, length in path:
        if merged and merged[-1][0] == turn and merged[-1][1] * length > 0.0:
            merged[-1] = (turn, merged[-1][1] + length)
        else:
            merged.append((turn, length))
    return merged
