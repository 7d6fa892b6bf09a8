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
  // a fix's own bound (springs, contact) combined with the bonds', logged on rank 0 as
  // "<fix>: stable dt of the <what> alone ..., with the bonds ...", warned above; returns it
  static double report_fix_timestep(LAMMPS *lmp, const std::string &fix, const std::string &what,
                                    double dt_alone);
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
  // dilatation of each local particle (extract "theta")
  double *theta;
  // per particle, local and ghost (forward communicated): theta / 3, 1 / m (0: no bonds),
  // 3 p / m (the bulk term) and 15 G / m (instantaneous deviatoric stiffness): what a bond
  // needs of its two ends, in one cache line for two particles
  double **particle_coef;
  // the intact bonds of the local particles in one compact list (CSR: the bonds of i are
  // bond_start[i] .. bond_start[i + 1]), rebuilt when the local partner indices are
  // (reneighbouring): partner's local index, its slot jj in the family (-1 - jj once broken),
  // partner type, reference length, weight omega beta V_j (0 once broken) and the deformed
  // length of the step (from the dilatation pass, reused by the force pass)
  std::vector<int> bond_start, bond_partner, bond_slot, bond_partner_type;
  std::vector<double> bond_length0, bond_weight, bond_length;
  bigint bond_cache_generation;
  bool generic_kernel;    // pair_style ... kernel generic: every bond through the general loop
  void refresh_bond_cache();
  void break_bond(int i, int b, int kind, double partner_volume);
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
