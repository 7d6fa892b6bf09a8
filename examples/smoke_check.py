#!/usr/bin/python3
"""Checks that a short run of an impact example left its outputs and that they hold sane
values (the test suite's smoke tests): history.dat present, finite, time increasing, contact
force >= 0, the impactor not faster than it started, crack lengths within the plies, and the
named pictures and dumps present.

    smoke_check.py <folder> <speed m/s> <top ply m> <bottom ply m> <dx m> [file ...]

(a ply holds a whole number of particle layers, so its length may exceed its thickness by dx)
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pdcases  # noqa: E402


def check(folder, speed, top, bottom, dx, files):
    history = pdcases.beam_history(os.path.join(folder, "history.dat"))
    problems = []
    for name, column in history.items():
        if not np.all(np.isfinite(column)):
            problems.append(f"{name} is not finite")
    if len(history["time_us"]) < 2 or np.any(np.diff(history["time_us"]) <= 0):
        problems.append("time does not increase")
    if np.any(history["force"] < 0):
        problems.append("negative contact force")
    if np.max(history["force"]) <= 0:
        problems.append("the impactor never touched")
    if np.max(np.abs(history["v_impactor"])) > speed * 1.0001:
        problems.append(f"impactor faster than it started ({np.max(np.abs(history['v_impactor']))})")
    if np.any(history["top_len"] < 0) or np.any(history["top_len"] > top + dx + 1e-9):
        problems.append("top crack length outside the ply")
    if np.any(history["bottom_len"] < 0) or np.any(history["bottom_len"] > bottom + dx + 1e-9):
        problems.append("bottom crack length outside the ply")
    for name in files:
        path = os.path.join(folder, name)
        if not os.path.exists(path) or os.path.getsize(path) == 0:
            problems.append(f"{name} missing or empty")
    return problems


def main():
    folder = sys.argv[1]
    speed, top, bottom, dx = (float(v) for v in sys.argv[2:6])
    problems = check(folder, speed, top, bottom, dx, sys.argv[6:])
    for p in problems:
        print(f"{folder}: {p}")
    if problems:
        sys.exit(1)
    print(f"{folder}: outputs present and sane")


if __name__ == "__main__":
    main()
