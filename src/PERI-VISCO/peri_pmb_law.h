/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The prototype microelastic brittle (PMB) material of bond-based peridynamics (Silling &
   Askari, Comput. Struct. 83 (2005) 1526; LAMMPS's pair peri/pmb, Parks et al. 2008): every
   bond acts alone, with the force density
     f_ij = c s V_j beta (x_j - x_i) / |x_j - x_i|,  s = (r - r0) / r0,  c = 18 K / (pi delta^4),
   and the strain energy density W_i = (1/2) sum_j (c s^2 r0 / 2) V_j beta. A bond-based material
   has Poisson's ratio 1/4: its shear modulus is 3 K / 5.

   A material law of the shared LPS bond loops (doc/design.md): the loops evaluate a bond's force
   state t_i + t_j = r0 (A_i + A_j) + (b_i + b_j) e with per-particle coefficients and weight
   w = omega beta V_j = beta V_j / r0, f = -(t_i + t_j) w / r. PMB is that state with A = 0 and
   b = c / 2 at each end: (t_i + t_j) w = c e beta V_j / r0 = c s beta V_j. In the kernel's
   parametrization b = 15 G / m and the deviatoric energy 7.5 G / m w (e - theta r0 / 3)^2 of a
   half, PMB's particle takes theta / 3 = 0 (no dilatation term), no pressure, G = 3 K / 5 and
   1 / m = c / (30 G): then b = c / 2 and the energy of a half is (c / 4) w e^2 = c s^2 r0 V_j
   beta / 4, the PMB energy, and the LPS stable-step bound (1 / m_i + 1 / m_j) max(9 K, 15 G)
   is c, the PMB bond's own (Silling & Askari 2005, Eq. 13).
------------------------------------------------------------------------- */

#ifndef LMP_PERI_PMB_LAW_H
#define LMP_PERI_PMB_LAW_H

#include <cmath>

namespace LAMMPS_NS {
namespace PeriVisco {

  // c = 18 K / (pi delta^4): the micromodulus of a PMB material of bulk modulus K
  inline double pmb_micromodulus(double bulk, double horizon)
  {
    const double d2 = horizon * horizon;
    return 18.0 * bulk / (3.14159265358979323846 * d2 * d2);
  }

  // the shear modulus of a bond-based material (Poisson's ratio 1/4)
  inline double pmb_shear_modulus(double bulk) { return 0.6 * bulk; }

  // the kernel's 1 / m of a PMB particle (see above), 0 for a particle without bonds
  inline double pmb_inverse_weighted_volume(double bulk, double horizon, bool has_bonds)
  {
    return has_bonds ? pmb_micromodulus(bulk, horizon) / (30.0 * pmb_shear_modulus(bulk)) : 0.0;
  }

  // the critical stretch from the fracture energy G0 (Silling & Askari 2005, Eq. 23):
  // s0 = sqrt(5 G0 / (9 K delta))
  inline double pmb_critical_stretch(double fracture_energy, double bulk, double horizon)
  {
    return std::sqrt(5.0 * fracture_energy / (9.0 * bulk * horizon));
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
