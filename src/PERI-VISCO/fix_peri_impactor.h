/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(peri/impactor,FixPeriImpactor);
// clang-format on
#else

#ifndef LMP_FIX_PERI_IMPACTOR_H
#define LMP_FIX_PERI_IMPACTOR_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

// A rigid impactor with mass (sphere, or cylinder with its axis along x, y or z) that hits the
// peridynamic particles of a group through a penalty contact and moves under the reaction
// (and optional gravity) with velocity Verlet, in step with fix nve.

class FixPeriImpactor : public Fix {
 public:
  FixPeriImpactor(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void post_force(int) override;
  void final_integrate() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  void reset_dt() override;
  double stable_timestep() const { return stable_dt; }

 protected:
  enum { SPHERE, CYLINDER };
  enum { LINEAR, INDENT };
  int shape, axis, law;
  double radius, mass;
  double position[3], velocity[3], gravity[3];
  double stiffness;         // LINEAR: force density per metre of overlap (N/m^4); INDENT: N/m^5
  bool stiffness_given;
  double contact_force[3];  // on the impactor, N (contact only)
  double contact_energy;    // sum over particles of penalty energy densities
  double dtf, dtv;
  double stable_dt;    // with the bonds, from the last setup (linear law)

  void compute_contact();
  void report_stable_timestep();
  double linear_stiffness(int i) const;
  std::vector<double> wall_stiffness;    // per type, per unit particle volume (linear law)
};

}    // namespace LAMMPS_NS

#endif
#endif
