#!/usr/bin/python3
"""Surface corrections for thin LPS plates, compared before one is built into the pair styles
(issue 23: "choose which to offer by measurement").

    /usr/bin/python3 corrections.py [--layers 2 3 4 6] [--check runs]
    /usr/bin/python3 corrections.py --grid 2     # the within / across layer factors tried
    /usr/bin/python3 corrections.py --inlayer 2  # theta from the bonds within a layer, fitted
    /usr/bin/python3 corrections.py --split 2 3  # theta within a layer with its own split
    /usr/bin/python3 corrections.py --gradient 2 3 4 6  # a strain-gradient term added
    /usr/bin/python3 corrections.py --bars       # the laminated beam's sections (bar_moduli)

An independent numpy model of in.plate-energy's plates: the same lattice (simple cubic, cell
centres, dx 1 mm, 30 x 30 mm, 'layers' thick), the same family (bonds within 3.015 dx), the
same influence function (1 / r0) and partial-volume factor as pair peri/lps-tc, the paper's
glass, and the two imposed fields (uniaxial in-plane stress, cylindrical bending; also
equibiaxial in-plane stress and in-plane shear, which no correction below is fitted to), with the
bond extensions linearized (e = xi . (u_j - u_i) / |xi|; the energies are quadratic in the
strain, so their ratios to the continuum's do not depend on it). The mean strain energy
density of the particles more than two horizons from the edges, over the continuum's, for:

  none      LPS as pair peri/lps-tc computes it (Silling et al. 2007):
              theta_i = (3 / m_i) sum w r0 e,  W_i = K theta^2 / 2 + (15 G / 2 m_i) sum w ed^2
  pals      position-aware influence functions per particle (Mitchell, Silling, Littlewood
            2015): a dilatation influence function omega_i(xi) = (1 / r0) xi^.L_i.xi^ with
            sum omega_i xi (x) xi V = I, so that theta_i = tr(eps) for every linear field, and a
            deviatoric one sigma_i(xi) = (1 / r0) sum_k mu_ik p_k(xi^) (the 15 quartic monomials
            of the bond's direction) with 1/2 sum sigma_i ed^2 V = G D:D for every deviatoric
            linear strain D: each particle's energy exact for linear fields
  energy    per-particle factors from three uniaxial probe strains (Madenci & Oterkus 2014,
            ch. 4.2, for the state-based model): per direction a, the dilatation's
            d_a = eps / theta_i and the deviatoric sum's s_a = W_inf / W_i under the probe,
            per bond the ellipsoid of the two ends' mean factors along its direction
  pals-theta  pals's dilatation influence function alone (theta exact for linear fields), the
            deviatoric sum LPS's own around that theta

--bars does the same for bars free on four sides (a beam's section: the glass plies and the
PVB of examples/lg-beam-bending, any moduli): under uniaxial stress and Saint-Venant bending.

--check reads plate_energy.py's runs of pair peri/lps-tc (no correction) and compares them
with this model's 'none': the same sums, but for the model's linearized extensions, so they
must agree to O(strain) = 1e-6 (relative 1e-5 allowed). The model checks itself too: pals
must give the continuum in plane to 1e-9. Either failing exits non-zero; "corrections: sane"
otherwise (the test suite runs it on the 2-layer plate of plate_energy.py --quick).
"""
import argparse
import json
import os
import sys

import numpy as np

E, NU = 74.0e9, 0.2
K = E / (3 * (1 - 2 * NU))
G = E / (2 * (1 + NU))
DX = 1.0e-3
M = 3.015
HORIZON = M * DX
L = 30 * DX
STRAIN = 1.0e-6
HERE = os.path.dirname(os.path.abspath(__file__))


def family_offsets(m=M):
    """a whole family's bonds on the lattice, in lattice spacings (within the horizon m dx, as
    the bond family takes them: fix_peri_neigh_visco's relative tolerance 1e-12 on its square)"""
    reach = int(np.ceil(m))
    return np.array([(a, b, c) for a in range(-reach, reach + 1)
                     for b in range(-reach, reach + 1) for c in range(-reach, reach + 1)
                     if 0 < a * a + b * b + c * c <= m * m * (1 + 1e-12)])


