#!/usr/bin/python3
"""Plots and table of the thickness sweeps (in.lg-beam-sweeps): the analogues of the paper's
Figs. 18-21 (Wu et al. 2019, Sec. 3.3). Reads pvb-<t>mm/ and top-<t>mm/ (history.dat, damage
pictures), writes pvb-crack.png, top-crack.png (bottom-ply crack length against time, one curve
per thickness, axes as the paper's: crack length across, time up), pvb-damage.png,
top-damage.png (the damage at 280 us of each run, stacked) and sweeps.json into --out
(default: the runs' root folder; scripts/results.py --run gives doc/results/lg-beam-sweeps),
and prints the table of bottom-ply crack initiation times.

    /usr/bin/python3 plot.py [--dx 1.5e-3] [--root runs folder (default .)] [--out folder]
"""
import argparse
import glob
import os
import re
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402


def runs(root, prefix):
    found = []
    for folder in glob.glob(os.path.join(root, prefix + "-*mm")):
        m = re.search(r"-(\d+)mm$", folder)
        if m and os.path.exists(os.path.join(folder, "history.dat")):
            found.append((int(m.group(1)), folder))
    return sorted(found)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dx", type=float, default=1.5e-3)
    parser.add_argument("--root", default=".", help="the folder of the sweep's runs")
    parser.add_argument("--out", default=None, help="default: the root folder")
    args = parser.parse_args()
    if args.out is None:
        args.out = args.root

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    table = []
    for prefix, what in (("pvb", "PVB"), ("top", "top glass")):
        found = runs(args.root, prefix)
        if not found:
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for thickness, folder in found:
            history = pdcases.beam_history(os.path.join(folder, "history.dat"))
            top = thickness * 1e-3 if prefix == "top" else 10.0e-3
            row = pdcases.beam_measures(history, top, 10.0e-3, args.dx)
            row.update({"sweep": prefix, "thickness_mm": thickness})
            table.append(row)
            # from initiation until the crack first reaches its final length
            length = history["bottom_len"]
            grows = length > 0
            if grows.any():
                last = int(np.argmax(length >= length.max()))
                grows[last + 1:] = False
            ax.plot(length[grows] * 1e3, history["time_us"][grows], marker=".",
                    ms=3, label=f"{thickness} mm")
        ax.set_xlabel("crack length in the bottom glass (mm)")
        ax.set_ylabel("time (us)")
        ax.set_title(f"Bottom-ply crack against time, {what} thickness varied")
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, f"{prefix}-crack.png"), dpi=110)
        plt.close(fig)

        # damage at 280 us (the last picture of each run), stacked as in Figs. 18 and 20
        pictures = []
        for thickness, folder in found:
            images = glob.glob(os.path.join(folder, "damage-*.png"))
            if images:
                last = max(images, key=lambda p: int(re.search(r"damage-(\d+)", p).group(1)))
                pictures.append((thickness, last))
        if pictures:
            fig, axes = plt.subplots(len(pictures), 1, figsize=(8, 2.0 * len(pictures)))
            for ax, (thickness, path) in zip(list(axes) if len(pictures) > 1 else [axes], pictures):
                ax.imshow(mpimg.imread(path))
                ax.set_axis_off()
                ax.set_title(f"{what} {thickness} mm", fontsize=9)
            fig.tight_layout()
            fig.savefig(os.path.join(args.out, f"{prefix}-damage.png"), dpi=100)
            plt.close(fig)
    command = "examples/lg-beam-sweeps/plot.py " + " ".join(sys.argv[1:])
    pdcases.save_json(os.path.join(args.out, "sweeps.json"),
                      {"provenance": pdcases.provenance([args.root], command), "rows": table})
    print(f"{'sweep':6s} {'mm':>3s} {'top start':>9s} {'bottom start':>12s} {'bottom through':>14s} "
          f"{'force peak':>10s}")
    for r in table:
        print(f"{r['sweep']:6s} {r['thickness_mm']:3d} {r['top_start_us']:9.1f} "
              f"{r['bottom_start_us']:12.1f} {r['bottom_through_us']:14.1f} {r['force_peak_N']:10.0f}")


if __name__ == "__main__":
    main()
