#!/usr/bin/python3
"""Error against run time for the laminated glass beam (paper case 3.3).

Runs in.lg-beam for dx = 3, 2, 1.5, 1 mm with horizon ratios m = 3 and 4 at the paper's time
step (4e-8 s), and dx = 1.5 mm, m = 3 at larger time steps (the log states each one's fraction
of the stable step). The error of each run is that of its crack initiation times and contact
force peak against the finest run of the same m (dx = 1 mm). Writes runs/<name>/ (LAMMPS
outputs), and convergence.{json,png} into --out (default runs/; scripts/results.py --run gives
doc/results/lg-beam).

    /usr/bin/python3 convergence.py            # all runs (about 25 min on one core here)
    /usr/bin/python3 convergence.py --plot     # table and plot from the runs already made
    /usr/bin/python3 convergence.py --quick    # dx = 3, 2 mm only (a minute)

A run folder is reused only when its run.json says it was made by today's commit, executable
and input (pdcases.reusable); otherwise the driver says why and runs it again.
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402

RUNS = os.path.join(HERE, "runs")
PAPER_DT = 4.0e-8
METRICS = ["top_start_us", "bottom_start_us", "bottom_through_us", "force_peak_N"]


def series(quick):
    runs = []
    for m in (3, 4):
        for dx in ((3.0, 2.0) if quick else (3.0, 2.0, 1.5, 1.0)):
            runs.append({"name": f"dx{dx:g}mm-m{m}", "dx": dx * 1e-3, "m": m, "dt": PAPER_DT})
    if not quick:
        for dt in (8.0e-8, 1.6e-7, 3.2e-7):
            runs.append({"name": f"dx1.5mm-m3-dt{dt:.2g}", "dx": 1.5e-3, "m": 3, "dt": dt})
    return runs


def variables(run):
    return {"dx": run["dx"], "m": run["m"], "dt": run["dt"]}


def run_all(runs, force):
    for run in runs:
        out = os.path.join(RUNS, run["name"])
        summary = os.path.join(out, "summary.json")
        if (os.path.exists(summary) and not force
                and pdcases.reusable(out, HERE, "in.lg-beam", variables(run))):
            continue
        print(f"running {run['name']} ...", flush=True)
        facts = pdcases.run_lammps(HERE, "in.lg-beam", variables(run), out)
        history = pdcases.beam_history(os.path.join(out, "history.dat"))
        facts.update(pdcases.beam_measures(history, 10.0e-3, 10.0e-3, run["dx"]))
        facts.update(run)
        pdcases.save_json(summary, facts)
        print(f"  {facts['wall_s']} s, bottom crack {facts['bottom_start_us']:.1f} us", flush=True)


def relative_error(value, reference):
    if math.isnan(value) or math.isnan(reference) or reference == 0:
        return float("nan")
    return abs(value - reference) / abs(reference)


def stable_step(run):
    """The stable time step the pair style reports for this resolution (zero steps run), kept
    apart from the run so that the table follows the current bound."""
    probe = os.path.join(RUNS, run["name"], "probe")
    settings = dict(variables(run), tend=0.0)
    if not pdcases.reusable(probe, HERE, "in.lg-beam", settings):
        pdcases.run_lammps(HERE, "in.lg-beam", settings, probe)
    return pdcases.read_log(os.path.join(probe, "log.lammps"))["dt_stable"]


def collect(runs):
    table = []
    for run in runs:
        summary = os.path.join(RUNS, run["name"], "summary.json")
        if os.path.exists(summary):
            row = pdcases.load_json(summary)
            row["dt_stable"] = stable_step(run)
            row["dt_fraction"] = row["dt"] / row["dt_stable"]
            table.append(row)
    for row in table:
        finest = [r for r in table if r["m"] == row["m"] and r["dt"] == PAPER_DT]
        reference = min(finest, key=lambda r: r["dx"]) if finest else None
        row["reference"] = reference["name"] if reference else None
        for key in METRICS:
            row["error_" + key] = relative_error(row[key], reference[key]) if reference else float("nan")
    return table


def plot(table, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    ax = axes[0]
    for m, marker in ((3, "o"), (4, "s")):
        rows = sorted([r for r in table if r["m"] == m and r["dt"] == PAPER_DT
                       and r["name"] != r["reference"]], key=lambda r: r["bonds"] * r["steps"])
        for key, colour in (("bottom_start_us", "C0"), ("force_peak_N", "C1")):
            x = [r["bonds"] * r["steps"] for r in rows]
            y = [r["error_" + key] * 100 for r in rows]
            ax.plot(x, y, marker=marker, color=colour, ls="-" if m == 3 else "--",
                    label=f"m = {m}: {'bottom-ply crack start' if key.startswith('bottom') else 'force peak'}")
            for r, xi, yi in zip(rows, x, y):
                ax.annotate(f"{r['dx'] * 1e3:g} mm", (xi, yi), fontsize=7, textcoords="offset points",
                            xytext=(3, 3))
    ax.set_xscale("log")
    ax.set_xlabel("work: bonds x steps (wall time = this x the cost per bond-step)")
    ax.set_ylabel("error against dx = 1 mm, same m (%)")
    ax.set_title("Resolution: dt = 4e-8 s (the paper's)")
    ax.legend(fontsize=7)

    ax = axes[1]
    rows = sorted([r for r in table if r["m"] == 3 and abs(r["dx"] - 1.5e-3) < 1e-9],
                  key=lambda r: r["dt"])
    reference = [r for r in rows if r["dt"] == PAPER_DT]
    if reference:
        reference = reference[0]
        for key, colour in (("bottom_start_us", "C0"), ("force_peak_N", "C1"), ("top_start_us", "C2")):
            x = [r["dt_fraction"] for r in rows]
            y = [relative_error(r[key], reference[key]) * 100 for r in rows]
            ax.plot(x, y, marker="o", color=colour, label=key.replace("_us", "").replace("_N", "").replace("_", " "))
        for r in rows:
            ax.annotate(f"{r['bonds'] * r['steps']:.2g} bond-steps", (r["dt_fraction"], 0), fontsize=7,
                        textcoords="offset points", xytext=(0, 8), rotation=90)
    ax.set_xlabel("dt / stable dt")
    ax.set_ylabel("change against dt = 4e-8 s (%)")
    ax.set_title("Time step: dx = 1.5 mm, m = 3")
    ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(out, exist_ok=True)
    fig.savefig(os.path.join(out, "convergence.png"), dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", action="store_true", help="only tabulate and plot existing runs")
    parser.add_argument("--quick", action="store_true", help="dx = 3 and 2 mm only")
    parser.add_argument("--force", action="store_true", help="rerun runs that already have results")
    parser.add_argument("--out", default=RUNS, help="folder of convergence.json and .png")
    args = parser.parse_args()
    runs = series(args.quick)
    if not args.plot:
        run_all(runs, args.force)
    table = collect(runs)
    folders = [os.path.join(RUNS, r["name"]) for r in table]
    pdcases.save_json(os.path.join(args.out, "convergence.json"),
                      {"provenance": pdcases.provenance(folders, "examples/lg-beam/convergence.py"),
                       "rows": table})
    print(f"{'run':22s} {'particles':>9s} {'wall s':>7s} {'dt/dts':>7s} {'top us':>7s} "
          f"{'bot us':>7s} {'thru us':>7s} {'F N':>7s} {'err bot':>7s} {'err F':>7s}")
    for r in table:
        print(f"{r['name']:22s} {r['particles']:9d} {r['wall_s']:7d} {r['dt_fraction']:7.3f} "
              f"{r['top_start_us']:7.1f} {r['bottom_start_us']:7.1f} {r['bottom_through_us']:7.1f} "
              f"{r['force_peak_N']:7.0f} {r['error_bottom_start_us'] * 100:6.1f}% "
              f"{r['error_force_peak_N'] * 100:6.1f}%")
    if table:
        plot(table, args.out)


if __name__ == "__main__":
    main()
