/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   Ordinary state-based peridynamics (LPS) with one material per atom type, Prony-series
   viscoelasticity and tensile/compressive bond failure. References:
     Silling, Epton, Weckner, Xu, Askari, J. Elasticity 88 (2007) 151  (LPS)
     Mitchell, SAND2011-8064 (2011)                                     (viscoelastic states)
     Wu, Wang, Huang, Xu, Compos. Struct. 230 (2019) 111722             (laminated glass)
     Parks, Lehoucq, Plimpton, Silling, Comput. Phys. Commun. 179 (2008) 777  (PD in LAMMPS)

   The style itself: construction, settings, the per-type tables, init, the time step's flow
   (compute), communication, restart files and extract. Its parts, each in a file of its own:
   pair_peri_lps_visco_materials.cpp (coefficients, material files), _bonds.cpp (the compact
   bond lists), _history.cpp (the viscoelastic history), _dilatation.cpp (the dilatation pass),
   _forces.cpp (the bond loops), _contact.cpp (short-range contact), _timestep.cpp (stable time
   step and checks); doc/design.md.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "lattice.h"
#include "memory.h"
#include "modify.h"
#include "neighbor.h"
#include "peri_visco_compat.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <sstream>

using namespace LAMMPS_NS;
using namespace PeriVisco;

static const char FAMILY_FIX_ID[] = "PERI_NEIGH_VISCO";

/* ---------------------------------------------------------------------- */

bool PairPeriLPSVisco::renumbering_enabled = true;
bool PairPeriLPSVisco::poison_step_values = false;
bool PairPeriLPSVisco::contact_refresh_every_step = false;
bool PairPeriLPSVisco::idle_lists_keep_broken_bonds = true;

PairPeriLPSVisco::PairPeriLPSVisco(LAMMPS *lmp) : Pair(lmp)
{
  for (int i = 0; i < 6; i++) virial[i] = 0.0;
  no_virial_fdotr_compute = 1;
  single_enable = 0;
  restartinfo = 1;
  one_coeff = 0;
  viscoelastic_allowed = true;

  type_material = nullptr;
  interface_mode = nullptr;
  interface_s0t = interface_s0c = nullptr;
  horizon_pair = nullptr;
  cut = nullptr;
  failure = nullptr;
  contact = nullptr;
  relaxation_dt = -1.0;
  default_horizon = 0.0;
  lattice_spacing = 0.0;
  dt_stable_silling = dt_stable_wave = 0.0;
  dt_reported = -1.0;
  contact_skin = 0.0;
  contact_refreshes = 0;
  bond_list_builds = 0;
  lattice_history_copies[0] = lattice_history_copies[1] = 0;
  contact_search_work = contact_test_work = 0.0;
  bond_cache_generation = contact_generation = lists_reneighbouring = -1;
  ghost_cache_generation = contact_ghost_generation = -1;
  bonds_broken_in_lists = 0;
  pair_history_unstored = false;
  pair_history_split = false;
  threads_wanted = 1;
  use_threads = false;

  fix_family = nullptr;
  fix_family_id = nullptr;
  theta = nullptr;
  particle_coef = bond_end_coef = nullptr;
  dashpot_coef = nullptr;
  dashpot_sum = nullptr;
  deviatoric_energy_sum = nullptr;
  energy_from_sums = false;
  energy_from_forces = false;
  weight_r0_sq_current = false;
  split_history = false;
  history_advances = false;
  fold_back_extension = false;
  dissipation_setting = DISSIPATION_AUTO;
  tally_dissipation = steps_untallied = false;
  generic_kernel = false;
  lattice_kernel = lattice_step = false;
  pair_list_history = lists_idle = false;
  lattice_history = lattice_history_step = lattice_history_back = false;
  lattice_codes = 0;
  lattice_history_behind = list_history_behind = false;
  plane_cuts = false;
  pair_list_end = nullptr;
  surface = SURFACE_NONE;
  surface_pressure = nullptr;
  nmax = 0;

  bonds_broken_tension = bonds_broken_compression = bonds_lost = energy_dissipated = 0.0;
  nextra = 4;
  pvector = new double[nextra];
  for (int i = 0; i < nextra; i++) pvector[i] = 0.0;

  // what a bond needs of each ghost: particle_coef and bond_end_coef (and with a surface
  // correction its surface_pressure)
  comm_forward = PARTICLE_COEFFICIENTS + BOND_END_COEFFICIENTS + 1;
}

/* ---------------------------------------------------------------------- */

