"""How much a per-channel calibration could give an adapter on a test set, at best.

Reads the CSV of `byoc eval --predictions-out` and fits, for every blendshape, the gain and
offset (prediction -> clamp(g * p - c, 0, 1)) that minimise the MAE on one half of the
samples, scored on the other half (and the other way round): an oracle, since it sees the
test face's own labels, which no performer calibration has. It bounds what fitting each
channel's range to a face can do; what is left is in how the features are read.

  python tools/calibration_ceiling.py PRED.csv [PRED.csv ...]
  python tools/calibration_ceiling.py --regions PRED.csv [PRED.csv ...]

With --regions it says instead where the error is: for each group of channels (gaze,
lids, brows, jaw, mouth, cheeks and nose, tongue), its share of the MAE and its MAE over
that of predicting 0 on the same channels (above 1: the group reads worse than no reading).
"""

import csv
import sys

import numpy as np

GAINS = np.linspace(0.3, 2.5, 23)
OFFSETS = np.linspace(-0.1, 0.2, 16)


REGIONS = [
    ("gaze", ("eyeLook",)),
    ("lids", ("eyeBlink", "eyeSquint", "eyeWide")),
    ("brows", ("brow",)),
    ("jaw", ("jaw",)),
    ("mouth", ("mouth",)),
    ("cheeks, nose", ("cheek", "nose")),
    ("tongue", ("tongue",)),
]


def load(path, names=False):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head = rows[0]
    labels = [i for i, h in enumerate(head) if h.startswith("label:")]
    preds = [i for i, h in enumerate(head) if h.startswith("predicted:")]
    if not labels or len(labels) != len(preds) or len(rows) < 5:
        sys.exit(f"{path}: not a `byoc eval --predictions-out` file with a few samples")
    data = np.array([[float(v) for v in r] for r in rows[1:]], dtype=np.float64)
    if names:
        return data[:, labels], data[:, preds], [head[i].split(":", 1)[1] for i in labels]
    return data[:, labels], data[:, preds]


def fit(p, y, with_offset):
    """(gain, offset) of the least MAE on these samples, over a grid."""
    best = (np.abs(p - y).mean(), 1.0, 0.0)
    for g in GAINS:
        for c in OFFSETS if with_offset else [0.0]:
            e = np.abs(np.clip(g * p - c, 0, 1) - y).mean()
            if e < best[0]:
                best = (e, g, c)
    return best[1], best[2]


def calibrated_mae(p, y, with_offset):
    h = len(y) // 2
    out = np.empty_like(p)
    for fit_rows, test_rows in [(slice(0, h), slice(h, None)), (slice(h, None), slice(0, h))]:
        for j in range(p.shape[1]):
            g, c = fit(p[fit_rows, j], y[fit_rows, j], with_offset)
            out[test_rows, j] = np.clip(g * p[test_rows, j] - c, 0, 1)
    return np.abs(out - y).mean()


def regions(paths):
    print("file: per group of channels, its share of the MAE and its MAE over predicting 0 on those channels")
    for path in paths:
        y, p, names = load(path, names=True)
        err, zero = np.abs(p - y).mean(axis=0), np.abs(y).mean(axis=0)
        parts = []
        for region, prefixes in REGIONS:
            cols = [j for j, n in enumerate(names) if n.startswith(prefixes)]
            if cols and zero[cols].sum() > 0:
                parts.append(f"{region} {err[cols].sum() / err.sum():.0%} at {err[cols].sum() / zero[cols].sum():.2f}")
        print(f"{path}: " + ", ".join(parts))


def main(paths):
    if not paths:
        sys.exit(__doc__)
    if paths[0] == "--regions":
        return regions(paths[1:])
    print("file: MAE over the better trivial predictor (0 or the labels' mean), as is / gain per channel / gain and offset per channel")
    for path in paths:
        y, p = load(path)
        trivial = min(np.abs(y).mean(), np.abs(y - y.mean(axis=0)).mean())
        figures = [np.abs(p - y).mean(), calibrated_mae(p, y, False), calibrated_mae(p, y, True)]
        print(f"{path}: " + " / ".join(f"{m / trivial:.3f}" for m in figures) + f"  ({len(y)} samples)")


if __name__ == "__main__":
    main(sys.argv[1:])
