#!/usr/bin/python3
"""Writes doc/results.md: every case of the paper, the paper's figure or number, ours, the
difference, the resolution and the run time, with the pictures.

    /usr/bin/python3 scripts/results.py          # the report from the stored results
                                                 # (doc/results/<case>/*.json, *.png)
    /usr/bin/python3 scripts/results.py --run    # run every study first, then the report
    /usr/bin/python3 scripts/results.py --run --jobs 2 [--only beam,plate] [--skip-full]

--run takes about 2 h of one core, then the full plate's 29 min on both and the full plate with
surface pals-theta (full-plate-pals-theta) about 40 min (--skip-full leaves both out); --jobs N
runs N studies at once (each on one core; the full plates run alone at the end).
This script alone writes doc/results/: every study writes its stored result there only when
told to (--out); by default each writes next to the runs it reads. A run folder is reused only
when it was made by today's commit, executable and input (examples/pdcases.py, reusable()).

The studies (each can be run alone, see its docstring):
  examples/creep-plate/creep.py          creep and recovery against the analytic solution
  examples/lg-beam/convergence.py        the beam at dx 3, 2, 1.5, 1 mm, m 3 and 4, four dt
  examples/lg-beam/plot.py               the beam at the paper's resolution (the dx 1.5 mm run)
  examples/lg-beam-sweeps                PVB and top-glass thickness sweeps
  examples/lg-plate                      the plate, coarse default (dx 1 mm), and the paper's
                                         resolution (measure_full.py)
  examples/lg-beam-bending/bending.py    the laminated beam in three-point bending against the
                                         effective thickness of laminated-glass design
  examples/spread.py                     the beam and the coarse plate under perturbations
  examples/results_check.py              the coarse runs CI compares with doc/results/coarse/
"""
import argparse
import concurrent.futures
import math
import os
import subprocess
import sys
import time

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(TOP, "examples"))
import pdcases  # noqa: E402

RESULTS = os.path.join(TOP, "doc", "results")
PY = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable


EX = os.path.join(TOP, "examples")
LOGS = os.path.join(EX, "runs-results")


def run(args, cwd, log):
    print("+", " ".join(args), flush=True, file=log)
    log.flush()
    subprocess.run(args, cwd=cwd, check=True, stdout=log, stderr=subprocess.STDOUT)


def lammps_once(folder, infile, variables, out, log, nprocs=1):
    """A run through pdcases, unless today's commit, executable and input already made it."""
    if pdcases.reusable(out, folder, infile, variables, nprocs):
        print(f"reused {out}", file=log, flush=True)
        return
    print(f"+ lmp -in {infile} {variables} -> {out}", file=log, flush=True)
    pdcases.run_lammps(folder, infile, variables, out, nprocs=nprocs)


def study_creep(log, _):
    run([PY, "creep.py", "--out", os.path.join(RESULTS, "creep-plate")],
        os.path.join(EX, "creep-plate"), log)


def study_beam(log, _):
    beam = os.path.join(EX, "lg-beam")
    run([PY, "convergence.py", "--out", os.path.join(RESULTS, "lg-beam")], beam, log)
    run([PY, "plot.py", os.path.join(beam, "runs", "dx1.5mm-m3"), os.path.join(RESULTS, "lg-beam")],
        beam, log)


def study_beam_strong(log, _):
    beam = os.path.join(EX, "lg-beam")
    strong = os.path.join(beam, "runs", "dx1.5mm-m3-glass-1e-3")
    lammps_once(beam, "in.lg-beam", {"glass": "glass-1e-3"}, strong, log)
    run([PY, "plot.py", strong, os.path.join(RESULTS, "lg-beam-glass-1e-3")], beam, log)


def sweeps_once(dx, root, results, glass, log, surface=None):
    """the thickness sweeps at dx into runs/<root>, their table and plots into results"""
    sweeps = os.path.join(EX, "lg-beam-sweeps")
    folder = os.path.join(sweeps, "runs", root)
    variables = {"glass": glass, "dt": 1.2e-7, "dx": dx, "root": folder}
    if surface:
        variables["surface"] = surface
    lammps_once(sweeps, "in.lg-beam-sweeps", variables, folder, log)
    run([PY, "plot.py", "--dx", str(dx), "--root", folder, "--out",
         os.path.join(RESULTS, results)], sweeps, log)


def study_sweeps(dx, root, results):
    def study(log, args):
        sweeps_once(dx, root, results, args.glass_sweeps, log)
    return study


def study_bending(log, _):
    run([PY, "bending.py", "--dx", "2e-3", "1.5e-3", "--out",
         os.path.join(RESULTS, "lg-beam-bending")], os.path.join(EX, "lg-beam-bending"), log)


SURFACE_RESULTS = os.path.join(RESULTS, "surface-correction")


def study_surface(log, _):
    """issue 23's checks 1 and 2 with pair_style ... surface pals-theta beside none: the thin
    plates' energies, the creep strip"""
    out = SURFACE_RESULTS
    plates = os.path.join(EX, "plate-energy")
    for name, surface in (("plates-none", []), ("plates-pals-theta", ["--surface",
                                                                        "surface pals-theta"])):
        run([PY, "plate_energy.py", "--layers", "2", "3", "4", "6", *surface, "--out",
             os.path.join(out, name)], plates, log)
    creep = os.path.join(EX, "creep-plate")
    run([PY, "creep.py", "--surface", "pals-theta", "--runs", os.path.join(creep, "runs-pals-theta"),
         "--out", os.path.join(out, "creep")], creep, log)


def study_surface_bending(log, _):
    """issue 23's check 3 with pair_style ... surface pals-theta: the laminated beam in bending"""
    run([PY, "bending.py", "--dx", "2e-3", "1.5e-3", "--surface", "pals-theta", "--out",
         os.path.join(SURFACE_RESULTS, "bending")], os.path.join(EX, "lg-beam-bending"), log)


def study_surface_cases(log, args):
    """issue 23's check 4: the paper's cases 3.3 (the beam at its resolution, the thickness
    sweeps at dx 1.5 mm) and 3.2 (the coarse plate) with surface pals-theta (3.1 is the creep
    strip of study_surface)"""
    beam = os.path.join(EX, "lg-beam")
    folder = os.path.join(beam, "runs", "dx1.5mm-m3-pals-theta")
    lammps_once(beam, "in.lg-beam", {"surface": "pals-theta"}, folder, log)
    run([PY, "plot.py", folder, os.path.join(SURFACE_RESULTS, "lg-beam")], beam, log)
    plate = os.path.join(EX, "lg-plate")
    folder = os.path.join(plate, "runs", "dx1mm-pals-theta")
    lammps_once(plate, "in.lg-plate", {"surface": "pals-theta"}, folder, log)
    run([PY, "plot.py", "--run", folder, "--out", os.path.join(SURFACE_RESULTS, "lg-plate")],
        plate, log)
    sweeps_once(1.5e-3, "dx1.5mm-pals-theta",
                os.path.join("surface-correction", "lg-beam-sweeps-dx1.5mm"), args.glass_sweeps,
                log, surface="pals-theta")


def study_plate(log, _):
    plate = os.path.join(EX, "lg-plate")
    folder = os.path.join(plate, "runs", "dx1mm")
    lammps_once(plate, "in.lg-plate", {}, folder, log)
    run([PY, "plot.py", "--run", folder, "--out", os.path.join(RESULTS, "lg-plate")], plate, log)


def study_spread(scene):
    def study(log, _):
        run([PY, "spread.py", scene, "--out", os.path.join(RESULTS, "spread", scene)], EX, log)
    return study


def study_coarse(log, _):
    for case in ("lg-beam", "lg-beam-pals-theta", "lg-plate", "lg-beam-sweeps", "creep-plate"):
        folder = os.path.join(EX, "runs-results", "coarse", case)
        run([PY, "results_check.py", "run", case, folder], EX, log)
        run([PY, "results_check.py", "store", case, folder,
             os.path.join(RESULTS, "coarse", case + ".json")], EX, log)


def study_full_plate(log, _):
    """The paper's resolution (both cores): the whole 0.5 ms on 2 ranks with its outputs, then
    250 steps on 1 rank x 2 threads for the comparison in doc/performance.md."""
    plate = os.path.join(EX, "lg-plate")
    run([PY, "measure_full.py", "--np", "2", "--steps", "6250", "--out",
         os.path.join(RESULTS, "lg-plate", "full-resolution.json")], plate, log)
    run([PY, "plot.py", "--run", os.path.join(plate, "runs", "full-dx0.3mm"), "--dx", "0.3e-3",
         "--out", os.path.join(RESULTS, "lg-plate-dx0.3mm")], plate, log)
    run([PY, "measure_full.py", "--np", "1", "--threads", "2", "--steps", "250", "--out",
         os.path.join(RESULTS, "lg-plate", "full-resolution-threads.json")], plate, log)


