/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(peri/damage,FixPeriDamage);
// clang-format on
#else

#ifndef LMP_FIX_PERI_DAMAGE_H
#define LMP_FIX_PERI_DAMAGE_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

// Damage of a group of particles every N steps: per particle (damage, the parts broken in
// tension and compression, time of the first broken bond) and global measurements of the
// crack (broken bonds, damaged particles, initiation time, crack length along a direction,
// radial and circular cracks on a ring). Reads the records that the PERI-VISCO bond family
// keeps of every broken bond, so it costs nothing between its output steps.

class FixPeriDamage : public Fix {
 public:
  FixPeriDamage(class LAMMPS *, int, char **);
  ~FixPeriDamage() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  double compute_vector(int) override;
  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;

 protected:
  class FixPeriNeighVisco *family;
  double threshold;    // a particle is damaged when its damage exceeds this

  bool has_length;
  double length_origin[3], length_direction[3], length_radius;
  int length_bins;     // extent of the group along the direction, in lattice spacings

  bool has_ring;
  double ring_center[3], ring_normal[3], ring_e1[3], ring_e2[3], ring_radius;
  int ring_sectors;
  double circular_fraction;

  double **peratom;    // damage, damage in tension, in compression, first break time
  int nmax;
  double results[7];

  void measure();
  double crack_length(const std::vector<int> &damaged);
  void ring_sectors_damaged(const std::vector<int> &damaged, int &runs, double &fraction);
};

}    // namespace LAMMPS_NS

#endif
#endif