def bond_volume(r0, m=M):
    """the partner's volume times the partial-volume factor beta (peri_lps_kernel.h)"""
    half = 0.5 * DX
    horizon = m * DX
    beta = np.where(np.abs(r0 - horizon) <= half,
                    (-1.0 / (2 * half)) * r0 + (1.0 + (horizon - half) / (2 * half)), 1.0)
    return beta * DX ** 3


def body(shape, m=M):
    """a block of shape[0] x shape[1] x shape[2] particles at the cell centres of the lattice:
    positions, bonds (i, j, xi = x_j - x_i) and their weights beta V"""
    ix, iy, iz = np.meshgrid(*(np.arange(n) for n in shape), indexing="ij")
    grid = np.stack([ix, iy, iz], -1).reshape(-1, 3)
    x = (grid + 0.5) * DX
    offsets = family_offsets(m)
    index = {tuple(g): k for k, g in enumerate(grid)}
    bi, bj, bo = [], [], []
    for k, g in enumerate(grid):
        for o in offsets:
            j = index.get((g[0] + o[0], g[1] + o[1], g[2] + o[2]))
            if j is not None:
                bi.append(k)
                bj.append(j)
                bo.append(o)
    bi, bj = np.array(bi), np.array(bj)
    xi = np.array(bo, dtype=float) * DX
    r0 = np.linalg.norm(xi, axis=1)
    return x, bi, bj, xi, r0, bond_volume(r0, m)


def plate(layers):
    """positions, bonds (i, j, xi = x_j - x_i), their weights beta V and the inner particles"""
    x, bi, bj, xi, r0, v = body((30, 30, layers))
    edge = 2 * HORIZON
    inner = ((x[:, 0] >= edge) & (x[:, 0] <= L - edge) & (x[:, 1] >= edge) &
             (x[:, 1] <= L - edge))
    return x, bi, bj, xi, r0, v, inner


def bar_moduli(width, depth, m=M, length=30, bulk=K, shear=G, correction="none"):
    """A bar of width x depth particles (long along x), its inner particles' mean strain energy
    density over the continuum's under uniaxial stress along x and under pure bending about y
    (Saint-Venant: sigma_xx = -E kappa z the only stress, anticlastic): the factors by which
    LPS makes a narrow beam's axial and bending stiffness E A and E I larger or smaller (a
    beam's section has free faces on four sides; the plates above, on two). correction: none,
    pals or pals-theta"""
    x, bi, bj, xi, r0, v = body((length, width, depth), m)
    edge = 2 * m * DX
    inner = (x[:, 0] >= edge) & (x[:, 0] <= length * DX - edge)
    X, Y, Z = (x - x.mean(axis=0)).T
    youngs = 9 * bulk * shear / (3 * bulk + shear)
    poisson = (3 * bulk - 2 * shear) / (6 * bulk + 2 * shear)
    h = depth * DX
    kappa = STRAIN / (0.5 * h)
    stretch = STRAIN * np.stack([X, -poisson * Y, -poisson * Z], -1)
    bend = np.stack([-kappa * X * Z, poisson * kappa * Y * Z,
                     0.5 * kappa * (X * X + poisson * (Z * Z - Y * Y))], -1)
    options = {}
    if correction in ("pals", "pals-theta"):
        pals = pals_weights(x, bi, xi, r0, v, shear)
        options = {"weights": pals} if correction == "pals" else {"theta_weights": pals[0]}

    def mean(u):
        return lps_energy(x, bi, bj, xi, r0, v, u, bulk=bulk, shear=shear,
                          **options)[inner].mean()
    return (mean(stretch) / (0.5 * youngs * STRAIN ** 2),
            mean(bend) / (youngs * kappa ** 2 * h ** 2 / 24))


