/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The surface correction 'pals-theta' of pair peri/lps-tc and peri/lps-visco: the dilatation
   of a particle whose family is cut by a free surface made exact for every linear
   displacement field, with the position-aware dilatation influence function of Mitchell,
   Silling & Littlewood, J. Mech. Mater. Struct. 10 (2015) 539-557 (Peridigm's "Pals"
   material), and LPS's own deviatoric sum around that dilatation.

   In LPS (Silling et al. 2007, Eq. 89) theta_i = (3 / m_i) sum_j w r0 e, w = omega beta V_j.
   For a linear field e = r0 n.eps.n (n the bond's unit vector), and theta = tr(eps) only
   where (3 / m) sum w r0^2 n_a n_c = delta_ac: a whole family. A cut one (a surface
   particle's) takes the in-plane strains for more than they are. pals-theta puts a factor
   q_ij per bond end on the dilatation's terms,
     theta_i = (3 / m_i) sum_j q_ij w r0 e,   q_ij = n.L_i.n,
   with the symmetric L_i (the "dilatation shape", 6 values, m_i / 3 folded in) solved once
   per particle from its reference family so that (3 / m_i) sum_j q_ij w r0^2 n_a n_c =
   delta_ac (6 equations): q = 1 for every bond of a whole family of a cubic lattice. The
   factors are fixed with the reference family, as Mitchell et al.'s are, and stay when bonds
   break. The measurements that chose this correction over the others are in
   examples/plate-energy/README.md.

   The force state is the derivative of the particle's energy (see PairPeriLPSVisco's
   dilatation pass and doc/pair_peri_lps_visco.md); with the cross sum
     C_i = sum_j w r0 (ed - f eb_i),  ed = e - theta_i r0 / 3
   (f = G_1 / G, eb_i the back extension of i's half: 0 for an elastic material; with the
   general Prony series f eb_i is sum_k (G_k / G) eb_k, PairPeriLPSVisco::
   add_general_back_sums), which LPS's symmetric weights make vanish for a whole family and
   which here does not vanish, i's half of a bond's force state is
     t_ij = r0 q_ij P_i - b_i theta_i r0 / 3 + b_i e - g_i eb_i,
     P_i = 3 p_i / m_i - b_i C_i / m_i,  b = 15 G / m,  g = 15 G_1 / m.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_SURFACE_CORRECTION_H
#define LMP_PERI_SURFACE_CORRECTION_H

#include <cmath>
#include <utility>

namespace LAMMPS_NS {
namespace PeriVisco {

  // pair_style ... surface none|pals-theta
  enum SurfaceCorrection { SURFACE_NONE = 0, SURFACE_PALS_THETA };

  // a particle's sums over its bonds on a step, for P_i: sum w r0 e and sum w r0 eb (the
  // pair list's dilatation pass sums the corrected theta's sum in the first until the pass
  // ends, its plain sum in theta, and then swaps them)
  enum SurfaceSum { SURFACE_R0_E = 0, SURFACE_R0_EB, SURFACE_SUMS };

  // the six quadratic monomials of a bond's unit vector n, in the order xx yy zz xy xz yz
  inline void quadratic_monomials(const double *n, double *q)
  {
    q[0] = n[0] * n[0];
    q[1] = n[1] * n[1];
    q[2] = n[2] * n[2];
    q[3] = n[0] * n[1];
    q[4] = n[0] * n[2];
    q[5] = n[1] * n[2];
  }

  // The 6 x 6 system of a particle's dilatation shape, summed over its reference family:
  // row (a, c) of the equations (3 / m) sum w r0^2 n_a n_c q = delta_ac, column k of the
  // unknowns (q = sum_k L_k Q_k(n), Q the monomials above); 'moments' is row-major 36 doubles
  struct DilatationShapeSystem {
    double moments[36] = {0.0};
    void add_bond(double weight, double r0, const double *n)
    {
      double q[6];
      quadratic_monomials(n, q);
      const double scale = weight * r0 * r0;
      for (int row = 0; row < 6; row++)
        for (int k = 0; k < 6; k++) moments[6 * row + k] += scale * q[row] * q[k];
    }
    // L from the system, with m_i / 3 folded in (3 / m times the moments); false where the
    // family is too flat for a solution (a single layer of particles: no bond has n_z), and
    // L is then LPS's (q = 1)
    bool solve(double weighted_volume, double *shape) const;
  };

  inline bool DilatationShapeSystem::solve(double weighted_volume, double *shape) const
  {
    // Gaussian elimination with partial pivoting on [3 / m M | delta]; the right-hand side
    // is delta_ac: 1 for the rows xx, yy, zz and 0 for xy, xz, yz
    double a[6][7];
    double largest = 0.0;
    for (int row = 0; row < 6; row++) {
      for (int k = 0; k < 6; k++) {
        a[row][k] = 3.0 / weighted_volume * moments[6 * row + k];
        largest = std::fmax(largest, std::fabs(a[row][k]));
      }
      a[row][6] = row < 3 ? 1.0 : 0.0;
    }
    const double tiny = 1.0e-10 * largest;
    bool solved = largest > 0.0;
    for (int col = 0; col < 6 && solved; col++) {
      int pivot = col;
      for (int row = col + 1; row < 6; row++)
        if (std::fabs(a[row][col]) > std::fabs(a[pivot][col])) pivot = row;
      if (!(std::fabs(a[pivot][col]) > tiny)) solved = false;
      else {
        for (int k = 0; k < 7; k++) std::swap(a[col][k], a[pivot][k]);
        for (int row = 0; row < 6; row++) {
          if (row == col) continue;
          const double factor = a[row][col] / a[col][col];
          for (int k = col; k < 7; k++) a[row][k] -= factor * a[col][k];
        }
      }
    }
    for (int k = 0; k < 6; k++)
      shape[k] = solved ? a[k][6] / a[k][k] : (k < 3 ? 1.0 : 0.0);
    return solved;
  }

  // q_ij = n.L.n of a bond along (dx, dy, dz) (either sign) from the end whose shape is L
  inline double dilatation_factor(const double *shape, double dx, double dy, double dz)
  {
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double n[3] = {dx / r, dy / r, dz / r};
    double q[6];
    quadratic_monomials(n, q);
    double factor = 0.0;
    for (int k = 0; k < 6; k++) factor += shape[k] * q[k];
    return factor;
  }

  // P_i of the force state above from the particle's sums over its intact bonds: 3 p / m
  // (bulk_term), b, f, 1 / m, theta / 3, thb (the back value of theta / 3), and
  // sum w r0 e, sum w r0^2, sum w r0 eb (eb the bond's back extension, 0 where elastic)
  inline double surface_pressure_term(double bulk_term, double shear_term, double back_fraction,
                                      double inv_m, double theta3, double theta3_back,
                                      double sum_r0_e, double sum_r0_r0, double sum_r0_eb)
  {
    const double cross = (sum_r0_e - theta3 * sum_r0_r0) -
        back_fraction * (sum_r0_eb - theta3_back * sum_r0_r0);
    return bulk_term - shear_term * cross * inv_m;
  }

  // what the correction adds to a bond's force state t_ij + t_ji: the halves' r0 q P in
  // place of LPS's r0 P, r0 ((q_ij - 1) P_i + (q_ji - 1) P_j) (P_i the particle's
  // surface_pressure_term, whose r0 P the force state holds already)
  inline double surface_force_term(double r0, double factor_i, double factor_j,
                                   double pressure_i, double pressure_j)
  {
    return r0 * ((factor_i - 1.0) * pressure_i + (factor_j - 1.0) * pressure_j);
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
