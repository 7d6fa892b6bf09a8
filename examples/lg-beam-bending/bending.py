#!/usr/bin/python3
"""Laminated glass in quasi-static three-point bending against laminated-glass beam theory:
issue 23's check 3, the first check of glass, PVB and the adhesion springs working together.

    /usr/bin/python3 bending.py                       # dx 2 mm, PVB shear modulus 0.01-100 MPa
    /usr/bin/python3 bending.py --dx 1.5e-3 --G 1e6   # other resolutions, other moduli
    /usr/bin/python3 bending.py --quick --runs DIR    # the test suite's run (below)

The section of the paper's case 3.3 (glass 10 / PVB 4 / glass 10 mm, 10 mm wide), simply
supported over the span between the centres of the scene's supports (190 mm), a load P at
mid-span (in.lg-beam-bending), elastic PVB of shear modulus G (bulk modulus the paper's PVB's),
the scenes' adhesion springs, damped to rest. The mid-span deflection against:

  layered / monolithic: the two plies bending alone (I_l = I_1 + I_2) / as one section
      (I_tot = I_l + A* d^2, A* = A_1 A_2 / (A_1 + A_2), d the distance between the plies'
      centroids); delta = P l^3 / (48 E I);
  EET: the enhanced effective thickness of Galuppi & Royer-Carfagni, Eng. Struct. 38 (2012)
      53-67, the reference of laminated-glass design:
        1 / I_eff = eta / I_tot + (1 - eta) / I_l,
        eta = 1 / (1 + t E I_l A* Psi / (G b I_tot)),  Psi = 10 / l^2 (point load at mid-span);
  sandwich: the exact solution of the same beam model (two Euler-Bernoulli plies coupled by an
      interlayer in shear, Newmark's partial interaction), which the EET approximates: the
      axial force N of a ply obeys N'' - alpha^2 N = -(G b d / (t E I_l)) M(x), N = 0 at the
      ends, alpha^2 = (G b / t) (1 / (E A*) + d^2 / (E I_l)), curvature (M - N d) / (E I_l),
      deflection by virtual work; G_eff / G: the interlayer modulus with which the sandwich
      with the LPS plies (below) gives the run's deflection, over G;
  + shear: the glass plies' own shear deflection P l / (4 k G_g A_g) (Timoshenko, k = 5/6),
      which the peridynamic beam has and both beam models leave out (5 % of the deflection at
      the monolithic end, 24 mm deep over 190 mm);
  sandwich, LPS plies: the same with the plies' E I and E A scaled by the factors that LPS
      without a surface correction gives a glass bar of the ply's section (width x depth
      particles, free on four sides), from the independent numpy model of examples/plate-energy
      (corrections.bar_moduli): what the beam theory predicts for the peridynamic plies. What
      is left between it and the run is the interlayer's coupling (PVB and springs);
  all glass (section glass): the same beam, all glass, against Timoshenko's beam, and against
      it with the model's factors for the whole section.

The thicknesses in the formulas are the model's, layers x dx (at dx 2 mm exactly 10 / 4 / 10
mm). The damping is critical for the beam's first mode as the sandwich model gives it, and the
run lasts 12 of its time constants; the deflection is then extrapolated (Aitken, from the last
three outputs a tenth of the run apart) and the extrapolation's size reported as how far from
rest the beam still was. Runs go to runs/dx<dx>mm-m<m>-G<G>/ (deflection.dat, log.lammps,
run.json); the table and bending.json to --out (default: the runs folder). --quick runs the
all-glass beam and the laminate at G = 0.01 MPa (the layered end) at dx 2 mm, and fails unless
each is at rest and within 2 % of its reference with the LPS factors: the supports, the load,
the damping to rest and the springs' and the PVB's part at the layered end together.
"""
import argparse
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "plate-energy"))
import corrections  # noqa: E402 (the independent numpy model of the LPS sums)
import pdcases  # noqa: E402

E_GLASS, NU_GLASS, RHO_GLASS = 74.0e9, 0.20, 2500.0     # in.lg-beam-bending's glass
RHO_PVB = 1000.0
WIDTH = 0.010
SPAN = 0.190
BOTTOM, PVB, TOP = 0.010, 0.004, 0.010
LOAD = 100.0
TOLERANCE = 0.02
# PVB shear moduli (Pa): 0.01-100 MPa as issue 23 asks, with the paper's PVB's, E 15.8 MPa and
# nu 0.49: G = 5.30 MPa
PAPER_G = 15.8e6 / (2 * 1.49)
MODULI = (1.0e4, 1.0e5, 1.0e6, 3.0e6, PAPER_G, 1.0e7, 3.0e7, 1.0e8)
RUNS = os.path.join(HERE, "runs")


