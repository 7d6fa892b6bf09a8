#!/usr/bin/python3
"""Side-by-side benchmark of PERI-VISCO's pair styles against LAMMPS's own, on the same inputs,
in one session of this script:

  1. LAMMPS's examples/peri cylinder hit by an indenter (in.cylinder; same physics on both sides:
     tension-only critical stretch 5e-4, LAMMPS alpha = 0; one standard-linear-solid term
     lambda 0.5, tau 1 ms), one core;
  2. a laminated block (glass / PVB / glass, in.block) at two sizes, indented at its centre;
  3. scaling of our styles on the larger block: 1 rank, 2 MPI ranks, 1 rank x 2 OpenMP threads
     (the /omp styles);
  4. the paper's beam (case 3.3, examples/lg-beam at its resolution), 1 core and 2 threads.

Prints the tables (ns per bond and step, ratio to LAMMPS, bytes per bond from the largest
resident set, speed-ups) and writes them to doc/performance.md.
Each case is run in several rounds, the styles taking turns, one-core runs pinned to one core:
times and speed-ups are of the fastest of the rounds, next to each round's own ratio; the
scaling's speed-ups are the medians of the rounds' own ratios.
Usage: bench/bench.py [--quick] [--lmp PATH] [--other-lmp PATH]
  --quick:     the cylinder only, fewer steps; nothing written
  --lmp:       the lmp to time (default build/lmp); its LAMMPS version is written beside the tables
  --other-lmp: an lmp of another LAMMPS release (e.g. build-2021/lmp): the cylinder's styles run
               with it too, in the same rounds, for a table of both releases side by side"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

top = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
here = os.path.join(top, "bench")
lmp = os.path.join(top, "build", "lmp")
# options as the usage says, anything else refused (not run as if it were none)
args = sys.argv[1:]
while args:
    option = args.pop(0)
    if option in ("-h", "--help"):
        print(__doc__)
        sys.exit(0)
    if option in ("--lmp", "--other-lmp") and args and not args[0].startswith("--"):
        args.pop(0)
    elif option != "--quick":
        sys.exit(f"bench.py: unknown or incomplete option '{option}'\n{__doc__}")
if "--lmp" in sys.argv:
    lmp = os.path.abspath(sys.argv[sys.argv.index("--lmp") + 1])
other_lmp = None
if "--other-lmp" in sys.argv:
    other_lmp = os.path.abspath(sys.argv[sys.argv.index("--other-lmp") + 1])
quick = "--quick" in sys.argv
base_env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
                OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1",
                LAMMPS_POTENTIALS=os.path.join(top, "potentials"))


def command(inp, variables, ranks=1, threads=1, suffix_omp=False, sf=False, core=0, exe=None):
    """the command line of one LAMMPS run (see run())"""
    cmd = [exe or lmp, "-in", inp, "-log", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    if sf:
        cmd += ["-sf", "omp"]
    if suffix_omp:
        cmd += ["-pk", "omp", str(threads)]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd
    elif threads == 1:
        # every one-core run on the same core: the machine's two cores have run at speeds up to
        # 1.5x apart, and a run left to the scheduler lands on either
        cmd = ["taskset", "-c", str(core)] + cmd
    return cmd


def parse(text, rss_text):
    """a run's loop time (the fastest segment's, if the input runs in segments), bonds, steps,
    last thermo line and largest resident set, from its output and /usr/bin/time's"""
    rss_kb = [int(x) for x in rss_text.split() if x.isdigit()]
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", text)
    bonds = re.search(r"total # of bonds = (\d+)", text)
    thermo = re.findall(r"^\s+\d+\s+\S+\s+(\S+)\s*$", text, re.M)
    # mpirun's time: the largest of the ranks' resident sets is what /usr/bin/time sees of
    # mpirun; with ranks, multiply the per-rank estimate below
    return dict(loop=min(float(t) for t, _ in loops), steps=int(loops[0][1]),
                segments=[float(t) for t, _ in loops],
                bonds=int(bonds.group(1)) if bonds else None,
                last=float(thermo[-1]) if thermo else float("nan"),
                rss=(rss_kb[-1] * 1024 if rss_kb else 0))


def run(inp, variables, cwd=here, ranks=1, threads=1, suffix_omp=False, sf=False, core=0,
        exe=None):
    """One LAMMPS run; returns loop time (the fastest segment's, if the input runs in segments),
    bonds, steps, last thermo line, largest RSS (bytes, all ranks together). suffix_omp: package
    omp with 'threads' threads (the inputs name the /omp style); sf: also -sf omp (for inputs
    that name the plain styles); core: the core of a one-core run; exe: another lmp"""
    return run_together(inp, variables, [dict(ranks=ranks, threads=threads, suffix_omp=suffix_omp,
                                               sf=sf, core=core, exe=exe)], cwd)[0]


