"""Shared helpers of the example drivers: run LAMMPS on an input, read what its log states,
measure the laminated-beam outputs. Python 3 standard library plus numpy (Debian's
/usr/bin/python3 with python3-matplotlib has both)."""
import json
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np

TOP = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def lmp_command():
    """The LAMMPS binary: $LMP, else the package's build/lmp, else lmp on the PATH."""
    if os.environ.get("LMP"):
        return os.environ["LMP"].split()
    built = os.path.join(os.environ.get("PERI_VISCO_BUILD_DIR", os.path.join(TOP, "build")), "lmp")
    if os.access(built, os.X_OK):
        return [built]
    found = shutil.which("lmp")
    if not found:
        sys.exit("no LAMMPS binary: build the package (scripts/build.sh) or set LMP")
    return [found]


def mpi_prefix(nprocs):
    if nprocs <= 1:
        return []
    return ["mpirun", "-np", str(nprocs), "--oversubscribe"] + \
        (["--allow-run-as-root"] if os.geteuid() == 0 else [])


def run_lammps(folder, infile, variables, out, nprocs=1, quiet=True):
    """Runs `lmp -in infile` in folder with -var name value for each variable and the output
    folder out; returns the log's facts (wall time, particles, bonds, time-step fraction)."""
    os.makedirs(out, exist_ok=True)
    log = os.path.join(out, "log.lammps")
    cmd = mpi_prefix(nprocs) + lmp_command() + ["-in", infile, "-log", log, "-var", "out", out]
    for name, value in variables.items():
        cmd += ["-var", name, str(value)]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    start = time.time()
    with open(os.path.join(out, "screen.txt"), "w") as screen:
        result = subprocess.run(cmd, cwd=folder, env=env, stdout=screen if quiet else None,
                                stderr=subprocess.STDOUT)
    elapsed = time.time() - start
    if result.returncode != 0:
        sys.exit(f"LAMMPS failed ({' '.join(cmd)}), see {log}")
    facts = read_log(log)
    facts["elapsed_s"] = elapsed
    facts["nprocs"] = nprocs
    facts["variables"] = {k: str(v) for k, v in variables.items()}
    return facts


def read_log(log):
    text = open(log).read()
    facts = {}
    m = re.search(r"Total wall time: (\d+):(\d+):(\d+)", text)
    if m:
        facts["wall_s"] = 3600 * int(m.group(1)) + 60 * int(m.group(2)) + int(m.group(3))
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if m:
        facts["loop_s"] = float(m.group(1))
        facts["steps"] = int(m.group(3))
        facts["particles"] = int(m.group(4))
    m = re.search(r"total # of bonds = (\d+)", text)
    if m:
        facts["bonds"] = int(m.group(1))
    m = re.search(r"bond family memory = ([0-9.]+) bytes/bond", text)
    if m:
        facts["family_bytes_per_bond"] = float(m.group(1))
    m = re.search(r"dt = ([0-9.eE+-]+) is ([0-9.eE+-]+) of the smallest bound ([0-9.eE+-]+)", text)
    if m:
        facts["dt"] = float(m.group(1))
        facts["dt_fraction"] = float(m.group(2))
        facts["dt_stable"] = float(m.group(3))
    m = re.search(r"Per MPI rank memory allocation \(min/avg/max\) = [0-9.]+ \| [0-9.]+ \| ([0-9.]+) Mbytes",
                  text)
    if m:
        facts["memory_mb_per_rank"] = float(m.group(1))
    return facts


def beam_history(path):
    """Columns of an lg-beam history.dat (fix ave/time): a dict of numpy arrays."""
    names = ["step", "time_us", "force", "z_impactor", "v_impactor", "top_init", "top_len",
             "bottom_init", "bottom_len", "springs_bottom", "springs_top"]
    data = np.atleast_2d(np.loadtxt(path, comments="#"))
    return {name: data[:, i] for i, name in enumerate(names[:data.shape[1]])}


def beam_measures(history, top_thickness, bottom_thickness, dx):
    """Crack initiation (threshold crossing recorded by fix peri/damage) and through-thickness
    times of both plies in us (nan when it does not happen), and the contact-force peak."""
    t = history["time_us"]

    def first(mask):
        idx = np.nonzero(mask)[0]
        return float(t[idx[0]]) if len(idx) else float("nan")

    def start(column):
        value = history[column][-1]
        return float(value * 1e6) if value >= 0 else float("nan")

    peak = int(np.argmax(history["force"]))
    return {
        "top_start_us": start("top_init"),
        "top_through_us": first(history["top_len"] >= top_thickness - dx),
        "bottom_start_us": start("bottom_init"),
        "bottom_through_us": first(history["bottom_len"] >= bottom_thickness - dx),
        "force_peak_N": float(history["force"][peak]),
        "force_peak_us": float(t[peak]),
        "springs_broken": float(history["springs_bottom"][-1] + history["springs_top"][-1])
        if "springs_top" in history else 0.0,
    }


def save_json(path, value):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(value, f, indent=1, sort_keys=True)


def load_json(path):
    with open(path) as f:
        return json.load(f)
