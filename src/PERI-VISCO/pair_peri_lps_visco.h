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
#include "peri_bond_family_owner.h"
#include "peri_lattice_bonds.h"
#include "peri_lps_kernel.h"
#include "peri_material.h"
#include "peri_pair_search.h"
#include "peri_step_values.h"
#include "peri_surface_correction.h"

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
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
// a bond's viscoelastic history are kept by both particles. The default kernel computes each
// bond between two local particles once for both ends (the pair list); 'kernel generic' from
// each end, in the family's order (decomposition-independent sums).

class PairPeriLPSVisco : public Pair, public PeriVisco::BondFamilyOwner {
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

  // rules of the bond family (PeriVisco::BondFamilyOwner, asked by FixPeriNeighVisco)
  double bond_horizon(int itype, int jtype) const override { return horizon_pair[itype][jtype]; }
  double type_horizon(int itype) const override { return material_of_type(itype).horizon; }
  bool type_viscoelastic(int itype) const override
  {
    return material_of_type(itype).is_viscoelastic();
  }
  int deviatoric_terms_max() const;
  int volumetric_terms_max() const;
  // the history the materials need: values per bond and per particle, and where the split
  // history's [theta_old / 3, thb] begins in a particle's (after the volumetric terms)
  bool history_splits() const;
  void history_layout(int &per_bond, int &per_atom, int &split_offset) const override;
  double lattice_half_spacing() const override;
  double stable_timestep_bound() const override
  {
    return dt_stable_silling < dt_stable_wave ? dt_stable_silling : dt_stable_wave;
  }
  int surface_correction() const override { return surface; }
  double plane_cut_spacing() const override { return plane_cuts ? lattice_spacing : 0.0; }
  void restart_totals(double *totals) const override;
  void set_restart_totals(const double *totals) override;
  // smallest stable time step over the particles (Silling & Askari 2005) and over the
  // materials (dilatational wave, paper Eq. 27), from the last report; 0 before the first
  double stable_timestep_silling() const { return dt_stable_silling; }
  double stable_timestep_wave() const { return dt_stable_wave; }
  double stable_timestep_with(double dt_other) const;
  // a fix's own bound (springs, contact) combined with the bonds', logged on rank 0 as
  // "<fix>: stable dt of the <what> alone ..., with the bonds ...", warned above; returns it
  static double report_fix_timestep(LAMMPS *lmp, const std::string &fix, const std::string &what,
                                    double dt_alone);
  // the family's copies of the viscoelastic history brought up to date (see pair_history)
  void store_bond_history() override;
  const PeriVisco::Material &material_of_type(int itype) const
  {
    return materials[type_material[itype]];
  }

 protected:
  // ---- the materials (pair_peri_lps_visco_materials.cpp; PeriVisco::Material) ----
  enum InterfaceMode { UNSET = 0, SAME, BONDED, NONE };
  bool viscoelastic_allowed;    // false for peri/lps-tc
  double default_horizon;       // pair_style ... horizon <delta>, 0: none
  double lattice_spacing;       // lc, from the lattice command or a restart file
  std::vector<PeriVisco::Material> materials;
  int *type_material;    // material index of each atom type, -1: not set
  int **interface_mode;
  double **interface_s0t, **interface_s0c;    // failure of bonds between types, 0: default
  void allocate();
  void set_material(int itype, int index);
  void parse_material_arguments(int narg, char **arg, int first, PeriVisco::Material &m);
  void read_material_file_coeff(int narg, char **arg);
  FILE *open_material_file(const std::string &name);
  void report_materials();

  // ---- the per-type tables, derived in init_one() (pair_peri_lps_visco.cpp) ----
  double **horizon_pair;    // horizon of bonds between the types, 0: no bonds
  double **cut;
  // the failure rule of bonds between the types (PeriVisco::TensionCompressionFailure)
  PeriVisco::TensionCompressionFailure **failure;
  // per atom type i: the smallest 0.999 s0t and 0.999 s0c of its bonds (the thresholds of
  // TensionCompressionFailure::check(e, r0)), to tell the bonds that cannot break this step
  std::vector<double> failure_screen_tension, failure_screen_compression;
  // the contact law between the types (PeriVisco::ShortRangeContact)
  PeriVisco::ShortRangeContact **contact;