def run_together(inp, variables, runs, cwd=here):
    """the runs of 'runs' (each a dict of run()'s keywords) started at once, in the same folder
    (the inputs write no files); their results when all have ended"""
    procs = []
    with tempfile.TemporaryDirectory() as tmp:
        for n, kw in enumerate(runs):
            rss_file = os.path.join(tmp, f"{n}.time")
            cmd = ["/usr/bin/time", "-f", "%M", "-o", rss_file] + command(inp, variables, **kw)
            env = dict(base_env, OMP_NUM_THREADS=str(kw.get("threads", 1)))
            procs.append((cmd, rss_file, subprocess.Popen(cmd, cwd=cwd, env=env, text=True,
                                                          stdout=subprocess.PIPE,
                                                          stderr=subprocess.PIPE)))
        results = []
        for cmd, rss_file, p in procs:
            stdout, stderr = p.communicate()
            if p.returncode != 0:
                sys.exit(f"failed: {' '.join(cmd)}\n{stdout[-2000:]}\n{stderr[-2000:]}")
            with open(rss_file) as f:
                results.append(parse(stdout, f.read()))
    return results


def lammps_version(exe=None):
    """the release of the lmp timed, as its start-up line says it ("4 Jul 2026")"""
    out = subprocess.run([exe or lmp, "-h"], capture_output=True, text=True, env=base_env).stdout
    m = re.search(r"Parallel Simulator - (\d+ \w+ \d+)", out)
    return m.group(1) if m else "unknown"


