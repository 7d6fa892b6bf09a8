#!/usr/bin/python3
"""Plots of the lg-beam run (history.dat): contact force and crack length against time, with
the paper's reported crack times (Wu et al. 2019, Sec. 3.3) marked. Writes force.png,
crack-length.png and prints the crack times it finds. Usage: plot.py [folder]"""
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

folder = sys.argv[1] if len(sys.argv) > 1 else "."
data = np.loadtxt(os.path.join(folder, "history.dat"), comments="#")
step, t_us, force, z_imp, v_imp, top_init, top_len, bot_init, bot_len = data.T[:9]
top_thick = float(os.environ.get("TOP_THICKNESS", "10.0e-3"))
bottom_thick = float(os.environ.get("BOTTOM_THICKNESS", "10.0e-3"))

# the paper: PD (and FEM of its ref. [31])
paper = {"top starts": 52.0, "top through": 110.0, "bottom starts": 175.0, "bottom through": 280.0}


def first_time(mask):
    idx = np.nonzero(mask)[0]
    return t_us[idx[0]] if len(idx) else float("nan")


dx = float(os.environ.get("DX", "1.5e-3"))
ours = {
    "top starts": top_init[-1] * 1e6 if top_init[-1] >= 0 else float("nan"),
    "top through": first_time(top_len >= top_thick - dx),
    "bottom starts": bot_init[-1] * 1e6 if bot_init[-1] >= 0 else float("nan"),
    "bottom through": first_time(bot_len >= bottom_thick - dx),
}
for key in paper:
    print(f"{key:15s} paper {paper[key]:6.1f} us   here {ours[key]:6.1f} us")

fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(t_us, force, lw=1)
ax.set_xlabel("time (us)")
ax.set_ylabel("contact force on the impactor (N)")
ax.set_title("Laminated glass beam, 0.1 kg at 3.13 m/s")
fig.tight_layout()
fig.savefig(os.path.join(folder, "force.png"), dpi=120)

fig, ax = plt.subplots(figsize=(7, 4))
ax.plot(t_us, top_len * 1e3, label="top glass (from its bottom face)")
ax.plot(t_us, bot_len * 1e3, label="bottom glass (from its bottom face)")
for key, t in paper.items():
    ax.axvline(t, color="0.6", ls=":", lw=1)
    ax.text(t, ax.get_ylim()[1] * 0.02 if False else 0.2, "paper: " + key, rotation=90,
            fontsize=7, color="0.4", va="bottom")
ax.set_xlabel("time (us)")
ax.set_ylabel("crack length (mm)")
ax.legend(loc="upper left")
ax.set_title("Crack length against time (paper's times dotted)")
fig.tight_layout()
fig.savefig(os.path.join(folder, "crack-length.png"), dpi=120)