  // ---- the bond family (FixPeriNeighVisco, created by init_style) ----
  class FixPeriNeighVisco *fix_family;
  char *fix_family_id;

  // ---- the compact bond lists (pair_peri_lps_visco_bonds.cpp) ----
  // A compact list of the intact bonds of the local particles (CSR: the bonds of i are
  // start[i] .. start[i + 1]), rebuilt when the local partner indices change (reneighbouring):
  // partner's local index, its slot jj in i's family (-1 - jj once broken), reference length,
  // weight omega beta V_j (0 once broken), for a list of pairs also the partner's weight
  // omega beta V_i (where it differs), and the deformed length of the step (from the dilatation
  // pass, reused by the force pass, with its inverse). The partner's type is atom->type's (the
  // paths that need it are rare: 4 bytes per bond less)
  struct BondList {
    // the slot in two bytes (2 of the plate's 48 bytes per bond): families of at most
    // SLOT_MAX partners (a horizon of 3 lattice spacings has 122 on a cubic lattice)
    using Slot = std::int16_t;
    static constexpr int SLOT_MAX = 32767;
    std::vector<int> start, partner;
    std::vector<Slot> slot;
    std::vector<double> length0, weight, weight_partner;
    // per step: the deformed length r (the list from both ends) or the extension e = r - r0
    // (the pair list, whose force pass needs r only where a bond may break or touch), and 1 / r,
    // not filled at a rebuild (PeriVisco::StepValues: the lattice's bonds' take no memory)
    PeriVisco::StepValues length, extension, inverse_length;
    // per local particle: 1 where one of its bonds here has a ghost partner (whose virial the
    // force pass corrects, PeriVisco::add_ghost_bond_virial)
    std::vector<char> ghost_partner;
    // with a surface correction: the bond's dilatation factors at its particle, q_ij, and at
    // its partner, q_ji (FixPeriNeighVisco::dilatation_factor)
    std::vector<double> factor, factor_partner;
    // partner_weights: weight_partner kept; without it (both ends of every bond with the same
    // volume) the partner's weight is the bond's own
    void resize(int nlocal, size_t count, bool pairs, bool partner_weights);
    const double *partner_weight() const
    {
      return weight_partner.empty() ? weight.data() : weight_partner.data();
    }
  };
  // kernel fast: every bond in pair_bonds, each pair once: from the lower local index when
  // both ends are local (the force goes to both), from the local end when the partner is a
  // ghost (its owner computes the other end). kernel generic: every bond in directed_bonds,
  // once from each end, each particle summing its own in the family's order
  BondList pair_bonds, directed_bonds;
  bool generic_kernel;    // pair_style ... kernel generic: every bond from both ends, one loop
  // pair_style ... kernel lattice: the pair list's elastic bonds in lattice order on the steps
  // that allow it (lattice_step), PeriVisco::LatticeBonds
  bool lattice_kernel;
  // pair_style ... cuts planes: the processors' cuts between planes of particles
  // (PeriVisco::place_cuts_between_planes, called by the family at each reneighbouring)
  bool plane_cuts;
  PeriVisco::LatticeBonds lattice_bonds;
  bool lattice_step;
  // the lattice holds the pair list's bonds with the split history too, where it folds into
  // their extensions and their horizon is the elastic bonds' (begin_lattice_bonds), and takes
  // them on the lattice steps that tally nothing (lattice_history_step), the list on the
  // others; each copy of their history (eb, e - fold eb) is brought up to date from the other
  // before it is read where the other has moved it (the 'behind' flags)
  bool lattice_history, lattice_history_step;
  bool lattice_history_back;    // their history not folded: eb in the force state
  bool lattice_history_behind, list_history_behind;
  // per bond of the pair list with history (its place n in pair_history), its place in the
  // lattice's history (LatticeBonds::add_bonds), -1 for none: found with the lists' build (a
  // ghost's renumbering moves no site), so that each copy is a gather or a scatter
  std::vector<long> lattice_history_places;
  void lattice_history_from_list();
  void lattice_history_to_list();
  // per local particle: where its elastic bonds begin in the pair list (after those with a
  // viscoelastic half), and the end of what the pair list's passes take of its bonds this
  // step (start[i + 1]; on a lattice step its viscoelastic bonds alone)
  std::vector<int> pair_elastic_first;
  const int *pair_list_end;
  // the pair list holds bonds with a viscoelastic half (refresh_bond_cache); the step's passes
  // take no bond of the lists but the lattice's (a lattice step that takes the history bonds
  // too, or whose list has none): the lists' loops are not made, and a bond broken since costs
  // nothing (the next step's rebuild reads this step's)
  bool pair_list_history, lists_idle;
  std::vector<PeriVisco::LatticeBonds::Flagged> lattice_flagged;
  // the lattice's bonds, made with the pair list's (refresh_bond_cache)
  void begin_lattice_bonds();
  void add_lattice_bonds(int i, int first, int end, int *scratch, long *places = nullptr);
  void finish_lattice_bonds();
  void lattice_failure(const std::string &why) const;
  // during the lattice's build: each offset's length class (the first offset of its length), and
  // per reference-length code and pair of types the class a bond of them was checked against
  std::vector<int> lattice_length_class, lattice_checked;
  int lattice_codes;    // the reference-length codes lattice_checked has per pair of types
  void test_lattice_flagged(double *tally);
  int pair_bond_index(int i, int j, int &owner) const;
  // pair_style ... surface none|pals-theta (PeriVisco::SurfaceCorrection,
  // peri_surface_correction.h), in either kernel
  int surface;
  // the family's counts that the bond lists and the contact pairs follow
  bigint bond_cache_generation, contact_generation, lists_reneighbouring;
  // the family's ghost_index_generation the lists' ghost partners follow
  bigint ghost_cache_generation, contact_ghost_generation;
  size_t bonds_broken_in_lists;    // entries broken since the lists were built
  // the entries of each list broken since the contact list took them (the pair list's, the
  // list from both ends'), handed to it by hand_broken_bonds_to_contact
  std::vector<size_t> broken_pair_entries, broken_directed_entries;
  // the particle that lists each of broken_pair_entries (kernel lattice's test of their contact,
  // contact_pairs_current)
  std::vector<int> broken_pair_owners;
  void refresh_bond_cache();
  // the lists' ghost partners at the indices of the family's last check (ghost_renumbering);
  // false where that cannot be done (a listed partner gone, or checks missed): then rebuild
  bool renumber_ghost_partners();

