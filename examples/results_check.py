#!/usr/bin/python3
"""The runs that keep doc/results/ true: the examples' coarse runs (the test suite's smoke runs)
and the paper's beam at its resolution, each defined once here, and a check of what a run gives
against what is stored.

    results_check.py run <case> <folder>     # run the case into folder (LAMMPS's screen output)
    results_check.py check <case> <folder>   # compare the run's measures with the stored ones
    results_check.py store <case> <folder> <json>
                                             # write the run's measures as the stored ones
                                             # (scripts/results.py --run alone does this)
    results_check.py list

Cases: lg-beam, lg-beam-pals-theta (the same with the surface correction), lg-plate,
lg-beam-sweeps, creep-plate (coarse: seconds each; stored in doc/results/coarse/<case>.json) and lg-beam-paper (the paper's beam, dx 1.5 mm, 300 us: about
40 s on one core; stored in doc/results/lg-beam/beam.json, the report's headline beam).

`check` fails (exit 1) when a crack start or the contact-force peak differs from the stored value
by more than TOLERANCE (3 %), or a crack happens in one and not in the other. A change that moves
the physics fails it until the stored results are regenerated in the same change
(scripts/results.py --run), and its commit message says what moved and why.

The beam's bottom-ply crack start is sensitive to round-off (doc/results.md, the spread: 181 to
245 us between runs that differ by a 1e-9 dx jitter of the positions or half the time step), so
a change that only reorders a sum of the forces can fail this check; its message then says so,
and the regenerated results say what the spread is.
"""
import math
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import pdcases  # noqa: E402

TOLERANCE = 0.03
STORED = os.path.join(pdcases.TOP, "doc", "results")

# folder (under examples/), input, variables, (top ply, bottom ply, dx) for the crack measures
CASES = {
    "lg-beam": ("lg-beam", "in.lg-beam", {"dx": 3.0e-3, "tend": 60.0e-6}, (10e-3, 10e-3, 3e-3)),
    # the same beam with the surface correction (pair_style ... surface pals-theta)
    "lg-beam-pals-theta": ("lg-beam", "in.lg-beam",
                           {"dx": 3.0e-3, "tend": 60.0e-6, "surface": "pals-theta"},
                           (10e-3, 10e-3, 3e-3)),
    "lg-plate": ("lg-plate", "in.lg-plate", {"dx": 2.0e-3, "dt": 1.6e-7, "tend": 30.0e-6},
                 (2e-3, 3e-3, 2e-3)),
    "lg-beam-sweeps": ("lg-beam-sweeps", "in.lg-beam-sweeps", {"dx": 3.0e-3, "tend": 12.0e-6},
                       None),
    "creep-plate": ("creep-plate", None, None, None),
    "lg-beam-paper": ("lg-beam", "in.lg-beam", {}, (10e-3, 10e-3, 1.5e-3)),
}
SWEEPS = ["pvb-2mm", "pvb-3mm", "pvb-4mm", "pvb-5mm", "pvb-6mm",
          "top-6mm", "top-8mm", "top-10mm", "top-12mm", "top-14mm"]
# the measures compared: crack starts and the force peak (crack-through times are reported)
COMPARED = ["top_start_us", "bottom_start_us", "force_peak_N"]
CREEP_QUICK = "periodic-w10.5mm-dx1.5mm-t2ms"


def stored_path(case):
    if case == "lg-beam-paper":
        return os.path.join(STORED, "lg-beam", "beam.json")
    return os.path.join(STORED, "coarse", case + ".json")


def run(case, folder):
    where, infile, variables, _ = CASES[case]
    os.makedirs(folder, exist_ok=True)
    cwd = os.path.join(HERE, where)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if case == "creep-plate":
        cmd = [sys.executable, "creep.py", "--quick", "--force", "--runs", folder]
    else:
        log = os.path.join(folder, "log.lammps")
        cmd = pdcases.lmp_command() + ["-in", infile, "-log", log]
        cmd += ["-var", "root" if case == "lg-beam-sweeps" else "out", folder]
        for name, value in variables.items():
            cmd += ["-var", name, str(value)]
    print("+", " ".join(cmd), flush=True)
    rc = subprocess.run(cmd, cwd=cwd, env=env).returncode
    if rc == 0 and case != "creep-plate":
        pdcases.save_run(folder, cwd, infile, variables, 1, cmd, log)
    return rc


