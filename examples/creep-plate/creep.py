#!/usr/bin/python3
"""Creep and recovery of the viscoelastic cantilever plate (paper case 3.1) against the analytic
viscoelastic cantilever (reference.py), with the error at the end of each load stage against
run time.

    /usr/bin/python3 creep.py              # the resolution study: a periodic strip of the plate
                                           # (cylindrical bending) at dx = 1.5 and 1 mm
    /usr/bin/python3 creep.py --plot       # table and plots from the runs already made
    /usr/bin/python3 creep.py --dx 1.5e-3 --edges free --width 0.1
                                           # the paper's plate itself (free edges), one run
    /usr/bin/python3 creep.py --quick      # dx = 1.5 mm to 2 ms (the test suite's smoke run)

Each run first runs zero steps to read the stable time step from the log, then uses
--dtfrac of it. Runs go to runs/<name>/ (tip.csv, log.lammps, run.json); the table, the plots
and creep.json go to --out (default: the runs folder; scripts/results.py --run gives
doc/results/creep-plate). A run folder is reused only when its run.json says it was made by
today's commit, executable and input (pdcases.reusable).
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, HERE)
import pdcases  # noqa: E402
import reference  # noqa: E402

# the 'mitchell' material of potentials/laminated-glass.materials
MITCHELL = {"bulk": 14.9e9, "shear": 14.9e9, "prony": [(0.5, 1.0e-3)], "rho": 2200.0}
PAPER_PEAK = 2.1e-6       # the paper's Fig. 8, read off the plot
STAGES = (reference.T0, reference.T1, 0.03)
RUNS = os.path.join(HERE, "runs")


def run_name(dx, edges, width, tend, surface="none"):
    name = f"{edges}-w{width * 1e3:g}mm-dx{dx * 1e3:g}mm"
    if surface != "none":
        name += f"-{surface}"
    return name if tend >= 0.03 else name + f"-t{tend * 1e3:g}ms"


def run_case(dx, edges, width, sigma0, dtfrac, tend, force, nprocs=1, surface="none"):
    name = run_name(dx, edges, width, tend, surface)
    out = os.path.join(RUNS, name)
    summary = os.path.join(out, "summary.json")
    variables = {"dx": dx, "edges": edges, "width": width, "sigma0": sigma0}
    if surface != "none":
        variables["surface"] = surface
    probe_out = os.path.join(out, "probe")
    probe_settings = dict(variables, tend=0.0)
    if force or not pdcases.reusable(probe_out, HERE, "in.creep-plate", probe_settings):
        pdcases.run_lammps(HERE, "in.creep-plate", probe_settings, probe_out)
    probe = pdcases.run_facts(probe_out)
    dt = dtfrac * probe["dt_stable"]
    settings = dict(variables, tend=tend, dt=dt)
    if (os.path.exists(summary) and not force
            and pdcases.reusable(out, HERE, "in.creep-plate", settings, nprocs)):
        return pdcases.load_json(summary)
    print(f"running {name}: dt = {dt:.4g} s ({dtfrac} of the stable {probe['dt_stable']:.4g})",
          flush=True)
    facts = pdcases.run_lammps(HERE, "in.creep-plate", settings, out, nprocs=nprocs)
    facts.update({"name": name, "dx": dx, "edges": edges, "width": width, "sigma0": sigma0,
                  "tend": tend, "surface": surface})
    pdcases.save_json(summary, facts)
    print(f"  {facts['wall_s']} s", flush=True)
    return facts


def compare(facts):
    data = np.loadtxt(os.path.join(RUNS, facts["name"], "tip.csv"), comments="#")
    data = np.atleast_2d(data)
    times, ours = data[:, 0], data[:, 2]
    ref = reference.deflection(times, facts["sigma0"], MITCHELL["bulk"], MITCHELL["shear"],
                               MITCHELL["prony"], MITCHELL["rho"], facts["dx"], facts["edges"])
    peak = np.max(np.abs(ref))
    facts["reference_peak_m"] = float(peak)
    facts["peak_m"] = float(np.max(ours))
    facts["rms_error"] = float(np.sqrt(np.mean((ours - ref) ** 2)) / peak)
    for label, t in zip(("ramp", "hold", "recovery"), STAGES):
        if len(times) > 1 and t <= times[-1] + 1.01 * (times[1] - times[0]):
            i = int(np.argmin(np.abs(times - t)))
            facts[f"error_{label}"] = float(abs(ours[i] - ref[i]) / peak)
            facts[f"ours_{label}_m"] = float(ours[i])
            facts[f"reference_{label}_m"] = float(ref[i])
    return times, ours, ref


def plot(rows, curves, results):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(results, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    drawn = set()
    for facts, (times, ours, ref) in zip(rows, curves):
        key = (facts["edges"], facts["dx"])
        if facts["edges"] not in drawn:
            ax.plot(times * 1e3, ref * 1e6, color="k", lw=1.5,
                    label=f"analytic viscoelastic cantilever ({facts['edges']} edges)")
            drawn.add(facts["edges"])
        ax.plot(times * 1e3, ours * 1e6, lw=1, ls="--",
                label=f"peri/lps-visco, {key[0]}, dx = {key[1] * 1e3:g} mm"
                f"{'' if facts.get('surface', 'none') == 'none' else ', ' + facts['surface']}"
                f" ({facts['wall_s']} s)")
    # the quasi-static elastic bounds: instantaneous and long-term modulus
    beam = reference.Cantilever(MITCHELL["bulk"], MITCHELL["shear"], [], MITCHELL["rho"],
                                rows[0]["dx"], rows[0]["edges"])
    relaxed = reference.Cantilever(MITCHELL["bulk"], MITCHELL["shear"] * 0.5, [], MITCHELL["rho"],
                                   rows[0]["dx"], rows[0]["edges"])
    force = rows[0]["sigma0"] * reference.H
    for b, label, style in ((beam, "static, instantaneous modulus", ":"),
                            (relaxed, "static, long-term modulus", "-.")):
        ax.axhline(b.static_compliance() * force * 1e6, color="0.5", ls=style, lw=0.8, label=label)
    ax.axhline(PAPER_PEAK * 1e6, color="C3", ls=":", lw=0.8, label="the paper's Fig. 8 peak")
    for t in STAGES[:2]:
        ax.axvline(t * 1e3, color="0.8", lw=0.8)
    ax.set_xlabel("time (ms)")
    ax.set_ylabel("tip deflection, downward (um)")
    ax.set_title(f"Creep plate: ramp to {rows[0]['sigma0']:g} Pa, hold, release")
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(os.path.join(results, "tip-deflection.png"), dpi=110)

    fig, ax = plt.subplots(figsize=(6, 4))
    series = sorted([r for r in rows if r["edges"] == "periodic" and r["tend"] >= 0.03],
                    key=lambda r: r["wall_s"])
    if series:
        for label, marker in (("ramp", "o"), ("hold", "s"), ("recovery", "^")):
            ax.plot([r["wall_s"] for r in series], [r[f"error_{label}"] * 100 for r in series],
                    marker=marker, label=f"end of {label}")
        ax.plot([r["wall_s"] for r in series], [r["rms_error"] * 100 for r in series], marker="x",
                color="k", label="rms over the history")
        for r in series:
            ax.annotate(f"dx {r['dx'] * 1e3:g} mm\ndt/dts {r['dt_fraction']:.2f}",
                        (r["wall_s"], r["rms_error"] * 100), fontsize=7,
                        textcoords="offset points", xytext=(4, 4))
        ax.set_xscale("log")
        ax.set_xlabel("wall time on one core (s)")
        ax.set_ylabel("error / peak deflection (%)")
        ax.set_title("Creep plate strip: error against run time")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(results, "error-vs-time.png"), dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", action="store_true")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--force", action="store_true")
    parser.add_argument("--dx", type=float, nargs="*", default=[1.5e-3, 1.0e-3])
    parser.add_argument("--edges", default="periodic", choices=("periodic", "free"))
    parser.add_argument("--width", type=float, default=0.0,
                        help="plate width (m); 0: 7 dx, a periodic strip just wider than 2 horizons")
    parser.add_argument("--sigma0", type=float, default=20.0)
    parser.add_argument("--dtfrac", type=float, default=0.8)
    parser.add_argument("--tend", type=float, default=0.03)
    parser.add_argument("--np", type=int, default=1)
    parser.add_argument("--surface", default="none", choices=("none", "pals-theta"),
                        help="the pair style's surface correction")
    parser.add_argument("--runs", default=os.path.join(HERE, "runs"), help="folder of the runs")
    parser.add_argument("--out", default=None,
                        help="folder of creep.json and the plots (default: the runs folder)")
    args = parser.parse_args()
    global RUNS
    RUNS = args.runs
    if args.out is None:
        args.out = RUNS
    if args.quick:
        args.dx, args.tend = [1.5e-3], 0.002

    widths = [args.width if args.width > 0 else 7 * dx for dx in args.dx]
    wanted = [run_name(dx, args.edges, w, args.tend, args.surface)
              for dx, w in zip(args.dx, widths)]
    if not args.plot:
        for dx, width in zip(args.dx, widths):
            run_case(dx, args.edges, width, args.sigma0, args.dtfrac, args.tend, args.force,
                     args.np, args.surface)
    # every run made so far goes into the table (the quick one only when asked for)
    rows, folders = [], []
    runs = RUNS
    for name in sorted(os.listdir(runs)) if os.path.isdir(runs) else []:
        summary = os.path.join(runs, name, "summary.json")
        if not os.path.exists(summary):
            continue
        facts = pdcases.load_json(summary)
        if facts["tend"] < 0.03 and name not in wanted:
            continue
        rows.append(facts)
        folders.append(os.path.join(runs, name))
    curves = [compare(r) for r in rows]
    print(f"{'run':34s} {'particles':>9s} {'wall s':>7s} {'dt/dts':>6s} {'peak um':>8s} "
          f"{'ref um':>7s} {'ramp':>6s} {'hold':>6s} {'recov':>6s} {'rms':>6s}")
    for r in rows:
        errors = " ".join(f"{r.get('error_' + k, float('nan')) * 100:5.1f}%"
                          for k in ("ramp", "hold", "recovery"))
        print(f"{r['name']:34s} {r['particles']:9d} {r['wall_s']:7d} {r['dt_fraction']:6.2f} "
              f"{r['peak_m'] * 1e6:8.3f} {r['reference_peak_m'] * 1e6:7.3f} {errors} "
              f"{r['rms_error'] * 100:5.1f}%")
    if rows and not args.quick:
        command = "examples/creep-plate/creep.py " + " ".join(sys.argv[1:])
        pdcases.save_json(os.path.join(args.out, "creep.json"),
                          {"provenance": pdcases.provenance(folders, command), "rows": rows})
        plot(rows, curves, args.out)
    if args.quick:
        # the smoke run's sanity: the tip moves down, by about what the reference says
        r = rows[[row["name"] for row in rows].index(wanted[0])]
        assert 0.5 < r["peak_m"] / r["reference_peak_m"] < 2.0, r
        print("creep-plate smoke run: sane")


if __name__ == "__main__":
    main()