def study_full_plate_surface(log, _):
    """issue 23's check 4 at the paper's resolution (both cores): the whole 0.5 ms of the full
    plate on 2 ranks with surface pals-theta"""
    plate = os.path.join(EX, "lg-plate")
    folder = os.path.join(SURFACE_RESULTS, "lg-plate-dx0.3mm")
    run([PY, "measure_full.py", "--np", "2", "--steps", "6250", "--surface", "pals-theta",
         "--out", os.path.join(folder, "full-resolution.json")], plate, log)
    run([PY, "plot.py", "--run", os.path.join(plate, "runs", "full-dx0.3mm-pals-theta"), "--dx",
         "0.3e-3", "--out", folder], plate, log)


# the studies that take both cores, run alone after the others (not in the thread pool)
ALONE = {"full-plate": study_full_plate, "full-plate-pals-theta": study_full_plate_surface}

# name: (study, estimated minutes on one core today, for the order of the queue)
STUDIES = {
    "sweeps-dx1mm": (study_sweeps(1.0e-3, "dx1mm", "lg-beam-sweeps"), 40),
    "beam": (study_beam, 25),
    "bending": (study_bending, 33),
    "surface": (study_surface, 45),
    "surface-bending": (study_surface_bending, 45),
    "surface-cases": (study_surface_cases, 20),
    "creep": (study_creep, 20),
    "spread-plate": (study_spread("plate"), 20),
    "sweeps-dx1.5mm": (study_sweeps(1.5e-3, "dx1.5mm", "lg-beam-sweeps-dx1.5mm"), 7),
    "spread-beam": (study_spread("beam"), 7),
    "plate": (study_plate, 3),
    "beam-strong": (study_beam_strong, 1),
    "coarse": (study_coarse, 1),
}


def run_studies(args):
    """Every study (or those named by --only), --jobs at a time, the longest first; the full
    plates (ALONE) one after the other at the end. Each study's output goes to examples/runs-results/<name>.log."""
    os.makedirs(LOGS, exist_ok=True)
    names = [n for n in STUDIES if not args.only or n in args.only]
    alone = [n for n in ALONE if not args.skip_full and (not args.only or n in args.only)]

    def one(name, study):
        start = time.time()
        with open(os.path.join(LOGS, name + ".log"), "w") as log:
            study(log, args)
        return time.time() - start

    failed = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(one, n, STUDIES[n][0]): n for n in names}
        for future in concurrent.futures.as_completed(futures):
            name = futures[future]
            try:
                print(f"{name}: done in {future.result() / 60:.1f} min", flush=True)
            except (Exception, SystemExit) as e:  # noqa: B902 (a driver's sys.exit included)
                failed.append(name)
                print(f"{name}: FAILED ({e}), see {os.path.join(LOGS, name + '.log')}", flush=True)
    for name in alone:
        if failed:
            break
        print(f"{name}: done in {one(name, ALONE[name]) / 60:.1f} min", flush=True)
    if failed:
        sys.exit(f"studies failed: {', '.join(failed)}")


def load(case, name):
    """A stored result; tables stored with their provenance ({"provenance", "rows"}) give rows."""
    path = os.path.join(RESULTS, case, name)
    if not os.path.exists(path):
        return None
    value = pdcases.load_json(path)
    if isinstance(value, dict) and set(value) == {"rows", "provenance"}:
        return value["rows"]
    return value


def made(case, name):
    """The provenance line of a stored result, for the report."""
    path = os.path.join(RESULTS, case, name)
    value = pdcases.load_json(path) if os.path.exists(path) else {}
    p = value.get("provenance") if isinstance(value, dict) else None
    if not p:
        return f"*{case}/{name}: no provenance (stored before results carried it)*\n"
    commit = p["commit"] if isinstance(p["commit"], str) else ", ".join(p["commit"])
    lammps = p["lammps"] if isinstance(p["lammps"], str) else ", ".join(p["lammps"])
    return (f"*{case}/{name}: `{p['command']}`, commit {commit[:10]}, LAMMPS {lammps}, "
            f"{p['date']}*\n")


def us(value):
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.0f} us"


def diff(ours, paper):
    if ours is None or paper is None or math.isnan(ours):
        return "-"
    return f"{(ours - paper) / paper * 100:+.0f} %"


def picture(case, name, caption):
    if os.path.exists(os.path.join(RESULTS, case, name)):
        return f"![{caption}](results/{case}/{name})\n\n*{caption}*\n"
    return f"(no picture: {case}/{name} has not been made)\n"


