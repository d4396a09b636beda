#!/usr/bin/python3
"""Draws every plot of a benchmark run from its CSV files.

fovea_bench and bench_outofcore write CSV only; this script (matplotlib,
Debian's python3-matplotlib, which packaging/install-deps.sh installs) turns
each CSV found in the folder into the plots README and DESIGN link to:

    tests/bench/plots.py docs/bench            # every plot of the folder
    tests/bench/plots.py OUT --only cut.csv    # one CSV's plots

Debian's interpreter is named in the first line: the python3 found first on
a PATH may be another one without matplotlib.
"""

import argparse
import csv
import math
import os
import sys
from collections import OrderedDict, defaultdict

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import LogLocator, MaxNLocator, NullFormatter, ScalarFormatter  # noqa: E402

DPI = 110


def number(text):
    try:
        value = float(text)
    except (TypeError, ValueError):
        return math.nan
    return value


def read_rows(path):
    """BenchRow CSV (BenchReport.cpp's writeCsv): numbers as floats."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    text = {"suite", "scene", "renderer", "variant"}
    for r in rows:
        for key in list(r):
            if key not in text:
                r[key] = number(r[key])
    return rows


def grouped(rows, key):
    groups = OrderedDict()
    for r in rows:
        groups.setdefault(key(r), []).append(r)
    return groups


def size_of(r):
    return "%dx%d" % (r["width"], r["height"])


def finish(fig, path, legend_outside=None):
    """Saves with the legend beside the axes, never over the data."""
    if legend_outside is not None:
        legend_outside.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.savefig(path, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    print("wrote", path)


def timing_plot(rows, title, path):
    """Median ms per renderer and variant, grouped by scene and window size,
    each bar labelled with its PSNR against the reference."""
    if not rows:
        return
    groups = grouped(rows, lambda r: "%s\n%s" % (r["scene"], size_of(r)))
    series = list(OrderedDict.fromkeys("%s %s" % (r["renderer"], r["variant"]) for r in rows))
    bar = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.0 + 0.35 * len(series) * len(groups)), 4.6))
    colours = plt.get_cmap("tab20" if len(series) > 10 else "tab10")
    for s, name in enumerate(series):
        xs, ms, labels = [], [], []
        for g, members in enumerate(groups.values()):
            for r in members:
                if "%s %s" % (r["renderer"], r["variant"]) == name:
                    xs.append(g - 0.4 + (s + 0.5) * bar)
                    ms.append(r["ms_median"])
                    psnr = r.get("psnr_ref", math.nan)
                    labels.append("%.1f dB" % psnr if math.isfinite(psnr) and psnr > 0 else "")
        bars = ax.bar(xs, ms, width=bar * 0.92, label=name, color=colours(s % colours.N))
        ax.bar_label(bars, labels=labels, rotation=90, padding=2, fontsize=6)
    ax.set_xticks(range(len(groups)), list(groups.keys()), fontsize=8)
    ax.set_ylabel("median ms per frame")
    ax.set_title(title, fontsize=10)
    ax.margins(y=0.18)  # room for the dB labels above the tallest bar
    ax.yaxis.set_major_locator(MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]))
    ax.grid(axis="y", alpha=0.3)
    finish(fig, path, ax)


def roi_sweep_plot(rows, title, path):
    """Frame time against ROI area, a line per renderer and variant (the
    paper's Figures 5 and 6); a single-point series is a flat baseline."""
    lines = grouped(rows, lambda r: "%s %s" % (r["renderer"], r["variant"]))
    fig, ax = plt.subplots(figsize=(7.2, 4.4))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, points) in enumerate(lines.items()):
        colour = colours[i % len(colours)]
        points.sort(key=lambda r: r["roi_fraction"])
        last = points[-1]
        label = "%s (%.1f dB at the largest ROI)" % (name, last["psnr_ref"])
        if len(points) == 1:
            ax.axhline(last["ms_median"], linestyle="--", linewidth=1.2, label=label, color=colour)
        else:
            ax.plot([100 * r["roi_fraction"] for r in points], [r["ms_median"] for r in points], marker="o",
                    markersize=3, label=label, color=colour)
    ax.set_xlim(0, 100)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("ROI area, % of the view")
    ax.set_ylabel("median ms per frame")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    finish(fig, path, ax)