PairPeriLPSVisco::~PairPeriLPSVisco()
{
  if (fix_family_id && modify->nfix && find_fix(lmp, fix_family_id))
    modify->delete_fix(fix_family_id);
  delete[] fix_family_id;
  delete[] pvector;

  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(cut);
    memory->destroy(horizon_pair);
    memory->destroy(interface_mode);
    memory->destroy(interface_s0t);
    memory->destroy(interface_s0c);
    memory->sfree(failure[0]);
    memory->sfree(failure);
    memory->sfree(contact[0]);
    memory->sfree(contact);
    delete[] type_material;
  }
  memory->destroy(theta);
  memory->destroy(particle_coef);
  memory->destroy(bond_end_coef);
  memory->destroy(dashpot_coef);
  memory->destroy(dashpot_sum);
  memory->destroy(deviatoric_energy_sum);
  memory->destroy(surface_pressure);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;

  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(cut, n + 1, n + 1, "pair:cut");
  memory->create(horizon_pair, n + 1, n + 1, "pair:horizon_pair");
  memory->create(interface_mode, n + 1, n + 1, "pair:interface_mode");
  memory->create(interface_s0t, n + 1, n + 1, "pair:interface_s0t");
  memory->create(interface_s0c, n + 1, n + 1, "pair:interface_s0c");
  failure = (TensionCompressionFailure **) memory->smalloc(
      sizeof(TensionCompressionFailure *) * (n + 1), "pair:failure");
  contact = (ShortRangeContact **) memory->smalloc(sizeof(ShortRangeContact *) * (n + 1),
                                                   "pair:contact");
  failure[0] = (TensionCompressionFailure *) memory->smalloc(
      sizeof(TensionCompressionFailure) * (n + 1) * (n + 1), "pair:failure");
  contact[0] = (ShortRangeContact *) memory->smalloc(
      sizeof(ShortRangeContact) * (n + 1) * (n + 1), "pair:contact");
  for (int i = 1; i <= n; i++) {
    failure[i] = failure[0] + i * (n + 1);
    contact[i] = contact[0] + i * (n + 1);
  }
  type_material = new int[n + 1];
  for (int i = 0; i <= n; i++) {
    type_material[i] = -1;
    for (int j = 0; j <= n; j++) {
      setflag[i][j] = 0;
      interface_mode[i][j] = UNSET;
      interface_s0t[i][j] = interface_s0c[i][j] = 0.0;
      horizon_pair[i][j] = cut[i][j] = 0.0;
      failure[i][j] = TensionCompressionFailure();
      contact[i][j] = ShortRangeContact{0.0, 1.0};
    }
    // Pair::init() only says "All pair coeffs are not set"; init_one() names the type
    setflag[i][i] = 1;
  }
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::settings(int narg, char **arg)
{
  // pair_style peri/lps-visco [horizon delta] [kernel fast|generic|lattice]
  // [surface none|pals-theta] [dissipation auto|yes|no] [cuts lammps|planes]: the horizon of
  // materials that do not give one; the loop elastic bonds take (generic: the general one, for
  // checking; lattice: the pair list's elastic bonds in lattice order, PeriVisco::LatticeBonds);
  // the surface correction; whether the dashpots' work is tallied (compute pair, [4]); the
  // processors' cuts as LAMMPS makes them or between planes of particles (peri_plane_cuts.h)
  default_horizon = 0.0;
  generic_kernel = lattice_kernel = false;
  plane_cuts = false;
  surface = SURFACE_NONE;
  dissipation_setting = DISSIPATION_AUTO;
  // a keyword that takes one of two words: true for 'second'
  auto one_of = [&](int iarg, const char *first, const char *second) {
    if (iarg + 1 >= narg)
      error->all(FLERR, "Illegal pair_style {} command: '{}' needs {} or {}", force->pair_style,
                 arg[iarg], first, second);
    if (strcmp(arg[iarg + 1], first) == 0) return false;
    if (strcmp(arg[iarg + 1], second) != 0)
      error->all(FLERR, "Illegal pair_style {} command: {} must be {} or {}, got '{}'",
                 force->pair_style, arg[iarg], first, second, arg[iarg + 1]);
    return true;
  };
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "horizon") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Illegal pair_style {} command: 'horizon' needs a value", force->pair_style);
      default_horizon = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (default_horizon <= 0.0)
        error->all(FLERR, "Illegal pair_style {} command: horizon must be > 0, got {}",
                   force->pair_style, default_horizon);
      iarg += 2;
    } else if (strcmp(arg[iarg], "kernel") == 0) {
      if (iarg + 1 >= narg)
        error->all(FLERR, "Illegal pair_style {} command: 'kernel' needs fast, generic or lattice",
                   force->pair_style);
      const std::string value = arg[iarg + 1];
      if (value != "fast" && value != "generic" && value != "lattice")
        error->all(FLERR, "Illegal pair_style {} command: kernel must be fast, generic or "
                   "lattice, got '{}'", force->pair_style, value);
      generic_kernel = value == "generic";
      lattice_kernel = value == "lattice";
      iarg += 2;
    } else if (strcmp(arg[iarg], "surface") == 0) {
      surface = one_of(iarg, "none", "pals-theta") ? SURFACE_PALS_THETA : SURFACE_NONE;
      iarg += 2;
    } else if (strcmp(arg[iarg], "cuts") == 0) {
      plane_cuts = one_of(iarg, "lammps", "planes");
      iarg += 2;
    } else if (strcmp(arg[iarg], "dissipation") == 0) {
      if (!viscoelastic_allowed)
        error->all(FLERR, "Illegal pair_style {} command: 'dissipation' is a keyword of "
                   "peri/lps-visco (an elastic style dissipates nothing)", force->pair_style);
      if (iarg + 1 >= narg)
        error->all(FLERR, "Illegal pair_style {} command: 'dissipation' needs auto, yes or no",
                   force->pair_style);
      const std::string value = arg[iarg + 1];
      if (value == "auto") dissipation_setting = DISSIPATION_AUTO;
      else if (value == "yes") dissipation_setting = DISSIPATION_YES;
      else if (value == "no") dissipation_setting = DISSIPATION_NO;
      else
        error->all(FLERR, "Illegal pair_style {} command: dissipation must be auto, yes or no, "
                   "got '{}'", force->pair_style, value);
      iarg += 2;
    } else {
      error->all(FLERR, "Illegal pair_style {} command: unexpected argument '{}'",
                 force->pair_style, arg[iarg]);
    }
  }
}

