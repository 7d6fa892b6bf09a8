#!/usr/bin/python3
"""How stiff a thin peridynamic plate is, in plane and in bending, against the continuum and the
Kirchhoff plate: issue 23's check 1, the measure of a surface correction.

    /usr/bin/python3 plate_energy.py                  # 2, 3, 4 and 6 layers, both fields
    /usr/bin/python3 plate_energy.py --layers 2 3     # fewer plates
    /usr/bin/python3 plate_energy.py --surface "..."  # extra keywords of pair peri/lps-tc
    /usr/bin/python3 plate_energy.py --quick --runs DIR   # the test suite's smoke run: the
                                                      # 2-layer plate at two strains

A free glass plate of 30 x 30 mm, dx 1 mm, horizon 3.015 dx, 'layers' particle layers thick
(h = layers dx), takes an imposed linear displacement field (in.plate-energy): uniaxial in-plane
stress (strain 1e-6), and cylindrical bending, plane strain across, to a curvature whose
largest strain is 1e-6. The strain energy densities of the particles more than two horizons
from the plate's edges, averaged, over the continuum's:
  in plane:  E eps^2 / 2;
  bending:   the Kirchhoff plate's D kappa^2 / 2 over h, D = E h^3 / 12 (1 - nu^2), and the
             same continuum sampled at the particles' layers z_k (its mean of z^2 is
             dx^2 (n^2 - 1) / 12, not h^2 / 12: what the thickness's discretization alone
             gives, the surface effect apart).
Runs go to runs/<field>-<n>layers/ (energy.txt, log.lammps, run.json; --runs another folder);
the table and plate_energy.json to --out (default: the runs folder). --quick checks the
harness itself: a 2-layer plate under both fields at the strain and at twice it, whose
energies must be positive and in the ratio 4 (the strain energy is quadratic in these small
strains), which a field not imposed, or imposed before the family's reference, fails. A run is reused only when its run.json says it
was made by today's commit, executable and input (pdcases.reusable).
"""
import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402

E, NU = 74.0e9, 0.2    # in.plate-energy's glass
DX = 1.0e-3
STRAIN = 1.0e-6
RUNS = os.path.join(HERE, "runs")


def mean_density(field, layers, surface, force, runs=RUNS, strain=STRAIN):
    """The mean strain energy density of the plate's inner particles (J/m^3), their count and
    the run's folder."""
    name = f"{field}-{layers}layers" + (f"-{surface.replace(' ', '_')}" if surface else "")
    if strain != STRAIN:
        name += f"-strain{strain:g}"
    out = os.path.join(runs, name)
    variables = {"layers": layers, "mode": field, "strain": strain, "dx": DX}
    if surface:
        variables["surface"] = surface
    energy = os.path.join(out, "energy.txt")
    if force or not (os.path.exists(energy)
                     and pdcases.reusable(out, HERE, "in.plate-energy", variables)):
        pdcases.run_lammps(HERE, "in.plate-energy", variables, out)
    with open(energy) as f:
        total, count = (float(v) for v in f.read().split())
    return total / count, int(count), out


def references(field, layers):
    """The continuum's mean energy density over the thickness: (Kirchhoff or uniaxial, at the
    particles' layers)."""
    if field == "stretch":
        w = 0.5 * E * STRAIN ** 2
        return w, w
    h = layers * DX
    kappa = STRAIN / (0.5 * h)
    plate_modulus = E / (1.0 - NU ** 2)
    kirchhoff = 0.5 * plate_modulus * kappa ** 2 * h ** 2 / 12.0
    sampled = 0.5 * plate_modulus * kappa ** 2 * DX ** 2 * (layers ** 2 - 1) / 12.0
    return kirchhoff, sampled


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--layers", type=int, nargs="+", default=[2, 3, 4, 6])
    parser.add_argument("--surface", default="", help="extra keywords of the pair style")
    parser.add_argument("--runs", default=RUNS, help="folder of the runs")
    parser.add_argument("--out", default=None, help="folder of the table (default: --runs)")
    parser.add_argument("--force", action="store_true", help="rerun every plate")
    parser.add_argument("--quick", action="store_true", help="the harness's own check")
    args = parser.parse_args()
    if args.quick:
        for field in ("stretch", "bend"):
            once = mean_density(field, 2, args.surface, True, args.runs)[0]
            twice = mean_density(field, 2, args.surface, True, args.runs, 2 * STRAIN)[0]
            print(f"{field}: {once:.6g} J/m^3 at strain {STRAIN:g}, {twice:.6g} at twice it")
            if not (once > 0.0 and abs(twice / once - 4.0) < 1e-4):
                sys.exit(f"plate-energy smoke run: {field} energies {once:g}, {twice:g} are not "
                         "positive in the ratio 4")
        print("plate-energy smoke run: sane")
        return
    args.out = args.out or args.runs
    for n in args.layers:
        if n < 2:
            sys.exit(f"plate_energy.py: a plate needs 2 or more layers, not {n}")

    rows, results, runs = [], [], []
    for n in args.layers:
        row = {"layers": n}
        for field in ("stretch", "bend"):
            mean, count, out = mean_density(field, n, args.surface, args.force, args.runs)
            runs.append(out)
            reference, sampled = references(field, n)
            row[field] = mean / reference
            if field == "bend":
                row["bend_sampled"] = mean / sampled
            row[f"{field}_particles"] = count
        results.append(row)
        rows.append(f"| {n} | {row['stretch']:.3f} | {row['bend']:.3f} | "
                    f"{row['bend_sampled']:.3f} | {row['stretch_particles']} |")
    label = args.surface or "none"
    table = ("| layers | in plane / continuum | bending / Kirchhoff | bending / continuum at "
             "the layers | inner particles |\n|---|---|---|---|---|\n" + "\n".join(rows))
    print(f"pair peri/lps-tc surface correction: {label}\n\n{table}")
    os.makedirs(args.out, exist_ok=True)
    pdcases.save_json(os.path.join(args.out, "plate_energy.json"),
                      {"surface": label, "dx": DX, "horizon_over_dx": 3.015, "strain": STRAIN,
                       "plates": results,
                       "provenance": pdcases.provenance(runs, "plate_energy.py")})
    with open(os.path.join(args.out, "plate_energy.md"), "w") as f:
        f.write(f"surface correction: {label}\n\n{table}\n")


if __name__ == "__main__":
    main()
