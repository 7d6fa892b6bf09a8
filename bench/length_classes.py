#!/usr/bin/python3
"""How many distinct reference lengths r0 (as bit patterns) the bonds of the paper's full plate
take: the measurement behind a one-byte length class per bond (issue 22's "fewer bytes per
bond"). Creates the plate's particles with LAMMPS (examples/lg-plate's lattice: simple cubic,
dx = 0.3 mm, cell centres, 100 x 40 x 5.76 mm), writes their positions at %.17g, and forms
r0 = sqrt(dx^2 + dy^2 + dz^2) of each bond within the horizon (3 dx) in the order of operations
of the bond family, in float64. Reports the lattice's length classes, the distinct bit patterns
over a sample of particles, per particle, and per block of consecutive particles.

    /usr/bin/python3 bench/length_classes.py [--lmp build/lmp] [--sample 1500]

Python 3 with numpy (Debian's /usr/bin/python3); about a minute."""
import argparse
import os
import subprocess
import tempfile

import numpy as np

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DX = 0.3e-3
HORIZON = 3 * DX

DECK = f"""units si
boundary s s s
atom_style peri
atom_modify map array
lattice sc {DX} origin 0.5 0.5 0.5
region space block -0.001 0.101 -0.001 0.041 -0.0022 0.00676 units box
create_box 1 space
region plate block 0 0.100 0 0.040 0 0.00576 units box
create_atoms 1 region plate
write_dump all custom pos.dump id x y z modify format float %.17g sort id
"""


def lengths(x, order, xs, i):
    """r0 of particle i's bonds (float64, the family's order of operations)"""
    a, b = np.searchsorted(xs, [x[i, 0] - HORIZON - 1e-9, x[i, 0] + HORIZON + 1e-9])
    de = x[i] - x[order[a:b]]
    r = np.sqrt(de[:, 0] * de[:, 0] + de[:, 1] * de[:, 1] + de[:, 2] * de[:, 2])
    return r[(r > 0) & (r <= HORIZON * (1 + 1e-12))]


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--lmp", default=os.path.join(TOP, "build", "lmp"))
    parser.add_argument("--sample", type=int, default=1500)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        with open(os.path.join(work, "in.positions"), "w") as f:
            f.write(DECK)
        subprocess.run([args.lmp, "-in", "in.positions", "-log", "none", "-screen", "none"],
                       cwd=work, check=True)
        x = np.loadtxt(os.path.join(work, "pos.dump"), skiprows=9)[:, 1:4]
    order = np.argsort(x[:, 0])
    xs = x[order, 0]
    rng = np.random.default_rng(0)
    sample = rng.choice(len(x), args.sample, replace=False)
    values, per_particle, classes = set(), [], set()
    for i in sample:
        r = lengths(x, order, xs, i)
        values.update(r.tolist())
        per_particle.append(len(np.unique(r)))
        classes.update(np.rint((r / DX) ** 2).astype(int).tolist())
    spread = 0.0
    vals = np.array(sorted(values))
    cls = np.rint((vals / DX) ** 2).astype(int)
    for c in np.unique(cls):
        spread = max(spread, np.ptp(vals[cls == c]) / vals[cls == c].mean())
    print(f"{len(x):,} particles, {args.sample} sampled; horizon 3 dx")
    print(f"lattice length classes (|offset|^2): {len(classes)}")
    print(f"distinct r0 bit patterns over the sample: {len(values)} "
          f"(largest relative spread within a class {spread:.1e})")
    print(f"distinct r0 per particle: min {min(per_particle)}, median "
          f"{int(np.median(per_particle))}, max {max(per_particle)}")
    for block in (64, 256, 1024):
        counts = []
        for s in rng.choice(len(x) - block, 6, replace=False):
            seen = set()
            for i in range(s, s + block):
                seen.update(lengths(x, order, xs, i).tolist())
            counts.append(len(seen))
        print(f"blocks of {block} consecutive particles (6 of them): distinct r0 "
              f"{' '.join(str(c) for c in sorted(counts))}")


if __name__ == "__main__":
    main()
