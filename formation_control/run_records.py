"""The supervisor's run folder: distances.csv, goal_errors.csv, bag/ (rosbag2, MCAP),
status.json and summary.json. CSV rows are flushed as they are written; the bag is kept
in short complete parts until it is closed (bag_recorder)."""
import csv
import json
import os

import numpy as np

from .bag_recorder import BagRecorder, recover_bag

POSE_TYPE = "geometry_msgs/msg/Pose2D"


def fresh_folder(path):
    """``path`` itself if it holds no run yet, else the first free ``path.K`` (K = 2, 3, ...).
    A run found cut short by a crash gets its bag rebuilt from the complete parts."""
    candidate, k = path, 1
    while os.path.exists(os.path.join(candidate, "distances.csv")):
        recover_bag(os.path.join(candidate, "bag"))
        k += 1
        candidate = f"{path}.{k}"
    os.makedirs(candidate, exist_ok=True)
    return candidate


def _atomic_json(path, data):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2)
    os.replace(tmp, path)


class RunRecords:
    def __init__(self, out_dir, n):
        self.folder = fresh_folder(out_dir)
        self.pairs = np.triu_indices(n, 1)
        self._distances = self._csv("distances.csv",
                                    ["t"] + [f"d_{i}_{j}" for i, j in zip(*self.pairs)])
        self._errors = self._csv("goal_errors.csv", ["t"] + [f"e_{i}" for i in range(n)]
                                 + [f"heading_deg_{i}" for i in range(n)])
        self.bag = BagRecorder(os.path.join(self.folder, "bag"),
                               {f"/robot_{i}/{kind}": POSE_TYPE
                                for i in range(n) for kind in ("pose", "goal")})

    def _csv(self, name, header):
        fh = open(os.path.join(self.folder, name), "w", newline="", encoding="utf-8")
        writer = csv.writer(fh)
        writer.writerow(header)
        fh.flush()
        return fh, writer

    def sample(self, t, poses, pos_err, head_err):
        xy = poses[:, :2]
        d = np.linalg.norm(xy[self.pairs[0]] - xy[self.pairs[1]], axis=1)
        for (fh, writer), row in ((self._distances, d), (self._errors, np.r_[pos_err, head_err])):
            writer.writerow([f"{t:.4f}", *(f"{v:.6f}" for v in row)])
            fh.flush()

    def bag_write(self, topic, data, t_ns):
        if self.bag is not None:
            self.bag.write(topic, data, t_ns)

    def write_status(self, status):
        _atomic_json(os.path.join(self.folder, "status.json"), status)

    def write_summary(self, summary):
        _atomic_json(os.path.join(self.folder, "summary.json"), summary)

    def close(self):
        for fh, _ in (self._distances, self._errors):
            fh.close()
        if self.bag is not None:
            self.bag.close()
            self.bag = None
