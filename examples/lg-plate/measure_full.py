#!/usr/bin/python3
"""Measures the paper's full-resolution plate (dx = 0.3 mm) without running it through: a few
steps on --np ranks, then the run time of the paper's 0.5 ms at dt = 8e-8 s (6250 steps) is
extrapolated from the time per step, and the memory is the largest resident set of the ranks.
Writes doc/results/lg-plate/full-resolution.json for doc/results.md.

    /usr/bin/python3 measure_full.py [--np 2] [--threads 1] [--steps 20] [--out FILE]

--threads N runs the /omp styles on N OpenMP threads per rank (-sf omp -pk omp N).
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


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--np", type=int, default=2)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--dx", type=float, default=0.3e-3)
    parser.add_argument("--out", default=os.path.join(pdcases.TOP, "doc", "results", "lg-plate",
                                                      "full-resolution.json"))
    args = parser.parse_args()
    out = os.path.join(HERE, "runs", f"full-dx{args.dx * 1e3:g}mm")
    os.makedirs(out, exist_ok=True)
    dt = 8.0e-8
    cmd = (["/usr/bin/time", "-v"] + pdcases.mpi_prefix(args.np) + pdcases.lmp_command() +
           ["-in", "in.lg-plate", "-log", os.path.join(out, "log.lammps"), "-var", "out", out,
            "-var", "dx", str(args.dx), "-var", "dt", str(dt), "-var", "tend",
            str(args.steps * dt)])
    if args.threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(args.threads)]
    start = time.time()
    result = subprocess.run(cmd, cwd=HERE, capture_output=True, text=True,
                            env=dict(os.environ, OMP_NUM_THREADS=str(args.threads)))
    wall = time.time() - start
    if result.returncode != 0:
        sys.exit(result.stdout[-2000:] + result.stderr[-2000:])
    facts = pdcases.read_log(os.path.join(out, "log.lammps"))
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", result.stderr)
    facts.update({
        "np": args.np, "threads": args.threads, "dx": args.dx, "steps_run": args.steps,
        "wall_s": wall, "date": time.strftime("%Y-%m-%d"),
        "setup_s": wall - facts["loop_s"],
        "seconds_per_step": facts["loop_s"] / args.steps,
        # the largest rank's resident set, times the ranks (GNU time reports the largest child)
        "max_rss_gb_per_rank": int(rss.group(1)) / 1e6 if rss else None,
    })
    facts["estimated_run_s"] = facts["setup_s"] + 6250 * facts["seconds_per_step"]
    pdcases.save_json(args.out, facts)
    print(f"{facts['particles']} particles, {facts.get('bonds')} bonds; setup {facts['setup_s']:.0f} s, "
          f"{facts['seconds_per_step']:.3f} s per step on {args.np} ranks x {args.threads} threads; 0.5 ms (6250 steps) "
          f"about {facts['estimated_run_s'] / 3600:.2f} h; largest rank {facts['max_rss_gb_per_rank']} GB")


if __name__ == "__main__":
    main()
