#!/usr/bin/python3
"""Measures the paper's full-resolution plate (dx = 0.3 mm): the first --steps steps of the
paper's 0.5 ms at dt = 8e-8 s (6250 steps) on --np ranks, the run time of the whole
extrapolated from their time per step (--steps 6250 runs it through, about 30 minutes
on this machine's two cores), and the memory, the largest resident set of the ranks. Writes
full-resolution.json (default: into the run folder; scripts/results.py --run gives
doc/results/lg-plate/ for doc/results.md and doc/performance.md).

    /usr/bin/python3 measure_full.py [--np 2] [--threads 1] [--steps 250] [--surface none]
                                     [--kernel fast] [--cuts lammps] [--out FILE]

The default 250 steps hold what every step of the run pays for at its rate: ten damage
measurements (every 25 steps) and a thermo output (every 250); 20 steps, the default before,
held none and gave 0.21 s per step where the whole run averaged 0.34 (its later steps also
carry the cracks and their contact, and the machine's speed drifts). --threads N runs the /omp
styles on N OpenMP threads per rank (-sf omp -pk omp N). The outputs (pictures and dumps at
the paper's times, history.dat) go to runs/full-dx<dx>mm, for plot.py. --surface pals-theta
runs it with the pair style's surface correction (runs/full-dx<dx>mm-pals-theta), --kernel
lattice with the glass's bonds in lattice order (runs/full-dx<dx>mm-lattice), --cuts planes with
the processors' cuts between the planes of particles (runs/full-dx<dx>mm-...-planes), --skin S
with a neighbor skin of S lattice spacings (default 0.25; runs/full-dx<dx>mm-...-skin<S>): late
in the run particles cross between the ranks at nearly every reneighbouring, each crossing
rebuilds the bond lists, and a wider skin reneighbours less often.
"""
import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402


# the paper's time step
DT = 8.0e-8


# in.lg-plate's variables of the pair style's settings: name, choices (the default first), what
PAIR_SETTINGS = (("surface", ("none", "pals-theta"), "the pair style's surface correction"),
                 ("kernel", ("fast", "lattice"), "the pair style's kernel"),
                 ("cuts", ("lammps", "planes"), "the processors' cuts"))


# in.lg-plate's neighbor skin in lattice spacings
SKIN = 0.25


def pair_settings(args):
    """the settings of args other than the defaults, in PAIR_SETTINGS' order, then the skin"""
    settings = {name: getattr(args, name) for name, choices, _ in PAIR_SETTINGS
                if getattr(args, name) != choices[0]}
    if args.skin != SKIN:
        settings["skin"] = f"{args.skin:g}"
    return settings


def settings_suffix(args):
    """the run folder's name's end: each setting of pair_settings, -lattice, -planes, -skin0.67"""
    return "".join(f"-{name}{value}" if name == "skin" else f"-{value}"
                   for name, value in pair_settings(args).items())


def add_run_arguments(parser, ranks):
    """the options of a run of the full plate (also profile_full.py's)"""
    parser.add_argument("--np", type=int, default=ranks)
    parser.add_argument("--steps", type=int, default=250)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--dx", type=float, default=0.3e-3)
    for name, choices, what in PAIR_SETTINGS:
        parser.add_argument(f"--{name}", choices=choices, default=choices[0],
                            help=f"{what} (in.lg-plate's {name})")
    parser.add_argument("--skin", type=float, default=SKIN,
                        help="the neighbor skin in lattice spacings (in.lg-plate's skin)")
    parser.add_argument("--runs", default=os.path.join(HERE, "runs"), help="folder of the runs")


def plate_command(args, out):
    """mpirun and lmp for the first args.steps steps of the plate, log and outputs into out"""
    cmd = (pdcases.mpi_prefix(args.np) + pdcases.lmp_command() +
           ["-in", "in.lg-plate", "-log", os.path.join(out, "log.lammps"), "-var", "out", out,
            "-var", "dx", str(args.dx), "-var", "dt", str(DT), "-var", "tend",
            str(args.steps * DT)])
    for name, value in pair_settings(args).items():
        cmd += ["-var", name, value]
    if args.threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(args.threads)]
    return cmd


def run_plate(cmd, args):
    """runs cmd (plate_command, behind a wrapper) in this folder; returns its result and its wall
    time, or exits with its output's end if it failed"""
    start = time.time()
    result = subprocess.run(cmd, cwd=HERE, capture_output=True, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS=str(args.threads)))
    wall = time.time() - start
    if result.returncode != 0:
        sys.exit(result.stdout[-2000:] + result.stderr[-2000:])
    return result, wall


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser, 2)
    parser.add_argument("--out", default=None, help="the json file (default: in the run folder)")
    args = parser.parse_args()
    out = os.path.join(args.runs, f"full-dx{args.dx * 1e3:g}mm" +
                       ("" if args.threads == 1 else f"-threads{args.threads}") +
                       settings_suffix(args))
    if args.out is None:
        args.out = os.path.join(out, "full-resolution.json")
    os.makedirs(out, exist_ok=True)
    cmd = ["/usr/bin/time", "-v"] + plate_command(args, out)
    result, wall = run_plate(cmd, args)
    facts = pdcases.read_log(os.path.join(out, "log.lammps"))
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", result.stderr)
    facts.update({
        "np": args.np, "threads": args.threads, "dx": args.dx, "steps_run": args.steps,
        **{name: getattr(args, name) for name, _, _ in PAIR_SETTINGS}, "skin": args.skin,
        "wall_s": wall, "date": time.strftime("%Y-%m-%d"),
        "setup_s": wall - facts["loop_s"],
        "seconds_per_step": facts["loop_s"] / args.steps,
        # the largest rank's resident set, times the ranks (GNU time reports the largest child)
        "max_rss_gb_per_rank": int(rss.group(1)) / 1e6 if rss else None,
    })
    facts["estimated_run_s"] = facts["setup_s"] + 6250 * facts["seconds_per_step"]
    variables = {"dx": args.dx, "dt": DT, "tend": args.steps * DT, **pair_settings(args)}
    log = os.path.join(out, "log.lammps")
    pdcases.save_run(out, HERE, "in.lg-plate", variables, args.np, cmd, log)
    facts["provenance"] = pdcases.provenance([out], "examples/lg-plate/measure_full.py " +
                                             " ".join(sys.argv[1:]))
    pdcases.save_json(args.out, facts)
    whole = "took" if args.steps >= 6250 else "about"
    print(f"{facts['particles']} particles, {facts.get('bonds')} bonds; setup "
          f"{facts['setup_s']:.0f} s, {facts['seconds_per_step']:.3f} s per step on {args.np} "
          f"ranks x {args.threads} threads; 0.5 ms (6250 steps) {whole} "
          f"{facts['estimated_run_s'] / 3600:.2f} h; largest rank "
          f"{facts['max_rss_gb_per_rank']} GB")


if __name__ == "__main__":
    main()