def bars():
    """the laminated beam's sections (examples/lg-beam-bending): its glass plies and the whole
    glass section at dx 2, 1.5 and 1 mm, and its PVB at the paper's moduli and others"""
    names = ("none", "pals", "pals-theta")
    print("\nbeam sections, horizon 3 dx: LPS energy over the continuum's\n")
    print("| section | particles (width x depth) | K / G | uniaxial: " + " | ".join(names) +
          " | bending: " + " | ".join(names) + " |")
    print("|---" * 9 + "|")
    rows = [("glass ply, dx 2 mm", 5, 5, K, G), ("glass ply, dx 1.5 mm", 7, 7, K, G),
            ("glass ply, dx 1 mm", 10, 10, K, G), ("all glass, dx 2 mm", 5, 12, K, G)]
    # the paper's PVB, E 15.8 MPa and nu 0.49: K 263 MPa, G 5.30 MPa
    pvb_bulk, pvb_shear = 15.8e6 / (3 * (1 - 2 * 0.49)), 15.8e6 / (2 * 1.49)
    for shear in (1.0e4, 1.0e6, pvb_shear, 3.0e7, 1.0e8):
        rows.append((f"PVB G {shear / 1e6:.3g} MPa, dx 2 mm", 5, 2, pvb_bulk, shear))
    rows.append(("PVB G 5.3 MPa, dx 1.5 mm", 7, 2, pvb_bulk, pvb_shear))
    for name, width, depth, bulk, shear in rows:
        values = [bar_moduli(width, depth, 3.0, bulk=bulk, shear=shear, correction=n)
                  for n in names]
        print(f"| {name} | {width} x {depth} | {bulk / shear:.3g} | " +
              " | ".join(f"{v[0]:.3f}" for v in values) + " | " +
              " | ".join(f"{v[1]:.3f}" for v in values) + " |", flush=True)


def field(mode, x, layers):
    """the displacement of in.plate-energy's field, the continuum's mean energy density over
    the thickness, and the continuum's sampled at the particles' layers"""
    h = layers * DX
    X, Y, Z = x[:, 0] - 0.5 * L, x[:, 1] - 0.5 * L, x[:, 2] - 0.5 * h
    if mode == "stretch":
        u = STRAIN * np.stack([X, -NU * Y, -NU * Z], -1)
        w = 0.5 * E * STRAIN ** 2
        return u, w, w
    if mode == "biaxial":
        # equibiaxial in-plane stress (sigma_zz = 0)
        u = STRAIN * np.stack([X, Y, -2 * NU / (1 - NU) * Z], -1)
        w = E * STRAIN ** 2 / (1 - NU)
        return u, w, w
    if mode == "shear":
        # in-plane shear, eps_xy = strain / 2
        u = 0.5 * STRAIN * np.stack([Y, X, 0 * Z], -1)
        w = 0.5 * G * STRAIN ** 2
        return u, w, w
    if mode == "tshear":
        # transverse shear, eps_xz = strain / 2 (through the thickness)
        u = 0.5 * STRAIN * np.stack([Z, 0 * Y, X], -1)
        w = 0.5 * G * STRAIN ** 2
        return u, w, w
    kappa = STRAIN / (0.5 * h)
    u = np.stack([-kappa * X * Z, 0 * X, 0.5 * kappa * (X * X + NU / (1 - NU) * Z * Z)], -1)
    modulus = E / (1 - NU ** 2)
    kirchhoff = 0.5 * modulus * kappa ** 2 * h ** 2 / 12
    sampled = 0.5 * modulus * kappa ** 2 * DX ** 2 * (layers ** 2 - 1) / 12
    return u, kirchhoff, sampled


def per_particle(values, bi, count):
    return np.bincount(bi, weights=values, minlength=count)


def weighted_volume(bi, r0, v, count):
    """each particle's m = sum omega r0^2 beta V over its family (omega = 1 / r0)"""
    return per_particle(r0 * v, bi, count)


def quartic_monomials(n):
    """the 15 monomials of degree 4 in the bond direction's components"""
    return np.stack([n[:, 0] ** a * n[:, 1] ** b * n[:, 2] ** (4 - a - b)
                     for a in range(5) for b in range(5 - a)], -1)


def deviatoric_basis():
    """5 orthonormal traceless symmetric tensors"""
    s = 1 / np.sqrt(2)
    basis = [np.diag([s, -s, 0]), np.diag([1, 1, -2]) / np.sqrt(6)]
    for a, b in ((0, 1), (0, 2), (1, 2)):
        t = np.zeros((3, 3))
        t[a, b] = t[b, a] = s
        basis.append(t)
    return np.array(basis)


