/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(peri/lps-visco,PairPeriLPSVisco);
// clang-format on
#else

#ifndef LMP_PAIR_PERI_LPS_VISCO_H
#define LMP_PAIR_PERI_LPS_VISCO_H

#include "pair.h"
#include "peri_lps_kernel.h"
#include "peri_material.h"

#include <cstdio>
#include <string>
#include <vector>

namespace LAMMPS_NS {

// Ordinary state-based peridynamics (LPS, Silling et al. 2007) with one material per atom type:
// elastic-brittle (glass) or viscoelastic with a Prony series (PVB; Mitchell 2011, paper
// Eqs. 13-19), a tensile/compressive critical-stretch failure rule, and LAMMPS's short-range
// contact. pair peri/lps-tc is the same style restricted to elastic materials.
//
// Each bond force is (t_ij + t_ji) M V_j beta, where t_ij is evaluated with particle i's
// material, dilatation, weighted volume and history and t_ji with j's, so equal and opposite
// forces (linear momentum) hold for any dilatation field and across materials. Both halves of
// a bond's viscoelastic history are kept by both particles and updated identically.

class PairPeriLPSVisco : public Pair {
  friend class FixPeriNeighVisco;

 public:
  PairPeriLPSVisco(class LAMMPS *);
  ~PairPeriLPSVisco() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  double memory_usage() override;
  void *extract(const char *, int &) override;

  // rules of the bond family, used by FixPeriNeighVisco
  double bond_horizon(int itype, int jtype) const { return horizon_pair[itype][jtype]; }
  int deviatoric_terms_max() const;
  int volumetric_terms_max() const;
  double lattice_half_spacing() const;
  // smallest stable time step over the particles (Silling & Askari 2005) and over the
  // materials (dilatational wave, paper Eq. 27), from the last report; 0 before the first
  double stable_timestep_silling() const { return dt_stable_silling; }
  double stable_timestep_wave() const { return dt_stable_wave; }
  double stable_timestep_with(double dt_other) const;
  const PeriVisco::Material &material_of_type(int itype) const
  {
    return materials[type_material[itype]];
  }

 protected:
  enum InterfaceMode { UNSET = 0, SAME, BONDED, NONE };

  bool viscoelastic_allowed;    // false for peri/lps-tc
  double default_horizon;       // pair_style ... horizon <delta>, 0: none
  double lattice_spacing;       // lc, from the lattice command or a restart file
  std::vector<PeriVisco::Material> materials;
  int *type_material;    // material index of each atom type, -1: not set
  int **interface_mode;
  double **interface_s0t, **interface_s0c;    // failure of bonds between types, 0: default

  // tables derived in init_one()
  double **horizon_pair;    // horizon of bonds between the types, 0: no bonds
  double **cut;
  PeriVisco::TensionCompressionFailure **failure;
  PeriVisco::ShortRangeContact **contact;

  // per-type relaxation steps for the current dt
  std::vector<std::vector<PeriVisco::RelaxationStep>> deviatoric_step, volumetric_step;
  double relaxation_dt;

  class FixPeriNeighVisco *fix_family;
  char *fix_family_id;
  // per particle, 3 blocks of nmax: dilatation, 1 / weighted volume (0: no bonds), bulk term p
  // (forward communicated)
  double *theta;
  std::vector<double> deformed_length;    // r of each bond of the step, [i * maxpartner + jj]
  // omega and beta of each bond, rebuilt when the local partner indices are (reneighbouring)
  std::vector<double> bond_omega, bond_beta;
  bigint bond_cache_generation;
  void refresh_bond_cache();
  int nmax;

  // per-process running totals, summed by compute pair (pvector)
  double bonds_broken_tension, bonds_broken_compression, bonds_lost, energy_dissipated;

  void allocate();
  void set_material(int itype, int index);
  void parse_material_arguments(int narg, char **arg, int first, PeriVisco::Material &m);
  void read_material_file_coeff(int narg, char **arg);
  FILE *open_material_file(const std::string &name);
  void update_relaxation_steps();
  void compute_contact(int eflag);
  void compute_dilatation();
  template <int VISCO, int EFLAG> void compute_bonds();
  void report_materials();
  void report_stable_timestep();
  void check_densities();
  void check_finite();
  double dt_stable_silling, dt_stable_wave, dt_reported;
};

}    // namespace LAMMPS_NS

#endif
#endif
