#!/usr/bin/python3
"""Side-by-side benchmark of PERI-VISCO's pair styles against LAMMPS's own, on the same input
(LAMMPS's examples/peri cylinder, same physics: tension-only critical stretch 5e-4, alpha 0;
one standard-linear-solid term lambda 0.5, tau 1 ms), in one session of this script.
Prints a table (ns per bond and step, ratio to LAMMPS, bytes per bond, 2-rank speed-up) and
writes it to doc/performance.md. Usage: bench/bench.py [steps]"""
import os
import re
import subprocess
import sys
import time

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
lmp = os.path.join(top, "build", "lmp")
steps = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
           OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")

K, G, DELTA, S0 = "14.9e9", "14.9e9", "0.0015001", "0.0005"
cases = [
    ("peri/lps", f"{K} {G} {DELTA} {S0} 0.0", None),
    ("peri/lps/omp", f"{K} {G} {DELTA} {S0} 0.0", None),
    ("peri/lps-tc", f"bulk {K} shear {G} horizon {DELTA} s0t {S0}", "peri/lps"),
    ("peri/ves", f"{K} {G} {DELTA} {S0} 0.0 0.5 0.001", None),
    ("peri/lps-visco", f"bulk {K} shear {G} horizon {DELTA} s0t {S0} lambda 0.5 tau 0.001",
     "peri/ves"),
]


def run(style, coeff, ranks=1):
    cmd = [lmp, "-in", "in.cylinder", "-log", "none", "-var", "pairstyle", style,
           "-var", "paircoeff", coeff, "-var", "steps", str(steps)]
    if style.endswith("/omp"):
        cmd += ["-pk", "omp", "1"]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd
    out = subprocess.run(cmd, cwd=os.path.dirname(os.path.abspath(__file__)), env=env,
                         capture_output=True, text=True, check=True).stdout
    loop = float(re.search(r"Loop time of ([0-9.eE+-]+)", out).group(1))
    bonds = re.search(r"total # of bonds = (\d+)", out)
    family = re.search(r"bond family memory = ([0-9.eE+-]+) bytes/bond", out)
    damage = float(re.findall(r"^\s+\d+\s+\S+\s+(\S+)\s*$", out, re.M)[-1])
    return loop, int(bonds.group(1)) if bonds else None, \
        float(family.group(1)) if family else None, damage


rows, times, nbonds = [], {}, None
for style, coeff, ref in cases:
    loop, bonds, family, damage = run(style, coeff)
    nbonds = bonds or nbonds
    times[style] = loop
    rows.append((style, loop, family, damage, ref))
for style, coeff, ref in cases:
    if ref:
        times[style + " 2 ranks"] = run(style, coeff, 2)[0]
omp_ratio = times["peri/lps/omp"] / times["peri/lps-tc"]

lines = ["| style | wall s | ns per bond-step | speed-up vs LAMMPS | bytes/bond (family) | "
         "2 ranks speed-up | total damage |", "|---|---|---|---|---|---|---|"]
for style, loop, family, damage, ref in rows:
    ns = loop / (nbonds * steps) * 1e9
    ratio = f"{times[ref] / loop:.2f}x vs {ref}" if ref else "-"
    two = f"{loop / times[style + ' 2 ranks']:.2f}x" if ref else "-"
    fam = f"{family:.1f}" if family else "-"
    lines.append(f"| {style} | {loop:.2f} | {ns:.1f} | {ratio} | {fam} | {two} | {damage:.2f} |")
table = "\n".join(lines)
print(table)

def full_plate_section():
    """The paper's 1.2-million-particle plate (examples/lg-plate/measure_full.py), if measured."""
    path = os.path.join(top, "doc", "results", "lg-plate", "full-resolution.json")
    if not os.path.exists(path):
        return ""
    import json
    f = json.load(open(path))
    ns = f["seconds_per_step"] / f["bonds"] * 1e9 * f["np"]
    return ("\n## The paper's plate at full resolution\n\n"
            f"examples/lg-plate/measure_full.py (dx = {f['dx'] * 1e3:g} mm): {f['particles']:,} "
            f"particles, {f['bonds']:,} bonds, {f['steps_run']} steps on {f['np']} rank(s): "
            f"{f['seconds_per_step']:.2f} s per step ({ns:.1f} ns per bond-step and core), "
            f"set-up {f['setup_s']:.0f} s; the paper's 0.5 ms (6250 steps) would take about "
            f"{f['estimated_run_s'] / 3600:.1f} h; largest resident set "
            f"{f['max_rss_gb_per_rank']:.1f} GB per rank, "
            f"{f['max_rss_gb_per_rank'] * 1e9 * f['np'] / f['bonds']:.0f} bytes per bond in all "
            f"(the bond family's rectangular arrays {f.get('family_bytes_per_bond', 0):.0f}).\n")


doc = os.path.join(top, "doc", "performance.md")
with open(doc, "w") as fp:
    fp.write("# Performance\n\nRegenerate with `bench/bench.py` (after `scripts/build.sh`). "
             f"LAMMPS's examples/peri cylinder: 3487 particles, {nbonds} bonds, {steps} steps "
             "with the indenter, one core unless stated, OMP_NUM_THREADS=1, measured "
             f"{time.strftime('%Y-%m-%d')} on this project's 2-core machine.\n\n" + table +
             "\n\nSame physics on both sides: critical stretch 5e-4 in tension only (LAMMPS "
             "alpha = 0), one Prony term lambda 0.5, tau 1 ms. LAMMPS's styles report no "
             "family memory here. Damage differs between the LAMMPS and PERI-VISCO columns "
             "only through round-off amplified by fracture and through peri/ves's wrong "
             "deviatoric term (it uses one end's dilatation). peri/lps-tc against "
             f"peri/lps/omp (one thread): {omp_ratio:.2f}x.\n" + full_plate_section())
print("written", doc)