def pals_weights(x, bi, xi, r0, v, shear=G):
    """per bond: the dilatation influence function omega_i(xi) and the deviatoric sigma_i(xi),
    solved per particle"""
    count = len(x)
    n = xi / r0[:, None]
    omega0 = 1.0 / r0
    quad = np.stack([n[:, a] * n[:, b] for a in range(3) for b in range(a, 3)], -1)
    quart = quartic_monomials(n)
    basis = deviatoric_basis()
    # (xi^ . D_s . xi^) per bond and basis tensor
    proj = np.einsum("ba,sac,bc->bs", n, basis, n)
    order = np.argsort(bi, kind="stable")
    starts = np.searchsorted(bi[order], np.arange(count + 1))
    omega = np.empty(len(bi))
    sigma = np.empty(len(bi))
    pairs = [(s, t) for s in range(5) for t in range(s, 5)]
    for i in range(count):
        b = order[starts[i]:starts[i + 1]]
        # dilatation: sum_k l_k sum omega0 q_k xi_a xi_b V = delta_ab (6 x 6)
        moments = np.einsum("b,bk,ba,bc->kac", omega0[b] * v[b], quad[b], xi[b], xi[b])
        moments = np.stack([moments[:, a, c] for a in range(3) for c in range(a, 3)], -1)
        target = np.array([1.0 if a == c else 0.0 for a in range(3) for c in range(a, 3)])
        lam = np.linalg.lstsq(moments.T, target, rcond=None)[0]
        omega[b] = omega0[b] * (quad[b] @ lam)
        # deviatoric: 1/2 sum sigma r0^2 (n.D_s.n)(n.D_t.n) V = G delta_st (15 x 15)
        rows = np.array([0.5 * np.einsum("b,bk->k", omega0[b] * r0[b] ** 2 * v[b] *
                                         proj[b, s] * proj[b, t], quart[b]) for s, t in pairs])
        target = np.array([shear if s == t else 0.0 for s, t in pairs])
        mu = np.linalg.lstsq(rows, target, rcond=None)[0]
        sigma[b] = omega0[b] * (quart[b] @ mu)
    return omega, sigma


def lps_parts(e, bi, r0, v, count, d=1.0, s=1.0, shear=G, theta_weights=None):
    """each particle's dilatation and deviatoric energy density from its bonds' extensions e,
    with factors d on the dilatation's terms and s on the deviatoric sum's (1: LPS as
    peri/lps-tc computes it); theta_weights: the dilatation from that influence function per
    bond instead (pals-theta), the deviatoric sum around it"""
    omega0 = 1.0 / r0
    m = weighted_volume(bi, r0, v, count)
    if theta_weights is None:
        theta = 3 / m * per_particle(d * omega0 * r0 * e * v, bi, count)
    else:
        theta = per_particle(theta_weights * r0 * e * v, bi, count)
    ed = e - theta[bi] * r0 / 3
    return theta, 7.5 * shear / m * per_particle(s * omega0 * ed * ed * v, bi, count)


def lps_energy(x, bi, bj, xi, r0, v, u, weights=None, factors=None, bulk=K, shear=G,
               theta_weights=None):
    """each particle's strain energy density; weights: (omega, sigma) per bond (pals);
    factors: (dilatation, deviatoric) per bond (energy); theta_weights: a dilatation influence
    function per bond (pals-theta: pals's omega, with LPS's deviatoric sum around that theta)"""
    count = len(x)
    e = np.einsum("ba,ba->b", xi, u[bj] - u[bi]) / r0
    if weights is not None:
        omega, sigma = weights
        theta = per_particle(omega * r0 * e * v, bi, count)
        ed = e - theta[bi] * r0 / 3
        return 0.5 * bulk * theta ** 2 + 0.5 * per_particle(sigma * ed * ed * v, bi, count)
    d, s = factors if factors is not None else (1.0, 1.0)
    theta, deviatoric = lps_parts(e, bi, r0, v, count, d, s, shear, theta_weights)
    return 0.5 * bulk * theta ** 2 + deviatoric


