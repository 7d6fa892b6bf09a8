#!/usr/bin/env python3
"""Times two builds of PERI-VISCO on the same scenes in alternating rounds, for a change that
should not move performance (a refactoring):

  bench/compare_builds.py <lmp A> <lmp B> [rounds]

Scenes: LAMMPS's examples/peri cylinder (bench/in.cylinder, 1000 steps) and the small
laminated block (bench/in.block, 200 steps), with peri/lps-tc and peri/lps-visco, one core
(core 0), OMP_NUM_THREADS=1. Each round runs every scene with A, then with B (the order
alternating between rounds); the table gives the fastest loop time of each and, per round,
B's time over A's, lowest to highest, and their median."""
import os
import re
import subprocess
import sys
import tempfile

if len(sys.argv) > 1 and sys.argv[1] in ("-h", "--help"):
    print(__doc__)
    sys.exit(0)
if len(sys.argv) < 3:
    sys.exit(__doc__)
lmp_a, lmp_b = (os.path.abspath(p) for p in sys.argv[1:3])
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
here = os.path.dirname(os.path.abspath(__file__))
top = os.path.dirname(here)
K, G, D, S0 = "14.9e9", "14.9e9", "0.0015001", "0.0005"
KG, GG, KP, GP, DB = "41.111e9", "30.833e9", "263.33e6", "5.3020e6", "0.0030001"
scenes = [
    ("cylinder", "peri/lps-tc", "in.cylinder",
     dict(pairstyle="peri/lps-tc", paircoeff=f"bulk {K} shear {G} horizon {D} s0t {S0}")),
    ("cylinder", "peri/lps-visco", "in.cylinder",
     dict(pairstyle="peri/lps-visco",
          paircoeff=f"bulk {K} shear {G} horizon {D} s0t {S0} lambda 0.5 tau 0.001")),
    # bench.py's small block, its glass and PVB
    ("small block", "peri/lps-tc", "in.block",
     dict(nx="50", ny="25", nz="20", steps="200", pairstyle="peri/lps-tc",
          glass=f"bulk {KG} shear {GG} horizon {DB} s0t 1e-4 density 2500",
          pvb=f"bulk {KP} shear {GP} horizon {DB} density 1000", interface="bonded")),
    ("small block", "peri/lps-visco", "in.block",
     dict(nx="50", ny="25", nz="20", steps="200", pairstyle="peri/lps-visco",
          glass=f"bulk {KG} shear {GG} horizon {DB} s0t 1e-4 density 2500",
          pvb=f"bulk {KP} shear {GP} horizon {DB} lambda 0.5 tau 2e-4 density 1000",
          interface="bonded")),
]
env = dict(os.environ, OMP_NUM_THREADS="1", LAMMPS_POTENTIALS=os.path.join(top, "potentials"))


def loop_time(lmp, inp, variables):
    with tempfile.TemporaryDirectory() as work:
        cmd = ["taskset", "-c", "0", lmp, "-in", os.path.join(here, inp), "-log", "log",
               "-screen", "none"]
        for k, v in variables.items():
            cmd += ["-var", k, v]
        subprocess.run(cmd, cwd=work, env=env, check=True, stdout=subprocess.DEVNULL)
        text = open(os.path.join(work, "log")).read()
    return float(re.findall(r"Loop time of ([0-9.eE+-]+)", text)[-1])


times = {}
for r in range(rounds):
    for scene, style, inp, variables in scenes:
        order = [("A", lmp_a), ("B", lmp_b)] if r % 2 == 0 else [("B", lmp_b), ("A", lmp_a)]
        for name, lmp in order:
            t = loop_time(lmp, inp, variables)
            times.setdefault((scene, style), []).append((r, name, t))
            print(f"round {r + 1} {scene} {style} {name}: {t:.3f} s", flush=True)

print(f"\nA = {lmp_a}\nB = {lmp_b}\n")
print("| scene | style | A fastest s | B fastest s | B / A each round | median |")
print("|---|---|---|---|---|---|")
for (scene, style), rows in times.items():
    a = {r: t for r, n, t in rows if n == "A"}
    b = {r: t for r, n, t in rows if n == "B"}
    ratios = sorted(b[r] / a[r] for r in a)
    median = ratios[len(ratios) // 2]
    print(f"| {scene} | {style} | {min(a.values()):.3f} | {min(b.values()):.3f} | "
          f"{' - '.join(f'{x:.3f}' for x in ratios)} | {median:.3f} |")