/* ---------------------------------------------------------------------- */

double PairPeriLPSVisco::init_one(int i, int j)
{
  if (type_material[i] < 0) error->all(FLERR, "No material (pair_coeff {} {}) for atom type {}", i, i, i);
  if (type_material[j] < 0) error->all(FLERR, "No material (pair_coeff {} {}) for atom type {}", j, j, j);
  const int lo = MIN(i, j), hi = MAX(i, j);
  const Material &mi = materials[type_material[i]];
  const Material &mj = materials[type_material[j]];

  int mode = (i == j) ? SAME : interface_mode[lo][hi];
  if (mode == UNSET) {
    if (type_material[i] == type_material[j]) mode = SAME;
    else
      error->all(FLERR, "Atom types {} and {} have different materials and no pair_coeff {} {} "
                 "none|bonded: say whether they are bonded", lo, hi, lo, hi);
  }

  const double inf = std::numeric_limits<double>::infinity();
  auto limit = [inf](double s) { return s > 0.0 ? s : inf; };
  TensionCompressionFailure rule;
  if (mode == SAME) {
    rule.critical_stretch_tension = limit(mi.critical_stretch_tension);
    rule.critical_stretch_compression = limit(mi.critical_stretch_compression);
  } else if (mode == BONDED) {
    // default: the weaker of the two materials
    double st = interface_s0t[lo][hi], sc = interface_s0c[lo][hi];
    rule.critical_stretch_tension = st < 0.0 ? inf : st > 0.0 ? st
        : MIN(limit(mi.critical_stretch_tension), limit(mj.critical_stretch_tension));
    rule.critical_stretch_compression = sc < 0.0 ? inf : sc > 0.0 ? sc
        : MIN(limit(mi.critical_stretch_compression), limit(mj.critical_stretch_compression));
  }

  const double delta_bond = (mode == NONE) ? 0.0 : MIN(mi.horizon, mj.horizon);
  const double delta_max = MAX(mi.horizon, mj.horizon);
  // contact of two bodies acts as two springs in series
  const double k_contact = 2.0 * mi.bulk * mj.bulk / (mi.bulk + mj.bulk);
  const double delta_contact = (i == j) ? mi.horizon : MIN(mi.horizon, mj.horizon);

  horizon_pair[i][j] = horizon_pair[j][i] = delta_bond;
  failure[i][j] = failure[j][i] = rule;
  for (const int t : {i, j}) {
    // the products of TensionCompressionFailure::check(e, r0), rounded the same way
    failure_screen_tension[t] =
        MIN(failure_screen_tension[t], 0.999 * rule.critical_stretch_tension);
    failure_screen_compression[t] =
        MIN(failure_screen_compression[t], 0.999 * rule.critical_stretch_compression);
  }
  contact[i][j] = contact[j][i] =
      ShortRangeContact{short_range_stiffness(k_contact, delta_contact), delta_contact};
  // the ghosts (cutoff + skin) must reach the short-range contact too, which acts below 1.35 lc
  // (refresh_contact_pairs): for a horizon below that
  const double reach = MAX(delta_max, 1.35 * lattice_spacing);
  cut[i][j] = cut[j][i] = reach;
  return reach;
}

/* ---------------------------------------------------------------------- */

double PairPeriLPSVisco::lattice_half_spacing() const
{
  return 0.5 * lattice_spacing;
}

int PairPeriLPSVisco::deviatoric_terms_max() const
{
  size_t n = 0;
  for (const auto &m : materials) n = MAX(n, m.deviatoric_prony.size());
  return (int) n;
}

int PairPeriLPSVisco::volumetric_terms_max() const
{
  size_t n = 0;
  for (const auto &m : materials) n = MAX(n, m.volumetric_prony.size());
  return (int) n;
}

/* ----------------------------------------------------------------------
   one deviatoric term per viscoelastic material, the same relaxation time for all (bitwise:
   the same relaxation step): the history splits into a bond's and a particle's part
------------------------------------------------------------------------- */

bool PairPeriLPSVisco::history_splits() const
{
  double tau = -1.0;
  for (const auto &m : materials) {
    if (m.deviatoric_prony.empty()) continue;
    if (m.deviatoric_prony.size() > 1) return false;
    const double tau_m = m.deviatoric_prony[0].tau * m.wlf.shift_factor();
    if (tau >= 0.0 && tau_m != tau) return false;
    tau = tau_m;
  }
  return tau >= 0.0;
}

