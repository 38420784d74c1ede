"""Reading fdemcl's histories.csv (DESIGN.md "Outputs") for the study and figure scripts."""

import csv

import numpy as np


def read_histories(path):
    """Columns of histories.csv as numpy arrays, by name; '#' lines are attributes."""
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    names = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:] if r], dtype=float)
    return {name: data[:, i] for i, name in enumerate(names)}
