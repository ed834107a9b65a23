#!/usr/bin/python3
"""The pooled curve of an experiment over a family of scenes.

  plot_pooled.py OUT.png CURVES.csv TITLE WORST_SCENE

CURVES.csv (written by `affmap experiment --scenes`): iteration, mean, low,
high, worst — the balanced accuracy averaged over scenes x replications,
the lowest and highest of the scenes' curves, and the worst scene's curve.
Draws the mean with the band of the scenes and the worst scene dashed.

Uses Debian's python3-matplotlib; writes nothing but OUT.png.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    columns = {"iteration": [], "mean": [], "low": [], "high": [], "worst": []}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for key in columns:
                text = row.get(key, "")
                columns[key].append(float(text) if text not in ("", None) else math.nan)
    if not columns["iteration"]:
        raise SystemExit(f"{path}: no rows")
    return columns


def main(argv):
    if len(argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    out_png, curves_csv, title, worst = argv[1:]
    c = read(curves_csv)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.fill_between(c["iteration"], c["low"], c["high"], color="#2ca02c", alpha=0.2, linewidth=0,
                    label="scenes (lowest to highest)")
    ax.plot(c["iteration"], c["mean"], color="#2ca02c", label="mean over scenes x replications")
    if worst:
        ax.plot(c["iteration"], c["worst"], color="#d62728", linestyle="--", label=f"worst scene: {worst}")
    ax.set_ylim(0, 1)
    ax.set_xlabel("interactions")
    ax.set_ylabel("balanced accuracy")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