void PairPeriLPSVisco::history_layout(int &per_bond, int &per_atom, int &split_offset) const
{
  const int ndev = deviatoric_terms_max();
  const int nvol = volumetric_terms_max();
  const bool split = history_splits();
  // split: [e_old, eb] per bond; else both halves' [ed_old, eb_1 .. eb_n]
  per_bond = split ? 2 : ndev > 0 ? 2 * (1 + ndev) : 0;
  // [theta_old, theta_b,1 .. theta_b,n] (volumetric terms), then [theta_old / 3, thb]
  split_offset = nvol > 0 ? 1 + nvol : 0;
  per_atom = split_offset + (split ? 2 : 0);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::init_style()
{
  if (!atom->peri_flag)
    error->all(FLERR, "Pair style {} requires atom style peri", force->pair_style);
  if (atom->map_style == Atom::MAP_NONE)
    error->all(FLERR, "Pair style {} requires an atom map, see atom_modify", force->pair_style);
  if (strcmp(update->unit_style, "si") != 0)
    error->all(FLERR, "Pair style {} requires units si (material constants are SI), got units {}",
               force->pair_style, update->unit_style);
  // the lattice spacing sets the partial-volume ramp and the contact distance; it is kept in
  // restart files, so a restarted run needs no lattice command
  const Lattice *lat = domain->lattice;
  if (lat && lat->style != Lattice::NONE) {
    if (lat->xlattice != lat->ylattice || lat->xlattice != lat->zlattice)
      error->all(FLERR, "Pair style {} needs a lattice with the same spacing in x, y and z, got "
                 "{} {} {}", force->pair_style, lat->xlattice, lat->ylattice, lat->zlattice);
    if (lattice_spacing > 0.0 && lat->xlattice != lattice_spacing && fix_family &&
        fix_family->family_built())
      error->all(FLERR, "Pair style {}: lattice spacing changed from {} to {} after the bond "
                 "family was built", force->pair_style, lattice_spacing, lat->xlattice);
    lattice_spacing = lat->xlattice;
  } else if (lattice_spacing <= 0.0) {
    error->all(FLERR, "Pair style {} requires a lattice (e.g. 'lattice sc <spacing>'): its "
               "spacing sets the partial-volume and contact distances", force->pair_style);
  }
  const double lc = lattice_spacing;

  const int ntypes = atom->ntypes;
  // lowered by init_one() for each pair of types
  failure_screen_tension.assign(ntypes + 1, std::numeric_limits<double>::infinity());
  failure_screen_compression.assign(ntypes + 1, std::numeric_limits<double>::infinity());
  for (int i = 1; i <= ntypes; i++) {
    if (type_material[i] < 0)
      error->all(FLERR, "No material (pair_coeff {} {}) for atom type {}", i, i, i);
    const Material &m = materials[type_material[i]];
    if (m.horizon < lc)
      error->all(FLERR, "Pair style {}: horizon {} of atom type {} is smaller than the lattice "
                 "spacing {}: no bonds would form", force->pair_style, m.horizon, i, lc);
  }

  // cuts planes: LAMMPS's brick decomposition's cuts along the box's axes (comm->style 0 is
  // Comm::BRICK, which 29 Sep 2021 does not name)
  if (plane_cuts && (comm->style != 0 || domain->triclinic))
    error->all(FLERR, "Pair style {} cuts planes needs comm_style brick and an orthogonal box, "
               "got comm_style {} and a {} box", force->pair_style,
               comm->style != 0 ? "tiled" : "brick",
               domain->triclinic ? "triclinic" : "orthogonal");

  // kernel lattice: the sites of the particles' reference positions, which a periodic image
  // (a ghost's x0 is its original's) would not give
  if (lattice_kernel && (domain->xperiodic || domain->yperiodic || domain->zperiodic))
    error->all(FLERR, "Pair style {} kernel lattice needs shrink-wrapped or fixed boundaries "
               "(boundary s, f or m in each direction), not periodic ones", force->pair_style);

  // kernel lattice: every particle's reference position a site of the lattice (checked here for
  // all processes at once; PeriVisco::LatticeBonds places the sites of each one's particles)
  if (lattice_kernel) {
    double **x0 = atom->x0;
    const int nlocal = atom->nlocal;
    double lo_local[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, lo[3];
    for (int i = 0; i < nlocal; i++)
      for (int d = 0; d < 3; d++) lo_local[d] = MIN(lo_local[d], x0[i][d]);
    MPI_Allreduce(lo_local, lo, 3, MPI_DOUBLE, MPI_MIN, world);
    tagint off_local = MAXTAGINT, off;
    for (int i = 0; i < nlocal; i++)
      for (int d = 0; d < 3; d++) {
        std::int64_t cells;
        if (!PeriVisco::LatticeBonds::on_lattice(x0[i][d], lo[d], lc, cells))
          off_local = MIN(off_local, atom->tag[i]);
      }
    MPI_Allreduce(&off_local, &off, 1, MPI_LMP_TAGINT, MPI_MIN, world);
    if (off != MAXTAGINT)
      error->all(FLERR, "Pair style {} kernel lattice: the reference position of particle {} is "
                 "not a site of a simple cubic lattice of spacing {} (kernel fast takes any "
                 "particles)", force->pair_style, off, lc);
  }

  // no neighbor list: bonds are found through the family, and the short-range contact, which
  // acts below 1.35 lc, searches its own pairs (refresh_contact_pairs), applying the type and
  // group exclusions of neigh_modify
  if (neighbor->nex_mol > 0)
    error->all(FLERR, "Pair style {} applies neigh_modify exclude type and group to its contact, "
               "not exclude molecule", force->pair_style);

  // compute dilatation/atom of 4 Feb 2025 and later reads the pair style's theta through
  // extract(); the one of 29 Sep 2021 casts any pair style named peri/lps* to LAMMPS's
  // PairPeriLPS and would read another member of ours as the dilatation
  if (!PeriVisco::compute_dilatation_reads_extract() &&
      PeriVisco::find_compute_by_style(lmp, "^dilatation/atom$"))
    error->all(FLERR, "Pair style {}: compute dilatation/atom of this LAMMPS ({}) reads only "
               "LAMMPS's own peri styles; use LAMMPS 4 Feb 2025 or newer for it",
               force->pair_style, lmp->version);

  // the bond family: created on first init, found again after a restart or a re-init
  if (fix_family_id == nullptr) fix_family_id = utils::strdup(FAMILY_FIX_ID);
  Fix *existing = find_fix(lmp, fix_family_id);
  if (existing == nullptr) {
    modify->add_fix(fmt::format("{} all PERI_NEIGH/VISCO", fix_family_id));
    existing = find_fix(lmp, fix_family_id);
  }
  if (existing == nullptr || strcmp(existing->style, "PERI_NEIGH/VISCO") != 0)
    error->all(FLERR, "Pair style {}: fix {} is missing or not PERI_NEIGH/VISCO",
               force->pair_style, fix_family_id);
  if (PeriVisco::find_fix_by_style(lmp, "^PERI_NEIGH$"))
    error->all(FLERR, "Pair style {} cannot share the box with a LAMMPS peri pair style",
               force->pair_style);
  fix_family = static_cast<FixPeriNeighVisco *>(existing);
  fix_family->check_history_layout();
  split_history = history_splits();
  // the dashpots' work is a sum over every step: it costs a fifth of the time of an
  // all-viscoelastic body, so that (dissipation auto) it is tallied in the runs that can report
  // it, those with a compute pair (any: the 2021 compute pair does not say which pair style it
  // reads), like fix langevin's opt-in tally of its energy
  bool compute_pair = false;
  for (int k = 0; k < modify->ncompute; k++)
    if (strcmp(modify->compute[k]->style, "pair") == 0) compute_pair = true;
  tally_dissipation = viscoelastic_allowed &&
      (dissipation_setting == DISSIPATION_YES ||
       (dissipation_setting == DISSIPATION_AUTO && compute_pair));
  if (compute_pair && viscoelastic_allowed && comm->me == 0) {
    if (dissipation_setting == DISSIPATION_NO)
      error->warning(FLERR, "Pair style {} dissipation no: the dissipated energy (compute "
                     "pair, fourth value) is not tallied and stays at {}", force->pair_style,
                     energy_dissipated);
    else if (steps_untallied)
      error->warning(FLERR, "Pair style {}: the dissipated energy (compute pair, fourth value) "
                     "is tallied from step {} on, the first run with a compute pair (or use "
                     "dissipation yes)", force->pair_style, update->ntimestep);
  }

  relaxation_dt = -1.0;
  threads_wanted = use_threads ? MAX(comm->nthreads, 1) : 1;
  report_materials();
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  if (atom->nmax > nmax) {
    memory->destroy(theta);
    memory->destroy(particle_coef);
    memory->destroy(bond_end_coef);
    memory->destroy(dashpot_coef);
    memory->destroy(dashpot_sum);
    memory->destroy(deviatoric_energy_sum);
    memory->destroy(surface_pressure);
    nmax = atom->nmax;
    memory->create(theta, nmax, "pair:theta");
    memory->create(particle_coef, nmax, PARTICLE_COEFFICIENTS, "pair:particle_coef");
    memory->create(bond_end_coef, nmax, BOND_END_COEFFICIENTS, "pair:bond_end_coef");
    memory->create(dashpot_coef, nmax, DASHPOT_COEFFICIENTS, "pair:dashpot_coef");
    memory->create(dashpot_sum, nmax, DASHPOT_SUMS, "pair:dashpot_sum");
    memory->create(deviatoric_energy_sum, nmax, DEVIATORIC_ENERGY_SUMS,
                   "pair:deviatoric_energy_sum");
    memory->create(surface_pressure, nmax, "pair:surface_pressure");
  }

  // before the family exists (the setup of the first run), contact over the whole list
  if (!fix_family->family_built()) {
    refresh_contact_pairs(false);
    compute_contact_unbonded(0, atom->nlocal, 0, atom->nlocal + atom->nghost, nullptr, eflag);
    bond_cache_generation = contact_generation = -1;
    return;
  }
  // the bond lists' two-byte slots (BondList::Slot); the family's size is the same on every
  // process (the largest over them), known from its setup on
  if (update->setupflag && fix_family->max_bond_count() > BondList::SLOT_MAX)
    error->all(FLERR,
               "Pair style {}: a family of {} partners is more than the bond lists hold ({}): "
               "a smaller horizon in lattice spacings",
               force->pair_style, fix_family->max_bond_count(), BondList::SLOT_MAX);

  // the relaxation steps and folds before the bond lists (their history) are built
  update_relaxation_steps();
  bonds_lost += 0.5 * fix_family->check_partners();
  // the bond lists follow other atoms at the local or ghost indices (or periodic images), or
  // (on a reneighbouring) 1/32 of their bonds broken since they were built: a broken bond costs
  // a loop iteration until it leaves them; the contact pairs follow the bond lists and the
  // particles' motion
  const bool reneighboured = fix_family->neighbor_refreshes != lists_reneighbouring;
  lists_reneighbouring = fix_family->neighbor_refreshes;
  const size_t listed = pair_bonds.partner.size() + directed_bonds.partner.size();
  bool lists_rebuilt = false;
  // (where the lattice's passes took every bond on the last step, lists_idle, the broken ones
  // cost its loops nothing, nor those of the lists: they stay until the lists are built again
  // for an exchange or a sort; LAMMPS's cylinder of bench/ rebuilt 9 times for them in 1000
  // steps, 10 ms each)
  if (fix_family->atom_index_generation != bond_cache_generation ||
      (reneighboured && 32 * bonds_broken_in_lists > listed &&
       !(lists_idle && idle_lists_keep_broken_bonds))) {
    refresh_bond_cache();
    lists_rebuilt = true;
  } else if (fix_family->ghost_index_generation != ghost_cache_generation) {
    // the same local particles, other ghosts: the lists as they are, their ghost partners
    // renumbered (the contact pairs searched again: they hold ghosts too)
    if (!renumbering_enabled || !renumber_ghost_partners()) refresh_bond_cache();
    lists_rebuilt = true;
  }
  // every process searches on the same steps: a bond with a ghost end that broke since the
  // last search takes its contact in the bond loop of the process that lists it until the
  // search hands it to the contact pairs, whose search may give the pair to the other process
  // (refresh_contact_pairs, hand_broken_bonds_to_contact); so it is counted once only where
  // both search together
  int search = lists_rebuilt || contact_refresh_every_step || !contact_pairs_current();
  MPI_Allreduce(MPI_IN_PLACE, &search, 1, MPI_INT, MPI_LOR, world);
  if (search) refresh_contact_pairs(true);
  if (update->setupflag) check_densities();
  const bool ev = eflag || vflag_either;
  const bool visco = fix_family->history_per_bond > 0 || fix_family->history_per_atom > 0;
  // the global energy alone from the bond loop's force states (PeriVisco::
  // bond_energy_from_force), where every bond is in the pair list, no tally compute takes the
  // bonds' energies one by one, and the bonds have no history or the split one folded into
  // their extensions (the general series advances its halves in the bond loop), and without
  // the surface correction (its family terms are not LPS's)
  const bool history_folded =
      pair_history.empty() || (split_history && pair_history_split && fold_back_extension);
  energy_from_forces = eflag_global && !eflag_atom && history_folded &&
      directed_bonds.partner.empty() && num_tally_compute == 0 && surface == SURFACE_NONE;
  // threads (the /omp styles) on the steps without energy or virial, and on those that tally
  // only the global ones (LAMMPS 4 Jul 2026 tallies them on every step of a run with a fix
  // that follows a variable): each thread sums its own share of them and of the dilatation
  // pass's energy sums; per-atom tallies and tally computes are serial, and so is the general
  // Prony series with the surface correction, which took 1.34x one thread's time on 2 threads
  // (the cylinder, 300 steps; not traced)
  const bool general_series_corrected =
      surface != SURFACE_NONE && !pair_history.empty() && !pair_history_split;
  const bool tallies_threaded =
      !eflag_atom && !vflag_atom && num_tally_compute == 0 && !general_series_corrected;
  // else the pair list's deviatoric energy from per-particle sums (deviatoric_energy), but
  // for the general series, whose halves' history advances in the bond loop
  energy_from_sums =
      eflag_either && !energy_from_forces && (pair_history.empty() || pair_history_split);
  // kernel lattice: the pair list's elastic bonds in lattice order (PeriVisco::LatticeBonds)
  // without the surface correction, on the steps without energy or virial or with the global
  // ones alone (from the force states, or from the dilatation pass's sums, which the lattice
  // adds to), on one thread (the lattice's passes on one take less time than the pair list's
  // on two); the others take the whole pair list
  // (a process whose lattice holds no bond, a viscoelastic scene's, takes the list: the same)
  // and its bonds with the split history, but on the steps that tally the dashpots' work (the
  // pair list's loops take them there); the global energy of the folded ones from the force
  // states, of the others from the dilatation pass's sums
  const bool lattice_allowed = lattice_kernel && surface == SURFACE_NONE &&
      directed_bonds.partner.empty() &&
      (!ev || (!eflag_atom && !vflag_atom && num_tally_compute == 0 &&
               (!eflag_global || energy_from_forces || energy_from_sums)));
  lattice_history_step = lattice_allowed && lattice_history && split_history &&
      fold_back_extension == !lattice_history_back && !tally_dissipation &&
      (!eflag_global || (lattice_history_back ? energy_from_sums : energy_from_forces)) &&
      lattice_bonds.has_history_bonds();
  lattice_step = lattice_allowed && (lattice_bonds.has_bonds() || lattice_history_step);
  // the copy of the history that this step's passes take brought up to date
  if (lattice_history_step && lattice_history_behind) lattice_history_from_list();
  if (!lattice_history_step && list_history_behind) lattice_history_to_list();
  pair_list_end = lattice_history_step ? pair_bonds.start.data()
      : lattice_step                   ? pair_elastic_first.data()
                                       : pair_bonds.start.data() + 1;
  lists_idle = lattice_history_step || (lattice_step && !pair_list_history);
  const int threads = (threads_wanted > 1 && !generic_kernel && !lattice_step &&
                       (!ev || tallies_threaded)) ? threads_wanted : 1;
  partition_threads(threads);
  if (energy_from_forces && !weight_r0_sq_current) sum_weight_r0_sq();
  compute_dilatation(threads);
  PeriVisco::forward_comm(lmp, this);
  // after the dilatation pass: the bound needs 1 / m of both ends
  if (update->setupflag && update->dt != dt_reported) report_stable_timestep();

  if (energy_from_forces) {
    // the particles' family terms with the bonds intact before the force pass, which may
    // break some (its sum w e t takes their halves before they break), and the volumetric
    // Prony terms' W_vol - p theta / 2 (volumetric_energy_term)
    const double *wvolume = fix_family->wvolume;
    const int *type = atom->type;
    const bool back = !dashpot_weight_r0_sq.empty();
    for (int i = 0; i < atom->nlocal; i++) {
      const double fold = history_fold.empty() ? 0.0 : history_fold[type[i]];
      eng_vdwl += family_energy_term(bond_end_coef[i][SHEAR_TERM], particle_coef[i][THETA3],
                                     particle_coef[i][THETA3_BACK], fold, wvolume[i],
                                     weight_r0_sq[i], back ? dashpot_weight_r0_sq[i] : 0.0);
      const Material &m = materials[type_material[type[i]]];
      if (m.volumetric_prony.empty()) continue;
      const double *h = fix_family->atom_history[i];
      for (size_t k = 0; k < m.volumetric_prony.size(); k++)
        eng_vdwl += volumetric_energy_term(m.volumetric_prony[k].fraction * m.bulk, h[1 + k],
                                           theta[i]);
    }
  }
  compute_pair_forces(threads, eflag);
  // the other copy of the history is now behind the one the passes moved
  if (lattice_history) {
    if (lattice_history_step) list_history_behind = true;
    else lattice_history_behind = true;
  }
  // the energy from the forces has no per-particle part there (compute(): the family terms;
  // the list from both ends is empty then)
  directed_bond_steps(visco, eflag && !energy_from_forces);
  if (visco) {
    if (history_advances && !tally_dissipation) steps_untallied = true;
    fix_family->history_step = update->ntimestep;
  }
  check_finite();

  pvector[0] = bonds_broken_tension;
  pvector[1] = bonds_broken_compression;
  pvector[2] = bonds_lost;
  pvector[3] = energy_dissipated;
}

/* ---------------------------------------------------------------------- */

int PairPeriLPSVisco::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                        int * /*pbc*/)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    for (int k = 0; k < PARTICLE_COEFFICIENTS; k++) buf[m++] = particle_coef[j][k];
    for (int k = 0; k < BOND_END_COEFFICIENTS; k++) buf[m++] = bond_end_coef[j][k];
    if (surface) buf[m++] = surface_pressure[j];
  }
  return m;
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  const int last = first + n;
  for (int i = first; i < last; i++) {
    for (int k = 0; k < PARTICLE_COEFFICIENTS; k++) particle_coef[i][k] = buf[m++];
    for (int k = 0; k < BOND_END_COEFFICIENTS; k++) bond_end_coef[i][k] = buf[m++];
    if (surface) surface_pressure[i] = buf[m++];
  }
}