def layers(thickness, start, dx):
    """the particle layers of in.lg-beam-bending's lattice (cell centres) in [start, start + t]"""
    k = np.arange(int(round((BOTTOM + PVB + TOP) / dx)) + 1)
    z = (k + 0.5) * dx
    return int(np.sum((z >= start - 1e-12) & (z <= start + thickness + 1e-12)))


def model_thicknesses(dx):
    """the plies as the lattice holds them: layers x dx each"""
    for boundary in (BOTTOM, BOTTOM + PVB):
        if abs((boundary / dx) % 1.0 - 0.5) < 1e-9:
            raise SystemExit(f"bending.py: dx {dx} puts a layer on a ply boundary")
    n1 = layers(BOTTOM, 0.0, dx)
    n_int = layers(PVB, BOTTOM, dx)
    n2 = layers(BOTTOM + PVB + TOP, 0.0, dx) - n1 - n_int
    return n1 * dx, n_int * dx, n2 * dx


def point_load(EI):
    """mid-span deflection of a simply supported Euler-Bernoulli beam under LOAD at mid-span"""
    return LOAD * SPAN ** 3 / (48.0 * EI)


def glass_shear(area):
    """the same beam's Timoshenko shear deflection, glass of cross-section 'area', k = 5/6"""
    G_glass = E_GLASS / (2.0 * (1.0 + NU_GLASS))
    return LOAD * SPAN / (4.0 * (5.0 / 6.0) * G_glass * area)


def damping_to_rest(deflection, mass, dx):
    """in.lg-beam-bending's rate, run time and time step for a beam of static mid-span
    deflection 'deflection' and span mass 'mass': its first angular frequency (Euler-Bernoulli,
    omega^2 = (pi^4 / 48) k / M with k = LOAD / deflection), damped critically for 12 of its
    time constants; half the Silling-Askari bound of the glass at horizon 3 dx (the log reports
    the fraction)"""
    omega = math.sqrt(math.pi ** 4 / 48.0 * (LOAD / deflection) / mass)
    return {"rate": 2.0 * omega, "tend": 12.0 / omega, "dt": 6.0e-8 * dx / 1.0e-3}


class Section:
    """the laminated section's beam constants (per the whole width b); 'bending' and 'axial'
    scale the plies' E I and E A (1: the continuum's)"""

    def __init__(self, h1, t, h2, b=WIDTH, E=E_GLASS, bending=1.0, axial=1.0):
        self.h1, self.t, self.h2, self.b, self.E = h1, t, h2, b, E
        self.bending, self.axial = bending, axial
        self.A1, self.A2 = b * h1, b * h2
        self.Astar = self.A1 * self.A2 / (self.A1 + self.A2)
        self.d = t + 0.5 * (h1 + h2)
        self.I_layered = b * (h1 ** 3 + h2 ** 3) / 12.0
        self.I_monolithic = self.I_layered + self.Astar * self.d ** 2

    def point_load(self, I):
        return point_load(self.E * self.bending * I)

    def eet(self, G):
        """Galuppi & Royer-Carfagni (2012): deflection-effective inertia, point load at mid-span"""
        psi = 10.0 / SPAN ** 2
        eta = 1.0 / (1.0 + self.t * self.E * self.I_layered * self.Astar * psi /
                     (G * self.b * self.I_monolithic))
        inverse = eta / self.I_monolithic + (1.0 - eta) / self.I_layered
        return self.point_load(1.0 / inverse)

    def sandwich(self, G, n=20001):
        """the exact partial-interaction solution (closed form for N, quadrature for delta)"""
        EIl = self.E * self.bending * self.I_layered
        EA = self.E * self.axial * self.Astar
        ks = G * self.b / self.t
        alpha = math.sqrt(ks * (1.0 / EA + self.d ** 2 / EIl))
        c = ks * self.d / EIl
        P, l = LOAD, SPAN
        x = np.linspace(0.0, 0.5 * l, n)
        moment = 0.5 * P * x
        # N = c M / alpha^2 + A sinh(alpha x); N(0) = 0, N'(l/2) = 0 (no slip at mid-span);
        # sinh / cosh written with exponentials of non-positive arguments (alpha l reaches 1e3)
        a = alpha * 0.5 * l
        ratio = ((np.exp(alpha * (x - 0.5 * l)) - np.exp(-alpha * (x + 0.5 * l))) /
                 (1.0 + np.exp(-2 * a)))
        N = c * P / (2.0 * alpha ** 2) * (x - ratio / alpha)
        curvature = (moment - N * self.d) / EIl
        # virtual work: delta = 2 int_0^{l/2} curvature(x) x / 2 dx
        f = curvature * x
        return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))

    def shear(self):
        """the glass plies' own (Timoshenko) shear deflection"""
        return glass_shear(self.A1 + self.A2)

    def mass(self):
        """the span's mass"""
        return SPAN * self.b * (RHO_GLASS * (self.h1 + self.h2) + RHO_PVB * self.t)