def energy_factors(x, bi, bj, xi, r0, v):
    """Madenci and Oterkus's factors from three uniaxial probe strains, per bond"""
    count = len(x)
    n = xi / r0[:, None]
    d_dir, s_dir = [], []
    # a bulk particle's values: one whole lattice family (a particle of a thick enough plate's
    # middle, far from its edges)
    xb = family_offsets() * DX
    rb = np.linalg.norm(xb, axis=1)
    vb, bulk = bond_volume(rb), np.zeros(len(rb), dtype=int)
    for a in range(3):
        # the probe: a uniaxial strain along a, e = xi_a^2 strain / r0
        theta, dev = lps_parts(xi[:, a] ** 2 * STRAIN / r0, bi, r0, v, count)
        theta_b, dev_b = lps_parts(xb[:, a] ** 2 * STRAIN / rb, bulk, rb, vb, 1)
        d_dir.append(theta_b[0] / theta)
        s_dir.append(dev_b[0] / dev)
    d_dir, s_dir = np.array(d_dir), np.array(s_dir)

    def ellipsoid(g):
        mean = 0.5 * (g[:, bi] + g[:, bj])
        return 1.0 / np.sqrt(np.sum((n.T / mean) ** 2, axis=0))
    return ellipsoid(d_dir), ellipsoid(s_dir)


def thickness_grid(layers):
    """a treatment of the thickness tried: a factor a on each particle's bonds within its layer
    and g on those across layers, on both the dilatation's and the deviatoric sum's terms; the
    inner particles' energy under uniaxial in-plane stress over the continuum's and under the
    bending field over Kirchhoff's, for a grid of (a, g)"""
    x, bi, bj, xi, r0, v, inner = plate(layers)
    across = xi[:, 2] != 0
    fields = [field(mode, x, layers) for mode in ("stretch", "bend")]
    gs = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
    print(f"{layers} layers: in plane / continuum, bending / Kirchhoff for a factor a on the "
          "bonds within a layer, g on those across\n")
    print("| a | " + " | ".join(f"g = {g:.1f}" for g in gs) + " |\n" + "|---" * (len(gs) + 1) +
          "|")
    for a in (0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 2.0):
        cells = []
        for g in gs:
            f = np.where(across, g, a)
            ratios = [lps_energy(x, bi, bj, xi, r0, v, u, factors=(f, f))[inner].mean() / ref
                      for u, ref, _ in fields]
            cells.append(f"{ratios[0]:.2f} / {ratios[1]:.2f}")
        print(f"| {a:.1f} | " + " | ".join(cells) + " |")


def inlayer_fit(layers, fitted):
    """a second treatment of the thickness tried: theta from the bonds within a particle's layer
    alone (a factor a on their terms), the deviatoric sum over all bonds with a factor b on
    those within the layer and g on those across; (a, b, g) fitted by Newton's method to three
    of the four fields (uniaxial and equibiaxial in-plane stress, in-plane shear, bending:
    ratio 1 each, bending against Kirchhoff), the fourth then a check. The same factors for
    every layer: meant for the 2-layer plate, whose layers are alike"""
    x, bi, bj, xi, r0, v, inner = plate(layers)
    across = xi[:, 2] != 0
    fields = {mode: field(mode, x, layers) for mode in ("stretch", "biaxial", "shear", "bend")}

    def ratios(p):
        a, b, g = p
        factors = (np.where(across, 0.0, a), np.where(across, g, b))
        return {mode: lps_energy(x, bi, bj, xi, r0, v, u, factors=factors)[inner].mean() /
                reference for mode, (u, reference, _) in fields.items()}

    p = np.ones(3)
    for _ in range(40):
        r = np.array([ratios(p)[f] - 1.0 for f in fitted])
        if np.max(np.abs(r)) < 1e-10:
            break
        jac = np.empty((3, 3))
        for k in range(3):
            dp = np.zeros(3)
            dp[k] = 1e-6
            jac[:, k] = (np.array([ratios(p + dp)[f] - 1.0 for f in fitted]) - r) / 1e-6
        p = p - np.linalg.lstsq(jac, r, rcond=None)[0]
    result = ratios(p)
    print(f"{layers} layers, fitted to {', '.join(fitted)}: a = {p[0]:.3f}, b = {p[1]:.3f}, "
          f"g = {p[2]:.3f}; " + ", ".join(f"{f} {result[f]:.3f}" for f in result))


