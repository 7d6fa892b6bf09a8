#!/usr/bin/python3
"""Outputs of the lg-plate run (paper case 3.2): force-time curve against the paper's peak,
the number of radial and circular cracks in each ply from the dumps, and the damage pictures
stacked by time. Writes force.png, damage.png and plate.json (with the run's provenance) into
the output folder (default: the run folder) and prints the counts. Times come from the run's own
outputs (history.dat, the dumps' steps), not from a log.

    /usr/bin/python3 plot.py [--run folder (default .)] [--out folder] [--dx m]

Crack counting (bottom layer of each ply, the face that cracks first in bending):
- radial cracks: the damage is sampled on circles of radius 6 to 19 mm about the impact point
  (nearest particle); a crack is a run of samples with damage >= 0.2; a circle more than half
  damaged counts 0; the count is the median over the circles;
- circular cracks: along 16 rays from the impact point, the number of damaged runs between
  5 mm and the plate's half width; the median over the rays.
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

PAPER = {"radial_start_us": 24.0, "circular_by_us": 112.0, "radial_at_232us": 22,
         "force_peak_N": (2000.0, 2500.0)}
CENTRE = (0.050, 0.020)
THRESHOLD = 0.2


def read_dump(path):
    with open(path) as f:
        lines = f.readlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    data = np.loadtxt(lines[start:])
    return data  # id type x y z damage


def runs_of(values):
    """Number of runs of True in a sequence (closed when circular is set by the caller)."""
    values = np.asarray(values, dtype=bool)
    return int(np.sum(values[1:] & ~values[:-1]) + (1 if values[0] else 0))


def count_cracks(data, ply_type, dx):
    ply = data[data[:, 1] == ply_type]
    if len(ply) == 0:
        return {"radial": 0, "circular": 0}
    # the bottom layer of the ply, by where most of its particles are (fragments that fell off
    # would spoil a minimum)
    bottom = np.percentile(ply[:, 4], 5)
    layer = ply[np.abs(ply[:, 4] - bottom) < 0.5 * dx]
    xy = layer[:, 2:4]
    damage = layer[:, 5]

    def sample(points):
        d2 = ((points[:, None, :] - xy[None, :, :]) ** 2).sum(-1)
        return damage[np.argmin(d2, axis=1)]

    # circles inside the plate (the short half width is 20 mm) that are mostly intact
    counts = []
    for radius in np.arange(0.006, 0.0195, 0.001):
        angles = np.linspace(0, 2 * np.pi, 720, endpoint=False)
        points = np.c_[CENTRE[0] + radius * np.cos(angles), CENTRE[1] + radius * np.sin(angles)]
        cracked = sample(points) >= THRESHOLD
        if cracked.mean() > 0.5 or not cracked.any():
            counts.append(0)
            continue
        # circular sequence: rotate so that it starts at an intact sample
        cracked = np.roll(cracked, -int(np.argmin(cracked)))
        counts.append(runs_of(cracked))
    radial = int(np.median(counts))
    circular = []
    for angle in np.linspace(0, 2 * np.pi, 16, endpoint=False):
        r = np.arange(0.005, 0.0195, dx / 3)
        points = np.c_[CENTRE[0] + r * np.cos(angle), CENTRE[1] + r * np.sin(angle)]
        circular.append(runs_of(sample(points) >= THRESHOLD))
    return {"radial": radial, "circular": int(np.median(circular))}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", default=".")
    parser.add_argument("--out", default=None, help="default: the run folder")
    parser.add_argument("--dx", type=float, default=1.0e-3)
    args = parser.parse_args()
    if args.out is None:
        args.out = args.run

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    history = pdcases.beam_history(os.path.join(args.run, "history.dat"))
    measures = pdcases.beam_measures(history, 2.0e-3, 3.0e-3, args.dx)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(history["time_us"], history["force"], lw=1, label="peri/lps-visco")
    ax.axhspan(*PAPER["force_peak_N"], color="C3", alpha=0.15, label="the paper's peak (Fig. 14)")
    ax.set_xlabel("time (us)")
    ax.set_ylabel("contact force (N)")
    ax.set_title("Laminated glass plate, 35.5 g at 6.78 m/s")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "force.png"), dpi=110)
    plt.close(fig)

    dumps = sorted(glob.glob(os.path.join(args.run, "dump.lg-plate.*")),
                   key=lambda p: int(p.rsplit(".", 1)[1]))
    dt = pdcases.time_step(history)
    counts = []
    for path in dumps:
        step = int(path.rsplit(".", 1)[1])
        t_us = step * dt * 1e6
        data = read_dump(path)
        counts.append({"time_us": round(t_us, 1), "bottom": count_cracks(data, 1, args.dx),
                       "top": count_cracks(data, 3, args.dx)})

    pictures = []
    for view in ("top", "bottom"):
        images = sorted(glob.glob(os.path.join(args.run, f"{view}-*.png")),
                        key=lambda p: int(re.search(r"-(\d+)\.png", p).group(1)))
        pictures.append(images)
    columns = max(len(p) for p in pictures)
    if columns:
        fig, axes = plt.subplots(2, columns, figsize=(2.6 * columns, 3.0), squeeze=False)
        for row, (view, images) in enumerate(zip(("top glass", "bottom glass"), pictures)):
            for col in range(columns):
                ax = axes[row][col]
                ax.set_axis_off()
                if col < len(images):
                    image = mpimg.imread(images[col])
                    # crop the white margin around the plate
                    mask = image[:, :, :3].min(axis=2) < 0.95
                    rows, cols = np.nonzero(mask)
                    if len(rows):
                        image = image[rows.min():rows.max() + 1, cols.min():cols.max() + 1]
                    ax.imshow(image)
                    step = int(re.search(r"-(\d+)\.png", images[col]).group(1))
                    label = f"{step * dt * 1e6:.0f} us"
                    ax.set_title(f"{view}, {label}", fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "damage.png"), dpi=110)
        plt.close(fig)

    summary = dict(measures, cracks=counts, paper=PAPER)
    summary.update(pdcases.run_facts(args.run))
    summary["dt"] = dt
    summary["provenance"] = pdcases.provenance([args.run], "examples/lg-plate/plot.py " +
                                               " ".join(sys.argv[1:]))
    pdcases.save_json(os.path.join(args.out, "plate.json"), summary)
    print(f"force peak {measures['force_peak_N']:.0f} N at {measures['force_peak_us']:.1f} us "
          f"(paper {PAPER['force_peak_N'][0]:.0f}-{PAPER['force_peak_N'][1]:.0f} N)")
    print(f"bottom ply: crack starts {measures['bottom_start_us']:.1f} us, through "
          f"{measures['bottom_through_us']:.1f} us; top ply starts {measures['top_start_us']:.1f} us")
    for c in counts:
        print(f"  {c['time_us']:6.1f} us: bottom {c['bottom']['radial']} radial, "
              f"{c['bottom']['circular']} circular; top {c['top']['radial']} radial, "
              f"{c['top']['circular']} circular")


if __name__ == "__main__":
    main()