def effective_interlayer(row):
    """the interlayer shear modulus with which the sandwich with the LPS plies gives the run's
    deflection (bisection in log G; None where no modulus in 1 Pa - 1 TPa does): how much the
    peridynamic PVB and springs couple the plies, against the G they were given"""
    h1, t, h2 = (v * 1e-3 for v in row["thicknesses_mm"])
    axial, bending = row["ply_factors"]
    plies = Section(h1, t, h2, bending=bending, axial=axial)
    shear = Section(h1, t, h2).shear()
    low, high = 1.0, 1.0e12
    if not plies.sandwich(high) + shear < row["deflection"] < plies.sandwich(low) + shear:
        return None
    for _ in range(200):
        middle = math.sqrt(low * high)
        if plies.sandwich(middle) + shear > row["deflection"]:
            low = middle
        else:
            high = middle
    return math.sqrt(low * high)


def aitken(series):
    """the limit of a geometric approach from three equally spaced values"""
    a, b, c = series
    denominator = (c - b) - (b - a)
    if denominator == 0.0:
        return c
    return c - (c - b) ** 2 / denominator


def run_case(dx, m, variables, name, runs, force):
    """runs in.lg-beam-bending (or reuses its run) and returns the deflection at rest, how far
    from rest the run ended, and its wall time"""
    out = os.path.join(runs, name)
    variables = dict(variables, dx=dx, m=m, P=LOAD)
    history = os.path.join(out, "deflection.dat")
    if force or not (os.path.exists(history)
                     and pdcases.reusable(out, HERE, "in.lg-beam-bending", variables)):
        pdcases.run_lammps(HERE, "in.lg-beam-bending", variables, out)
    data = np.loadtxt(history)
    n = len(data) - 1
    step = n // 10
    at_rest = aitken(data[[n - 2 * step, n - step, n], 1])
    facts = pdcases.load_json(os.path.join(out, "run.json")).get("facts", {})
    return at_rest, abs(at_rest - data[-1, 1]) / abs(at_rest), facts.get("loop_s"), out


def surface_variables(surface):
    """the scene's variables and the run's name suffix of a surface correction"""
    return ({}, "") if surface == "none" else ({"surface": surface}, f"-{surface}")


def laminated(G, dx, m, runs, force, surface="none"):
    h1, t, h2 = model_thicknesses(dx)
    section = Section(h1, t, h2)
    # the correction's factors for a glass bar of the ply's section (the numpy model)
    axial, bending = corrections.bar_moduli(int(round(WIDTH / dx)), int(round(h1 / dx)), m,
                                            correction=surface)
    plies = Section(h1, t, h2, bending=bending, axial=axial)
    sandwich = section.sandwich(G)
    extra, suffix = surface_variables(surface)
    variables = dict(damping_to_rest(sandwich, section.mass(), dx), G=G, **extra)
    name = f"dx{dx * 1e3:g}mm-m{m:g}-G{G:g}{suffix}"
    deflection, not_at_rest, wall, out = run_case(dx, m, variables, name, runs, force)
    return {
        "G": G, "dx": dx, "m": m, "surface": surface, "deflection": deflection,
        "not_at_rest": not_at_rest,
        "layered": section.point_load(section.I_layered),
        "monolithic": section.point_load(section.I_monolithic),
        "eet": section.eet(G), "sandwich": sandwich,
        "sandwich_shear": sandwich + section.shear(),
        "lps_plies": plies.sandwich(G) + section.shear(),
        "ply_factors": [axial, bending],
        "thicknesses_mm": [h1 * 1e3, t * 1e3, h2 * 1e3], "wall_s": wall, "run": out,
    }


def glass_beam(dx, m, runs, force, surface="none"):
    """the same beam all glass: the peridynamic beam against Timoshenko's"""
    depth = BOTTOM + PVB + TOP
    bending_part = point_load(E_GLASS * WIDTH * depth ** 3 / 12.0)
    shear_part = glass_shear(WIDTH * depth)
    extra, suffix = surface_variables(surface)
    variables = dict(damping_to_rest(bending_part, SPAN * WIDTH * depth * RHO_GLASS, dx),
                     section="glass", **extra)
    deflection, not_at_rest, wall, out = run_case(
        dx, m, variables, f"dx{dx * 1e3:g}mm-m{m:g}-glass{suffix}", runs, force)
    axial, bending = corrections.bar_moduli(int(round(WIDTH / dx)), int(round(depth / dx)), m,
                                            correction=surface)
    return {"dx": dx, "m": m, "surface": surface, "deflection": deflection,
            "not_at_rest": not_at_rest,
            "timoshenko": bending_part + shear_part,
            "lps_bar": bending_part / bending + shear_part, "bar_factors": [axial, bending],
            "wall_s": wall, "run": out}


