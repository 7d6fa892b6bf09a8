#!/usr/bin/python3
"""Plots of an lg-beam run (history.dat and the damage pictures): contact force and crack length
against time with the paper's reported crack times (Wu et al. 2019, Sec. 3.3) marked, and the
damage pictures stacked by time. Writes force.png, crack-length.png, damage.png and beam.json
(with the run's provenance, from its run.json when pdcases made it) and prints the crack times
against the paper's. Times come from the run's history.dat, not from a log.

    /usr/bin/python3 plot.py [run folder (default .)] [output folder (default: the run folder)]

Environment: TOP_THICKNESS, BOTTOM_THICKNESS, DX (m) when the run used other values than the
paper's 10 mm, 10 mm, 1.5 mm."""
import glob
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

# the paper: PD (and FEM of its ref. [31]), us
PAPER = {"top_start_us": 52.0, "top_through_us": 110.0, "bottom_start_us": 175.0,
         "bottom_through_us": 280.0}
PAPER_FEM = {"top_start_us": 59.0, "top_through_us": 133.0}


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "."
    out = sys.argv[2] if len(sys.argv) > 2 else folder
    os.makedirs(out, exist_ok=True)
    top = float(os.environ.get("TOP_THICKNESS", "10.0e-3"))
    bottom = float(os.environ.get("BOTTOM_THICKNESS", "10.0e-3"))
    dx = float(os.environ.get("DX", "1.5e-3"))
    history = pdcases.beam_history(os.path.join(folder, "history.dat"))
    ours = pdcases.beam_measures(history, top, bottom, dx)
    for key, value in PAPER.items():
        print(f"{key:18s} paper {value:6.1f} us   here {ours[key]:6.1f} us")
    print(f"force peak {ours['force_peak_N']:.0f} N at {ours['force_peak_us']:.1f} us; "
          f"adhesion springs broken {ours['springs_broken']:.0f}")
    summary = dict(ours, paper=PAPER, paper_fem=PAPER_FEM)
    summary.update(pdcases.run_facts(folder))
    summary["dt"] = pdcases.time_step(history)
    summary["provenance"] = pdcases.provenance([folder], "examples/lg-beam/plot.py " +
                                               " ".join(sys.argv[1:]))
    pdcases.save_json(os.path.join(out, "beam.json"), summary)

    t_us = history["time_us"]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t_us, history["force"], lw=1)
    ax.set_xlabel("time (us)")
    ax.set_ylabel("contact force on the impactor (N)")
    ax.set_title("Laminated glass beam, 0.1 kg at 3.13 m/s")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "force.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t_us, history["top_len"] * 1e3, label="top glass (from its bottom face)")
    ax.plot(t_us, history["bottom_len"] * 1e3, label="bottom glass (from its bottom face)")
    for key, t in PAPER.items():
        ax.axvline(t, color="0.6", ls=":", lw=1)
        ax.text(t, 0.2, "paper: " + key.replace("_us", "").replace("_", " "), rotation=90,
                fontsize=7, color="0.4", va="bottom")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("crack length (mm)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Crack length against time (paper's times dotted)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "crack-length.png"), dpi=110)
    plt.close(fig)

    images = sorted(glob.glob(os.path.join(folder, "damage-*.png")),
                    key=lambda p: int(re.search(r"damage-(\d+)", p).group(1)))
    dt = summary["dt"]
    if images:
        fig, axes = plt.subplots(len(images), 1, figsize=(8, 1.9 * len(images)), squeeze=False)
        for ax, path in zip(axes[:, 0], images):
            image = mpimg.imread(path)
            mask = image[:, :, :3].min(axis=2) < 0.95
            rows, cols = mask.nonzero()
            if len(rows):
                image = image[max(rows.min() - 5, 0):rows.max() + 5, max(cols.min() - 5, 0):cols.max() + 5]
            ax.imshow(image)
            ax.set_axis_off()
            step = int(re.search(r"damage-(\d+)", path).group(1))
            ax.set_title(f"{step * dt * 1e6:.0f} us" if dt else f"step {step}", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "damage.png"), dpi=60)
        plt.close(fig)


if __name__ == "__main__":
    main()