def scale_plot(rows, title, path):
    """The context's error against its downsampling factor."""
    lines = grouped([r for r in rows if r["renderer"] == "fovea-gpu" and math.isfinite(r["psnr_ref"])],
                    lambda r: "%s %s" % (r["scene"], size_of(r)))
    if not lines:
        return
    fig, ax = plt.subplots(figsize=(7.2, 4.4))
    for name, points in lines.items():
        points.sort(key=lambda r: r["context_scale"])
        ax.plot([r["context_scale"] for r in points], [r["psnr_ref"] for r in points], marker="o", label=name)
    ax.set_xlim(0, 1.02)
    ax.set_xlabel("context scale factor s")
    ax.set_ylabel("PSNR vs reference, dB")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    finish(fig, path, ax)


def quality_plot(rows, title, path):
    """ms (log axis) against dB, joined along the step factors of each rays
    per pixel setting, or else along rays per pixel."""
    def db(r):  # the oversampling suite renders only its ROI in one variant
        return r["psnr_ref_roi"] if r["suite"] == "oversampling" else r["psnr_ref"]

    measured = [r for r in rows if math.isfinite(db(r)) and r["ms_median"] > 0]
    if not measured:
        return
    lines = grouped(measured, lambda r: "%s %s %d rpp" % (r["scene"], r["variant"], r["rays_per_pixel"]))
    by_step = any(len(points) > 1 for points in lines.values())
    if not by_step:
        lines = grouped(measured, lambda r: "%s %s" % (r["scene"], r["variant"]))
    fig, ax = plt.subplots(figsize=(7.2, 4.6))
    for name, points in lines.items():
        points.sort(key=lambda r: r["ms_median"])
        line, = ax.plot([r["ms_median"] for r in points], [db(r) for r in points], marker="o", markersize=4,
                        label=name)
        for r in points:
            tag = "f%d" % r["step_factor"] if by_step else "%d" % r["rays_per_pixel"]
            ax.annotate(tag, (r["ms_median"], db(r)), textcoords="offset points", xytext=(3, 4), fontsize=7,
                        color=line.get_color())
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(LogLocator(base=10, subs=(1, 2, 5)))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())  # 1, 2, 5 a decade, no 3×10¹ between
    ax.set_xlabel("median ms per frame (log)")
    ax.set_ylabel("PSNR vs reference, dB")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3, which="both")
    finish(fig, path, ax)


def curves_plot(curves, title, x_label, y_label, path, legend, y_max=None, dots=False):
    fig, ax = plt.subplots(figsize=(7.2, 4.4))
    for name, points in curves.items():
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], marker="o" if dots else None, markersize=3,
                label=legend(name, points))
    ax.set_xlim(left=0)
    ax.set_ylim(0, y_max)
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    finish(fig, path, ax)


def refinement_plot(csv_path, out):
    curves = defaultdict(list)
    with open(csv_path, newline="") as f:
        for r in csv.DictReader(f):
            curves[r["view"]].append((number(r["ms"]), number(r["refined_fraction"])))
    curves_plot(curves, "Full-resolution fraction of the view after a camera move", "ms since the camera stopped",
                "full-resolution fraction", os.path.join(out, "refinement.png"),
                lambda name, points: "%s: all of it after %.0f ms" % (name, points[-1][0]), y_max=1.05)


def outofcore_plot(csv_path, out):
    """ROI frame time against the memory budget (bench_outofcore)."""
    with open(csv_path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["volume_cache"] != "failed"]
    if not rows:
        return
    size = rows[0]["size"]
    sweep = [r for r in rows if r["phase"] == "sweep"]
    largest = max((number(r["memory_budget_mib"]) for r in sweep), default=0)
    curves = OrderedDict()
    for roi in sorted({r["roi_fraction"] for r in rows}):
        name = "%.0f %% ROI" % (100 * number(roi))
        on_disk = [(number(r["memory_budget_mib"]), number(r["ms_roi"])) for r in sweep if r["roi_fraction"] == roi]
        if on_disk:
            curves[name + ", voxels on disk"] = on_disk
        for r in rows:
            if r["phase"] == "memory" and r["roi_fraction"] == roi:
                curves[name + ", in memory"] = [(0, number(r["ms_roi"])), (largest, number(r["ms_roi"]))]
    if curves:
        curves_plot(curves, "phantom:%s, ROI frame time against the memory budget (720x380, hybrid)" % size,
                    "memory budget, MiB", "ROI ms (median)", os.path.join(out, "outofcore-%s.png" % size),
                    lambda name, points: name, dots=True)