def ratio_text(row):
    """G_eff / G as text ('-' where none fits)"""
    g = effective_interlayer(row)
    return "-" if g is None else f"{g / row['G']:.3g}"


def table(rows, glass):
    um = lambda v: f"{v * 1e6:.2f}"  # noqa: E731
    lines = ["| surface | dx (mm) | G (MPa) | PD (um) | layered | EET | sandwich + shear | "
             "sandwich, LPS plies | monolithic | PD / EET | PD / (sandwich + shear) | "
             "PD / (sandwich, LPS plies) | G_eff / G | EET / sandwich | not at rest |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r.get('surface', 'none')} | {r['dx'] * 1e3:g} | {r['G'] / 1e6:g} | {um(r['deflection'])} | "
                     f"{um(r['layered'])} | {um(r['eet'])} | {um(r['sandwich_shear'])} | "
                     f"{um(r['lps_plies'])} | {um(r['monolithic'])} | "
                     f"{r['deflection'] / r['eet']:.3f} | "
                     f"{r['deflection'] / r['sandwich_shear']:.3f} | "
                     f"{r['deflection'] / r['lps_plies']:.3f} | {ratio_text(r)} | "
                     f"{r['eet'] / r['sandwich']:.3f} | {r['not_at_rest']:.1e} |")
    if glass:
        lines += ["", "| surface | dx (mm) | all glass: PD (um) | Timoshenko | Timoshenko, LPS bar | "
                  "PD / Timoshenko | PD / (Timoshenko, LPS bar) | not at rest |",
                  "|---|---|---|---|---|---|---|---|"]
        for g in glass:
            lines.append(f"| {g.get('surface', 'none')} | {g['dx'] * 1e3:g} | {um(g['deflection'])} | {um(g['timoshenko'])} | "
                         f"{um(g['lps_bar'])} | {g['deflection'] / g['timoshenko']:.3f} | "
                         f"{g['deflection'] / g['lps_bar']:.3f} | {g['not_at_rest']:.1e} |")
    return "\n".join(lines)


def disagreements(row, reference, name):
    """what --quick finds wrong with a row: off its reference by more than TOLERANCE, or not at
    rest to 1e-3"""
    problems = []
    ratio = row["deflection"] / row[reference]
    if not abs(ratio - 1.0) <= TOLERANCE:
        problems.append(f"{name}: PD / {reference} = {ratio:.4f}")
    if not row["not_at_rest"] < 1e-3:
        problems.append(f"{name}: not at rest ({row['not_at_rest']:.1e})")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[2.0e-3])
    parser.add_argument("--m", type=float, default=3.0)
    parser.add_argument("--G", type=float, nargs="+", default=list(MODULI))
    parser.add_argument("--no-glass", action="store_true", help="leave out the all-glass beam")
    parser.add_argument("--runs", default=RUNS)
    parser.add_argument("--out", default=None)
    parser.add_argument("--force", action="store_true")
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--surface", nargs="+", default=["none"], choices=("none", "pals-theta"),
                        help="the pair style's surface corrections to run (each a column)")
    args = parser.parse_args()
    if args.quick:
        args.dx, args.G, args.no_glass = [2.0e-3], [1.0e4], False
    rows = [laminated(G, dx, args.m, args.runs, args.force, s)
            for s in args.surface for dx in args.dx for G in args.G]
    glass = [] if args.no_glass else [glass_beam(dx, args.m, args.runs, args.force, s)
                                      for s in args.surface for dx in args.dx]
    print(table(rows, glass))
    out = args.out or args.runs
    os.makedirs(out, exist_ok=True)
    command = "examples/lg-beam-bending/bending.py " + " ".join(sys.argv[1:])
    provenance = pdcases.provenance([r["run"] for r in rows + glass], command)
    for r in rows + glass:
        r["run"] = os.path.relpath(r["run"], HERE)
    pdcases.save_json(os.path.join(out, "bending.json"),
                      {"provenance": provenance, "rows": {"laminated": rows, "glass": glass}})
    if args.quick:
        bad = [problem for g in glass for problem in disagreements(g, "lps_bar", "all glass")]
        bad += [problem for r in rows
                for problem in disagreements(r, "lps_plies", f"G {r['G']:g}")]
        if bad:
            sys.exit("lg-beam-bending: " + "; ".join(bad))
        print("lg-beam-bending quick run: agrees")


if __name__ == "__main__":
    main()
