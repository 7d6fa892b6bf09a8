/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(peri/adhesion,FixPeriAdhesion);
// clang-format on
#else

#ifndef LMP_FIX_PERI_ADHESION_H
#define LMP_FIX_PERI_ADHESION_H

#include "fix.h"

namespace LAMMPS_NS {

// Penalty springs tying the particles of one group (glass) on an interface to their nearest
// particles of another group (PVB): paper Eq. 28, with optional normal/tangential stiffness and
// debonding. Each spring is stored by both of its particles (up to MAXTIE per particle), and
// both compute its force identically, so no reverse communication is needed and the result
// does not depend on the decomposition.

class FixPeriAdhesion : public Fix {
 public:
  FixPeriAdhesion(class LAMMPS *, int, char **);
  ~FixPeriAdhesion() override;
  int setmask() override;
  void init() override;
  void init_list(int, class NeighList *) override;
  void setup_pre_force(int) override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  static constexpr int MAXTIE = 4;
  double stable_timestep() const { return stable_dt; }

 protected:
  int other_group, other_groupbit;
  char *other_group_name;
  double tolerance;                 // tie distance, in lattice spacings
  double stiffness_normal, stiffness_tangential;    // k (Pa), paper: E_PVB / (1 - 2 nu_PVB)
  bool stiffness_given, normal_given;
  double normal[3];                 // interface normal for the normal/tangential split
  double break_separation, break_force;    // 0: no debonding

  bool tied;                        // springs were made (first setup, or from a restart)
  int *ntie;
  tagint **tie;                     // partner tag, 0 once the spring broke
  class NeighList *list;

  double energy, springs_broken_local;
  double counts[4];                 // tied, untied near the interface, broken, (spare)
  bool counts_current;
  double stable_dt;    // with the bonds, from the last setup

  void make_springs();
  void apply(int vflag);
  double spacing() const;
  void report_stable_timestep();
};

}    // namespace LAMMPS_NS

#endif
#endif