 public:
  // the tests' switch: false rebuilds the lists where the ghosts alone changed (the same lists)
  static bool renumbering_enabled;
  // the tests' switch: every per-step value of the lists (BondList's StepValues) NaN at each
  // rebuild, so that a pass reading one it has not written shows in its results
  static bool poison_step_values;
  // the tests' switch: false rebuilds the lists for bonds broken since (1/32 of them) where
  // the lattice takes every bond too (lists_idle), as where the lists' loops take them
  static bool idle_lists_keep_broken_bonds;
  // the bond lists' builds on this process (refresh_bond_cache; since the pair style was made)
  bigint bond_list_builds;

 protected:
  void break_bond(int i, int b, int kind, double partner_volume);
  void break_pair_bond(int i, int b, int kind);
  void hand_broken_bonds_to_contact();

  // ---- the viscoelastic history (pair_peri_lps_visco_history.cpp) ----
  // per-type relaxation steps for the current dt
  std::vector<std::vector<PeriVisco::RelaxationStep>> deviatoric_step, volumetric_step;
  std::vector<std::vector<double>> deviatoric_modulus;    // G_k of each material's terms
  std::vector<PeriVisco::DeviatoricHalf> deviatoric_half;  // per atom type, into the above
  std::vector<std::vector<double>> deviatoric_back_weight;  // per atom type, its back_weight
  double relaxation_dt;
  // every viscoelastic material has one deviatoric Prony term, all with the same relaxation
  // time: the history splits into [e_old, eb] per bond and [theta_old / 3, thb] per particle
  // (PeriVisco::bond_force_state); split_step is that term's relaxation step
  bool split_history;
  PeriVisco::RelaxationStep split_step;
  bool history_advances;     // this force call advances the history (not a second one)
  // per type G_1 / G; true when every bond with a viscoelastic end has the same at both ends:
  // the dilatation pass folds eb into the extension (e - G_1 / G eb), the bond loop's force
  // state is then that of an elastic bond
  std::vector<double> back_fraction;
  bool fold_back_extension;
  // the pair list's copy of the history is split (eb per bond), with these folds per type
  bool pair_history_split;
  std::vector<double> history_fold;
  // the viscoelastic history of the pair list's bonds, [i's half, j's half] per bond in list
  // order, so that the steps stream through it; the family's copies (carried with the atoms,
  // written to restart files) are loaded from it and brought up to date by
  // store_bond_history() before atoms move between processes or are written
  std::vector<double> pair_history;
  // the bonds of i with history are history_first[i] .. history_first[i + 1] - 1 in it; the
  // partner's slot of i in its own family for each (-1: a ghost partner, or none)
  std::vector<int> history_first, history_partner_slot;
  bool pair_history_unstored;
  void update_relaxation_steps();
  void load_bond_history();
  void find_partner_slots();
  // f(i, b, n) for each bond b of the pair list with history, n its place in the history: i's
  // bonds with history are the first of its list (refresh_bond_cache), as many as
  // load_bond_history() counted. Nothing of the atoms is read: store_bond_history() runs this
  // when atoms are about to move, where a partner's index may already be another atom's (a
  // ghost's place taken by an atom arrived in the exchange)
  template <typename F> void for_each_history_bond(F f) const
  {
    const int nlocal = (int) history_first.size() - 1;
    for (int i = 0; i < nlocal; i++)
      for (int n = history_first[i]; n < history_first[i + 1]; n++)
        f(i, pair_bonds.start[i] + n - history_first[i], n);
  }
  bool deviatoric_half_empty(int itype, int jtype) const
  {
    return materials[type_material[itype]].deviatoric_prony.empty() &&
        materials[type_material[jtype]].deviatoric_prony.empty();
  }
  // pair_style ... dissipation auto|yes|no: the dashpots' work tallied with a compute pair,
  // always, never; tally_dissipation: in this run; steps_untallied: the history has advanced
  // on steps without the tally (a compute pair defined later then warns)
  enum { DISSIPATION_AUTO = 0, DISSIPATION_YES, DISSIPATION_NO };
  int dissipation_setting;
  bool tally_dissipation, steps_untallied;
  // the split history's sum of w r0^2 over each local particle's bonds with history
  std::vector<double> dashpot_weight_r0_sq;
  void add_dashpot_weight_r0_sq(int i, int b, double sign);