def inlayer_split_search(layers):
    """a third treatment of the thickness tried: inlayer_fit's theta from the bonds within a
    particle's layer (factor a on the bulk term, K (a theta)^2 / 2), the deviatoric extension
    ed = e - sigma theta r0 (LPS: sigma = a / 3) and the factors b within the layer and g across
    on its sum. The mean energy is linear in b and g for given (a, sigma): for each (a, sigma) of
    a grid, b and g by least squares over the four fields (uniaxial, equibiaxial, shear,
    bending; ratio 1 each), kept where both are >= 0; the best then on two 3-D fields it was not
    fitted to, uniaxial strain through the thickness and hydrostatic strain, against the
    continuum, LPS and pals-theta"""
    x, bi, bj, xi, r0, v, inner = plate(layers)
    across = xi[:, 2] != 0
    count = len(x)
    omega0 = 1.0 / r0
    m = weighted_volume(bi, r0, v, count)
    h = layers * DX
    X, Y, Z = x[:, 0] - 0.5 * L, x[:, 1] - 0.5 * L, x[:, 2] - 0.5 * h
    fields = {mode: field(mode, x, layers)[:2] for mode in ("stretch", "biaxial", "shear", "bend")}
    checks = {"thickness strain": (STRAIN * np.stack([0 * X, 0 * Y, Z], -1),
                                   0.5 * (K + 4 * G / 3) * STRAIN ** 2),
              "hydrostatic": (STRAIN * np.stack([X, Y, Z], -1), 4.5 * K * STRAIN ** 2)}

    def parts(u, reference):
        """the inner particles' mean of K T^2 / 2 and of (15 G / 2 m) times the sums of w e^2,
        T w r0 e and T^2 w r0^2 within and across, T the in-layer theta with a = 1, over the
        reference energy"""
        e = np.einsum("ba,ba->b", xi, u[bj] - u[bi]) / r0
        t = 3 / m * per_particle(np.where(across, 0.0, omega0 * r0 * e * v), bi, count)
        k = 7.5 * G / m
        rows = [0.5 * K * t * t]
        for mask in (~across, across):
            w = np.where(mask, omega0 * v, 0.0)
            rows += [k * per_particle(w * e * e, bi, count),
                     k * t * per_particle(w * r0 * e, bi, count),
                     k * t * t * per_particle(w * r0 * r0, bi, count)]
        return np.array([r[inner].mean() for r in rows]) / reference

    def ratio(c, a, sigma, b, g):
        return (a * a * c[0] + b * (c[1] - 2 * sigma * c[2] + sigma * sigma * c[3]) +
                g * (c[4] - 2 * sigma * c[5] + sigma * sigma * c[6]))
    fitted = {mode: parts(u, reference) for mode, (u, reference) in fields.items()}
    best = None
    for a in np.linspace(0.0, 2.5, 251):
        for sigma in np.linspace(-1.0, 1.5, 251):
            matrix = np.array([[c[1] - 2 * sigma * c[2] + sigma * sigma * c[3],
                                c[4] - 2 * sigma * c[5] + sigma * sigma * c[6]]
                               for c in fitted.values()])
            rhs = np.array([1.0 - a * a * c[0] for c in fitted.values()])
            bg = np.linalg.lstsq(matrix, rhs, rcond=None)[0]
            residual = np.linalg.norm(matrix @ bg - rhs)
            if bg.min() >= 0.0 and (best is None or residual < best[0]):
                best = (residual, a, sigma, bg[0], bg[1])
    _, a, sigma, b, g = best
    text = ", ".join(f"{mode} {ratio(c, a, sigma, b, g):.3f}" for mode, c in fitted.items())
    print(f"{layers} layers: a = {a:.2f}, sigma = {sigma:.2f}, b = {b:.3f}, g = {g:.3f}: {text}")
    theta_weights = pals_weights(x, bi, xi, r0, v)[0]
    for name, (u, reference) in checks.items():
        lps = lps_energy(x, bi, bj, xi, r0, v, u)[inner].mean() / reference
        corrected = lps_energy(x, bi, bj, xi, r0, v, u,
                               theta_weights=theta_weights)[inner].mean() / reference
        print(f"  {name}: {ratio(parts(u, reference), a, sigma, b, g):.3f} of the continuum "
              f"(LPS {lps:.3f}, pals-theta {corrected:.3f})")


