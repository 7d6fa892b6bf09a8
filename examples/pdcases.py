"""Shared helpers of the example drivers: run LAMMPS on an input, read what its log states,
measure the laminated-beam outputs. Python 3 standard library plus numpy (Debian's
/usr/bin/python3 with python3-matplotlib has both)."""
import hashlib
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


# --- provenance: where a run came from, and when a run folder may be reused ---------------------
#
# Every run folder that run_lammps() fills gets run.json: the commit of the sources, the LAMMPS
# version, a digest of the executable (lmp and the libraries it loads from outside the system),
# a digest of the input (the input file, the files it includes, the material files, the
# variables), the command and the date. A driver reuses a run folder only when all of these are
# today's (reusable()); otherwise it says why and runs again. A stored result in doc/results/
# carries the stamps of the runs it was made from (provenance()).

CODE_PATHS = ["src", "plugin", "cmake", "CMakeLists.txt", "potentials", "examples", "scripts"]


def _git(*args):
    try:
        return subprocess.run(["git", "-C", TOP] + list(args), capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ""


def source_commit():
    """The commit of the sources, with '+modified' when tracked code differs from it (a run from
    such a tree is never reused: its code is nobody's commit)."""
    commit = _git("rev-parse", "HEAD") or "unknown"
    if _git("status", "--porcelain", "--untracked-files=no", "--", *CODE_PATHS):
        commit += "+modified"
    return commit


def _digest(paths, extra=""):
    h = hashlib.sha256(extra.encode())
    for path in paths:
        h.update(os.path.basename(path).encode())
        with open(path, "rb") as f:
            h.update(f.read())
    return h.hexdigest()[:16]


def executable_files():
    """lmp and the shared libraries it loads from outside /lib and /usr (liblammps, ...)."""
    binary = next((c for c in reversed(lmp_command()) if os.path.isfile(c)), None)
    if binary is None:
        binary = shutil.which(lmp_command()[-1])
    files = [os.path.realpath(binary)]
    try:
        ldd = subprocess.run(["ldd", binary], capture_output=True, text=True).stdout
    except OSError:
        ldd = ""
    for m in re.finditer(r"=> (/\S+)", ldd):
        lib = os.path.realpath(m.group(1))
        if not lib.startswith(("/lib", "/usr/")):
            files.append(lib)
    return files


def executable_digest():
    return _digest(executable_files())


def input_files(folder, infile):
    """The input file, the files it includes (include commands, relative to folder) and the
    material files of the package's potentials folder."""
    files, todo = [], [os.path.join(folder, infile)]
    while todo:
        path = os.path.normpath(todo.pop())
        if path in files or not os.path.isfile(path):
            continue
        files.append(path)
        for m in re.finditer(r"^\s*include\s+(\S+)", open(path).read(), re.M):
            todo.append(os.path.join(folder, m.group(1)))
    potentials = os.path.join(TOP, "potentials")
    if os.path.isdir(potentials):
        files += sorted(os.path.join(potentials, f) for f in os.listdir(potentials)
                        if f.endswith(".materials"))
    return files


def input_digest(folder, infile, variables):
    settings = json.dumps({k: str(v) for k, v in sorted(variables.items())})
    return _digest(input_files(folder, infile), settings)


def lammps_version(log):
    """'4 Jul 2026' from the first line of a LAMMPS log."""
    with open(log) as f:
        m = re.match(r"LAMMPS \((.*?)\)", f.readline())
    return m.group(1).split(" - ")[0] if m else "unknown"


def stamp(folder, infile, variables, nprocs):
    return {"commit": source_commit(), "executable": executable_digest(),
            "input": input_digest(folder, infile, variables), "nprocs": nprocs}


def reusable(out, folder, infile, variables, nprocs=1):
    """True when out holds a finished run of this input made by today's commit and executable;
    otherwise prints why it is not reused and returns False."""
    path = os.path.join(out, "run.json")
    if not os.path.exists(path):
        return False
    made = load_json(path)
    today = stamp(folder, infile, variables, nprocs)
    if today["commit"].endswith("+modified"):
        print(f"{out}: not reused, the sources differ from their commit", flush=True)
        return False
    for key, value in today.items():
        if made.get(key) != value:
            print(f"{out}: not reused, made with {key} {made.get(key)}, today's is {value}",
                  flush=True)
            return False
    return True


def provenance(runs, command):
    """What a stored result came from: the stamps of its runs (folders with run.json), the
    command that made it and the date."""
    stamps = [load_json(os.path.join(r, "run.json")) for r in runs
              if os.path.exists(os.path.join(r, "run.json"))]
    def one(key):
        values = sorted({str(s.get(key)) for s in stamps})
        return values[0] if len(values) == 1 else values
    return {"commit": one("commit") if stamps else source_commit(),
            "lammps": one("lammps") if stamps else "unknown",
            "executable": one("executable") if stamps else executable_digest(),
            "run_dates": one("date") if stamps else None,
            "command": command.replace(TOP + os.sep, ""), "date": time.strftime("%Y-%m-%d")}


def run_lammps(folder, infile, variables, out, nprocs=1, quiet=True, extra_args=()):
    """Runs `lmp -in infile` in folder with -var name value for each variable and the output
    folder out; returns the log's facts (wall time, particles, bonds, time-step fraction) and
    writes them with the run's stamp to out/run.json."""
    os.makedirs(out, exist_ok=True)
    stale = os.path.join(out, "run.json")
    if os.path.exists(stale):
        os.remove(stale)
    log = os.path.join(out, "log.lammps")
    cmd = mpi_prefix(nprocs) + lmp_command() + ["-in", infile, "-log", log, "-var", "out", out]
    for name, value in variables.items():
        cmd += ["-var", name, str(value)]
    cmd += list(extra_args)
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
    save_run(out, folder, infile, variables, nprocs, cmd, log, facts)
    return facts


def save_run(out, folder, infile, variables, nprocs, cmd, log, facts=None):
    """out/run.json: the stamp of a finished run (reusable(), provenance()) with its log's facts."""
    save_json(os.path.join(out, "run.json"),
              dict(stamp(folder, infile, variables, nprocs), lammps=lammps_version(log),
                   command=" ".join(cmd), folder=os.path.relpath(folder, TOP),
                   date=time.strftime("%Y-%m-%d %H:%M"),
                   facts=read_log(log) if facts is None else facts))


def run_facts(folder):
    """The log facts run_lammps() recorded for a run folder (empty when it has none)."""
    path = os.path.join(folder, "run.json")
    return load_json(path).get("facts", {}) if os.path.exists(path) else {}


def time_step(history):
    """The time step of a run from its own history (time / step), not from a log."""
    step, t = history["step"], history["time_us"]
    last = int(np.argmax(step)) if len(step) else 0
    return float(t[last] / step[last] * 1e-6) if len(step) and step[last] > 0 else float("nan")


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