  // ---- the dilatation pass (pair_peri_lps_visco_dilatation.cpp) ----
  int nmax;
  // dilatation of each local particle (extract "theta")
  double *theta;
  // per local particle, from the dilatation pass: 1 where one of its pair-list bonds may break
  // or has a contact this step (the force pass then takes the loop with those tests)
  std::vector<char> bonds_near_limit;
  // with a surface correction, per particle, local and ghost (forward communicated with the
  // coefficients below): P_i of the force state (PeriVisco::surface_pressure_term), and per
  // local particle its sums over its bonds of the step (SurfaceSum: the pair list's pass sums
  // the corrected theta there, a thread's for the particles beyond its share), and
  // sum w r0^2 over its intact bonds (made with the lists, lowered when a bond breaks)
  double *surface_pressure;
  std::vector<double> surface_sums, surface_weight_r0_sq;
  std::vector<std::vector<double>> thread_surface_sums;
  // with the general Prony series: the pair list's part of the cross sum's back extensions
  void add_general_back_sums();
  // per particle, local and ghost (forward communicated): PeriVisco::ParticleCoefficient,
  // theta / 3, 1 / m (0: no bonds), 3 p / m (the bulk term) and thb (the split history's, 0
  // without it); PeriVisco::BondEndCoefficient, A = 3 p / m - b theta / 3 + g thb,
  // b = 15 G / m (instantaneous deviatoric stiffness) and g = 15 G_1 / m: what the force pass
  // gathers of a bond's ends
  double **particle_coef, **bond_end_coef;
  // the dilatation pass advances the split history, and sums each end's
  // PeriVisco::DashpotSum over its bonds of the pair list (per local particle, a thread's for
  // the particles beyond its share): the dashpots' work of the step, formed per particle once
  // its theta is known with its PeriVisco::DashpotCoefficient
  double **dashpot_sum, **dashpot_coef;
  std::vector<std::vector<double>> thread_dashpot_sum;
  // on a step that tallies energy, the pair list's elastic and split bonds' parts of each
  // local particle's deviatoric energy (PeriVisco::DeviatoricEnergySum), summed by the
  // dilatation pass to both ends; the energy is formed per particle with the volumetric one
  bool energy_from_sums;
  // an elastic scene's global energy from the force states (compute_pair_bonds)
  bool energy_from_forces;
  double **deviatoric_energy_sum;
  // their sums of w r0^2 over all pair bonds, per local particle (sum_weight_r0_sq)
  std::vector<double> weight_r0_sq;
  bool weight_r0_sq_current;
  void sum_weight_r0_sq();
  void dilatation_pairs(int ilo, int ihi, double *theta_beyond, double *sum_beyond,
                        double *surface_beyond);
  template <bool ENERGY>
  void dilatation_pair_forms(int ilo, int ihi, double *theta_beyond, double *sum_beyond,
                             double *surface_beyond);
  // a thread's sums of the pair list's deviatoric energy for the particles beyond its share
  std::vector<std::vector<double>> thread_energy_sums;
  void compute_dilatation(int threads);

