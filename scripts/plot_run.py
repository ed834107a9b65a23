#!/usr/bin/python3
"""Plots of affmap runs, like the seed paper's figures.

  plot_run.py curves OUT.png RUN_DIR [RUN_DIR ...]
      precision, recall and balanced accuracy against interactions, one panel
      per run (e.g. the replications of an experiment), from metrics.csv.

Uses Debian's python3-matplotlib; writes nothing but OUT.png.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_metrics(run_dir):
    path = os.path.join(run_dir, "metrics.csv")
    columns = {"iteration": [], "precision": [], "recall": [], "balanced_accuracy": []}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for key in columns:
                text = row.get(key, "")
                columns[key].append(float(text) if text not in ("", None) else math.nan)
    if not columns["iteration"]:
        raise SystemExit(f"{path}: no rows")
    return columns


def curves(out_png, run_dirs):
    n = len(run_dirs)
    cols = min(n, 2)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(6 * cols, 3.6 * rows), squeeze=False)
    for k, run_dir in enumerate(run_dirs):
        ax = axes[k // cols][k % cols]
        m = read_metrics(run_dir)
        ax.plot(m["iteration"], m["precision"], label="precision", color="#1f77b4")
        ax.plot(m["iteration"], m["recall"], label="recall", color="#ff7f0e")
        ax.plot(m["iteration"], m["balanced_accuracy"], label="balanced accuracy", color="#2ca02c")
        ax.set_ylim(0, 1)
        ax.set_xlabel("interactions")
        ax.set_title(os.path.basename(os.path.normpath(run_dir)))
        ax.grid(alpha=0.3)
        if k == 0:
            ax.legend(loc="lower right")
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)


def main(argv):
    if len(argv) < 4 or argv[1] != "curves":
        print(__doc__, file=sys.stderr)
        return 2
    curves(argv[2], argv[3:])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
