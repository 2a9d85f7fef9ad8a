#!/usr/bin/env python3
"""Draws lieact's figures: every <name>.plot.json in the given folders (written by
lieact::host::write_plot beside its <name>.csv) becomes <name>.svg, drawn with matplotlib.

  lieact_plot.py <dir> [<dir> ...]

Spec kinds:
  lines      stacked panels sharing the x axis; each panel has a y label (quantity and unit),
             series (CSV column, label, dashed) and horizontal limit lines;
  histogram  one CSV column of samples, `bins` equal bins, counts on a log axis when
             `log_counts`, markers for the percentiles in `marks`.
Legends are placed to the right of the axes (they never cover data) and the figure is saved
with a tight bounding box (no label is cut). Prints "drew N" on success; exit 1 on a broken
spec, 2 when matplotlib is missing (Debian: python3-matplotlib)."""
import csv
import glob
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    matplotlib.rcParams["svg.hashsalt"] = "lieact"  # the same data gives the same file
    import matplotlib.pyplot as plt
except ImportError:
    print("lieact_plot: matplotlib is missing (Debian package python3-matplotlib)", file=sys.stderr)
    sys.exit(2)

COLORS = ["#4477aa", "#ee6677", "#228833", "#ccbb44", "#66ccee", "#aa3377", "#bbbbbb"]


def number(s):
    try:
        v = float(s)
    except ValueError:
        return math.nan
    return v


def read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ValueError("%s: empty" % path)
    header, body = rows[0], rows[1:]
    cols = [[number(r[i]) if i < len(r) else math.nan for r in body] for i in range(len(header))]
    return header, cols


def lines(spec, folder):
    header, cols = read_columns(os.path.join(folder, spec["csv"]))
    panels = spec["panels"]
    fig, axes = plt.subplots(len(panels), 1, sharex=True, squeeze=False,
                             figsize=(9, 2.4 * len(panels) + 0.6), layout="constrained")
    x = cols[0]
    for ax, panel in zip(axes[:, 0], panels):
        k = 0
        for s in panel["series"]:
            c = s["column"]
            if c >= len(cols):
                raise ValueError("column %d beyond the CSV's %d" % (c, len(cols)))
            ax.plot(x, cols[c], color=COLORS[k % len(COLORS)], linewidth=1.2,
                    linestyle="--" if s.get("dashed") else "-", label=s["label"])
            k += 1
        for lim in panel.get("limits", []):
            ax.axhline(lim["y"], color="black", linewidth=0.9, linestyle=":", label=lim["label"])
        ax.set_ylabel(panel["ylabel"])
        ax.grid(True, linewidth=0.4, alpha=0.6)
        if panel["series"] or panel.get("limits"):
            ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    axes[-1, 0].set_xlabel(spec["xlabel"])
    fig.suptitle(spec["title"], fontsize=11)
    return fig


def histogram(spec, folder):
    _, cols = read_columns(os.path.join(folder, spec["csv"]))
    v = [s for s in cols[0] if math.isfinite(s)]
    fig, ax = plt.subplots(figsize=(9, 3.4), layout="constrained")
    if v:
        ax.hist(v, bins=int(spec["bins"]), color="#4477aa", log=bool(spec.get("log_counts")))
    for k, m in enumerate(spec.get("marks", [])):
        ax.axvline(m["x"], color=COLORS[(k + 1) % len(COLORS)], linestyle="--", linewidth=1.0,
                   label="%s %.4g" % (m["label"], m["x"]))
    ax.set_xlabel(spec["xlabel"])
    ax.set_ylabel("count (log scale)" if spec.get("log_counts") else "count")
    ax.grid(True, linewidth=0.4, alpha=0.6)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    ax.set_title("%s (n = %d)" % (spec["title"], int(spec.get("n", len(v)))), fontsize=11)
    return fig


def main(folders):
    if not folders:
        print(__doc__, file=sys.stderr)
        return 1
    drawn = 0
    for folder in folders:
        for path in sorted(glob.glob(os.path.join(folder, "*.plot.json"))):
            try:
                with open(path) as f:
                    spec = json.load(f)
                kind = spec.get("kind")
                if kind == "lines":
                    fig = lines(spec, folder)
                elif kind == "histogram":
                    fig = histogram(spec, folder)
                else:
                    raise ValueError("unknown kind %r" % kind)
            except (OSError, ValueError, KeyError, TypeError) as e:
                print("lieact_plot: %s: %s" % (path, e), file=sys.stderr)
                return 1
            out = path[: -len(".plot.json")] + ".svg"
            fig.savefig(out, bbox_inches="tight", metadata={"Date": None})
            plt.close(fig)
            drawn += 1
    print("drew %d" % drawn)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