  // ---- the force pass (pair_peri_lps_visco_forces.cpp) ----
  // threads of the bond loops: 1, or comm->nthreads in the /omp styles; each thread takes the
  // particles thread_first[t] .. thread_first[t + 1] - 1 and keeps what it adds to others
  bool use_threads;    // the /omp styles: the bond loops on comm->nthreads threads
  int threads_wanted;
  std::vector<int> thread_first;
  std::vector<std::vector<double>> thread_force, thread_theta;
  // a tallied step's forces before its bond loop, for the virial from the forces it leaves
  std::vector<double> force_before;
  // a thread's share of a step that tallies the global energy and virial (no per-atom tallies,
  // no tally computes): its sums, added to the members after the threads in their order, and
  // the forces before its bond loop, on its own particles and on those beyond its share
  struct ThreadTallies {
    double energy;
    double virial[6];
    std::vector<double> force_before, beyond_before;
  };
  std::vector<ThreadTallies> thread_tallies;
  void partition_threads(int threads);
  void compute_pair_forces(int threads, int eflag);
  template <int VISCO, int EFLAG, int SURFACE> void compute_directed_bonds();
  void directed_bond_steps(bool visco, bool eflag);
  // tallies: a thread's share of the energy and virial (null: the members, one thread)
  template <int VISCO, int EVFLAG, bool SURFACE>
  double compute_pair_bonds(int ilo, int ihi, double *f_beyond, ThreadTallies *tallies);
  // the per-atom virial of a bond's two halves, as ev_tally(i, i, ...) and (j, j, ...) add it
  void tally_bond_virial_atom(int i, int j, double fpair_i, double fpair_j, double delx,
                              double dely, double delz);
  template <int EVFLAG>
  double pair_bond_forms(int visco, int ilo, int ihi, double *f_beyond, ThreadTallies *tallies);
  double pair_bond_steps(int visco, int ilo, int ihi, double *f_beyond);
  double pair_bond_steps_tallied(int visco, int ilo, int ihi, double *f_beyond,
                                 ThreadTallies *tallies);
  // per-process running totals, summed by compute pair (pvector)
  double bonds_broken_tension, bonds_broken_compression, bonds_lost, energy_dissipated;