/* ----------------------------------------------------------------------
   restart: materials are written as the keyword text they were read from, so that the
   same parser reads them back
------------------------------------------------------------------------- */

static std::string material_to_keywords(const Material &m)
{
  // a PMB material's shear modulus follows from its bulk modulus
  std::string s = m.law == LAW_PMB
      ? fmt::format("law pmb bulk {:.17g} horizon {:.17g}", m.bulk, m.horizon)
      : fmt::format("bulk {:.17g} shear {:.17g} horizon {:.17g}", m.bulk, m.shear, m.horizon);
  if (m.density > 0.0) s += fmt::format(" density {:.17g}", m.density);
  if (m.critical_stretch_tension > 0.0) s += fmt::format(" s0t {:.17g}", m.critical_stretch_tension);
  if (m.critical_stretch_compression > 0.0)
    s += fmt::format(" s0c {:.17g}", m.critical_stretch_compression);
  for (const auto &t : m.deviatoric_prony) s += fmt::format(" prony {:.17g} {:.17g}", t.fraction, t.tau);
  for (const auto &t : m.volumetric_prony)
    s += fmt::format(" prony_bulk {:.17g} {:.17g}", t.fraction, t.tau);
  if (m.wlf.active)
    s += fmt::format(" wlf {:.17g} {:.17g} {:.17g} {:.17g}", m.wlf.c1, m.wlf.c2, m.wlf.t_ref,
                     m.wlf.temperature);
  return s;
}