def git_commit():
    out = subprocess.run(["git", "-C", top, "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True)
    return out.stdout.strip() or "unknown"


lammps_release = lammps_version()
print(f"LAMMPS {lammps_release}: {lmp}", flush=True)
# the commit checked out when the run began (a commit made during the run is not what ran)
peri_visco_commit = git_commit()
other_release = lammps_version(other_lmp) if other_lmp else None
if other_lmp:
    print(f"and LAMMPS {other_release}: {other_lmp}", flush=True)


def ns_per_bond_step(r, bonds=None):
    return r["loop"] / ((bonds or r["bonds"]) * r["steps"]) * 1e9


# ---- 1. the LAMMPS cylinder ------------------------------------------------------------------
steps = 300 if quick else 1000
repeats = 1 if quick else 3
K, G, DELTA, S0 = "14.9e9", "14.9e9", "0.0015001", "0.0005"
cyl_cases = [
    ("peri/lps", f"{K} {G} {DELTA} {S0} 0.0", None),
    ("peri/lps/omp", f"{K} {G} {DELTA} {S0} 0.0", None),
    ("peri/lps-tc", f"bulk {K} shear {G} horizon {DELTA} s0t {S0}", "peri/lps"),
    # the elastic bonds in lattice order (pair_style ... kernel lattice; the cylinder's particles
    # are sites of one lattice); the same dynamics to round-off
    ("peri/lps-tc kernel lattice", f"bulk {K} shear {G} horizon {DELTA} s0t {S0}", "peri/lps"),
    ("peri/ves", f"{K} {G} {DELTA} {S0} 0.0 0.5 0.001", None),
    ("peri/lps-visco", f"bulk {K} shear {G} horizon {DELTA} s0t {S0} lambda 0.5 tau 0.001",
     "peri/ves"),
    # the bonds with the one-term split history in lattice order too (folded into their
    # extensions: every bond has the same G_1 / G at both ends)
    ("peri/lps-visco kernel lattice",
     f"bulk {K} shear {G} horizon {DELTA} s0t {S0} lambda 0.5 tau 0.001", "peri/ves"),
    # the same dynamics (bit for bit) with the tally of the dashpots' work, which peri/ves does
    # not make (the inputs have no compute pair: the default, dissipation auto, does not tally)
    ("peri/lps-visco dissipation yes",
     f"bulk {K} shear {G} horizon {DELTA} s0t {S0} lambda 0.5 tau 0.001", "peri/ves"),
    # the surface correction (pair_style ... surface pals-theta): every bond from both ends,
    # with its factors; other dynamics, the cost of the correction
    ("peri/lps-tc surface pals-theta", f"bulk {K} shear {G} horizon {DELTA} s0t {S0}",
     "peri/lps"),
    ("peri/lps-visco surface pals-theta",
     f"bulk {K} shear {G} horizon {DELTA} s0t {S0} lambda 0.5 tau 0.001", "peri/ves"),
    # the general Prony series (two terms of other times: each half of a bond keeps its own
    # back extensions), without and with the correction; peri/ves has one term only. A label's
    # part after the comma names the case, the part before it is the pair_style line
    ("peri/lps-visco, two Prony terms",
     f"bulk {K} shear {G} horizon {DELTA} s0t {S0} prony 0.3 0.001 prony 0.2 0.005",
     "peri/ves"),
    ("peri/lps-visco surface pals-theta, two Prony terms",
     f"bulk {K} shear {G} horizon {DELTA} s0t {S0} prony 0.3 0.001 prony 0.2 0.005",
     "peri/ves"),
]


def pair_line(label):
    """the pair_style line of a case's label (the label's part before a comma)"""
    return label.split(",")[0]


def omp_style(style):
    """the /omp variant of a pair_style line's style, its keywords kept"""
    name, _, keywords = style.partition(" ")
    return name + "/omp" + (" " + keywords if keywords else "")


def keep_fastest(table, key, r):
    if key not in table or r["loop"] < table[key]["loop"]:
        table[key] = r


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def round_ratio(rounds, slower, faster):
    """the median over the rounds of each round's own time ratio (the runs of one round follow
    each other within seconds)"""
    return median([r[slower] / r[faster] for r in rounds])


def round_ratios(rounds, slower, faster):
    """each round's own ratio, lowest to highest: the spread that the machine's drifts give"""
    return " - ".join(f"{x:.1f}" for x in sorted(r[slower] / r[faster] for r in rounds))


# the styles take turns, so that a slow spell of the machine falls on all of them
cyl, nbonds, cyl_rounds = {}, None, []
for rep in range(repeats):
    times = {}
    for style, coeff, ref in cyl_cases:
        r = run("in.cylinder", dict(pairstyle=pair_line(style), paircoeff=coeff, steps=steps),
                suffix_omp=style.endswith("/omp"))
        keep_fastest(cyl, style, r)
        times[style] = r["loop"]
        nbonds = r["bonds"] or nbonds
        print(f"cylinder {style}: {r['loop']:.2f} s", flush=True)
        if ref:
            for label, kw in ((" 2 ranks", dict(ranks=2)),
                              (" 2 threads", dict(threads=2, suffix_omp=True))):
                name = pair_line(style) if label == " 2 ranks" else omp_style(pair_line(style))
                r2 = run("in.cylinder", dict(pairstyle=name, paircoeff=coeff, steps=steps), **kw)
                keep_fastest(cyl, style + label, r2)
                times[style + label] = r2["loop"]
    if other_lmp:
        for style, coeff, ref in cyl_cases:
            r = run("in.cylinder", dict(pairstyle=pair_line(style), paircoeff=coeff, steps=steps),
                    suffix_omp=style.endswith("/omp"), exe=other_lmp)
            keep_fastest(cyl, "other " + style, r)
            times["other " + style] = r["loop"]
            print(f"cylinder {style} in LAMMPS {other_release}: {r['loop']:.2f} s", flush=True)
    cyl_rounds.append(times)

lines = ["| style | wall s (fastest) | ns per bond-step | speed-up vs LAMMPS (fastest of each) | "
         "each round's | bytes/bond (whole process) | 2 ranks | 2 threads (/omp) | "
         "total damage |", "|---|---|---|---|---|---|---|---|---|"]
for style, coeff, ref in cyl_cases:
    r = cyl[style]
    ratio = f"**{cyl[ref]['loop'] / r['loop']:.2f}x** vs {ref}" if ref else "-"
    spread = round_ratios(cyl_rounds, ref, style) if ref else "-"
    two = f"{round_ratio(cyl_rounds, style, style + ' 2 ranks'):.2f}x" if ref else "-"
    thr = f"{round_ratio(cyl_rounds, style, style + ' 2 threads'):.2f}x" if ref else "-"
    lines.append(f"| {style} | {r['loop']:.2f} | {ns_per_bond_step(r, nbonds):.1f} | {ratio} | "
                 f"{spread} | {r['rss'] / nbonds:.0f} | {two} | {thr} | {r['last']:.2f} |")
cyl_table = "\n".join(lines)
if other_lmp:
    lines = ["", "", f"The same runs with LAMMPS {other_release} (another build of this project, "
             "the same rounds):", "",
             f"| style | wall s in {other_release} (fastest) | speed-up vs LAMMPS (fastest of each) | "
             f"{lammps_release} time / {other_release} time (each round's) | total damage |",
             "|---|---|---|---|---|"]
    for style, coeff, ref in cyl_cases:
        r = cyl["other " + style]
        ratio = f"**{cyl['other ' + ref]['loop'] / r['loop']:.2f}x** vs {ref}" if ref else "-"
        each = " - ".join(f"{x:.2f}" for x in sorted(t[style] / t["other " + style]
                                                      for t in cyl_rounds))
        lines.append(f"| {style} | {r['loop']:.2f} | {ratio} | "
                     f"{cyl[style]['loop'] / r['loop']:.2f} ({each}) | {r['last']:.2f} |")
    cyl_table += "\n".join(lines)
for style, coeff, ref in cyl_cases:
    if ref:
        print(f"rounds {style} vs {ref}: " +
              " ".join(f"{t[ref] / t[style]:.2f}x" for t in cyl_rounds))
omp_ratio = cyl["peri/lps/omp"]["loop"] / cyl["peri/lps-tc"]["loop"]
print(cyl_table)
print(f"peri/lps-tc vs peri/lps/omp (one thread): {omp_ratio:.2f}x")
if quick:
    sys.exit(0)

# ---- 2. the laminated block at two sizes -----------------------------------------------------
# glass K, G from E 74 GPa, nu 0.2; PVB from E 15.8 MPa, nu 0.49 (the paper's), horizon 3 dx
KG, GG, KP, GP, D = "41.111e9", "30.833e9", "263.33e6", "5.3020e6", "0.0030001"
block_styles = [
    # LAMMPS's: one set of constants per type pair, the glass/PVB bonds with the PVB's
    ("peri/lps", dict(glass=f"{KG} {GG} {D} 1e-4 0.0", pvb=f"{KP} {GP} {D} 1.0 0.0",
                      interface=f"{KP} {GP} {D} 1e-4 0.0"), None),
    # ours: each half of a glass/PVB bond with its own end's material, the glass's failure
    ("peri/lps-tc", dict(glass=f"bulk {KG} shear {GG} horizon {D} s0t 1e-4 density 2500",
                         pvb=f"bulk {KP} shear {GP} horizon {D} density 1000",
                         interface="bonded"), "peri/lps"),
    ("peri/ves", dict(glass=f"{KG} {GG} {D} 1e-4 0.0 0.0 1.0",
                      pvb=f"{KP} {GP} {D} 1.0 0.0 0.5 2e-4",
                      interface=f"{KP} {GP} {D} 1e-4 0.0 0.5 2e-4"), None),
    ("peri/lps-visco", dict(glass=f"bulk {KG} shear {GG} horizon {D} s0t 1e-4 density 2500",
                            pvb=f"bulk {KP} shear {GP} horizon {D} lambda 0.5 tau 2e-4 "
                                "density 1000", interface="bonded"), "peri/ves"),
    ("peri/lps-visco dissipation yes",
     dict(glass=f"bulk {KG} shear {GG} horizon {D} s0t 1e-4 density 2500",
          pvb=f"bulk {KP} shear {GP} horizon {D} lambda 0.5 tau 2e-4 density 1000",
          interface="bonded"), "peri/ves"),
    # the bonds in lattice order (pair_style ... kernel lattice): all of peri/lps-tc's, and all
    # of peri/lps-visco's, the PVB's and the glass/PVB bonds with their eb in the force state
    # (the glass/PVB bonds' ends have other G_1 / G, so the PVB's history does not fold)
    ("peri/lps-tc kernel lattice",
     dict(glass=f"bulk {KG} shear {GG} horizon {D} s0t 1e-4 density 2500",
          pvb=f"bulk {KP} shear {GP} horizon {D} density 1000", interface="bonded"), "peri/lps"),
    ("peri/lps-visco kernel lattice",
     dict(glass=f"bulk {KG} shear {GG} horizon {D} s0t 1e-4 density 2500",
          pvb=f"bulk {KP} shear {GP} horizon {D} lambda 0.5 tau 2e-4 density 1000",
          interface="bonded"), "peri/ves"),
]
sizes = [("small", dict(nx=50, ny=25, nz=20, steps=200)),
         ("large", dict(nx=100, ny=50, nz=40, steps=50))]
block, block_rounds = {}, []
for rep in range(4):
    times = {}
    for size, dims in sizes:
        for style, coeffs, ref in block_styles:
            r = run("in.block", dict(dims, pairstyle=style, **coeffs))
            keep_fastest(block, (size, style), r)
            times[(size, style)] = r["loop"]
            print(f"block {size} {style}: {r['loop']:.2f} s", flush=True)
    block_rounds.append(times)

lines = ["| block | particles x bonds | style | steps | wall s (fastest) | ns per bond-step | "
         "speed-up vs LAMMPS (fastest of each) | each round's | bytes/bond (whole process) |",
         "|---|---|---|---|---|---|---|---|---|"]
for size, dims in sizes:
    n = (dims["nx"] + 1) * (dims["ny"] + 1) * (dims["nz"] + 1)
    for style, coeffs, ref in block_styles:
        r = block[(size, style)]
        bonds = r["bonds"] or block[(size, "peri/lps-tc")]["bonds"]
        ratio = f"**{block[(size, ref)]['loop'] / r['loop']:.2f}x** vs {ref}" if ref else "-"
        spread = round_ratios(block_rounds, (size, ref), (size, style)) if ref else "-"
        lines.append(f"| {size} | {n:,} x {bonds:,} | {style} | {r['steps']} | {r['loop']:.2f} | "
                     f"{ns_per_bond_step(r, bonds):.1f} | {ratio} | {spread} | "
                     f"{r['rss'] / bonds:.0f} |")
block_table = "\n".join(lines)
print(block_table)

# scaling: our styles only, 1 rank on each core, 2 MPI ranks and 1 rank x 2 threads, four rounds,
# each run in three segments of the block's 50 steps after one setup (a run's time: its fastest
# segment). This machine's two virtual cores run in spells up to 1.5x slower, minutes long, one
# core or both, whether or not the other is busy; a run on both cores, its work split in two
# equal halves, waits for the slower of them. Each round's own ratios (its runs follow each
# other within a minute, the order alternating from round to round) are taken against the
# one-rank run on core 0, the core of every other one-core run here, and against the slower of
# the two cores' one-rank runs: the code's own scaling, without the machine's unequal cores.
dims = dict(sizes[1][1], segments=3)
rounds = {}
for rep in range(4):
    for style, coeffs, ref in block_styles:
        if not ref:
            continue
        kinds = [("core 0", {}, style), ("two", dict(ranks=2), style),
                 ("threads", dict(threads=2, suffix_omp=True), omp_style(style)),
                 ("core 1", dict(core=1), style)]
        # and the machine's own ceiling: two copies of the one-rank run at once, one on each
        # core, each doing the whole work (what two cores give work that needs no exchange)
        kinds.insert(2, ("copies", None, style))
        times = {}
        for kind, kw, name in (kinds if rep % 2 == 0 else kinds[::-1]):
            variables = dict(dims, pairstyle=name, **coeffs)
            if kind == "copies":
                both = run_together("in.block", variables, [dict(core=0), dict(core=1)])
                times[kind] = max(r["loop"] for r in both)
                print(f"scaling {style} copies: " + " / ".join(f"{r['loop']:.2f}" for r in both) +
                      " s", flush=True)
                continue
            r = run("in.block", variables, **kw)
            times[kind] = r["loop"]
            print(f"scaling {style} {kind}: segments " +
                  " ".join(f"{t:.2f}" for t in r["segments"]) + " s", flush=True)
        rounds.setdefault(style, []).append(times)


def scaling_cell(r, parallel):
    """median of the rounds' speed-ups against core 0, and against the slower core"""
    core0 = median([t["core 0"] / t[parallel] for t in r])
    slower = median([max(t["core 0"], t["core 1"]) / t[parallel] for t in r])
    return f"**{core0:.2f}x** | {slower:.2f}x"


def ceiling(t):
    """two copies' work in the time of the slower copy, over one run's on core 0"""
    return 2.0 * t["core 0"] / t["copies"]


lines = ["| style (large block) | 1 rank s, core 0 / core 1 | 2 MPI ranks s | speed-up | "
         "vs the slower core | 1 rank x 2 threads s | speed-up | vs the slower core | "
         "two copies at once s | the cores' ceiling |",
         "|---|---|---|---|---|---|---|---|---|---|"]
for style, coeffs, ref in block_styles:
    if not ref:
        continue
    r = rounds[style]
    fastest = {k: min(t[k] for t in r) for k in r[0]}
    lines.append(f"| {style} | {fastest['core 0']:.2f} / {fastest['core 1']:.2f} | "
                 f"{fastest['two']:.2f} | {scaling_cell(r, 'two')} | {fastest['threads']:.2f} | "
                 f"{scaling_cell(r, 'threads')} | {fastest['copies']:.2f} | "
                 f"{median([ceiling(t) for t in r]):.2f}x |")
lines.append("")
for style, coeffs, ref in block_styles:
    if not ref:
        continue
    rounds_two = sorted(t["core 0"] / t["two"] for t in rounds[style])
    rounds_threads = sorted(t["core 0"] / t["threads"] for t in rounds[style])
    rounds_ceiling = sorted(ceiling(t) for t in rounds[style])
    lines.append(f"- {style}, each round's speed-up against core 0, lowest to highest: 2 ranks " +
                 " - ".join(f"{x:.2f}" for x in rounds_two) + "; 2 threads " +
                 " - ".join(f"{x:.2f}" for x in rounds_threads) + "; the ceiling " +
                 " - ".join(f"{x:.2f}" for x in rounds_ceiling))
scaling_table = ("\n".join(lines) + "\n\nTimes (50 steps): the fastest of four rounds of three "
                 "segments each (one setup per run). Speed-ups: the median of the rounds' own "
                 "ratios (each round's runs follow each other within a minute, the order "
                 "alternating from round to round), against the one-rank run on core 0 (bold), "
                 "and against the slower of the two cores' one-rank runs of the round: this "
                 "machine's virtual cores run in spells up to 1.5x slower, one or both, and a "
                 "run on both cores, its work split in equal halves, waits for the slower. "
                 "The cores' ceiling: two copies of the one-rank run started at once, one on "
                 "each core, each with the whole block; twice the one-rank time on core 0 over "
                 "the slower copy's, the median of the rounds. It is what the two cores give "
                 "work that exchanges nothing (their shared caches, memory and the host's "
                 "share of the machine), the bound of 2 ranks and 2 threads.")
print(scaling_table)

# ---- 4. the paper's beam ---------------------------------------------------------------------
beam_dir = os.path.join(top, "examples", "lg-beam")
beam = {}
with tempfile.TemporaryDirectory() as out:
    for label, threads in (("1 core", 1), ("2 threads (/omp)", 2)):
        beam[label] = run("in.lg-beam", dict(out=out), cwd=beam_dir, threads=threads,
                          suffix_omp=threads > 1, sf=threads > 1)
        print(f"beam {label}: {beam[label]['loop']:.1f} s", flush=True)
b1 = beam["1 core"]
beam_text = (f"examples/lg-beam/in.lg-beam at the paper's resolution (dx 1.5 mm, horizon 4.5 mm, "
             f"dt 4e-8 s, 300 us = {b1['steps']} steps, {b1['bonds']:,} bonds, outputs and "
             f"pictures included): **{b1['loop']:.0f} s on one core**, "
             f"{beam['2 threads (/omp)']['loop']:.0f} s on 2 threads (-sf omp -pk omp 2); "
             f"{ns_per_bond_step(b1):.1f} ns per bond-step; largest resident set "
             f"{b1['rss'] / 1e6:.0f} MB.\n")
print(beam_text)


def full_plate_section():
    """The paper's plate at full resolution (examples/lg-plate/measure_full.py), if measured:
    on 2 ranks (full-resolution.json), on 1 rank x 2 threads (full-resolution-threads.json) and on
    2 ranks with kernel lattice (full-resolution-lattice.json)"""
    rows = []
    for name in ("full-resolution.json", "full-resolution-threads.json",
                 "full-resolution-lattice.json"):
        path = os.path.join(top, "doc", "results", "lg-plate", name)
        if os.path.exists(path):
            rows.append(json.load(open(path)))
    if not rows:
        return ""
    f = rows[0]
    text = ("\n## The paper's plate at full resolution\n\n"
            f"examples/lg-plate/measure_full.py (dx = {f['dx'] * 1e3:g} mm, the paper's dt 8e-8 "
            f"s): {f['particles']:,} particles (the paper counts 1,195,259 with its impactor), "
            f"{f['bonds']:,} bonds; the paper's 0.5 ms (6250 steps) run through, or a few "
            "hundred steps of it measured and the rest extrapolated (the steps column says "
            f"which). Not rerun by this script ({f['max_rss_gb_per_rank'] * f['np']:.1f} GB on "
            f"{f['np']} ranks; the whole run {f['estimated_run_s'] / 60:.0f} minutes).\n\n"
            "| run | measured | LAMMPS | steps | s per step | ns per bond-step and core | set-up s | "
            "0.5 ms takes | largest resident set |\n|---|---|---|---|---|---|---|---|---|\n")
    for f in rows:
        threads = f.get("threads", 1)
        ns = f["seconds_per_step"] / f["bonds"] * 1e9 * f["np"] * threads
        how = f"{f['np']} rank(s) x {threads} thread(s)"
        if f.get("kernel", "fast") != "fast":
            how += f", kernel {f['kernel']}"
        if f.get("cuts", "lammps") != "lammps":
            how += f", cuts {f['cuts']}"
        if f.get("skin", 0.25) != 0.25:
            how += f", skin {f['skin']:g} dx"
        # the release from the run's provenance (scripts/results.py); the measurements stored
        # before it was recorded were all made with 2021
        release = f.get("lammps") or f.get("provenance", {}).get("lammps", "29 Sep 2021")
        text += (f"| {how} | {f.get('date', 'earlier')} | {release} | "
                 f"{f['steps_run']} | "
                 f"{f['seconds_per_step']:.3f} | {ns:.1f} | {f['setup_s']:.0f} | "
                 f"**{f['estimated_run_s'] / 3600:.2f} h**"
                 f"{'' if f['steps_run'] >= 6250 else ' (extrapolated)'} | "
                 f"{f['max_rss_gb_per_rank']:.2f} GB per rank, "
                 f"{f['max_rss_gb_per_rank'] * 1e9 * f['np'] / f['bonds']:.0f} bytes per bond in "
                 "all |\n")
    # a note for each setting other than the default that a row has
    notes = [
        ("kernel", "fast", "lattice",
         "the bonds in lattice order (PeriVisco::LatticeBonds): the elastic ones (the glass's "
         "and the rubber supports') and the PVB's viscoelastic ones, whose one-term history "
         "folds into their extensions; the same "
         "scene to round-off, which its impactor's contact amplifies (doc/pair_peri_lps_tc.rst). "
         "The rows were measured on different days, in this machine's states of those days."),
        ("cuts", "lammps", "planes",
         "the two ranks' cut moved from the plane of particles at x = 49.95 mm, where LAMMPS's "
         "uniform cut of the shrink-wrapped box puts it, to between two planes "
         "(peri_plane_cuts.h): without it round-off moves that plane's particles from rank to "
         "rank at every reneighbouring and the bond lists are built again each time; and moved "
         "with the particles that cross it where none of the other side is passed (the crushed "
         "glass under the impactor), which then keep their rank."),
    ]
    for key, default, value, note in notes:
        if any(r.get(key, default) == value for r in rows):
            text += (f"\n{key} {value} (pair_style ... {key} {value}, measure_full.py --{key} "
                     f"{value}): {note}\n")
    skins = sorted({r["skin"] for r in rows if r.get("skin", 0.25) != 0.25})
    if skins:
        text += (f"\nskin {', '.join(f'{v:g}' for v in skins)} dx (in.lg-plate -var skin, "
                 "measure_full.py --skin; the neighbor skin in lattice spacings, 0.25 by default): "
                 "late in the run particles cross between the two ranks at nearly every "
                 "reneighbouring, and each crossing builds the bond lists again (about 0.55 s "
                 "per rank); a wider skin reneighbours less often. The same scene to round-off "
                 "(the steps of the exchanges and the atom sorts move), which its contact and "
                 "fracture amplify as they do a 1e-9 dx jitter (doc/results.md, the spread "
                 "study); doc/performance-experiments.md compares the runs.\n")
    family = f.get("family_bytes_per_bond", 0)
    text += (f"\nThe bond family's arrays take {family:.0f} bytes per bond of these: per "
             "particle, maxpartner entries of the partner's tag and of a two-byte code of its "
             "reference length into a table of the process's distinct lengths "
             "(PeriVisco::ReferenceLengthTable, bit for bit); the partners' local indices are "
             "looked up when the bond lists are built, not stored. The pair list takes about 19 "
             "(r0, weight, e, 1 / r, the partner's index and its two-byte slot in the family per "
             "pair bond; with kernel lattice the lattice's bonds' e and 1 / r only once a step "
             "takes the pair list: PeriVisco::StepValues, whose pages a rebuild does not "
             "touch). LAMMPS's "
             "occasional neighbor lists, the bond family's and the adhesion fixes', each about "
             "0.5 GB on one rank, are emptied once used (PeriVisco::release_list_pages), and "
             "the bond lists no longer keep the partner's type. Until 9ac40e8 the plate took "
             "3.34 GB per rank on 2 ranks and 6.19 GB on 1 rank x 2 threads (measured "
             "2026-12-17); until e211656, with r0 (8 bytes) and the local index (4) in each of "
             "the family's entries, 2.56 and 4.65 GB (2026-12-18); until 24d403d, with a "
             "four-byte slot, every pair the contact search found kept for its filter (33.5 MB "
             "per rank) and the particle dump's text (17 MB), 2.05 GB per rank on 2 ranks "
             "(2026-12-18); until bca683f, with the lattice's bonds' e and 1 / r filled with "
             "zeros at each rebuild, 2.14 GB per rank with kernel lattice (2026-12-25).\n")
    # where its time goes: examples/lg-plate/profile_full.py's breakdowns (stored with --out)
    folder = os.path.join(top, "doc", "results", "lg-plate")
    profiles = sorted(p for p in os.listdir(folder) if p.startswith("profile") and
                      p.endswith(".md"))
    if profiles:
        text += ("\nWhere a step's time goes (perf, by part of the step, with LAMMPS's own "
                 "timers; examples/lg-plate/profile_full.py): " +
                 ", ".join(f"[{p}](results/lg-plate/{p})" for p in profiles) + ".\n")
    return text


# LAMMPS 2026's Modify::addstep_compute() gives every time-dependent compute the steps that a fix
# with variable arguments asks for: the cylinder's and the block's fix indent (its centre a
# variable) then has energy and virial tallied on every step, for every style
tally_note = ""
if lammps_release.endswith("2026"):
    tally_note = (
        f"With LAMMPS {lammps_release} the cylinder and the block tally energy and virial on "
        "every step, for LAMMPS's styles and ours alike: their fix indent follows a variable, "
        "it asks Modify::addstep_compute() for each next step, and in this release that step "
        "goes to every time-dependent compute, the thermo's pressure and energy among them "
        "(4 Feb 2025 and 29 Sep 2021 gave it only to computes already invoked, so their runs "
        "tally on the thermo steps alone). LAMMPS's own styles compute their energy terms "
        "anyway; ours take the strain energy from the force states the bond loop forms "
        "(Euler's theorem and a family term per particle; in a viscoelastic scene also each "
        "bond's back extension, where the history folds into the extensions as on the "
        "cylinder; the block's glass-PVB bonds do not fold, its energy comes per particle "
        "from sums of the dilatation pass), and the virial from the forces the bond loop "
        "leaves (doc/pair_peri_lps_tc.rst). The "
        "beam (fix peri/impactor, no variables) is not "
        "affected.\n\n")

doc = os.path.join(top, "doc", "performance.md")
with open(doc, "w") as fp:
    fp.write(
        "# Performance\n\nRegenerate with `bench/bench.py` (after `scripts/build.sh`; 40-55 "
        f"minutes). Measured {time.strftime('%Y-%m-%d')} with LAMMPS {lammps_release} (every "
        f"table: LAMMPS's styles and ours in the same lmp, PERI-VISCO {peri_visco_commit}) on "
        "this project's 2-core machine "
        "(a virtual machine whose speed drifts by up to 30 % over minutes, and differs between "
        "its two cores by up to 1.5x: every one-core run is pinned to the same core (the "
        "scaling rounds use both); the styles take turns in rounds, the cylinder three rounds, "
        "the block four; wall times and the speed-ups against LAMMPS are of the fastest run of "
        "each style, and each round's own "
        "ratio, lowest to highest, shows the spread; between days it has "
        "differed by 2-3x in absolute time: LAMMPS's peri/lps on the cylinder, first table, is "
        f"the yardstick of this run, {cyl['peri/lps']['loop']:.1f} s). "
        "OMP_NUM_THREADS=1 unless stated. Bytes per "
        "bond: the largest resident set of the whole process (atoms, lists, LAMMPS) over the "
        "bonds.\n\n" + tally_note +
        f"## LAMMPS's examples/peri cylinder\n\n3487 particles, {nbonds:,} bonds, {steps} steps "
        "with the indenter, one core unless stated.\n\n" + cyl_table +
        "\n\nSame physics on both sides: critical stretch 5e-4 in tension only (LAMMPS "
        "alpha = 0), one Prony term lambda 0.5, tau 1 ms. Damage differs between the LAMMPS and "
        "PERI-VISCO columns through round-off amplified by fracture and through peri/ves's "
        "deviatoric term (it uses one end's dilatation); peri/lps/omp's from peri/lps likewise. "
        f"peri/lps-tc against peri/lps/omp (one thread): **{omp_ratio:.2f}x**. "
        "peri/lps-visco tallies the work of its dashpots (compute pair, fourth value) in the "
        "runs that have a compute pair (its default, `dissipation auto`; these inputs have "
        "none, and peri/ves makes no such tally); `dissipation yes` tallies it anyway and moves "
        "the particles bit for bit the same: the row of a scene that reports it. The two-term "
        "rows take the general Prony series (prony 0.3 1 ms, prony 0.2 5 ms: each half of a "
        "bond keeps its own back extensions, where one term is split into per-particle sums), "
        "against peri/ves's one term: their cost, not the same physics.\n\n"
        "## A laminated block\n\nbench/in.block: glass / PVB / glass (the middle fifth PVB), "
        "dx 1 mm, horizon 3 dx, a rigid sphere pressed into the top face at 20 m/s, dt 5e-8 s, "
        "one core. The paper's glass (E 74 GPa, nu 0.2, s0t 1e-4) and PVB (E 15.8 MPa, nu 0.49, "
        "lambda 0.5, tau 0.2 ms; elastic for peri/lps and peri/lps-tc). LAMMPS's styles take one "
        "set of constants per type pair (the glass/PVB bonds get the PVB's), ours each half of "
        "such a bond with its own end's material, so the two sides differ at the interface.\n\n" +
        block_table + "\n\n## Scaling (the large block)\n\n" + scaling_table +
        "\n\n## The paper's beam (case 3.3)\n\n" + beam_text + full_plate_section() +
        "\n## Measured and not adopted\n\nChanges timed against these and left out, with their "
        "numbers (written by hand): [performance-experiments.md](performance-experiments.md).\n")
print("written", doc)