  // ---- short-range contact (pair_peri_lps_visco_contact.cpp) ----
  // the short-range contact's pairs that are not intact bonds (CSR over the local particles,
  // refresh_contact_pairs); intact bonds take their contact in the bond loops, where the
  // deformed length is known
  PeriVisco::BinnedPairSearch contact_search;
  std::vector<int> contact_start, contact_partner, contact_mark;
  // the search's pairs (local particle, partner) before the intact bonds are taken out
  std::vector<std::pair<int, int>> contact_found;
  std::vector<double> contact_reference_x;
  double contact_skin;
  // the particles that have moved half the skin or more since the search, binned where they
  // are now, and the positions the search and the tests since looked at (contact_pairs_current)
  std::vector<int> contact_fast;
  double contact_search_work, contact_test_work;
  std::vector<double> contact_fast_x;
  PeriVisco::BinnedPairSearch contact_fast_search;
  void refresh_contact_pairs(bool exclude_bonded);
  bool contact_pairs_current();

 public:
  // the tests' switch: true searches the contact pairs again on every step (the same forces
  // where no bond breaks: the contact loop sums each particle's pairs in the order of their
  // partners' indices)
  static bool contact_refresh_every_step;
  // searches of the contact pairs on this process (since the pair style was made)
  bigint contact_refreshes;
  // kernel lattice: the lattice holds the bonds with the split history (lattice_history), and
  // the copies of their history on this process, [0] from the pair list into the lattice, [1]
  // back (lattice_history_from_list, lattice_history_to_list)
  bool lattice_takes_history() const { return lattice_history; }
  bigint lattice_history_copies[2];
  // kernel lattice: the lattice axis numbered d-th fastest (0 x, 1 y, 2 z; LatticeBonds)
  int lattice_numbering_axis(int d) const { return lattice_bonds.numbering_axis(d); }

 protected:
  void compute_contact_unbonded(int ilo, int ihi, int jlo, int jhi, double *f_other, int eflag,
                                ThreadTallies *tallies = nullptr);
  // the contact force coefficient c of two particles at distance r whose reference distance
  // is r0_ref (i gets c V_j (x_i - x_j), j the opposite with V_i), 0 when they are not in
  // contact; energy: the contact energy of i's side per V_j, stiffness (r - d)^2 / (2 delta).
  // Here, so that the bond loops inline it
  double contact_coefficient(int itype, int jtype, double r, double r0_ref, double &energy) const
  {
    const double d_contact = 0.9 * r0_ref < 1.35 * lattice_spacing ? 0.9 * r0_ref
                                                                   : 1.35 * lattice_spacing;
    energy = 0.0;
    if (r >= d_contact || r <= 0.0) return 0.0;
    const PeriVisco::ShortRangeContact &c = contact[itype][jtype];
    const double dr = r - d_contact;
    energy = 0.5 * c.stiffness * dr * dr / c.horizon;
    return c.coefficient(r, d_contact);
  }

  // ---- the stable time step and the checks of a run (pair_peri_lps_visco_timestep.cpp) ----
  double dt_stable_silling, dt_stable_wave, dt_reported;
  void report_stable_timestep();
  void check_densities();
  void check_finite();
};

}    // namespace LAMMPS_NS

#endif
#endif