def plot_bench_csv(name, rows, out):
    """The plots of one fovea_bench CSV, named as README and DESIGN link them."""
    png = lambda stem: os.path.join(out, stem + ".png")  # noqa: E731
    if name == "cpu.csv":
        timing_plot([r for r in rows if r["variant"] != "oversampling"], "CPU pass vs vtkFixedPointVolumeRayCastMapper",
                    png("cpu-timing"))
        quality_plot([r for r in rows if r["variant"] == "oversampling"], "Oversampling: ms against PSNR",
                     png("cpu-oversampling"))
    elif name == "gpu.csv":
        timing_plot(rows, "Context pass vs vtkGPUVolumeRayCastMapper", png("gpu-timing"))
        scale_plot(rows, "Context error against the downsampling factor", png("gpu-context-error"))
    elif name == "hybrid.csv":
        for key, group in grouped(rows, lambda r: (r["scene"], size_of(r), r["budget_mib"])).items():
            stem = "hybrid-%s-%s-%gMiB" % key
            roi_sweep_plot(group, "Frame time against ROI area: " + stem, png(stem))
    elif name == "frame.csv":
        moved = [r for r in rows if r["variant"] == "camera-moved"]
        for key, group in grouped(moved, lambda r: (r["scene"], size_of(r))).items():
            stem = "frame-%s-%s" % key
            roi_sweep_plot(group, "Serial vs concurrent passes: " + stem, png(stem))
    elif name == "shading.csv":
        timing_plot(rows, "Shading on and off: Fovea against VTK's mappers with SetShade(1)", png("shading-timing"))
    elif name == "classification.csv":
        swept = [r for r in rows if r["renderer"] == "fovea-cpu" and r["variant"] in ("post", "preintegrated")]
        for scene, group in grouped(swept, lambda r: r["scene"]).items():
            quality_plot(group, "Pre-integrated and post-classified CPU pass: " + scene, png("classification-" + scene))
    elif name == "projection.csv":
        timing_plot(rows, "MIP, MinIP and mean: Fovea against VTK's mappers in the same mode", png("projection-timing"))
    elif name == "cut.csv":
        timing_plot(rows, "Crop box and clip plane: Fovea against VTK's mappers with the same cuts", png("cut-timing"))
    elif name == "jitter.csv":
        timing_plot(rows, "Ray-start jitter: CPU and GPU passes with and without", png("jitter-timing"))
    elif name == "context.csv":
        for scene, group in grouped(rows, lambda r: r["scene"]).items():
            stem = "context-build-" + ("vhf" if scene == "paper-vhf" else scene)
            timing_plot(group, "Building the context volume: Fovea's streamed filter against ITK's (%s)" % scene,
                        png(stem))
    elif name == "oversampling.csv":
        quality_plot(rows, "Oversampling in a 10 % ROI and the whole view", png("oversampling"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="a benchmark run's output folder (CSV in, PNG out)")
    parser.add_argument("--only", action="append", default=[], help="draw only this CSV's plots (repeatable)")
    args = parser.parse_args()
    names = args.only or sorted(os.listdir(args.folder))
    for name in names:
        path = os.path.join(args.folder, name)
        if not name.endswith(".csv") or not os.path.isfile(path):
            continue
        if name == "refinement.csv":
            refinement_plot(path, args.folder)
        elif name.startswith("outofcore-"):
            outofcore_plot(path, args.folder)
        elif name not in ("slices.csv", "pacs.csv", "drag-gaps.csv", "gpu-paper-quiet.csv"):  # tables only
            plot_bench_csv(name, read_rows(path), args.folder)
    return 0


if __name__ == "__main__":
    sys.exit(main())