def creep_section():
    rows = load("creep-plate", "creep.json")
    out = ["## 3.1 Creep and recovery of a viscoelastic cantilever plate (`examples/creep-plate`)\n"]
    out.append(
        "The paper's plate (0.2 x 0.1 x 0.003 m, clamped, end traction ramped to sigma0 in 10 ms, "
        "held to 20 ms, released) with the constants it cites (Mitchell 2011, as in LAMMPS's "
        "`in.peri.ves`: K = G = 14.9 GPa, lambda = 0.5, tau_b = 1 ms, rho = 2200). The paper's "
        "20 MPa cannot be what it ran (a 2 m deflection with these constants); **20 Pa gives the "
        "paper's peak of about 2.1 um** (beam theory: 2.06 um elastic), so the example uses "
        "sigma0 = 20 Pa. The first bending period is 21 ms, longer than the ramp, so the response "
        "is dynamic: the reference (`reference.py`) is the Euler-Bernoulli cantilever with the "
        "correspondence principle solved with its inertia (60 modes, Laplace domain, "
        "Fourier-series inversion, checked against beam theory's static compliance and the "
        "closed-form elastic modal solution to 1e-7). The resolution study is a periodic strip "
        "of the plate (cylindrical bending, plate stiffness E/(1 - nu^2), exact for the "
        "reference); the free-edge plate differs from it by 1.6 % in stiffness (nu = 1/8). The "
        "thickness holds 2 (dx 1.5 mm) or 3 (dx 1 mm) particles; dx = 4 and 2 mm hold one or none "
        "and cannot bend, and dx = 0.75 mm would take about 2 h here.\n")
    if rows:
        out.append("| run | particles | dt / stable | wall time (1 core, machine shared) | peak, ours | peak, analytic | "
                   "error end of ramp | end of hold | end of recovery | rms over history |")
        out.append("|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            def e(key):
                v = r.get(key)
                return "-" if v is None else f"{v * 100:.1f} %"
            out.append(f"| {r['name']} | {r['particles']} | {r['dt_fraction']:.2f} | {r['wall_s']} s | "
                       f"{r['peak_m'] * 1e6:.3f} um | {r['reference_peak_m'] * 1e6:.3f} um | "
                       f"{e('error_ramp')} | {e('error_hold')} | {e('error_recovery')} | "
                       f"{e('rms_error')} |")
        out.append("\n" + made("creep-plate", "creep.json"))
        out.append("Errors are |ours - analytic| at the end of each stage over the analytic peak "
                   "deflection. The peridynamic strip follows the analytic history through the "
                   "ramp (3 % at its end) and is then softer: it peaks 30 % higher and later, and "
                   "swings back later after the release. The same strip with the elastic constants "
                   "(lambda = 0, the load released at 2 ms) peaks 13 % above the elastic analytic "
                   "solution with a longer period, so much of the difference is the peridynamic "
                   "plate's bending stiffness rather than its viscoelasticity: with 2 or 3 particles through the "
                   "thickness and a horizon as large as the thickness, every particle is a surface "
                   "particle with an incomplete family, and the plate is softer than the classical "
                   "one. That error does not shrink from dx 1.5 to 1 mm (2 to 3 layers, "
                   "horizon / thickness 1.5 to 1); converging it needs 6 or more layers (dx 0.5 mm "
                   "or less, about ten hours here); the surface correction pals-theta makes it worse "
                   "(section \"Surface correction\"). Paper (Fig. 8): peak about 2.1 um, PD and FEM agree; its FEM "
                   "curve is quasi-static in shape, which this load history cannot give for this "
                   "plate (its first period is 21 ms).\n")
    out.append(picture("creep-plate", "tip-deflection.png", "Tip deflection against time: ours, "
                       "the analytic viscoelastic cantilever and the static bounds"))
    out.append(picture("creep-plate", "error-vs-time.png", "Error against run time"))
    return "\n".join(out)


def beam_section():
    out = ["## 3.3 Laminated glass beam under a drop weight (`examples/lg-beam`)\n"]
    out.append("200 x 10 mm, glass 10 / PVB 4 / glass 10 mm on rubber supports, 0.1 kg at "
               "3.13 m/s; dx = 1.5 mm, horizon 4.5 mm, dt = 4e-8 s (the paper's).\n")
    rows = []
    for case, label in (("lg-beam", "glass s0t = 1e-4 (the paper's)"),
                        ("lg-beam-glass-1e-3", "glass s0t = 1e-3 (74 MPa)")):
        beam = load(case, "beam.json")
        if beam:
            rows.append((case, label, beam))
    if rows:
        paper = rows[0][2]["paper"]
        fem = rows[0][2]["paper_fem"]
        out.append("| | paper PD | paper's FEM [31] | " + " | ".join(f"ours, {l}" for _, l, _ in rows) + " |")
        out.append("|---|---|---|" + "---|" * len(rows))
        for key, label in (("top_start_us", "top ply: crack starts"),
                           ("top_through_us", "top ply: crack through"),
                           ("bottom_start_us", "bottom ply: crack starts"),
                           ("bottom_through_us", "bottom ply: crack through")):
            cells = [f"{us(b[key])} ({diff(b[key], paper[key])})" for _, _, b in rows]
            out.append(f"| {label} | {us(paper[key])} | {us(fem.get(key))} | " + " | ".join(cells) + " |")
        cells = [f"{b['force_peak_N']:.0f} N at {b['force_peak_us']:.0f} us" for _, _, b in rows]
        out.append("| contact force peak | - | - | " + " | ".join(cells) + " |")
        cells = [f"{b['springs_broken']:.0f} springs broken" for _, _, b in rows]
        out.append("| delamination | none | none | " + " | ".join(cells) + " |")
        cells = [f"{b.get('particles', 0)} particles, {b.get('wall_s', '-')} s" for _, _, b in rows]
        out.append("| resolution, run time (1 core) | 23,608 particles | - | " + " | ".join(cells) + " |")
        out.append("")
        for case, _, _ in rows:
            out.append(made(case, "beam.json"))
    weak = rows[0][2] if rows and rows[0][0] == "lg-beam" else None
    strong = next((b for case, _, b in rows if case == "lg-beam-glass-1e-3"), None)
    spread = load(os.path.join("spread", "beam"), "spread.json")
    if weak and strong and spread:
        low = spread["perturbations"]["bottom_start_us"]
        out.append(
            "With the paper's glass (s0t = 1e-4, a tensile strength of 7.4 MPa) the contact of the "
            "rigid impactor damages the top ply from its top face within "
            f"{weak['top_start_us']:.0f} us, and the ply is broken through at "
            f"{weak['top_through_us']:.0f} us, before the paper's crack even starts (52 us). The "
            f"bottom ply's crack starts at {weak['bottom_start_us']:.0f} us as stored (the paper: "
            f"175) and goes through at {weak['bottom_through_us']:.0f} (280). That start is not "
            "a robust number: the same run with every particle moved by 1e-9 dx, or with half the "
            f"time step, starts it between {low['min']:.0f} and {low['max']:.0f} us (the spread "
            "below), and the runs at 2, 4 and 8 times the time step at 189-190 us; the paper's "
            "175 us lies just below that range. A glass ten times stronger (s0t = 1e-3, "
            "74 MPa, within float glass's measured bending strength of 45-100 MPa; material "
            "`glass-1e-3`) breaks in the paper's sequence: the top ply cracks below the contact, "
            f"in bending, not at its top face ({strong['top_start_us']:.0f} us against the "
            f"paper's 52, through at {strong['top_through_us']:.0f} against 110), then the bottom "
            f"ply from its bottom face ({strong['bottom_start_us']:.0f} us against 175, through "
            f"at {strong['bottom_through_us']:.0f} against 280). So the strength the paper states "
            "is not the one that produced its Fig. 16, or its contact spread the load more than a "
            "rigid cylinder does (the paper gives neither the impactor's shape nor its contact "
            "law; the spread study's `indent` contact changes the sequence). Neither run shows "
            "delamination (no adhesion spring breaks; none has a debonding criterion set, as in "
            "the paper).\n")
    out.append(picture("lg-beam", "damage.png", "Damage at the paper's times (52, 60, 110, 175, "
                       "205, 280 us), paper's glass; blue intact, yellow 0.25, red 0.5 and more"))
    out.append(picture("lg-beam-glass-1e-3", "damage.png", "The same with glass s0t = 1e-3"))
    out.append(picture("lg-beam", "crack-length.png", "Crack length against time, paper's glass"))
    out.append(picture("lg-beam-glass-1e-3", "crack-length.png", "Crack length against time, "
                       "glass s0t = 1e-3"))
    out.append(picture("lg-beam", "force.png", "Contact force on the impactor, paper's glass"))
    return "\n".join(out)


def convergence_section():
    table = load("lg-beam", "convergence.json")
    out = ["## Error against run time: the beam\n"]
    if not table:
        return "\n".join(out + ["(not run)\n"])
    out.append("Each run's crack initiation times and force peak against the finest run of the "
               "same horizon ratio m (dx = 1 mm); paper's glass. The time-step rows are dx 1.5 mm, "
               "m 3 at larger steps, against dt = 4e-8 s. The cost is given as work (bonds x "
               "steps), which does not depend on what else the machine is doing, and as the wall "
               "time measured: each run had one core, the other running another study "
               "(`results.py --run --jobs 2`; doc/performance.md gives the cost per bond-step "
               "measured alone).\n")
    out.append("| run | particles | bonds | dt / stable | work (bond-steps) | wall time | top starts | "
               "bottom starts | bottom through | force peak | error bottom start | error force peak |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        e1 = r["error_bottom_start_us"]
        e2 = r["error_force_peak_N"]
        fmt = lambda v: "-" if v is None or math.isnan(v) else f"{v * 100:.1f} %"  # noqa: E731
        out.append(f"| {r['name']} | {r['particles']} | {r.get('bonds', 0)} | {r['dt_fraction']:.3f} | "
                   f"{r.get('bonds', 0) * r.get('steps', 0):.2e} | {r['wall_s']} s | {us(r['top_start_us'])} | {us(r['bottom_start_us'])} | "
                   f"{us(r['bottom_through_us'])} | {r['force_peak_N']:.0f} N | {fmt(e1)} | {fmt(e2)} |")
    out.append("\n" + made("lg-beam", "convergence.json"))
    out.append("With the paper's weak glass the answers are not converged at these resolutions, "
               "and at dx 1.5 mm not even repeatable to round-off: the contact zone, a few "
               "particles wide, decides when and how the top ply breaks (2-19 us), and the bottom "
               "ply's crack start moves between 49 and 245 us with dx; from dx = 1.5 to 1 mm by "
               "23 % (m = 3) and 11 % (m = 4), the force peak by 15-22 %. A user who needs crack "
               "times to 10 % needs dx = 1 mm or finer here. The time step: 2, 4 and 8 times the "
               "paper's 4e-8 s (0.40, 0.81 and 1.6 of the reported bound, which is conservative "
               "near surfaces) start the bottom-ply crack at 189-190 us, 4 % from the dx = 1 mm "
               "run, where the paper's own step gives 245 us; with particles moved by 1e-9 dx the "
               "paper's step gives 181 us (the spread study): the step's effect is smaller than "
               "the run's own sensitivity, and the run at the paper's step is the outlier. The "
               "force peak moves by 3-15 % with the step, for a half, a quarter and an eighth of "
               "the work.\n")
    out.append(picture("lg-beam", "convergence.png", "Error against wall time, and the effect of "
                       "the time step"))
    return "\n".join(out)


def sweeps_table(table):
    out = ["| sweep | thickness | top ply crack starts | bottom ply crack starts | "
           "bottom ply through | force peak |", "|---|---|---|---|---|---|"]
    for r in table:
        out.append(f"| {r['sweep']} | {r['thickness_mm']} mm | {us(r['top_start_us'])} | "
                   f"{us(r['bottom_start_us'])} | {us(r['bottom_through_us'])} | "
                   f"{r['force_peak_N']:.0f} N |")
    return out


def sweeps_section():
    out = ["## 3.3 Thickness sweeps (`examples/lg-beam-sweeps`)\n"]
    out.append("PVB 2-6 mm (glass 10/10 mm) and top glass 6-14 mm (bottom 10 mm, PVB 4 mm); glass "
               "s0t = 1e-3 (see the beam above), 0.1 kg at 3.13 m/s, to 360 us. The paper (Figs. "
               "19, 21): a thinner PVB and a thinner top glass make the bottom-ply crack start "
               "earlier; the crack speed is nearly unchanged and slows at about 7 mm; with a 14 mm "
               "top glass the bottom crack stops at about 3.3 mm.\n")
    fine = load("lg-beam-sweeps", "sweeps.json")
    if fine:
        out.append("dx = 1 mm (every thickness a whole number of particle layers), dt = 1.2e-7 s "
                   "(0.91 of the reported bound):\n")
        out += sweeps_table(fine)
        out.append("\n" + made("lg-beam-sweeps", "sweeps.json"))
        out.append("\nAgainst the paper: the 14 mm top glass arrests the bottom-ply crack (the "
                   "paper: it stops at 3.3 mm), but the PVB thickness hardly moves the bottom-ply "
                   "crack start (186-199 us, no trend), and a thinner top glass delays it "
                   "(224 us at 6 mm, 187 us at 12 mm), the reverse of the paper's trend. Here the "
                   "top ply breaks within 15 us at the contact for 10 mm and more (later, at "
                   "37-45 us, for 6 and 8 mm), so the bottom ply is loaded through a broken top "
                   "ply; the paper's contact and strength, which it does not state fully, decide "
                   "this.\n")
        for name, caption in (("pvb-crack.png", "Bottom-ply crack length against time, PVB "
                               "thickness (the paper's Fig. 19), dx 1 mm"),
                              ("pvb-damage.png", "Damage at 280 us, PVB thickness (Fig. 18)"),
                              ("top-crack.png", "Bottom-ply crack length against time, top glass "
                               "thickness (Fig. 21), dx 1 mm"),
                              ("top-damage.png", "Damage at 280 us, top glass thickness (Fig. 20)")):
            out.append(picture("lg-beam-sweeps", name, caption))
    coarse = load("lg-beam-sweeps-dx1.5mm", "sweeps.json")
    if coarse:
        out.append("At the paper's dx = 1.5 mm (dt = 1.2e-7 s) a ply holds the layers whose centres "
                   "fall in it, so thicknesses are resolved to 1.5 mm: PVB 3 and 4 mm both get 2 "
                   "layers, and the 'PVB 3 mm' and 'top glass 8 mm' beams are the same particles "
                   "(their rows are identical):\n")
        out += sweeps_table(coarse)
        out.append("\n" + made("lg-beam-sweeps-dx1.5mm", "sweeps.json"))
        out.append(picture("lg-beam-sweeps-dx1.5mm", "pvb-crack.png", "PVB sweep at dx 1.5 mm"))
        out.append(picture("lg-beam-sweeps-dx1.5mm", "top-crack.png", "Top glass sweep at dx 1.5 mm"))
    if not fine and not coarse:
        out.append("(not run)\n")
    return "\n".join(out)


def matching(rows, r, keys):
    """the first of rows with r's values of keys (the run without the correction of one with
    it), or None"""
    return next((b for b in rows if all(b[k] == r[k] for k in keys)), None)


def surface_section():
    """issue 23's checks with the surface correction beside those without"""
    case = "surface-correction"
    out = ["## Surface correction: pair_style ... surface pals-theta (issue 23)\n"]
    out.append("The position-aware dilatation of Mitchell, Silling & Littlewood (J. Mech. Mater. "
               "Struct. 10 (2015) 539-557) with LPS's own deviatoric sum around it "
               "(doc/pair_peri_lps_tc.rst, \"Surface correction\"), against no correction, on "
               "issue 23's checks. The thin glass plates of examples/plate-energy (30 x 30 mm, dx "
               "1 mm, horizon 3.015 dx; the energy of the particles more than two horizons from "
               "the edges): in plane, under uniaxial stress, against the continuum; in bending, "
               "under a cylindrical curvature, against the Kirchhoff plate (h = layers x dx).\n")
    none = load(case, os.path.join("plates-none", "plate_energy.json"))
    pals = load(case, os.path.join("plates-pals-theta", "plate_energy.json"))
    if none and pals:
        out.append("| layers | in plane: none | pals-theta | bending: none | pals-theta |")
        out.append("|---|---|---|---|---|")
        for a, b in zip(none["plates"], pals["plates"]):
            out.append(f"| {a['layers']} | {a['stretch']:.3f} | {b['stretch']:.3f} | "
                       f"{a['bend']:.3f} | {b['bend']:.3f} |")
        out.append("")
        out.append(made(case, os.path.join("plates-pals-theta", "plate_energy.json")))
    else:
        out.append("(not stored yet: `scripts/results.py --run --only surface`)\n")
    beams = load("lg-beam-bending", "bending.json")
    corrected = load(case, os.path.join("bending", "bending.json"))
    if beams and corrected:
        out.append("The laminated beam in three-point bending (the section above), the "
                   "peridynamic mid-span deflection over the EET's:\n")
        out.append("| dx | G (MPa) | none | pals-theta |")
        out.append("|---|---|---|---|")
        def row(kind, r, keys, reference, label):
            """one row: the run without the correction (same keys) beside the one with it"""
            match = matching(beams[kind], r, keys)
            before = f"{match['deflection'] / match[reference]:.3f}" if match else "-"
            out.append(f"| {r['dx'] * 1e3:g} mm | {label} | {before} | "
                       f"{r['deflection'] / r[reference]:.3f} |")
        for r in corrected["laminated"]:
            row("laminated", r, ("dx", "G"), "eet", f"{r['G'] / 1e6:.3g}")
        for g in corrected["glass"]:
            row("glass", g, ("dx",), "timoshenko", "all glass, over Timoshenko")
        out.append("")
        out.append(made(case, os.path.join("bending", "bending.json")))
    creep = load("creep-plate", "creep.json")
    creep_corrected = load(case, os.path.join("creep", "creep.json"))
    if creep and creep_corrected:
        out.append("The creep strip of case 3.1 (the section above), rms error over the history "
                   "against the analytic viscoelastic cantilever:\n")
        out.append("| dx | none | pals-theta | run time, pals-theta |")
        out.append("|---|---|---|---|")
        for r in creep_corrected:
            match = matching(creep, r, ("dx", "edges"))
            before = f"{match['rms_error']:.1%}" if match else "-"
            out.append(f"| {r['dx'] * 1e3:g} mm | {before} | {r['rms_error']:.1%} | "
                       f"{r['wall_s']} s |")
        out.append("")
        out.append(made(case, os.path.join("creep", "creep.json")))
    out.append(cases_with_surface())
    out.append("What it says: the correction mends what LPS's cut families do to narrow bars "
               "(free on four sides) and to stretching in plane, and makes thin plates (free on "
               "two sides) softer in bending. The laminated beam in bending comes within 5 % of "
               "the EET from 0.01 to 30 MPa at dx 2 mm (-11 to -9 % without), and from 0.01 to 3 "
               "MPa at dx 1.5 mm (-7 % at the paper's PVB, -12 % at 30 MPa; -13 to -18 % "
               "without); at 100 MPa, where the adhesion springs' compliance shows, it is 8 % too "
               "soft at dx 2 mm. Issue 23's 5 % over the whole range is not met with or without "
               "it. The creep strip, a plate of 7 particles across and 2-3 through its thickness "
               "bending about its width, moves further from the analytic cantilever at both "
               "resolutions, as the plates' bending says.\n")
    out.append("In the paper's cases (check 4) the correction makes the glass crack earlier, "
               "further from the paper's times in the beam: its bottom ply starts at 78 us "
               "(the paper 175 us, 245 us without) and its top ply is through at 14 us (110 us, "
               "33 us). In the sweeps the bottom ply's start now follows the paper's trend with "
               "the PVB's thickness (later for a thicker PVB, from 144 to 203 us), but not with "
               "the top glass's (nearly the same from 8 to 14 mm, and the 14 mm top glass no "
               "longer arrests the bottom crack). The coarse plate's bottom ply starts at 8 us "
               "(24 us without, the paper's radial cracks at 24 us) with the same cracks at 232 "
               "us and a lower force peak; its time step is 1.06 times the stable step that the "
               "correction reports (0.63 without: the correction's bound is lower), so that row "
               "is of a run above its bound. So the correction is offered, not the default: "
               "it helps the beam's static sections and stretching in plane, and moves the "
               "plate cases, which crack where thin plies bend, away from the paper.\n")
    fine = load("lg-plate-dx0.3mm", "plate.json")
    fine_corrected = load(case, os.path.join("lg-plate-dx0.3mm", "plate.json"))
    if fine and fine_corrected:
        def last(r, ply):
            c = r["cracks"][-1][ply]
            return f"{c['radial']} + {c['circular']}"
        out.append(f"At the paper's resolution (plies of 7, 3 and 10 layers, where fewer of the "
                   f"particles have cut families) the correction moves the plate less: its "
                   f"bottom ply starts at {fine_corrected['bottom_start_us']:.0f} us "
                   f"({fine['bottom_start_us']:.0f} us without: nearer the paper's radial cracks at "
                   f"24 us), the force peaks at {fine_corrected['force_peak_N']:.0f} N "
                   f"({fine['force_peak_N']:.0f} N), and at 232 us the bottom ply holds "
                   f"{last(fine_corrected, 'bottom')} radial + circular cracks "
                   f"({last(fine, 'bottom')} without), the top ply {last(fine_corrected, 'top')} "
                   f"({last(fine, 'top')}); the paper's 22 radial cracks stay out of reach. Its "
                   f"time step is {fine_corrected['dt_fraction']:.2f} times the bound the "
                   f"correction reports ({fine['dt_fraction']:.2f} without), and it ran stable "
                   "through the 0.5 ms. Its cost: 1.6 times the memory (the two factors per "
                   "family entry and per pair bond, 16 bytes each) and about 1.3 times the time "
                   "(0.36 s per step over its last 3,900 steps, read from the times of its "
                   "output with the machine otherwise idle, against 0.276 s averaged over the "
                   "run without it; the table's 0.82 h includes 25 minutes that shared the "
                   "machine with builds and tests).\n")
    return "\n".join(out)


def cases_with_surface():
    """issue 23's check 4: the paper's cases 3.3 and 3.2 with surface pals-theta beside none"""
    case = "surface-correction"
    out = []
    beam = load("lg-beam", "beam.json")
    beam_corrected = load(case, os.path.join("lg-beam", "beam.json"))
    if beam and beam_corrected:
        paper, fem = beam["paper"], beam["paper_fem"]
        out.append("Check 4, the paper's cases with the correction. The beam of case 3.3 at the "
                   "paper's resolution (dx 1.5 mm, glass s0t 1e-4):\n")
        out.append("| | paper (PD) | paper (FEM) | none | pals-theta |")
        out.append("|---|---|---|---|---|")
        for key, label in (("top_start_us", "top ply crack starts"),
                           ("top_through_us", "top ply cracked through"),
                           ("bottom_start_us", "bottom ply crack starts"),
                           ("bottom_through_us", "bottom ply cracked through")):
            out.append(f"| {label} | {us(paper.get(key))} | {us(fem.get(key))} | "
                       f"{us(beam.get(key))} | {us(beam_corrected.get(key))} |")
        out.append(f"| contact force peak | - | - | {beam['force_peak_N']:.0f} N at "
                   f"{beam['force_peak_us']:.0f} us | {beam_corrected['force_peak_N']:.0f} N at "
                   f"{beam_corrected['force_peak_us']:.0f} us |")
        out.append(f"| run time (one core) | | | {beam['wall_s']} s | "
                   f"{beam_corrected['wall_s']} s |")
        out.append("")
        out.append(made(case, os.path.join("lg-beam", "beam.json")))
    sweeps = load("lg-beam-sweeps-dx1.5mm", "sweeps.json")
    sweeps_corrected = load(case, os.path.join("lg-beam-sweeps-dx1.5mm", "sweeps.json"))
    if sweeps and sweeps_corrected:
        out.append("Its thickness sweeps (dx 1.5 mm, glass s0t 1e-3 as in the section above): the "
                   "bottom ply's crack start, without and with the correction:\n")
        out.append("| sweep | thickness | none | pals-theta |")
        out.append("|---|---|---|---|")
        for r in sweeps_corrected:
            match = matching(sweeps, r, ("sweep", "thickness_mm"))
            before = us(match["bottom_start_us"]) if match else "-"
            name = "PVB" if r["sweep"] == "pvb" else "top glass"
            out.append(f"| {name} | {r['thickness_mm']} mm | {before} | "
                       f"{us(r['bottom_start_us'])} |")
        out.append("")
        out.append(made(case, os.path.join("lg-beam-sweeps-dx1.5mm", "sweeps.json")))
    plate = load("lg-plate", "plate.json")
    plate_corrected = load(case, os.path.join("lg-plate", "plate.json"))
    if plate and plate_corrected:
        paper = plate["paper"]
        out.append("The plate of case 3.2 at the default dx 1 mm (plies of 2, 1 and 3 particle "
                   "layers):\n")
        out.append("| | paper | none | pals-theta |")
        out.append("|---|---|---|---|")

        def cracks(r):
            last = r["cracks"][-1] if r["cracks"] else None
            if not last:
                return "-"
            return (f"{last['bottom']['radial']} radial, {last['bottom']['circular']} circular "
                    f"at {last['time_us']:.0f} us")
        peak = paper["force_peak_N"]
        rows = (("contact force peak", f"{peak[0]:.0f}-{peak[1]:.0f} N",
                 lambda r: f"{r['force_peak_N']:.0f} N at {r['force_peak_us']:.0f} us"),
                ("bottom ply crack starts", f"radial cracks at {paper['radial_start_us']:.0f} us",
                 lambda r: us(r["bottom_start_us"])),
                ("top ply crack starts", "-", lambda r: us(r["top_start_us"])),
                ("bottom ply's cracks", f"{paper['radial_at_232us']} radial at 232 us, "
                 "circular by 112 us", cracks),
                ("run time (one core)", "-", lambda r: f"{r['wall_s']} s"))
        for label, paper_value, cell in rows:
            out.append(f"| {label} | {paper_value} | {cell(plate)} | {cell(plate_corrected)} |")
        out.append("")
        out.append(made(case, os.path.join("lg-plate", "plate.json")))
        out.append(picture(case, os.path.join("lg-plate", "damage.png"),
                           "The plate's damage with surface pals-theta"))
    fine = load("lg-plate-dx0.3mm", "plate.json")
    fine_corrected = load(case, os.path.join("lg-plate-dx0.3mm", "plate.json"))
    full = load("lg-plate", "full-resolution.json")
    full_corrected = load(case, os.path.join("lg-plate-dx0.3mm", "full-resolution.json"))
    if fine and fine_corrected:
        paper = fine["paper"]
        out.append("The plate of case 3.2 at the paper's resolution (dx 0.3 mm, 876,603 "
                   "particles: plies of 7, 3 and 10 particle layers), its whole 0.5 ms on 2 "
                   "ranks:\n")
        out.append("| | paper | none | pals-theta |")
        out.append("|---|---|---|---|")

        def cracks_of(r, ply):
            last = r["cracks"][-1] if r["cracks"] else None
            if not last:
                return "-"
            return (f"{last[ply]['radial']} radial, {last[ply]['circular']} circular at "
                    f"{last['time_us']:.0f} us")

        def run_cost(f):
            if not f:
                return "-"
            return (f"{f['wall_s'] / 3600:.2f} h, largest rank {f['max_rss_gb_per_rank']:.1f} GB")
        peak = paper["force_peak_N"]
        rows = (("contact force peak", f"{peak[0]:.0f}-{peak[1]:.0f} N",
                 lambda r: f"{r['force_peak_N']:.0f} N at {r['force_peak_us']:.0f} us"),
                ("bottom ply crack starts", f"radial cracks at {paper['radial_start_us']:.0f} us",
                 lambda r: us(r["bottom_start_us"])),
                ("bottom ply cracked through", "-", lambda r: us(r.get("bottom_through_us"))),
                ("top ply crack starts", "-", lambda r: f"{r['top_start_us']:.1f} us"),
                ("bottom ply's cracks", f"{paper['radial_at_232us']} radial at 232 us, "
                 "circular by 112 us", lambda r: cracks_of(r, "bottom")),
                ("top ply's cracks", "-", lambda r: cracks_of(r, "top")),
                ("time step over the reported stable bound", "-",
                 lambda r: f"{r.get('dt_fraction', 0):.2f}"))
        for label, paper_value, cell in rows:
            out.append(f"| {label} | {paper_value} | {cell(fine)} | {cell(fine_corrected)} |")
        out.append(f"| run time and memory (2 ranks) | - | {run_cost(full)} | "
                   f"{run_cost(full_corrected)} |")
        out.append("")
        out.append(made(case, os.path.join("lg-plate-dx0.3mm", "plate.json")))
        if full_corrected:
            out.append(made(case, os.path.join("lg-plate-dx0.3mm", "full-resolution.json")))
        out.append(picture(case, os.path.join("lg-plate-dx0.3mm", "damage.png"),
                           "The plate's damage at dx 0.3 mm with surface pals-theta"))
        out.append(picture(case, os.path.join("lg-plate-dx0.3mm", "force.png"),
                           "Contact force against time at dx 0.3 mm with surface pals-theta"))
    if not (beam_corrected or plate_corrected):
        out.append("(check 4 not stored yet: `scripts/results.py --run --only surface-cases`)\n")
    return "\n".join(out)


def bending_section():
    sys.path.insert(0, os.path.join(EX, "lg-beam-bending"))
    import bending  # noqa: E402 (its beam theory, for the effective interlayer modulus)
    value = load("lg-beam-bending", "bending.json")
    out = ["## Laminated glass in three-point bending (`examples/lg-beam-bending`)\n"]
    out.append("Issue 23's check 3: the section of case 3.3 (glass 10 / PVB 4 / glass 10 mm, 10 "
               "mm wide) simply supported over 190 mm, 100 N at mid-span, elastic PVB of shear "
               "modulus G (bulk modulus the paper's PVB's, 263 MPa), the scenes' adhesion "
               "springs, damped to rest; no surface correction (surface none; with pals-theta in "
               "the next section). Against "
               "the enhanced effective thickness (EET) of Galuppi & Royer-Carfagni, Eng. Struct. "
               "38 (2012) 53-67, laminated-glass design's model; the exact solution of the beam "
               "model it approximates (sandwich: two Euler-Bernoulli plies coupled in shear) with "
               "the glass's Timoshenko shear deflection added (+ shear, which the peridynamic "
               "beam has); and that with the plies' E I and E A scaled by what LPS gives a glass "
               "bar of the ply's section (LPS plies: the independent numpy model of "
               "examples/plate-energy, `corrections.py --bars`), which leaves the interlayer's "
               "part; G_eff / G is the interlayer modulus with which it gives our deflection, over "
               "the PVB's G. Thicknesses are the lattice's (layers x dx: 10 / 4 / 10 mm at dx 2 "
               "mm, 10.5 / 3 / 10.5 at 1.5 mm).\n")
    if not value:
        out.append("(not stored yet: `scripts/results.py --run --only bending`)\n")
        return "\n".join(out)
    um = lambda v: f"{v * 1e6:.1f}"  # noqa: E731
    out.append("| dx | G (MPa) | ours (um) | EET | sandwich + shear | LPS plies | layered / "
               "monolithic | ours / EET | ours / (sandwich + shear) | ours / LPS plies | "
               "G_eff / G | run time |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in value["laminated"]:
        out.append(f"| {r['dx'] * 1e3:g} mm | {r['G'] / 1e6:.3g} | {um(r['deflection'])} | "
                   f"{um(r['eet'])} | {um(r['sandwich_shear'])} | {um(r['lps_plies'])} | "
                   f"{um(r['layered'])} / {um(r['monolithic'])} | "
                   f"{r['deflection'] / r['eet']:.3f} | "
                   f"{r['deflection'] / r['sandwich_shear']:.3f} | "
                   f"{r['deflection'] / r['lps_plies']:.3f} | {bending.ratio_text(r)} | "
                   f"{r['wall_s']:.0f} s |")
    out.append("")
    out.append("| dx | all glass: ours (um) | Timoshenko | with the LPS bar | ours / Timoshenko | "
               "ours / with the LPS bar |")
    out.append("|---|---|---|---|---|---|")
    for g in value["glass"]:
        out.append(f"| {g['dx'] * 1e3:g} mm | {um(g['deflection'])} | {um(g['timoshenko'])} | "
                   f"{um(g['lps_bar'])} | {g['deflection'] / g['timoshenko']:.3f} | "
                   f"{g['deflection'] / g['lps_bar']:.3f} |")
    out.append("")
    out.append(made("lg-beam-bending", "bending.json"))
    ratios = [r["deflection"] / r["eet"] for r in value["laminated"]]
    ends = []
    for g in value["glass"]:
        rows = [r for r in value["laminated"] if r["dx"] == g["dx"]]
        layered = min(rows, key=lambda r: r["G"])
        ends.append(f"at dx {g['dx'] * 1e3:g} mm {g['deflection'] / g['lps_bar'] - 1:+.1%} and "
                    f"{layered['deflection'] / layered['lps_plies'] - 1:+.1%}")
    out.append(f"Against the EET the peridynamic beam is off by {min(ratios) - 1:+.0%} to "
               f"{max(ratios) - 1:+.0%} (the goal: within 5 %). It is stiffer, not softer: its "
               "plies are narrow bars (5 or 7 particles across, free on four sides), and LPS's "
               "cut families make such a bar too stiff under uniaxial stress and in bending "
               "(the model: a 5 x 5 glass bar 1.22 and 1.09 times the continuum, 7 x 7 1.13 and "
               "1.10; thin plates, free on two sides, come out too soft in bending). With those "
               "factors beam theory predicts the all-glass beam and the layered end (the "
               f"smallest G): {'; '.join(ends)}. At dx 2 mm that says the supports, the load and "
               "the damping to rest are right; at 1.5 mm the bars' factors leave 4-5 % "
               "unexplained (the model's bars are free of supports and load). Between the ends "
               "the interlayer couples the plies more than G "
               "says, and at 100 MPa less (the springs' compliance, 3 K_PVB against G). The PVB "
               "is nearly incompressible (K / G = 50 for the paper's PVB) and 2 layers thick: "
               "its cut families cannot deform without changing volume, so its bulk modulus "
               "stiffens it (the model: a 5 x 2 PVB bar of the paper's moduli 9.8 times the "
               "continuum under uniaxial stress and 4.3 times in bending). PALS's influence "
               "functions make the PVB exact under uniaxial stress but 0.64 in bending, and the "
               "glass plies too soft (0.78 and 0.88 in bending, 5 x 5 and 7 x 7). PALS's "
               "dilatation influence function alone, with LPS's deviatoric sum (pals-theta), "
               "brings the glass plies to 0.98 and 1.00 in bending and the paper's PVB to 1.18 "
               "(dx 2 mm) and 1.03 (dx 1.5 mm): the lead for a correction of the laminated "
               "scenes (examples/plate-energy/README.md, 'Beams').\n")
    return "\n".join(out)


def plate_section():
    plate = load("lg-plate", "plate.json")
    out = ["## 3.2 Laminated glass plate under a drop weight (`examples/lg-plate`)\n"]
    out.append("100 x 40 mm, glass 2 / PVB 0.76 / glass 3 mm on rubber under both short ends, a "
               "rigid 35.5 g sphere (radius 10.3 mm) at 6.78 m/s. The paper: dx = 0.3 mm, "
               "1,195,259 particles, dt = 8e-8 s. Default here: dx = 1 mm (plies of 2 / 1 / 3 "
               "particle layers, so the PVB is 1 mm thick, not 0.76).\n")
    # the paper's resolution, run through by measure_full.py --steps 6250 and counted by plot.py
    fine = load("lg-plate-dx0.3mm", "plate.json")
    full = load("lg-plate", "full-resolution.json")
    runs = [(name, r) for name, r in (("dx 1 mm", plate), ("dx 0.3 mm", fine)) if r]
    if runs:
        paper = runs[0][1]["paper"]
        out.append("| | paper | " + " | ".join(name for name, _ in runs) + " |")
        out.append("|---|---|" + "---|" * len(runs))

        def row(label, paper_value, cell):
            out.append(f"| {label} | {paper_value} | " + " | ".join(cell(r) for _, r in runs) +
                       " |")

        peak = paper["force_peak_N"]
        row("contact force peak", f"{peak[0]:.0f}-{peak[1]:.0f} N",
            lambda r: f"{r['force_peak_N']:.0f} N at {r['force_peak_us']:.0f} us")
        row("radial cracks start", f"{paper['radial_start_us']:.0f} us",
            lambda r: f"bottom ply crack starts {us(r['bottom_start_us'])}, top ply "
                      f"{us(r['top_start_us'])}")

        def last_cracks(r):
            last = r["cracks"][-1] if r["cracks"] else None
            if not last:
                return "-"
            when = "" if round(last["time_us"]) == 232 else f" at {last['time_us']:.0f} us"
            return f"{last['bottom']['radial']} radial, {last['bottom']['circular']} circular{when}"
        row("cracks at 232 us (bottom ply)",
            f"{paper['radial_at_232us']} radial, circular by 112 us", last_cracks)

        def cost(r):
            if r is fine and full and full.get("steps_run", 0) >= 6250:
                return (f"{r.get('particles', 0):,} particles, {full['wall_s'] / 3600:.2f} h on "
                        f"{full['np']} ranks")
            return f"{r.get('particles', 0):,} particles, {r.get('wall_s', '-')} s on one core"
        row("resolution, run time", "1,195,259 particles", cost)
        out.append("")
        out.append(made("lg-plate", "plate.json"))
        if fine:
            out.append(made("lg-plate-dx0.3mm", "plate.json"))

        def at_end(r):
            last = r["cracks"][-1]["bottom"] if r["cracks"] else {"radial": 0, "circular": 0}
            return f"{last['radial']} radial and {last['circular']} circular"
        if plate:
            text = (f"At dx = 1 mm (plies of 2, 1 and 3 particle layers) the bottom ply's crack "
                    f"starts at {plate['bottom_start_us']:.0f} us, near the paper's radial "
                    f"cracks at 24 us, but the ply holds {at_end(plate)} cracks at the end, "
                    "too coarse to resolve the paper's 22, and its force peak is not robust "
                    "(the spread study below).")
            if fine:
                text += (f" At the paper's dx = 0.3 mm the bottom ply's crack starts at "
                         f"{fine['bottom_start_us']:.0f} us and it holds {at_end(fine)} cracks "
                         f"at the end (the paper: 22 radial); the force peaks at "
                         f"{fine['force_peak_N']:.0f} N at {fine['force_peak_us']:.0f} us, "
                         f"{fine['force_peak_N'] / 2000.0:.2f} of the paper's lower bound "
                         "(2000-2500 N): the rigid ball's contact with a "
                         "brittle top ply that breaks at once (its crack starts at "
                         f"{fine['top_start_us']:.1f} us) carries less than the paper's, whose "
                         "contact law is not given.")
            out.append(text + "\n")
        for name, r in runs:
            out.append(f"Crack counts by time at {name} (bottom ply / top ply, radial + "
                       "circular):\n")
            for c in r["cracks"]:
                out.append(f"- {c['time_us']:.0f} us: {c['bottom']['radial']} + "
                           f"{c['bottom']['circular']} / {c['top']['radial']} + "
                           f"{c['top']['circular']}")
            out.append("")
    if full:
        whole = full.get("steps_run", 0) >= 6250
        out.append(f"The paper's resolution (`-var dx 0.3e-3`, `measure_full.py`): "
                   f"{full['particles']:,} particles, {full.get('bonds', 0):,} bonds; "
                   + (f"the paper's whole 0.5 ms (6250 steps of 8e-8 s) ran on {full['np']} "
                      f"ranks x {full.get('threads', 1)} thread(s) in "
                      f"{full['estimated_run_s'] / 3600:.2f} h, {full['seconds_per_step']:.2f} s "
                      f"per step after {full['setup_s']:.0f} s of set-up (bond family), outputs "
                      "included" if whole else
                      f"{full['steps_run']} steps on {full['np']} ranks "
                      f"x {full.get('threads', 1)} thread(s) measured "
                      f"{full['seconds_per_step']:.2f} s per step after {full['setup_s']:.0f} s "
                      f"of set-up (bond family), so the paper's 0.5 ms (6250 steps of 8e-8 s) "
                      f"would take about {full['estimated_run_s'] / 3600:.2f} h here")
                   + f"; the largest rank held {full['max_rss_gb_per_rank']:.1f} GB (LAMMPS's "
                   f"own count: {full.get('memory_mb_per_rank', 0) / 1000:.1f} GB per rank).\n")
        out.append(made("lg-plate", "full-resolution.json"))
    else:
        out.append("The paper's resolution is an option (`-var dx 0.3e-3`); "
                   "`measure_full.py` measures its cost.\n")
    out.append(picture("lg-plate", "damage.png", "Damage of each ply seen from below at the "
                       "paper's times"))
    out.append(picture("lg-plate", "force.png", "Contact force against time"))
    if fine:
        out.append(picture("lg-plate-dx0.3mm", "damage.png", "Damage of each ply seen from "
                           "below at the paper's times, at the paper's resolution (dx 0.3 mm)"))
        out.append(picture("lg-plate-dx0.3mm", "force.png", "Contact force against time at dx "
                           "0.3 mm"))
    return "\n".join(out)


SPREAD_LABELS = {"top_start_us": "top ply: crack starts", "bottom_start_us":
                 "bottom ply: crack starts", "bottom_through_us": "bottom ply: crack through",
                 "force_peak_N": "contact force peak"}
PAPER_SCENES = {"beam": {"top_start_us": 52.0, "bottom_start_us": 175.0,
                         "bottom_through_us": 280.0},
                "plate": {"bottom_start_us": 24.0}}


def value_text(key, v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    return f"{v:.0f} N" if key.endswith("_N") else f"{v:.1f} us"


def spread_range(s, key):
    r = s[key]
    if math.isnan(r["min"]):
        return "never"
    text = f"{r['min']:.0f}-{r['max']:.0f}" + (" N" if key.endswith("_N") else " us")
    return text + (f", {r['missing']} never" if r["missing"] else "")


def spread_section():
    out = ["## How sure a number is: the spread of the beam and the coarse plate\n"]
    out.append("A brittle scene's crack times jump with small causes: the rule for partners at "
               "exactly the horizon moved the beam's bottom-ply crack start by a third (see "
               "Changes below). `examples/spread.py` reruns the paper's beam (dx 1.5 mm) and the "
               "coarse plate (dx 1 mm) with perturbations that leave the model as it is (every "
               "particle moved by a random 1e-9 dx, 2 ranks instead of 1, half the time step) "
               "and with the modelling choices the paper leaves open (horizon 2.999 dx, without "
               "the lattice partners at exactly 3 dx, and 3.015 dx; the contact law `indent` "
               "instead of `linear`). The ranges include the run as stored.\n")
    for scene, title in (("beam", "Beam (case 3.3, paper's glass)"),
                         ("plate", "Plate (case 3.2, dx 1 mm)")):
        s = load(os.path.join("spread", scene), "spread.json")
        if not s:
            out.append(f"({scene}: not run)\n")
            continue
        rows = s["rows"]
        keys = list(SPREAD_LABELS)
        out.append(f"**{title}**\n")
        out.append("| run | " + " | ".join(SPREAD_LABELS[k] for k in keys) + " |")
        out.append("|---|" + "---|" * len(keys))
        for r in rows:
            out.append(f"| {r['variant']} | " + " | ".join(value_text(k, r[k]) for k in keys) +
                       " |")
        out.append("| **range, perturbations** | " +
                   " | ".join(spread_range(s["perturbations"], k) for k in keys) + " |")
        out.append("| **range, modelling choices** | " +
                   " | ".join(spread_range(s["models"], k) for k in keys) + " |")
        paper = PAPER_SCENES[scene]
        out.append("| paper | " + " | ".join(value_text(k, paper.get(k)) for k in keys) + " |")
        out.append("")
        out.append(made(os.path.join("spread", scene), "spread.json"))
    beam = load(os.path.join("spread", "beam"), "spread.json")
    plate = load(os.path.join("spread", "plate"), "spread.json")
    if beam and plate:
        b, bm = beam["perturbations"], beam["models"]
        p, pm = plate["perturbations"], plate["models"]
        indent = next(r for r in beam["rows"] if r["variant"] == "contact indent")
        edge = [r["bottom_start_us"] for r in beam["rows"]
                if r["variant"].startswith("horizon") or r["kind"] == "reference"]
        out.append(
            "What this says. The beam's top ply starts at the same time in every perturbed run "
            f"({spread_range(b, 'top_start_us')}) and its force peak moves little "
            f"({spread_range(b, 'force_peak_N')}); 2 ranks give the stored run's numbers "
            "exactly. Its bottom-ply crack start does not: "
            f"{spread_range(b, 'bottom_start_us')} under perturbations that change nothing but "
            "round-off, through at "
            f"{spread_range(b, 'bottom_through_us')}. That spread is larger than the "
            "difference from the paper (175 and 280 us), so at the paper's resolution the "
            "beam's bottom-ply times neither confirm nor refute it; their range, not the "
            "stored value, is the result. The horizon's edge (2.999 or 3.015 dx) stays within "
            f"that range ({min(edge):.0f}-{max(edge):.0f} us with the stored run). The "
            "contact law is the choice that matters: the `indent` law, softer at small "
            f"overlaps, delays the top ply's crack to {indent['top_start_us']:.0f} us and starts "
            f"the bottom ply's at {indent['bottom_start_us']:.0f} us; the paper gives neither "
            "its impactor's shape nor its contact law. The coarse plate's bottom-ply start is "
            f"{spread_range(p, 'bottom_start_us')} under perturbations and "
            f"{spread_range(pm, 'bottom_start_us')} with the modelling choices (the paper: "
            "radial cracks from 24 us); its force peak, "
            f"{spread_range(p, 'force_peak_N')} under perturbations, is one sample of a contact "
            "force that chatters at dx = 1 mm and is no number to compare with the paper's "
            "2000-2500 N.\n")
    return "\n".join(out)


def row_of(name):
    """A getter of one run's row in a stored table (convergence, sweeps)."""
    def get(rows):
        for r in rows or []:
            if r.get("name") == name or f"{r.get('sweep')}-{r.get('thickness_mm')}mm" == name:
                return r
        return {}
    return get


HORIZON_RULE = "daa7aab (a)"
STALE = "the rule, yes; the move, unseen (b)"
# Headline numbers as the report stored them before the regeneration of 2026-12-17 (commit
# c42ae96), and what moved them: (number, unit, before, stored at, (case, file, getter, key),
# moved at and why, intended). "Now" is read from today's stored results. Numbers that did not
# move are listed in the text.
CHANGES = [
    ("beam, paper's glass: bottom ply crack starts", "us", "183 us", "b034182",
     ("lg-beam", "beam.json", None, "bottom_start_us"), HORIZON_RULE, STALE),
    ("beam, paper's glass: top ply through", "us", "12 us", "b034182",
     ("lg-beam", "beam.json", None, "top_through_us"), HORIZON_RULE, STALE),
    ("beam, paper's glass: contact force peak", "N", "1113 N", "b034182",
     ("lg-beam", "beam.json", None, "force_peak_N"), HORIZON_RULE, STALE),
    ("convergence, dx 1.5 mm, m 4: bottom ply crack starts", "us", "102 us", "2290db0",
     ("lg-beam", "convergence.json", row_of("dx1.5mm-m4"), "bottom_start_us"),
     "daa7aab (a), the partners at exactly 4 spacings", STALE),
    ("convergence, dx 1 mm, m 3: force peak", "N", "1411 N", "2290db0",
     ("lg-beam", "convergence.json", row_of("dx1mm-m3"), "force_peak_N"), HORIZON_RULE, STALE),
    ("sweep at dx 1.5 mm, top glass 12 mm: bottom ply crack starts", "us", "181 us", "5a9b896",
     ("lg-beam-sweeps-dx1.5mm", "sweeps.json", row_of("top-12mm"), "bottom_start_us"),
     "most likely daa7aab (c)", STALE),
    ("sweep at dx 1.5 mm, top glass 6 mm: bottom ply crack starts", "us", "215 us", "5a9b896",
     ("lg-beam-sweeps-dx1.5mm", "sweeps.json", row_of("top-6mm"), "bottom_start_us"),
     "most likely daa7aab (c)", STALE),
]


def changes_section():
    out = ["## Changes: why stored numbers moved\n"]
    out.append("Every stored result was made again on 2026-12-17 from commit c42ae96 "
               "(`scripts/results.py --run --jobs 2`). The creep plate, the beam with glass "
               "s0t = 1e-3, the coarse plate (its crack counts too) and the sweeps at dx 1 mm gave "
               "exactly the numbers stored before; these moved:\n")
    out.append("| number | before | stored at | now | moved at, and why | intended |")
    out.append("|---|---|---|---|---|---|")
    for label, unit, before, stored_at, (case, name, getter, key), why, intended in CHANGES:
        value = load(case, name)
        row = getter(value) if getter else (value or {})
        now = row.get(key)
        text = "-" if now is None else value_text("_N" if unit == "N" else "_us", now)
        out.append(f"| {label} | {before} | {stored_at} | {text} | {why} | {intended} |")
    out.append("\n(a) Partners at exactly the horizon are bonded from both ends (a relative "
               "tolerance of 1e-12 on the squared horizon): with a horizon of 3 spacings the 30 "
               "lattice partners at (3,0,0) and (2,2,1) are bonds now, 66.4 -> 78.6 bonds per "
               "particle at dx 1.5 mm (the convergence table's bond counts moved by the same).\n"
               "(b) The rule was meant (before it, a bond's two ends could disagree on whether "
               "it exists); that it moved these numbers went unseen: `convergence.py` reused "
               "every run folder that had a summary, and the beam stored at b034182 came from a "
               "run made before daa7aab.\n"
               "(c) Not bisected: the sweep stored at 5a9b896 was committed 4 minutes after "
               "daa7aab, too soon for its ten runs to have been made with it.\n")
    out.append("2026-12-18 (16f569b): the surface correction's results were made again when "
               "the pair kernel took the correction (before, it ran in kernel generic's loop): "
               "where they were stored before they moved by round-off, the plates' energies by "
               "1e-15 and the creep strip's rms error by 4e-10 relative (31.9 %), the beam's "
               "deflections at dx 2 mm not at all in their 17 digits. New: the beam in bending "
               "at dx 1.5 mm, the creep strip at dx 1 mm, and check 4 (the paper's beam, its "
               "sweeps at dx 1.5 mm and the coarse plate with the correction).\n")
    out.append("2026-12-18 (9d12366): the full plate made again after the neighbor lists' "
               "memory was released (issue 22): its crack starts, crack counts at every time, "
               "force peak and damage pictures are those stored before (the pictures byte for "
               "byte); its largest rank 2.6 GB (3.3 before), its run 0.50 h (0.61 before; the "
               "machine's speed drifts by up to 30 %).\n")
    out.append("2026-12-18 (77dfc85): the full plate made again after the bond family's "
               "reference lengths became two-byte codes and its partners' local indices were "
               "no longer stored (issue 22): again every crack start, crack count, the force "
               "peak and the damage pictures (byte for byte) are those stored before; its "
               "largest rank 2.0 GB (2.6 before), 1 rank x 2 threads 3.6 GB (4.7), its run "
               "0.48 h.\n")
    out.append("2026-12-18 (4f4cafa): new, no stored number moved: the full plate with surface "
               "pals-theta (check 4 at the paper's resolution, `--only full-plate-pals-theta`). "
               "Its numbers are those of an earlier run of the same case stopped at 234 us "
               "(aebee00's build): the force peak, the crack starts and the crack counts at "
               "232 us.\n")
    out.append("The stored results now carry their provenance (commit, LAMMPS version, "
               "command, date), the drivers reuse a run only when today's commit, executable "
               "and input made it, and the test suite fails when the paper's beam or the "
               "examples' coarse runs no longer give the stored numbers "
               "(`examples/results_check.py`, 3 %).\n")
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", action="store_true", help="run every study first")
    parser.add_argument("--jobs", type=int, default=1, help="studies at once (one core each)")
    parser.add_argument("--only", type=lambda s: s.split(","), default=None,
                        help="comma-separated studies: " + ", ".join(list(STUDIES) + list(ALONE)))
    parser.add_argument("--skip-full", action="store_true",
                        help="leave out the full plate (" + ", ".join(ALONE) + ")")
    parser.add_argument("--glass-sweeps", default="glass-1e-3")
    args = parser.parse_args()
    if args.only:
        unknown = [n for n in args.only if n not in STUDIES and n not in ALONE]
        if unknown:
            parser.error(f"unknown studies: {', '.join(unknown)}")
    if args.run:
        run_studies(args)
    text = ["# Results: the paper's cases\n",
            "Generated by `/usr/bin/python3 scripts/results.py` from the stored results in "
            "doc/results/ (`--run` runs every study first). Paper: Wu, Wang, Huang, Xu, Compos. "
            "Struct. 230 (2019) 111722. Run times are on this project's 2-core machine (one core "
            "per run unless stated).\n",
            creep_section(), beam_section(), convergence_section(), sweeps_section(),
            bending_section(), surface_section(),
            plate_section(), spread_section(), changes_section()]
    with open(os.path.join(TOP, "doc", "results.md"), "w") as f:
        f.write("\n".join(text))
    print("wrote doc/results.md")


if __name__ == "__main__":
    main()