/* ----------------------------------------------------------------------
   this process's running totals, which the bond family writes into restart files (summed
   over the processes) and gives back to rank 0 when it reads one
------------------------------------------------------------------------- */

void PairPeriLPSVisco::restart_totals(double *totals) const
{
  totals[0] = bonds_broken_tension;
  totals[1] = bonds_broken_compression;
  totals[2] = bonds_lost;
  totals[3] = energy_dissipated;
}

void PairPeriLPSVisco::set_restart_totals(const double *totals)
{
  bonds_broken_tension = totals[0];
  bonds_broken_compression = totals[1];
  bonds_lost = totals[2];
  energy_dissipated = totals[3];
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::write_restart(FILE *fp)
{
  std::ostringstream out;
  out << fmt::format("{:.17g}", lattice_spacing) << "\n" << materials.size() << "\n";
  for (const auto &m : materials) out << m.name << "\n" << material_to_keywords(m) << "\n";
  for (int i = 1; i <= atom->ntypes; i++) {
    out << type_material[i];
    for (int j = i + 1; j <= atom->ntypes; j++)
      out << " " << interface_mode[i][j] << " " << fmt::format("{:.17g} {:.17g}",
                                                               interface_s0t[i][j], interface_s0c[i][j]);
    out << "\n";
  }
  // after the types: read back by files of this version, absent from older ones
  out << "kernel " << (generic_kernel ? "generic" : lattice_kernel ? "lattice" : "fast") << "\n";
  const char *setting[] = {"auto", "yes", "no"};
  out << "dissipation " << setting[dissipation_setting] << "\n";
  out << "surface " << (surface == SURFACE_PALS_THETA ? "pals-theta" : "none") << "\n";
  out << "cuts " << (plane_cuts ? "planes" : "lammps") << "\n";
  const std::string text = out.str();
  const int length = (int) text.size();
  fwrite(&length, sizeof(int), 1, fp);
  fwrite(text.data(), 1, length, fp);
}

void PairPeriLPSVisco::read_restart(FILE *fp)
{
  allocate();
  int length = 0;
  if (comm->me == 0) utils::sfread(FLERR, &length, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&length, 1, MPI_INT, 0, world);
  std::string text(length, ' ');
  if (comm->me == 0) utils::sfread(FLERR, &text[0], 1, length, fp, nullptr, error);
  MPI_Bcast(&text[0], length, MPI_CHAR, 0, world);

  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  lattice_spacing = std::stod(line);
  std::getline(in, line);
  const size_t count = std::stoul(line);
  materials.clear();
  for (size_t k = 0; k < count; k++) {
    Material m;
    std::getline(in, m.name);
    std::getline(in, line);
    std::istringstream words(line);
    std::vector<std::string> w;
    std::string word;
    while (words >> word) w.push_back(word);
    std::string message;
    if (!parse_material_keywords(w, m, message) || !finalize_material(m, message))
      error->all(FLERR, "Corrupt restart file: material '{}': {}", m.name, message);
    materials.push_back(m);
  }
  for (int i = 1; i <= atom->ntypes; i++) {
    in >> type_material[i];
    if (type_material[i] >= 0) setflag[i][i] = 1;
    for (int j = i + 1; j <= atom->ntypes; j++)
      in >> interface_mode[i][j] >> interface_s0t[i][j] >> interface_s0c[i][j];
  }
  std::string word, kernel;
  if (in >> word >> kernel && word == "kernel") {
    generic_kernel = kernel == "generic";
    lattice_kernel = kernel == "lattice";
  }
  std::string tally;
  if (in >> word >> tally && word == "dissipation")
    dissipation_setting = tally == "auto" ? DISSIPATION_AUTO
        : tally == "yes"                  ? DISSIPATION_YES
                                          : DISSIPATION_NO;
  std::string correction;
  if (in >> word >> correction && word == "surface")
    surface = correction == "pals-theta" ? SURFACE_PALS_THETA : SURFACE_NONE;
  std::string cuts;
  if (in >> word >> cuts && word == "cuts") plane_cuts = cuts == "planes";
}

/* ---------------------------------------------------------------------- */

double PairPeriLPSVisco::memory_usage()
{
  // theta, particle_coef, bond_end_coef, dashpot_coef, dashpot_sum, deviatoric_energy_sum
  double bytes = (2.0 + PARTICLE_COEFFICIENTS + BOND_END_COEFFICIENTS + DASHPOT_COEFFICIENTS +
                  DASHPOT_SUMS + DEVIATORIC_ENERGY_SUMS) * nmax * sizeof(double);
  bytes += (surface_sums.capacity() + surface_weight_r0_sq.capacity()) * sizeof(double);
  for (const auto &v : thread_force) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_theta) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_dashpot_sum) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_surface_sums) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_energy_sums) bytes += v.capacity() * sizeof(double);
  for (const auto &t : thread_tallies)
    bytes += (t.force_before.capacity() + t.beyond_before.capacity()) * sizeof(double);
  bytes += force_before.capacity() * sizeof(double);
  bytes += lattice_bonds.memory_usage() + pair_elastic_first.capacity() * sizeof(int);
  bytes += lattice_history_places.capacity() * sizeof(long);
  bytes += (pair_history.capacity() + dashpot_weight_r0_sq.capacity() + weight_r0_sq.capacity()) *
          sizeof(double) +
      (history_first.capacity() + history_partner_slot.capacity() + contact_start.capacity() +
       contact_partner.capacity() + contact_mark.capacity()) * sizeof(int) +
      contact_reference_x.capacity() * sizeof(double) +
      contact_found.capacity() * sizeof(std::pair<int, int>) + contact_search.memory_usage() +
      contact_fast.capacity() * sizeof(int) + contact_fast_x.capacity() * sizeof(double) +
      contact_fast_search.memory_usage();
  for (const BondList *l : {&pair_bonds, &directed_bonds})
    bytes += (l->start.capacity() + l->partner.capacity() + l->slot.capacity()) * sizeof(int) +
        (l->length0.capacity() + l->weight.capacity() + l->weight_partner.capacity() +
         l->length.capacity() + l->extension.capacity() + l->inverse_length.capacity() +
         l->factor.capacity() + l->factor_partner.capacity()) *
            sizeof(double);
  return bytes;
}

/* ---------------------------------------------------------------------- */

void *PairPeriLPSVisco::extract(const char *name, int &dim)
{
  dim = 2;
  if (strcmp(name, "horizon") == 0) return (void *) horizon_pair;
  dim = 1;
  if (strcmp(name, "theta") == 0) return (void *) theta;
  return nullptr;
}