def beam_like(folder, plies):
    top, bottom, dx = plies
    return pdcases.beam_measures(pdcases.beam_history(os.path.join(folder, "history.dat")),
                                 top, bottom, dx)


def measures(case, folder):
    """What a run of the case gives: {run name: {measure: value}}."""
    if case == "lg-beam-sweeps":
        out = {}
        for name in SWEEPS:
            mm = int(name.split("-")[1][:-2]) * 1e-3
            out[name] = beam_like(os.path.join(folder, name),
                                  (mm if name.startswith("top") else 10e-3, 10e-3, 3e-3))
        return out
    if case == "creep-plate":
        data = np.atleast_2d(np.loadtxt(os.path.join(folder, CREEP_QUICK, "tip.csv"),
                                        comments="#"))
        return {CREEP_QUICK: {"tip_peak_m": float(np.max(data[:, 2])),
                              "tip_final_m": float(data[-1, 2])}}
    return {case: beam_like(folder, CASES[case][3])}


def compared_keys(values):
    return [k for k in values if k in COMPARED or k.startswith("tip_")]


def differs(ours, stored):
    """Why two values differ beyond the tolerance (None when they agree)."""
    if ours is None or stored is None:
        return "missing"
    if math.isnan(ours) or math.isnan(stored):
        return None if math.isnan(ours) and math.isnan(stored) else "happens in one run only"
    scale = max(abs(stored), 1e-300)
    if abs(ours - stored) > TOLERANCE * scale:
        return f"{(ours - stored) / scale * 100:+.1f} %"
    return None


def check(case, folder):
    path = stored_path(case)
    stored = pdcases.load_json(path)
    table = stored["runs"] if "runs" in stored else {case: stored}
    ours = measures(case, folder)
    bad = 0
    for name, values in ours.items():
        reference = table.get(name, {})
        for key in compared_keys(values):
            why = differs(values[key], reference.get(key))
            flag = "DIFFERS" if why else "ok"
            print(f"{name:16s} {key:16s} this run {values[key]:12.6g}  stored "
                  f"{reference.get(key, float('nan')):12.6g}  {flag} {why or ''}")
            bad += why is not None
    made = stored.get("provenance", {})
    print(f"stored: {os.path.relpath(path, pdcases.TOP)}, made at commit "
          f"{str(made.get('commit', 'unknown'))[:12]} on {made.get('date', 'an unknown date')}")
    if bad:
        print(f"{bad} measure(s) differ from the stored results by more than "
              f"{TOLERANCE * 100:.0f} %: the physics moved. If that is intended, regenerate the "
              "stored results (scripts/results.py --run) in the same change and say in its "
              "message what moved and why.")
        return 1
    print("the run gives the stored results")
    return 0


def store(case, folder, path):
    ours = measures(case, folder)
    command = f"examples/results_check.py run {case}"
    runs = [os.path.join(folder, CREEP_QUICK)] if case == "creep-plate" else [folder]
    value = {"runs": ours, "provenance": pdcases.provenance(runs, command),
             "variables": CASES[case][2]}
    pdcases.save_json(path, value)
    print(f"wrote {path}")


def main():
    args = sys.argv[1:]
    if args and args[0] == "list":
        print("\n".join(CASES))
        return 0
    if len(args) < 3 or args[0] not in ("run", "check", "store") or args[1] not in CASES:
        sys.exit(__doc__)
    action, case, folder = args[:3]
    folder = os.path.abspath(folder)
    if action == "run":
        return run(case, folder)
    if action == "check":
        return check(case, folder)
    if len(args) != 4:
        sys.exit(__doc__)
    store(case, folder, args[3])
    return 0


if __name__ == "__main__":
    sys.exit(main())