def strain_estimates(bi, bj, xi, r0, v, u, count):
    """each particle's strain from its family: the symmetric part of the least-squares
    displacement gradient (the shape tensor of the correspondence model), exact for linear
    fields wherever the family spans three directions"""
    w = v / r0
    shape = np.zeros((count, 3, 3))
    np.add.at(shape, bi, w[:, None, None] * xi[:, :, None] * xi[:, None, :])
    moment = np.zeros((count, 3, 3))
    np.add.at(moment, bi, w[:, None, None] * (u[bj] - u[bi])[:, :, None] * xi[:, None, :])
    gradient = np.einsum("iab,ibc->iac", moment, np.linalg.inv(shape))
    return 0.5 * (gradient + gradient.transpose(0, 2, 1))


def strain_energy_form(eps, bulk=K, shear=G):
    """eps : C : eps of an isotropic solid"""
    trace = np.trace(eps, axis1=-2, axis2=-1)
    return (bulk - 2 * shear / 3) * trace * trace + 2 * shear * np.einsum("...ab,...ab->...",
                                                                         eps, eps)


def gradient_term(layers):
    """a fourth treatment of the thickness tried: a strain-gradient energy added to each
    particle, the term by which a cell's mean energy under a linearly varying strain exceeds
    its centre's (dx^2 / 24 sum_d d_d eps : C : d_d eps, the 1 / n^2 of Kirchhoff that a
    model exact at the particles misses), formed from the particles' strains as
      W_g,i = 1/2 sum_j gamma_ij (eps_j - eps_i) : C : (eps_j - eps_i),
      gamma_ij = (dx^2 / 12) (3 / m_i) omega V_j,
    zero for every linear field (the plates in plane, through the thickness, hydrostatic) and
    for a whole family exactly that term; eps from strain_estimates. Bending against Kirchhoff
    with and without it, over none, pals-theta and pals"""
    x, bi, bj, xi, r0, v, inner = plate(layers)
    count = len(x)
    pals = pals_weights(x, bi, xi, r0, v)
    omega0 = 1.0 / r0
    m = weighted_volume(bi, r0, v, count)
    gamma = DX ** 2 / 12 * 3 / m[bi] * omega0 * v
    u, kirchhoff, sampled = field("bend", x, layers)
    eps = strain_estimates(bi, bj, xi, r0, v, u, count)
    added = 0.5 * per_particle(gamma * strain_energy_form(eps[bj] - eps[bi]), bi, count)
    cells = []
    for options in ({}, {"theta_weights": pals[0]}, {"weights": pals}):
        w = lps_energy(x, bi, bj, xi, r0, v, u, **options)
        without, with_term = w[inner].mean(), (w + added)[inner].mean()
        cells.append(f"{without / kirchhoff:.3f} / {with_term / kirchhoff:.3f}")
    print(f"| {layers} | " + " | ".join(cells) +
          f" | {added[inner].mean() / kirchhoff:.3f} | {(kirchhoff - sampled) / kirchhoff:.3f} |")


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--layers", type=int, nargs="+", default=[2, 3, 4, 6])
    parser.add_argument("--check", default=None,
                        help="plate_energy.py's runs folder: compare 'none' with them")
    parser.add_argument("--json", default=None, help="write the table's numbers here")
    parser.add_argument("--grid", type=int, default=None, metavar="LAYERS",
                        help="only the within / across layer factors' grid (thickness_grid)")
    parser.add_argument("--inlayer", type=int, default=None, metavar="LAYERS",
                        help="only the fits of theta from the bonds within a layer (inlayer_fit)")
    parser.add_argument("--split", type=int, nargs="+", default=None, metavar="LAYERS",
                        help="only the search of the in-layer theta with its own split "
                        "(inlayer_split_search)")
    parser.add_argument("--gradient", type=int, nargs="+", default=None, metavar="LAYERS",
                        help="only the strain-gradient term's bending (gradient_term)")
    parser.add_argument("--bars", action="store_true",
                        help="only the laminated beam's sections (bar_moduli)")
    args = parser.parse_args()
    if args.bars:
        bars()
        return
    if args.grid:
        thickness_grid(args.grid)
        return
    if args.gradient:
        print("bending / Kirchhoff without / with the strain-gradient term\n")
        print("| layers | none | pals-theta | pals | the term | what the particles' layers "
              "miss (1 / n^2) |\n|---|---|---|---|---|---|")
        for layers in args.gradient:
            gradient_term(layers)
        return
    if args.split:
        for layers in args.split:
            inlayer_split_search(layers)
        return
    if args.inlayer:
        inlayer_fit(args.inlayer, ("stretch", "shear", "bend"))
        inlayer_fit(args.inlayer, ("stretch", "biaxial", "bend"))
        return
    names = ("none", "pals", "energy", "pals-theta")
    modes = ("stretch", "bend", "biaxial", "shear", "tshear")
    results = []
    # the runs of plate_energy.py that each of the model's corrections is compared with: the
    # pair style's own (none, and pals-theta: pair_style ... surface pals-theta)
    run_suffix = {"none": "", "pals-theta": "-surface_pals-theta"}
    worst = {name: 0.0 for name in run_suffix}
    for layers in args.layers:
        x, bi, bj, xi, r0, v, inner = plate(layers)
        pals = pals_weights(x, bi, xi, r0, v)
        corrections = {"none": {}, "pals": {"weights": pals},
                       "energy": {"factors": energy_factors(x, bi, bj, xi, r0, v)},
                       "pals-theta": {"theta_weights": pals[0]}}
        row = {"layers": layers}
        for mode in modes:
            u, reference, sampled = field(mode, x, layers)
            for name in names:
                w = lps_energy(x, bi, bj, xi, r0, v, u, **corrections[name])
                mean = w[inner].mean()
                row[f"{mode}_{name}"] = mean / reference
                if name in run_suffix and args.check and mode in ("stretch", "bend"):
                    path = os.path.join(args.check, f"{mode}-{layers}layers{run_suffix[name]}",
                                        "energy.txt")
                    if os.path.exists(path):
                        total, n = (float(s) for s in open(path).read().split())
                        worst[name] = max(worst[name], abs(mean / (total / n) - 1))
        results.append(row)
    for title, pair in (("uniaxial in-plane stress / continuum, bending / Kirchhoff",
                         ("stretch", "bend")),
                        ("equibiaxial in-plane stress, in-plane shear / continuum (not fitted)",
                         ("biaxial", "shear"))):
        print(f"\n{title}\n")
        print("| layers | " + " | ".join(f"{pair[0]}: {n}" if k == 0 else n
                                         for k, n in enumerate(names)) + " | " +
              " | ".join(f"{pair[1]}: {n}" if k == 0 else n for k, n in enumerate(names)) +
              (" | sampled continuum |" if pair[1] == "bend" else " |"))
        print("|---" * (2 * len(names) + 1 + (pair[1] == "bend")) + "|")
        for row in results:
            n = row["layers"]
            cells = [f"{row[f'{m}_{c}']:.3f}" for m in pair for c in names]
            if pair[1] == "bend":
                cells.append(f"{(n * n - 1) / (n * n):.3f}")
            print(f"| {n} | " + " | ".join(cells) + " |")
    # transverse shear, through the thickness: a linear field too (pals exact), not fitted
    print("\ntransverse shear (eps_xz) / continuum (not fitted)\n")
    print("| layers | " + " | ".join(names) + " |\n" + "|---" * (len(names) + 1) + "|")
    for row in results:
        print(f"| {row['layers']} | " + " | ".join(f"{row[f'tshear_{c}']:.3f}" for c in names) +
              " |")
    # pals makes every particle's energy exact for linear fields: in plane and in transverse
    # shear, the continuum's
    off = max(abs(row[f"{m}_pals"] - 1.0) for row in results
              for m in ("stretch", "biaxial", "shear", "tshear"))
    if off > 1e-9:
        sys.exit(f"corrections.py: pals is {off:.2e} off the continuum under a linear field (its "
                 "influence functions do not meet their constraints)")
    if args.check:
        # the same sums but for the linearized extensions: O(strain) = 1e-6 apart
        for name, off in worst.items():
            print(f"\n'{name}' against pair peri/lps-tc surface {name} (plate_energy.py's "
                  f"runs): largest relative difference {off:.2e}")
            if off == 0.0 or off > 1e-5:
                sys.exit(f"corrections.py: the model's '{name}' does not reproduce "
                         f"peri/lps-tc's runs in {args.check} (or found none)")
    print("corrections: sane")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
