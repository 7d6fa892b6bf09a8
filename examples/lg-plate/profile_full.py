#!/usr/bin/python3
"""Where the time of the paper's full-resolution plate goes (dx = 0.3 mm, as measure_full.py):
the first --steps steps on --np ranks x --threads threads under `perf record` (Debian's perf,
sampling every rank), the samples of the run's loop (the set-up's left out: the last
loop / wall of the samples' time span) summed by symbol and grouped into the parts of a step,
next to LAMMPS's own timer breakdown (Pair, Neigh, Comm, Modify, Output) from the log.

    /usr/bin/python3 profile_full.py [--np 1] [--threads 1] [--steps 250] [--out FILE.md]

Writes the breakdown as Markdown (default: profile.md in the run folder; scripts/results.py
does not run it: doc/results/lg-plate/profile-*.md are written by hand with --out) and prints it.
perf must be allowed to sample (root, or kernel.perf_event_paranoid <= 1)."""
import argparse
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import pdcases  # noqa: E402
from measure_full import add_run_arguments, plate_command, run_plate, settings_suffix  # noqa: E402

# the parts of a step, by symbol (the first pattern that matches; searched in order)
PARTS = [
    ("dilatation pass (r, e, theta, the split history)",
     r"dilatation_pairs|lengths_and_terms|compute_dilatation|sum_weight_r0_sq"),
    ("force pass (bond forces, failure test, energy)",
     r"pair_bond_steps|compute_pair_bonds|compute_directed_bonds|compute_pair_forces|"
     r"break_pair_bond|break_bond"),
    ("contact between particles (pair style)",
     r"refresh_contact_pairs|compute_contact_unbonded|contact_pairs|PeriPairSearch|pair_search"),
    ("bond lists and their history (rebuilt after breaks or reneighbouring)",
     r"refresh_bond_cache|load_bond_history|store_bond_history|find_partner_slots|"
     r"hand_broken_bonds"),
    ("glass/PVB adhesion springs (fix peri/adhesion)", r"FixPeriAdhesion"),
    ("impactor (fix peri/impactor)", r"FixPeriImpactor"),
    ("damage output (fix peri/damage, compute damage/atom)", r"FixPeriDamage|ComputeDamage"),
    ("bond family (fix PERI_NEIGH_VISCO: partners' local indices, checks)",
     r"FixPeriNeighVisco"),
    ("neighbour lists (LAMMPS)", r"NPair|NBin|NStencil|Neighbor::"),
    ("ghost exchange and MPI (LAMMPS, Open MPI)",
     r"Comm|AtomVec|pack_|unpack_|MPI_|PMPI|ompi|opal|mca_|btl|pml|ucx|uct_|ucp_"),
    ("time integration and fixed supports (fix nve, setforce)", r"FixNVE|FixSetForce"),
    ("memory copies and allocation (libc)", r"memset|memmove|memcpy|malloc|free|_int_"),
    ("operating system (kernel)", r"^\[k\]"),
]


def parts_of(symbols, total):
    rows = {name: 0.0 for name, _ in PARTS}
    rows["other"] = 0.0
    for symbol, period in symbols:
        for name, pattern in PARTS:
            if re.search(pattern, symbol):
                rows[name] += period
                break
        else:
            rows["other"] += period
    return [(name, value / total) for name, value in rows.items() if value > 0.0]


def lammps_timers(log):
    """LAMMPS's 'MPI task timing breakdown': section -> avg time (s)"""
    text = open(log).read()
    timers = {}
    for name in ("Pair", "Neigh", "Comm", "Modify", "Output", "Other"):
        # "Pair | min | avg | max | ...", "Other | | avg | | ..."
        m = re.search(rf"^{name}\s+\|\s*[0-9.eE+-]*\s*\|\s*([0-9.eE+-]+)", text, re.M)
        if m:
            timers[name] = float(m.group(1))
    return timers


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser, 1)
    parser.add_argument("--freq", type=int, default=499, help="perf samples per second")
    parser.add_argument("--out", default=None, help="the Markdown file (default: run folder)")
    args = parser.parse_args()
    if not shutil.which("perf"):
        sys.exit("profile_full.py: perf is not installed (Debian: apt-get install linux-perf)")
    out = os.path.join(args.runs, f"profile-dx{args.dx * 1e3:g}mm-np{args.np}-t{args.threads}" +
                       settings_suffix(args))
    os.makedirs(out, exist_ok=True)
    if args.out is None:
        args.out = os.path.join(out, "profile.md")
    data = os.path.join(out, "perf.data")
    cmd = (["perf", "record", "-q", "-F", str(args.freq), "-o", data, "--"] +
           plate_command(args, out))
    _, wall = run_plate(cmd, args)
    log = os.path.join(out, "log.lammps")
    facts = pdcases.read_log(log)
    # the loop is the run's last loop_s seconds: the samples of that share of the time span
    first = max(0.0, 100.0 * (1.0 - facts["loop_s"] / wall))
    report = subprocess.run(
        ["perf", "report", "-i", data, "--no-children", "--stdio", "--sort", "sym",
         "-F", "period,sym", "--time", f"{first:.1f}%-100%"],
        capture_output=True, text=True, check=True).stdout
    symbols = []
    for line in report.splitlines():
        m = re.match(r"^\s+(\d+)\s+(\[[.k]\])\s+(.*\S)\s*$", line)
        if m:
            name = m.group(3) if m.group(2) == "[.]" else "[k] " + m.group(3)
            symbols.append((name, float(m.group(1))))
    total = sum(p for _, p in symbols)
    if total <= 0.0:
        sys.exit("profile_full.py: no samples in the loop")
    per_step = facts["loop_s"] / args.steps
    timers = lammps_timers(log)
    commit = pdcases.source_commit()
    commit = commit[:12] + ("+modified" if commit.endswith("+modified") else "")
    lines = [
        f"# The paper's plate at dx = {args.dx * 1e3:g} mm: where a step's time goes",
        "",
        f"Written by `examples/lg-plate/profile_full.py --np {args.np} --threads {args.threads} "
        f"--steps {args.steps}` on {time.strftime('%Y-%m-%d')} (PERI-VISCO "
        f"{commit}, LAMMPS {pdcases.lammps_version(log) or 'unknown'}): "
        f"{facts['particles']:,} particles, {facts['bonds']:,} bonds, {args.steps} steps of the "
        f"paper's run (its outputs included), {per_step:.3f} s per step on {args.np} rank(s) x "
        f"{args.threads} thread(s) under perf ({args.freq} samples per second and core; the "
        f"samples of the loop's {facts['loop_s']:.0f} s, the set-up's {wall - facts['loop_s']:.0f} "
        "s left out).",
        "",
        "| part of a step | share of the samples | s per step |",
        "|---|---|---|",
    ]
    for name, share in sorted(parts_of(symbols, total), key=lambda r: -r[1]):
        lines.append(f"| {name} | {100 * share:.1f} % | {share * per_step:.3f} |")
    lines += ["", "LAMMPS's own timers of the loop (average over the ranks):", "",
              "| section | s | share |", "|---|---|---|"]
    for name, seconds in timers.items():
        lines.append(f"| {name} | {seconds:.2f} | {100 * seconds / facts['loop_s']:.1f} % |")
    lines += ["", "The symbols with the most samples:", "", "| symbol | share |", "|---|---|"]
    for name, period in sorted(symbols, key=lambda r: -r[1])[:15]:
        lines.append(f"| `{name[:90]}` | {100 * period / total:.1f} % |")
    text = "\n".join(lines) + "\n"
    with open(args.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
