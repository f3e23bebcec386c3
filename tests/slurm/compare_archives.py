#!/usr/bin/python3
"""Compares two sweep archives task by task, bit for bit.

    compare_archives.py A.h5 B.h5

Every dataset whose first index is the task slot is compared row by row, the rows matched by
tasks/key (a merged archive's slots are in its inputs' order, not the sweep's), apart from the
fields that legitimately differ between runs (wall clock, speed, attempts, update time,
messages). Both archives must hold the same tasks, all finished, and the same /parameters.
Prints one line per difference (at most 20) and exits 1 if there is any, else prints a summary
and exits 0.
"""
import sys

import h5py
import numpy as np

SKIPPED = {"tasks/wall_seconds", "tasks/ns_per_particle_step", "tasks/updated",
           "tasks/attempts", "tasks/message"}


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj) if isinstance(obj, h5py.Dataset)
                 else None)
    return out


def main(a_path, b_path):
    problems = []
    with h5py.File(a_path, "r") as a, h5py.File(b_path, "r") as b:
        keys_a = [k.decode() for k in a["tasks/key"][()]]
        keys_b = [k.decode() for k in b["tasks/key"][()]]
        if sorted(keys_a) != sorted(keys_b):
            problems.append(f"task keys differ: {sorted(keys_a)} vs {sorted(keys_b)}")
            return report(problems, 0, 0)
        order = [keys_b.index(k) for k in keys_a]  # row of b holding a's task
        statuses = set(a["tasks/status"][()].tolist()) | set(b["tasks/status"][()].tolist())
        if len(statuses) != 1:
            problems.append(f"not every task has one status: {sorted(statuses)} (not all finished?)")
        for name in sorted(set(a["parameters"].attrs) | set(b["parameters"].attrs)):
            x, y = a["parameters"].attrs.get(name), b["parameters"].attrs.get(name)
            if np.asarray(x).tobytes() != np.asarray(y).tobytes():
                problems.append(f"/parameters {name}: {x} vs {y}")
        da, db = datasets(a), datasets(b)
        if set(da) != set(db):
            problems.append(f"datasets differ: {sorted(set(da) ^ set(db))}")
        compared = 0
        for name in sorted(set(da) & set(db)):
            x, y = da[name], db[name]
            if x.shape[:1] != (len(keys_a),):
                continue  # not indexed by task slot (bin names, the archive's update time)
            if name in SKIPPED:
                continue
            x, y = x[()], y[()][order]
            if x.dtype != y.dtype or x.shape != y.shape:
                problems.append(f"{name}: {x.dtype}{x.shape} vs {y.dtype}{y.shape}")
                continue
            for row, key in enumerate(keys_a):
                if x[row].tobytes() != y[row].tobytes():
                    problems.append(f"{name} of {key}: differs")
            compared += 1
    return report(problems, compared, len(keys_a))


def report(problems, compared, tasks):
    for p in problems[:20]:
        print(f"  {p}")
    if problems:
        print(f"  {len(problems)} differences")
        return 1
    print(f"  same bits: {compared} datasets of {tasks} tasks")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
