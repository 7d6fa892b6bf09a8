#!/usr/bin/python3
"""How sure a headline number is: the paper's beam (case 3.3 at its resolution) and the coarse
plate (case 3.2, dx 1 mm) rerun with perturbations that leave the model as it is, and with the
modelling choices the paper leaves open. Crack times of a brittle scene jump with small causes
(a rule at the horizon's edge moved the beam's bottom-ply crack start by a third); the spread
says how far a number can be trusted, and whether the difference from the paper is larger.

    /usr/bin/python3 spread.py beam [--out folder]     # 8 runs, about 8 min on one core
    /usr/bin/python3 spread.py plate [--out folder]    # 8 runs, about 25 min

Perturbations (the model unchanged): every particle moved by a random 1e-9 dx at the start
(`-var jitter 1e-9`), 2 MPI ranks instead of 1, half the time step.
Modelling choices the paper leaves open: the horizon 2.999 dx (without the lattice partners at
exactly 3 dx, 66 bonds per particle instead of 79) and 3.015 dx (with them, clear of the
rule's tolerance); the impactor's contact law `indent K` instead of `linear`, with K = k / dx
for the glass (the same force density at an overlap of one spacing as the linear law's k =
15 x 18 K_glass / (pi delta^4) x V / delta).

Runs go to examples/<case>/runs/spread-<variant>/ (reused only when made by today's commit,
executable and input); spread.json (each variant's measures, and per measure the range over
the perturbations and over the modelling choices) to --out (default: the runs folder).
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import pdcases  # noqa: E402

GLASS_BULK = 74.0e9 / (3 * (1 - 2 * 0.20))   # potentials/laminated-glass.materials, glass

SCENES = {
    # folder, input, base variables, dx, m, dt, (top ply, bottom ply)
    "beam": ("lg-beam", "in.lg-beam", {}, 1.5e-3, 3.0, 4.0e-8, (10e-3, 10e-3)),
    "plate": ("lg-plate", "in.lg-plate", {}, 1.0e-3, 3.0, 8.0e-8, (2e-3, 3e-3)),
}
MEASURES = ["top_start_us", "bottom_start_us", "bottom_through_us", "force_peak_N"]


def indent_stiffness(dx, m):
    delta = m * dx
    linear = 15 * 18 * GLASS_BULK / (math.pi * delta ** 4) * dx ** 3 / delta
    return linear / dx


def variants(scene):
    _, _, base, dx, m, dt, _ = SCENES[scene]
    return [
        ("as stored", "reference", base, 1),
        ("jitter 1e-9 dx", "perturbation", dict(base, jitter=1e-9), 1),
        ("2 ranks", "perturbation", base, 2),
        ("dt x 0.5", "perturbation", dict(base, dt=dt / 2), 1),
        ("horizon 2.999 dx", "model", dict(base, m=2.999), 1),
        ("horizon 3.015 dx", "model", dict(base, m=3.015), 1),
        ("contact indent", "model",
         dict(base, contact=f"indent {indent_stiffness(dx, m):.6g}"), 1),
    ]


def folder_name(label):
    return "spread-" + label.replace(" ", "-").replace(".", "p")


def run_variant(scene, label, settings, nprocs):
    where, infile, _, _, _, _, _ = SCENES[scene]
    cwd = os.path.join(HERE, where)
    out = os.path.join(cwd, "runs", folder_name(label))
    if not pdcases.reusable(out, cwd, infile, settings, nprocs):
        print(f"running {scene}: {label} ...", flush=True)
        pdcases.run_lammps(cwd, infile, settings, out, nprocs=nprocs)
    return out


def measure(scene, out, settings):
    _, _, _, dx, _, _, (top, bottom) = SCENES[scene]
    history = pdcases.beam_history(os.path.join(out, "history.dat"))
    values = pdcases.beam_measures(history, top, bottom, float(settings.get("dx", dx)))
    values["wall_s"] = pdcases.run_facts(out).get("wall_s")
    return values


def spread(rows, kind):
    """Per measure: the smallest and largest value over the reference and the variants of a kind
    (nan, a crack that does not happen, is reported apart)."""
    chosen = [r for r in rows if r["kind"] in ("reference", kind)]
    out = {}
    for key in MEASURES:
        values = [r[key] for r in chosen]
        finite = [v for v in values if not math.isnan(v)]
        out[key] = {"min": min(finite) if finite else float("nan"),
                    "max": max(finite) if finite else float("nan"),
                    "missing": len(values) - len(finite)}
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene", choices=sorted(SCENES))
    parser.add_argument("--out", default=None, help="folder of spread.json")
    args = parser.parse_args()
    where = SCENES[args.scene][0]
    out_dir = args.out or os.path.join(HERE, where, "runs")
    rows, folders = [], []
    for label, kind, settings, nprocs in variants(args.scene):
        folder = run_variant(args.scene, label, settings, nprocs)
        folders.append(folder)
        row = dict(measure(args.scene, folder, settings), variant=label, kind=kind,
                   variables={k: str(v) for k, v in settings.items()}, nprocs=nprocs)
        rows.append(row)
        print(f"{label:18s} " + " ".join(f"{k} {row[k]:8.2f}" for k in MEASURES), flush=True)
    result = {"scene": args.scene, "rows": rows,
              "perturbations": spread(rows, "perturbation"), "models": spread(rows, "model"),
              "provenance": pdcases.provenance(folders, "examples/spread.py " + args.scene)}
    pdcases.save_json(os.path.join(out_dir, "spread.json"), result)
    print(f"wrote {os.path.join(out_dir, 'spread.json')}")


if __name__ == "__main__":
    main()
