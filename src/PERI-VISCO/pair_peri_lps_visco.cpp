/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   Ordinary state-based peridynamics (LPS) with one material per atom type, Prony-series
   viscoelasticity and tensile/compressive bond failure. References:
     Silling, Epton, Weckner, Xu, Askari, J. Elasticity 88 (2007) 151  (LPS)
     Mitchell, SAND2011-8064 (2011)                                     (viscoelastic states)
     Wu, Wang, Huang, Xu, Compos. Struct. 230 (2019) 111722             (laminated glass)
     Parks, Lehoucq, Plimpton, Silling, Comput. Phys. Commun. 179 (2008) 777  (PD in LAMMPS)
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
#include "math_const.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "peri_visco_compat.h"
#include "tokenizer.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#if defined(_OPENMP)
#include <omp.h>
#endif

using namespace LAMMPS_NS;
using namespace PeriVisco;

static const char FAMILY_FIX_ID[] = "PERI_NEIGH_VISCO";
// bonds per particle taken at a time by the SIMD loops of the dilatation and force passes
// (stack buffers)
static constexpr int TERM_CHUNK = 64;

// The SIMD loops below are compiled three times where the compiler can pick at run time (GCC
// on x86-64 Linux, an ifunc): for AVX-512 (eight bonds at a time), AVX2 (four, gathers) and
// the baseline (SSE2, two). No FMA in any (-ffp-contract=off: GCC would contract with
// AVX-512F), so all give the same bits: IEEE add, multiply, divide and square root are exact
// roundings, and the loops reorder no sums (but for the partial sums of the dashpots' work, a
// tally that moves nothing, whose last digits depend on the ISA).
#if defined(__GNUC__) && !defined(__clang__) && !defined(__INTEL_COMPILER) && \
    defined(__x86_64__) && defined(__linux__)
#define PERI_VISCO_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define PERI_VISCO_SIMD_CLONES
#endif
// a loop body compiled into each of those clones, for its ISA
#if defined(__GNUC__)
#define PERI_VISCO_INLINE_BODY inline __attribute__((always_inline))
#else
#define PERI_VISCO_INLINE_BODY inline
#endif

/* ----------------------------------------------------------------------
   the dilatation pass's arithmetic for 'count' pair bonds of one particle: deformed length r
   from its square, the extension e = r - r0 and 1 / r (kept for the force pass: storing them
   costs less than a second square root and division there, measured), and the bond's term
   r0 e of theta (without the weight). Returns 1 where an intact bond may break this step
   (e beyond the particle type's smallest thresholds 'screen_tension' r0, -'screen_compression'
   r0) or a bond is pressed into contact (r < contact_max and r < 0.9 r0): only then does the
   force pass need the failure and contact tests (TensionCompressionFailure::check, the bond
   loop's contact) for this particle.
   HISTORY: bonds with the split history (PeriVisco::bond_force_state), whose back extension
   eb advances here, where e is formed: eb = RelaxationStep::advance(e_old, e, eb) with the
   step 'step' (relaxed = beta = 0 holds eb: a second force call on the same step). The
   bond's e_old is the extension the list kept from the last pass, which for these bonds is
   e - fold eb: where both ends have g = fold b (the same G_1 / G) the force state is then that
   of an elastic bond, r0 (A_i + A_j) + (b_i + b_j) e (fold = 0: e itself, the bond loop takes
   eb). So a bond's history is one value, eb. With TALLY, each bond's X and Y of
   PeriVisco::dashpot_work go to dashpot_x / dashpot_y (the chunk's, for dilatation_pairs to
   sum to the partners), and their sums with the weights w_i (PeriVisco::add_dashpot) are
   added to dashpot_sum_i.
------------------------------------------------------------------------- */

struct SplitHistoryChunk {
  RelaxationStep step;
  double fold;
  double *back_extension, *dashpot_x, *dashpot_y;
  double *dashpot_sum_i;
};

template <bool HISTORY, bool TALLY>
static PERI_VISCO_INLINE_BODY int lengths_and_terms_body(
    int count, const double *_noalias squared_length, const double *_noalias length0,
    const double *_noalias weight, double screen_tension, double screen_compression,
    double contact_max, double *_noalias extension, double *_noalias inverse_length,
    double *_noalias term, SplitHistoryChunk split)
{
  double *_noalias back_extension = split.back_extension;
  double *_noalias dashpot_x = split.dashpot_x;
  double *_noalias dashpot_y = split.dashpot_y;
  int near_limit = 0;
  for (int k = 0; k < count; k++) {
    const double r = sqrt(squared_length[k]);
    const double bond0 = length0[k];
    const double e = bond_extension(r, bond0);
    if (HISTORY) {
      const double eb_old = back_extension[k];
      const double e_old = extension[k] + split.fold * eb_old;
      const double eb = split.step.advance(e_old, e, eb_old);
      back_extension[k] = eb;
      extension[k] = e - split.fold * eb;
      if (TALLY) {
        dashpot_x[k] = (e_old - eb_old) + (e - eb);
        dashpot_y[k] = eb - eb_old;
      }
    } else {
      extension[k] = e;
    }
    // the force pass multiplies by it: a division there would sit on its critical path
    inverse_length[k] = inverse_or_zero(r);
    term[k] = bond0 * e;
    // a broken bond has no weight (an intact one omega beta V_j > 0): the weights, which the
    // pass reads anyway, instead of the slots (4 bytes per bond less)
    const bool may_break = (weight[k] > 0.0) &
        ((e > screen_tension * bond0) | (e < -(screen_compression * bond0)));
    const bool touching = (r < contact_max) & (r < 0.9 * bond0);
    near_limit |= (int) (may_break | touching);
  }
  if (TALLY) {
    // the sums of PeriVisco::add_dashpot in SIMD partial sums: a serial sum would wait on
    // each add's latency
    double xy = 0.0, r0y = 0.0, r0x = 0.0;
#if defined(_OPENMP)
#pragma omp simd reduction(+ : xy, r0y, r0x)
#endif
    for (int k = 0; k < count; k++) {
      const double w = weight[k], bond0 = length0[k], x = dashpot_x[k], y = dashpot_y[k];
      xy += w * (x * y);
      r0y += w * (bond0 * y);
      r0x += w * (bond0 * x);
    }
    double *sum = split.dashpot_sum_i;
    sum[SUM_XY] += xy;
    sum[SUM_R0_Y] += r0y;
    sum[SUM_R0_X] += r0x;
  }
  return near_limit;
}

#define LENGTHS_AND_TERMS_ARGUMENTS                                                              \
  int count, const double *_noalias squared_length, const double *_noalias length0,             \
      const double *_noalias weight, double screen_tension, double screen_compression,          \
      double contact_max, double *_noalias extension, double *_noalias inverse_length,          \
      double *_noalias term, SplitHistoryChunk split
#define LENGTHS_AND_TERMS_CALL                                                                   \
  (count, squared_length, length0, weight, screen_tension, screen_compression, contact_max,      \
   extension, inverse_length, term, split)
PERI_VISCO_SIMD_CLONES static int lengths_and_terms(LENGTHS_AND_TERMS_ARGUMENTS)
{
  return lengths_and_terms_body<false, false> LENGTHS_AND_TERMS_CALL;
}
PERI_VISCO_SIMD_CLONES static int lengths_and_terms_history(LENGTHS_AND_TERMS_ARGUMENTS)
{
  return lengths_and_terms_body<true, false> LENGTHS_AND_TERMS_CALL;
}
PERI_VISCO_SIMD_CLONES static int lengths_and_terms_history_tallied(LENGTHS_AND_TERMS_ARGUMENTS)
{
  return lengths_and_terms_body<true, true> LENGTHS_AND_TERMS_CALL;
}
#undef LENGTHS_AND_TERMS_ARGUMENTS
#undef LENGTHS_AND_TERMS_CALL

/* ----------------------------------------------------------------------
   the dilatation pass's terms of 'count' bonds of one particle i to their partners j (local,
   of this share: dilatation and dashpot; local beyond it: the _other arrays; ghosts: their
   owner's), with the dashpots' sums of the first 'tallied'; returns i's own sum of w_i term
   continued from 'sum' (in bond order, over the chunks).
   A function of its own so that the weights' pointers are restrict parameters: the partner's
   weights may be the bond's own (one volume), and GCC drops the restrict of a local pointer
   chosen by a condition, the loop then waiting on each store (1.27x the time, measured)
------------------------------------------------------------------------- */

struct PartnerTerms {
  const int *partner;
  const double *weight, *weight_partner, *length0, *term, *dashpot_x, *dashpot_y;
  // ENERGY: the bonds' e and d = e - eb (the first 'with_history'), for the partners' sums
  // of PeriVisco::DeviatoricEnergySum (serial steps: every local partner is of this share)
  const double *bond_e, *bond_d;
  int with_history;
  double *energy;
};

template <bool ENERGY>
static PERI_VISCO_INLINE_BODY double partner_terms(const PartnerTerms &t, int count, int tallied,
                                                   int ihi, int nlocal, double sum,
                                                   double *_noalias dilatation,
                                                   double *_noalias dilatation_other,
                                                   double *_noalias dashpot,
                                                   double *_noalias dashpot_other)
{
  const int *_noalias partner_index = t.partner;
  const double *_noalias weight = t.weight;
  const double *_noalias weight_partner = t.weight_partner;
  const double *_noalias length0 = t.length0;
  const double *_noalias term = t.term;
  const double *_noalias dashpot_x = t.dashpot_x;
  const double *_noalias dashpot_y = t.dashpot_y;
  for (int k = 0; k < count; k++) {
    const int j = partner_index[k];
    sum += weight[k] * term[k];
    // j > i: a later particle, of this share or beyond it
    if (j < ihi) {
      dilatation[j] += weight_partner[k] * term[k];
      if (k < tallied)
        add_dashpot(dashpot + DASHPOT_SUMS * j, weight_partner[k], length0[k], dashpot_x[k],
                    dashpot_y[k]);
      if (ENERGY) {
        double *_noalias energy_j = t.energy + DEVIATORIC_ENERGY_SUMS * j;
        const double e = t.bond_e[k];
        energy_j[ENERGY_E_E] += weight_partner[k] * (e * e);
        if (k < t.with_history) {
          const double d = t.bond_d[k];
          energy_j[ENERGY_D_D] += weight_partner[k] * (d * d);
          energy_j[ENERGY_R0_D] += weight_partner[k] * (length0[k] * d);
        }
      }
    } else if (j < nlocal) {
      dilatation_other[j] += weight_partner[k] * term[k];
      if (k < tallied)
        add_dashpot(dashpot_other + DASHPOT_SUMS * j, weight_partner[k], length0[k],
                    dashpot_x[k], dashpot_y[k]);
    }
  }
  return sum;
}

// the calling thread's number in a parallel region of the /omp styles, 0 without OpenMP
static inline int thread_number()
{
#if defined(_OPENMP)
  return omp_get_thread_num();
#else
  return 0;
#endif
}

/* ---------------------------------------------------------------------- */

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
  bond_cache_generation = contact_generation = lists_reneighbouring = -1;
  bonds_broken_in_lists = 0;
  broken_bonds_unhanded = false;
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
  weight_r0_sq_current = false;
  split_history = false;
  history_advances = false;
  fold_back_extension = false;
  dissipation_setting = DISSIPATION_AUTO;
  tally_dissipation = steps_untallied = false;
  generic_kernel = false;
  nmax = 0;

  bonds_broken_tension = bonds_broken_compression = bonds_lost = energy_dissipated = 0.0;
  nextra = 4;
  pvector = new double[nextra];
  for (int i = 0; i < nextra; i++) pvector[i] = 0.0;

  // what a bond needs of each ghost: particle_coef and bond_end_coef but its padding
  comm_forward = PARTICLE_COEFFICIENTS + BACK_TERM + 1;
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
  // pair_style peri/lps-visco [horizon delta] [kernel fast|generic] [dissipation auto|yes|no]:
  // the horizon of materials that do not give one; the loop elastic bonds take (generic: the
  // general one, for checking); whether the dashpots' work is tallied (compute pair, [4])
  default_horizon = 0.0;
  generic_kernel = false;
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
      generic_kernel = one_of(iarg, "fast", "generic");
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

/* ----------------------------------------------------------------------
   pair_coeff I J <material keywords>       material of types I..J (and bonds among them)
   pair_coeff I J none                      no bonds between types I and J (I != J)
   pair_coeff I J bonded [s0t x] [s0c y] [unbreakable]   bonds across an interface
   pair_coeff * * <file> <material per type>
------------------------------------------------------------------------- */

static bool is_material_keyword(const std::string &w)
{
  static const char *keys[] = {"density", "bulk",   "shear",   "youngs",      "E",
                               "poisson", "nu",     "horizon", "s0t",         "sigma_t",
                               "G0",      "s0c",    "sigma_c", "unbreakable", "lambda",
                               "tau",     "prony",  "prony_bulk", "wlf"};
  for (const char *k : keys)
    if (w == k) return true;
  return false;
}

void PairPeriLPSVisco::coeff(int narg, char **arg)
{
  if (narg < 3) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J <material>");
  if (!allocated) allocate();

  const int ntypes = atom->ntypes;
  if (strcmp(arg[0], "*") == 0 && strcmp(arg[1], "*") == 0 && !is_material_keyword(arg[2]) &&
      strcmp(arg[2], "none") != 0 && strcmp(arg[2], "bonded") != 0) {
    read_material_file_coeff(narg, arg);
    return;
  }

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, ntypes, jlo, jhi, error);

  if (strcmp(arg[2], "none") == 0 || strcmp(arg[2], "bonded") == 0) {
    const bool none = strcmp(arg[2], "none") == 0;
    double s0t = 0.0, s0c = 0.0;
    int iarg = 3;
    while (iarg < narg) {
      if (none) error->all(FLERR, "pair_coeff {} {} none: unexpected argument '{}'", arg[0], arg[1], arg[iarg]);
      if (strcmp(arg[iarg], "unbreakable") == 0) {
        s0t = s0c = -1.0;
        iarg += 1;
      } else if (strcmp(arg[iarg], "s0t") == 0 || strcmp(arg[iarg], "s0c") == 0) {
        if (iarg + 1 >= narg) error->all(FLERR, "pair_coeff bonded: '{}' needs a value", arg[iarg]);
        double v = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (v <= 0.0) error->all(FLERR, "pair_coeff bonded: '{}' must be > 0, got {}", arg[iarg], v);
        (arg[iarg][2] == 't' ? s0t : s0c) = v;
        iarg += 2;
      } else {
        error->all(FLERR, "pair_coeff {} {} bonded: unknown keyword '{}'", arg[0], arg[1], arg[iarg]);
      }
    }
    int count = 0;
    for (int i = ilo; i <= ihi; i++)
      for (int j = MAX(jlo, i); j <= jhi; j++) {
        if (i == j) continue;
        interface_mode[i][j] = none ? NONE : BONDED;
        interface_s0t[i][j] = s0t;
        interface_s0c[i][j] = s0c;
        count++;
      }
    if (count == 0)
      error->all(FLERR, "pair_coeff {} {} {}: needs two different atom types", arg[0], arg[1], arg[2]);
    return;
  }

  Material m;
  m.name = fmt::format("pair_coeff {} {}", arg[0], arg[1]);
  parse_material_arguments(narg, arg, 2, m);
  materials.push_back(m);
  const int index = (int) materials.size() - 1;

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      if (i == j) {
        set_material(i, index);
        count++;
      } else if (i >= jlo && i <= jhi && j >= ilo && j <= ihi) {
        // both types get this material here: bonds between them are bonds of the material
        interface_mode[i][j] = SAME;
        count++;
      }
    }
  if (count == 0)
    error->all(FLERR, "pair_coeff {} {}: a material is given for I = J; use 'none' or 'bonded' "
               "for an interface between two types", arg[0], arg[1]);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::parse_material_arguments(int narg, char **arg, int first, Material &m)
{
  std::vector<std::string> words(arg + first, arg + narg);
  std::string message;
  if (!parse_material_keywords(words, m, message))
    error->all(FLERR, "pair_coeff {} {}: {}", arg[0], arg[1], message);
  if (m.horizon == 0.0) m.horizon = default_horizon;
  if (!finalize_material(m, message))
    error->all(FLERR, "pair_coeff {} {}: {}", arg[0], arg[1], message);
  if (!viscoelastic_allowed && m.is_viscoelastic())
    error->all(FLERR, "pair_coeff {} {}: pair style {} is elastic; use peri/lps-visco for Prony "
               "terms", arg[0], arg[1], force->pair_style);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::read_material_file_coeff(int narg, char **arg)
{
  const int ntypes = atom->ntypes;
  if (narg != 3 + ntypes)
    error->all(FLERR, "pair_coeff * * {}: expected {} material names (one per atom type), got {}",
               arg[2], ntypes, narg - 3);

  // rank 0 reads the file (also from LAMMPS_POTENTIALS), every rank parses the same text
  std::string text;
  int length = 0;
  if (comm->me == 0) {
    FILE *fp = open_material_file(arg[2]);
    if (fp == nullptr) {
      length = -1;
    } else {
      char buffer[4096];
      size_t got;
      while ((got = fread(buffer, 1, sizeof(buffer), fp)) > 0) text.append(buffer, got);
      fclose(fp);
      length = (int) text.size();
    }
  }
  MPI_Bcast(&length, 1, MPI_INT, 0, world);
  if (length < 0) error->all(FLERR, "Cannot open material file {}: {}", arg[2], utils::getsyserror());
  text.resize(length);
  MPI_Bcast(&text[0], length, MPI_CHAR, 0, world);

  std::vector<Material> filemat;
  std::string message;
  if (!read_material_file(text, arg[2], filemat, message))
    error->all(FLERR, "Material file error: {}", message);

  std::vector<int> type_index(ntypes + 1, -1);
  for (int i = 1; i <= ntypes; i++) {
    const char *name = arg[2 + i];
    int found = -1;
    for (size_t k = 0; k < filemat.size(); k++)
      if (filemat[k].name == name) found = (int) k;
    if (found < 0)
      error->all(FLERR, "pair_coeff * * {}: material '{}' for atom type {} is not in the file",
                 arg[2], name, i);
    if (!viscoelastic_allowed && filemat[found].is_viscoelastic())
      error->all(FLERR, "pair_coeff * * {}: material '{}' is viscoelastic; pair style {} is "
                 "elastic, use peri/lps-visco", arg[2], name, force->pair_style);
    // one entry per material used, shared by the types that use it
    int index = -1;
    for (size_t k = 0; k < materials.size(); k++)
      if (materials[k].name == name) index = (int) k;
    if (index < 0) {
      Material m = filemat[found];
      if (m.horizon == 0.0) m.horizon = default_horizon;
      if (!finalize_material(m, message))
        error->all(FLERR, "pair_coeff * * {}: material '{}': {}{}", arg[2], name, message,
                   m.horizon > 0.0 ? "" : " (give it in the file or as 'pair_style " +
                   std::string(force->pair_style) + " horizon <delta>')");
      materials.push_back(m);
      index = (int) materials.size() - 1;
    }
    set_material(i, index);
    type_index[i] = index;
  }
  // types of one material are bonded to each other; different materials are not (the paper's
  // glass/PVB interface is carried by fix peri/adhesion): change with 'pair_coeff I J bonded'
  for (int i = 1; i <= ntypes; i++)
    for (int j = i + 1; j <= ntypes; j++)
      interface_mode[i][j] = (type_index[i] == type_index[j]) ? SAME : NONE;
}

/* ----------------------------------------------------------------------
   a material file as given, else in each folder of $LAMMPS_POTENTIALS, else this package's
   potentials folder, else wherever LAMMPS's own potential search finds it (Debian's LAMMPS
   patches that search to /usr/share/lammps/potentials and ignores $LAMMPS_POTENTIALS)
------------------------------------------------------------------------- */

FILE *PairPeriLPSVisco::open_material_file(const std::string &name)
{
  std::vector<std::string> candidates = {name};
  if (!name.empty() && name[0] != '/') {
    const char *env = getenv("LAMMPS_POTENTIALS");
    if (env) {
      for (const auto &dir : Tokenizer(env, ":").as_vector())
        candidates.push_back(PeriVisco::path_join(dir, name));
    }
#ifdef PERI_VISCO_POTENTIALS_DIR
    candidates.push_back(PeriVisco::path_join(PERI_VISCO_POTENTIALS_DIR, name));
#endif
  }
  for (const auto &path : candidates)
    if (PeriVisco::file_is_readable(path)) return fopen(path.c_str(), "r");
  return utils::open_potential(name, lmp, nullptr);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::set_material(int itype, int index)
{
  type_material[itype] = index;
  setflag[itype][itype] = 1;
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

void PairPeriLPSVisco::report_materials()
{
  if (comm->me != 0) return;
  std::string msg = fmt::format("{} materials (SI units):\n", force->pair_style);
  for (int i = 1; i <= atom->ntypes; i++) {
    const Material &m = materials[type_material[i]];
    msg += fmt::format("  type {} '{}': K {:.6g} G {:.6g} E {:.6g} nu {:.4g} horizon {:.6g} "
                       "s0t {} s0c {}", i, m.name, m.bulk, m.shear, m.youngs(), m.poisson(),
                       m.horizon,
                       m.critical_stretch_tension > 0.0 ? fmt::format("{:.6g}", m.critical_stretch_tension) : "none",
                       m.critical_stretch_compression > 0.0 ? fmt::format("{:.6g}", m.critical_stretch_compression) : "none");
    for (const auto &t : m.deviatoric_prony)
      msg += fmt::format(" prony {:.6g} {:.6g}", t.fraction, t.tau * m.wlf.shift_factor());
    for (const auto &t : m.volumetric_prony)
      msg += fmt::format(" prony_bulk {:.6g} {:.6g}", t.fraction, t.tau * m.wlf.shift_factor());
    msg += "\n";
  }
  utils::logmesg(lmp, msg);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::update_relaxation_steps()
{
  if (update->dt == relaxation_dt) return;
  relaxation_dt = update->dt;
  deviatoric_step.assign(materials.size(), {});
  volumetric_step.assign(materials.size(), {});
  for (size_t k = 0; k < materials.size(); k++) {
    const Material &m = materials[k];
    const double shift = m.wlf.shift_factor();
    for (const auto &t : m.deviatoric_prony) {
      RelaxationStep s;
      s.set(update->dt, t.tau * shift);
      deviatoric_step[k].push_back(s);
    }
    for (const auto &t : m.volumetric_prony) {
      RelaxationStep s;
      s.set(update->dt, t.tau * shift);
      volumetric_step[k].push_back(s);
    }
  }
  deviatoric_modulus.assign(materials.size(), {});
  for (size_t k = 0; k < materials.size(); k++)
    for (const auto &t : materials[k].deviatoric_prony)
      deviatoric_modulus[k].push_back(t.fraction * materials[k].shear);
  deviatoric_half.assign(atom->ntypes + 1, DeviatoricHalf());
  for (int t = 1; t <= atom->ntypes; t++) {
    const int k = type_material[t];
    DeviatoricHalf &half = deviatoric_half[t];
    half.n = (int) materials[k].deviatoric_prony.size();
    half.step = deviatoric_step[k].data();
    half.modulus = deviatoric_modulus[k].data();
    half.long_term_shear = materials[k].long_term_shear();
    if (half.n == 1) half.single_modulus = half.modulus[0];
  }
  // the term all viscoelastic materials share when the history splits
  split_step = RelaxationStep();
  for (size_t k = 0; k < materials.size(); k++)
    if (!deviatoric_step[k].empty()) split_step = deviatoric_step[k][0];
  // G_1 / G of each type; the back extension folds into the extension (lengths_and_terms)
  // when every bonded pair of types with a viscoelastic end has the same on both ends
  back_fraction.assign(atom->ntypes + 1, 0.0);
  for (int t = 1; t <= atom->ntypes; t++) {
    const double shear = materials[type_material[t]].shear;
    back_fraction[t] = shear > 0.0 ? deviatoric_half[t].single_modulus / shear : 0.0;
  }
  fold_back_extension = split_history;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++)
      if (horizon_pair[i][j] > 0.0 && !deviatoric_half_empty(i, j) &&
          back_fraction[i] != back_fraction[j])
        fold_back_extension = false;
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
    nmax = atom->nmax;
    memory->create(theta, nmax, "pair:theta");
    memory->create(particle_coef, nmax, PARTICLE_COEFFICIENTS, "pair:particle_coef");
    memory->create(bond_end_coef, nmax, BOND_END_COEFFICIENTS, "pair:bond_end_coef");
    memory->create(dashpot_coef, nmax, DASHPOT_COEFFICIENTS, "pair:dashpot_coef");
    memory->create(dashpot_sum, nmax, DASHPOT_SUMS, "pair:dashpot_sum");
    memory->create(deviatoric_energy_sum, nmax, DEVIATORIC_ENERGY_SUMS, "pair:deviatoric_energy_sum");
  }

  // before the family exists (the setup of the first run), contact over the whole list
  if (!fix_family->family_built()) {
    refresh_contact_pairs(false);
    compute_contact_unbonded(0, atom->nlocal, 0, atom->nlocal + atom->nghost, nullptr, eflag);
    bond_cache_generation = contact_generation = -1;
    return;
  }

  // the relaxation steps and folds before the bond lists (their history) are built
  update_relaxation_steps();
  bonds_lost += 0.5 * fix_family->refresh_partner_local();
  // the bond lists follow a change of local indices, or (on a reneighbouring) 1/32 of their
  // bonds broken since they were built: a broken bond costs a loop iteration until it leaves
  // them; the contact pairs follow the bond lists and the particles' motion
  const bool reneighboured = fix_family->neighbor_refreshes != lists_reneighbouring;
  lists_reneighbouring = fix_family->neighbor_refreshes;
  const size_t listed = pair_bonds.partner.size() + directed_bonds.partner.size();
  bool lists_rebuilt = false;
  if (fix_family->partner_local_generation != bond_cache_generation ||
      (reneighboured && 32 * bonds_broken_in_lists > listed)) {
    refresh_bond_cache();
    lists_rebuilt = true;
  }
  if (lists_rebuilt || !contact_pairs_current()) refresh_contact_pairs(true);
  if (update->setupflag) check_densities();
  const bool ev = eflag || vflag_either;
  // threads (the /omp styles) on steps without energy or virial, whose tallies are serial
  const int threads = (threads_wanted > 1 && !ev && !generic_kernel) ? threads_wanted : 1;
  partition_threads(threads);
  // the pair list's deviatoric energy from per-particle sums (deviatoric_energy), but for the
  // general series, whose halves' history advances in the bond loop
  energy_from_sums = eflag_either && threads == 1 && (pair_history.empty() || pair_history_split);
  compute_dilatation(threads);
  PeriVisco::forward_comm(lmp, this);
  // after the dilatation pass: the bound needs 1 / m of both ends
  if (update->setupflag && update->dt != dt_reported) report_stable_timestep();

  compute_pair_forces(threads, eflag);
  const bool visco = fix_family->history_per_bond > 0 || fix_family->history_per_atom > 0;
  if (visco) {
    if (eflag) compute_directed_bonds<1, 1>();
    else compute_directed_bonds<1, 0>();
  } else {
    if (eflag) compute_directed_bonds<0, 1>();
    else compute_directed_bonds<0, 0>();
  }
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

/* ----------------------------------------------------------------------
   LAMMPS's PERI particles carry their mass density in rmass (set ... density); a material that
   names a density must agree with it, or the dynamics would silently be those of another
   density (create_atoms leaves rmass = 1)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::check_densities()
{
  const int nlocal = atom->nlocal;
  int *type = atom->type;
  double *rmass = atom->rmass;
  tagint *tag = atom->tag;

  // the lowest id of a particle whose density disagrees, and its type and density
  tagint bad = MAXTAGINT, bad_all;
  int ibad = -1;
  for (int i = 0; i < nlocal; i++) {
    const double rho = materials[type_material[type[i]]].density;
    if (rho > 0.0 && fabs(rmass[i] - rho) > 1.0e-6 * rho && tag[i] < bad) {
      bad = tag[i];
      ibad = i;
    }
  }
  MPI_Allreduce(&bad, &bad_all, 1, MPI_LMP_TAGINT, MPI_MIN, world);
  if (bad_all == MAXTAGINT) return;
  double info[2] = {0.0, 0.0}, info_all[2];
  if (ibad >= 0 && bad == bad_all) {
    info[0] = type[ibad];
    info[1] = rmass[ibad];
  }
  MPI_Allreduce(info, info_all, 2, MPI_DOUBLE, MPI_SUM, world);
  const int itype = static_cast<int>(info_all[0]);
  const Material &m = materials[type_material[itype]];
  error->all(FLERR, "Pair style {}: atom {} of type {} has density {:.6g} but its material '{}' "
             "has density {:.6g} (use 'set type {} density {:.6g}')", force->pair_style, bad_all,
             itype, info_all[1], m.name, m.density, itype, m.density);
}

/* ----------------------------------------------------------------------
   stable time step, reported at the setup of a run whenever dt changed:
     Silling & Askari (2005), Eq. 13: dt_i = sqrt(2 rho_i / sum_j V_j c_ij / r0),
       c_ij = (1 / m_i + 1 / m_j) max(9 K, 15 G) of the stiffer end: the LPS bond's deviatoric
       stiffness 15 G (1 / m_i + 1 / m_j) (influence 1/r), or its bond-based counterpart
       9 K (1 / m_i + 1 / m_j) where that is larger; in the bulk (m = pi delta^4) these are 30 G
       and 18 K over pi delta^4, the bond-based micromodulus. Near surfaces m is smaller and the
       bonds stiffer: a bound from the bulk micromodulus alone was exceeded in thin plates
       (3 layers thick) and by a K = G solid;
     paper Eq. 27: dt <= delta / c_d, c_d = sqrt((K + 4 G / 3) / rho)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::report_stable_timestep()
{
  dt_reported = update->dt;
  const int ntypes = atom->ntypes;
  const int nlocal = atom->nlocal;
  int *type = atom->type;
  double *rmass = atom->rmass;
  double *vfrac = atom->vfrac;
  double **r0 = fix_family->r0;

  std::vector<double> silling(ntypes + 1, HUGE_VAL), silling_all(ntypes + 1);
  for (int i = 0; i < nlocal; i++) {
    const Material &mi = materials[type_material[type[i]]];
    double sum = 0.0;
    for (int jj = 0; jj < fix_family->npartner[i]; jj++) {
      if (fix_family->partner[i][jj] == 0) continue;
      const int j = fix_family->partner_local[i][jj];
      if (j < 0) continue;
      const Material &mj = materials[type_material[type[j]]];
      const double k = MAX(MAX(9.0 * mi.bulk, 15.0 * mi.shear), MAX(9.0 * mj.bulk, 15.0 * mj.shear));
      const double c = (particle_coef[i][INV_M] + particle_coef[j][INV_M]) * k;
      sum += vfrac[j] * c / r0[i][jj];
    }
    if (sum > 0.0) silling[type[i]] = MIN(silling[type[i]], sqrt(2.0 * rmass[i] / sum));
  }
  MPI_Allreduce(silling.data(), silling_all.data(), ntypes + 1, MPI_DOUBLE, MPI_MIN, world);

  // the densities present, per type, for the wave bound
  std::vector<double> rho(ntypes + 1, 0.0), rho_all(ntypes + 1);
  for (int i = 0; i < nlocal; i++) rho[type[i]] = MAX(rho[type[i]], rmass[i]);
  MPI_Allreduce(rho.data(), rho_all.data(), ntypes + 1, MPI_DOUBLE, MPI_MAX, world);

  dt_stable_silling = dt_stable_wave = HUGE_VAL;
  std::string msg = fmt::format("{} stable time step (s):\n", force->pair_style);
  for (int t = 1; t <= ntypes; t++) {
    if (rho_all[t] <= 0.0) continue;
    const Material &m = materials[type_material[t]];
    const double wave = m.horizon / sqrt(m.p_wave_modulus() / rho_all[t]);
    dt_stable_wave = MIN(dt_stable_wave, wave);
    if (silling_all[t] < HUGE_VAL) dt_stable_silling = MIN(dt_stable_silling, silling_all[t]);
    msg += fmt::format("  type {} '{}': Silling-Askari {:.4g}, dilatational wave {:.4g}\n", t,
                       m.name, silling_all[t] < HUGE_VAL ? silling_all[t] : 0.0, wave);
  }
  const double bound = MIN(dt_stable_silling, dt_stable_wave);
  if (bound == HUGE_VAL) return;
  msg += fmt::format("  dt = {:.4g} is {:.3g} of the smallest bound {:.4g}\n", update->dt,
                     update->dt / bound, bound);
  if (comm->me == 0) {
    utils::logmesg(lmp, msg);
    if (update->dt > bound)
      error->warning(FLERR, "Pair style {}: time step {:.4g} is {:.3g} times the stable bound {:.4g} "
                     "(Silling & Askari 2005 / dilatational wave): the run may blow up",
                     force->pair_style, update->dt, update->dt / bound, bound);
  }
}

/* ----------------------------------------------------------------------
   the stable time step of the bonds combined with another bound (adhesion springs, impactor
   contact) on the same particle, worst case: 1 / dt^2 = 1 / dt_bonds^2 + 1 / dt_other^2
------------------------------------------------------------------------- */

double PairPeriLPSVisco::stable_timestep_with(double dt_other) const
{
  const double dt_bonds = MIN(dt_stable_silling, dt_stable_wave);
  if (!(dt_bonds > 0.0 && dt_bonds < HUGE_VAL)) return dt_other;
  return 1.0 / sqrt(1.0 / (dt_bonds * dt_bonds) + 1.0 / (dt_other * dt_other));
}

double PairPeriLPSVisco::report_fix_timestep(LAMMPS *lmp, const std::string &fix,
                                             const std::string &what, double dt_alone)
{
  auto *pair = dynamic_cast<PairPeriLPSVisco *>(lmp->force->pair);
  const double combined = pair ? pair->stable_timestep_with(dt_alone) : dt_alone;
  const double dt = lmp->update->dt;
  if (lmp->comm->me == 0) {
    utils::logmesg(lmp, "{}: stable dt of the {} alone {:.4g} s, with the bonds {:.4g} s; dt = "
                   "{:.4g} is {:.3g} of it\n", fix, what, dt_alone, combined, dt, dt / combined);
    if (dt > combined)
      lmp->error->warning(FLERR, "{}: time step {:.4g} is above the stable bound {:.4g} of bonds "
                          "and {}", fix, dt, combined, what);
  }
  return combined;
}

/* ----------------------------------------------------------------------
   a NaN or infinity in a position or force stops the run here, naming the step and the
   particle, before it spreads through the bonds and into dumps
------------------------------------------------------------------------- */

void PairPeriLPSVisco::check_finite()
{
  double **x = atom->x;
  double **f = atom->f;
  const int nlocal = atom->nlocal;
  // a bad position is where it started; its partners' forces go bad in the same step
  tagint bad[2] = {MAXTAGINT, MAXTAGINT};
  for (int i = 0; i < nlocal; i++) {
    if (!std::isfinite(x[i][0] + x[i][1] + x[i][2])) bad[0] = MIN(bad[0], atom->tag[i]);
    if (!std::isfinite(f[i][0] + f[i][1] + f[i][2])) bad[1] = MIN(bad[1], atom->tag[i]);
  }
  tagint bad_all[2];
  MPI_Allreduce(bad, bad_all, 2, MPI_LMP_TAGINT, MPI_MIN, world);
  if (bad_all[0] != MAXTAGINT || bad_all[1] != MAXTAGINT)
    error->all(FLERR, "Pair style {}: {} of atom {} is not finite at step {} (time step above the "
               "stable bound? see the stable time step report)", force->pair_style,
               bad_all[0] != MAXTAGINT ? "position" : "force",
               bad_all[0] != MAXTAGINT ? bad_all[0] : bad_all[1], update->ntimestep);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::BondList::resize(int nlocal, size_t count, bool pairs,
                                        bool partner_weights)
{
  start.resize(nlocal + 1);
  partner.resize(count);
  slot.resize(count);
  partner_type.resize(count);
  length0.resize(count);
  weight.resize(count);
  weight_partner.resize(partner_weights ? count : 0);
  // no capacity kept: the plate's lists are hundreds of MB
  if (!partner_weights) weight_partner.shrink_to_fit();
  length.resize(pairs ? 0 : count);
  extension.resize(pairs ? count : 0);
  inverse_length.resize(count);
}

/* ----------------------------------------------------------------------
   the contact force coefficient c of two particles at distance r whose reference distance is
   r0_ref (i gets c V_j (x_i - x_j), j the opposite with V_i), 0 when they are not in contact;
   energy: the contact energy of i's side per V_j, stiffness (r - d)^2 / (2 delta)
------------------------------------------------------------------------- */

double PairPeriLPSVisco::contact_coefficient(int itype, int jtype, double r, double r0_ref,
                                             double &energy) const
{
  const double d_contact = MIN(0.9 * r0_ref, 1.35 * lattice_spacing);
  energy = 0.0;
  if (r >= d_contact || r <= 0.0) return 0.0;
  const ShortRangeContact &c = contact[itype][jtype];
  const double dr = r - d_contact;
  energy = 0.5 * c.stiffness * dr * dr / c.horizon;
  return c.coefficient(r, d_contact);
}

/* ----------------------------------------------------------------------
   the contact loop's pairs: those closer than the contact distance plus contact_skin without an
   intact bond between them (all of them when there are no bonds yet: exclude_bonded false),
   found by the package's own binned search, with the positions they were found at. They stay
   complete until two particles (local or ghost: the loop sees both) have moved contact_skin
   together from there (contact_pairs_current), or other atoms sit at the indices. In intact
   material every pair that near is an intact bond, which takes its contact in the bond loops,
   where its deformed length is known: the contact loop goes through the few pairs at cracks
   and surfaces. Each pair once: a
   pair of local particles from the lower index, a pair with a ghost from its local end (on one
   of the two processes that see it, when Newton's third law is on), as the pair list lists
   bonds, so that i's intact bonds among them are those of i's own list
------------------------------------------------------------------------- */

void PairPeriLPSVisco::refresh_contact_pairs(bool exclude_bonded)
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const double *xp = atom->x[0];
  const bool ghost_pairs_once = force->newton_pair;
  // one lattice spacing (not more than the neighbor skin, which the ghosts reach beyond the
  // contact distance). A wider skin refreshes less often but searches and loops over more
  // pairs; of 0.5, 1 and 1.5 lc, 1 was the fastest on the LAMMPS cylinder
  contact_skin = MIN(neighbor->skin, lattice_spacing);
  contact_generation = fix_family->atom_index_generation;

  const int bad = contact_search.bin(xp, nall, 1.35 * lattice_spacing + contact_skin);
  if (bad >= 0)
    PeriVisco::error_one(lmp, FLERR, "Pair style {}: atom {} has a non-finite position",
                         force->pair_style, atom->tag[bad]);
  // neigh_modify exclude (type and group pairs), as LAMMPS's lists take it (NPair::exclusion):
  // contact is off between them
  const int *type = atom->type;
  const int *mask = atom->mask;
  const Neighbor *nb = neighbor;
  auto excluded = [type, mask, nb](int a, int b) {
    if (nb->nex_type && nb->ex_type[type[a]][type[b]]) return true;
    for (int m = 0; m < nb->nex_group; m++)
      if (((mask[a] & nb->ex1_bit[m]) && (mask[b] & nb->ex2_bit[m])) ||
          ((mask[a] & nb->ex2_bit[m]) && (mask[b] & nb->ex1_bit[m])))
        return true;
    return false;
  };
  const bool excluding = neighbor->exclude;
  // the pairs near enough, by the particle that takes them: local ones by the lower index
  contact_found.clear();
  contact_search.for_each_pair([&](int a, int b) {
    if (a > b) std::swap(a, b);
    if (a >= nlocal) return;
    if (b >= nlocal && ghost_pairs_once && !PeriVisco::ghost_above(xp + 3 * b, xp + 3 * a))
      return;
    if (excluding && excluded(a, b)) return;
    contact_found.emplace_back(a, b);
  });
  contact_start.assign(nlocal + 1, 0);
  for (const auto &p : contact_found) contact_start[p.first + 1]++;
  for (int i = 0; i < nlocal; i++) contact_start[i + 1] += contact_start[i];
  contact_partner.resize(contact_found.size());
  {
    // contact_mark's storage as the counting sort's next free place per particle, before the
    // marks below
    std::vector<int> &fill = contact_mark;
    fill.assign(contact_start.begin(), contact_start.end() - 1);
    for (const auto &p : contact_found) contact_partner[fill[p.first]++] = p.second;
  }
  // less i's intact bonds, which take their contact in the bond loops: those i lists (a bond
  // broken since the lists were built has a negative slot)
  contact_mark.assign(nall, -1);
  int *mark = contact_mark.data();
  int *found = contact_partner.data();
  int kept = 0;
  for (int i = 0; i < nlocal; i++) {
    const int first = contact_start[i], last = contact_start[i + 1];
    contact_start[i] = kept;
    if (first == last) continue;
    for (const BondList *l : {&pair_bonds, &directed_bonds}) {
      if (!exclude_bonded || l->start.empty()) continue;
      const int *partner = l->partner.data(), *slot = l->slot.data();
      for (int b = l->start[i]; b < l->start[i + 1]; b++)
        if (slot[b] >= 0) mark[partner[b]] = i;
    }
    for (int k = first; k < last; k++)
      if (mark[found[k]] != i) found[kept++] = found[k];
  }
  contact_start[nlocal] = kept;
  contact_partner.resize(kept);
  contact_reference_x.assign(xp, xp + 3 * nall);
  // the bonds broken since the lists were built are contact pairs now
  hand_broken_bonds_to_contact();
}

// false once the two particles that moved most since refresh_contact_pairs() have moved
// contact_skin or more together: a pair left out was at least the contact distance plus the
// skin apart then, so it cannot have come nearer than the contact distance before. One fast
// particle alone (a fragment flying off) refreshes them after the whole skin, not half of it
bool PairPeriLPSVisco::contact_pairs_current() const
{
  const int nall = atom->nlocal + atom->nghost;
  if (fix_family->atom_index_generation != contact_generation) return false;
  if ((int) contact_reference_x.size() != 3 * nall) return false;
  const double *xp = atom->x[0];
  const double *x_ref = contact_reference_x.data();
  // the two largest squared displacements
  double first_sq = 0.0, second_sq = 0.0;
  for (int k = 0; k < nall; k++) {
    const double dx = xp[3 * k] - x_ref[3 * k];
    const double dy = xp[3 * k + 1] - x_ref[3 * k + 1];
    const double dz = xp[3 * k + 2] - x_ref[3 * k + 2];
    const double moved_sq = dx * dx + dy * dy + dz * dz;
    if (moved_sq > second_sq) {
      second_sq = MIN(moved_sq, first_sq);
      first_sq = MAX(moved_sq, first_sq);
    }
  }
  return sqrt(first_sq) + sqrt(second_sq) < contact_skin;
}

/* ----------------------------------------------------------------------
   short-range contact over the pairs without an intact bond (see refresh_contact_pairs), of
   the particles ilo .. ihi - 1; forces on particles jlo .. jhi - 1 go to f, the others to
   f_other (a thread's own array)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::compute_contact_unbonded(int ilo, int ihi, int jlo, int jhi,
                                                double *f_other, int eflag)
{
  double *fp = atom->f[0];
  double **x = atom->x;
  double **x0 = atom->x0;
  double *vfrac = atom->vfrac;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const int periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  const double contact_max = 1.35 * lattice_spacing;
  const int *start = contact_start.data();
  const int *partner_index = contact_partner.data();

  for (int i = ilo; i < ihi; i++) {
    const int itype = type[i];
    for (int k = start[i]; k < start[i + 1]; k++) {
      const int j = partner_index[k];
      const double delx = x[i][0] - x[j][0];
      const double dely = x[i][1] - x[j][1];
      const double delz = x[i][2] - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq >= contact_max * contact_max) continue;
      double delx0 = x0[i][0] - x0[j][0];
      double dely0 = x0[i][1] - x0[j][1];
      double delz0 = x0[i][2] - x0[j][2];
      if (periodic) PeriVisco::minimum_image(domain, FLERR, delx0, dely0, delz0);
      double energy;
      const double coeff = contact_coefficient(
          itype, type[j], sqrt(rsq), sqrt(delx0 * delx0 + dely0 * dely0 + delz0 * delz0), energy);
      if (coeff == 0.0) continue;
      const double fi = coeff * vfrac[j];
      fp[3 * i] += delx * fi;
      fp[3 * i + 1] += dely * fi;
      fp[3 * i + 2] += delz * fi;
      if (newton_pair || j < nlocal) {
        const double fj = coeff * vfrac[i];
        double *f_j = (j >= jlo && j < jhi) ? fp + 3 * j : f_other + 3 * j;
        f_j[0] -= delx * fj;
        f_j[1] -= dely * fj;
        f_j[2] -= delz * fj;
      }
      if (evflag)
        ev_tally(i, j, nlocal, newton_pair, eflag ? energy * vfrac[j] : 0.0, 0.0, fi * vfrac[i],
                 delx, dely, delz);
    }
  }
}

/* ----------------------------------------------------------------------
   the share of each thread: consecutive particles with about the same number of pair bonds
------------------------------------------------------------------------- */

void PairPeriLPSVisco::partition_threads(int threads)
{
  const int nlocal = atom->nlocal;
  const std::vector<int> &start = pair_bonds.start;
  thread_first.assign(threads + 1, nlocal);
  thread_first[0] = 0;
  const double total = start.empty() ? 0.0 : start[nlocal];
  for (int t = 1; t < threads; t++) {
    const int target = (int) (total * t / threads);
    thread_first[t] = (int) (std::lower_bound(start.begin(), start.begin() + nlocal, target) -
                             start.begin());
  }
  if (threads > 1) {
    const int nall = nlocal + atom->nghost;
    thread_force.resize(threads);
    thread_theta.resize(threads);
    thread_dashpot_sum.resize(threads);
    for (int t = 0; t < threads; t++) {
      if ((int) thread_force[t].size() < 3 * nall) thread_force[t].resize(3 * nmax);
      if ((int) thread_theta[t].size() < nlocal) thread_theta[t].resize(nmax);
    }
  }
}

/* ----------------------------------------------------------------------
   contact and the pair list's bond forces, on 'threads' threads: each writes the particles of
   its own share directly and the others into its own array, added up after
------------------------------------------------------------------------- */

void PairPeriLPSVisco::compute_pair_forces(int threads, int eflag)
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  // 0: no history, 1: the split history (one shared Prony term: [e_old, eb] per bond, no loop
  // over terms), 2: the general series (both halves' history)
  const int visco = pair_history.empty() ? 0 : pair_history_split ? 1 : 2;
  const bool ev = eflag || vflag_either;
  // the split history folded into the extensions (its dashpots' work is summed by the
  // dilatation pass): the viscoelastic bonds are elastic ones to the bond loop (energy and
  // virial aside)
  const int visco_steps = (visco == 1 && fold_back_extension) ? 0 : visco;
  if (threads == 1) {
    compute_contact_unbonded(0, nlocal, 0, nall, nullptr, eflag);
    double dissipated;
    if (!ev) dissipated = pair_bond_steps(visco_steps, 0, nlocal, nullptr);
    else dissipated = pair_bond_steps_tallied(visco);
    if (tally_dissipation) energy_dissipated += dissipated;
    return;
  }
  double dissipated_all = 0.0;
#if defined(_OPENMP)
#pragma omp parallel num_threads(threads) reduction(+ : dissipated_all)
#endif
  {
    const int t = thread_number();
    const int ilo = thread_first[t], ihi = thread_first[t + 1];
    double *own = thread_force[t].data();
    std::fill(own, own + 3 * nall, 0.0);
    compute_contact_unbonded(ilo, ihi, ilo, ihi, own, 0);
    dissipated_all += pair_bond_steps(visco_steps, ilo, ihi, own);
#if defined(_OPENMP)
#pragma omp barrier
#endif
    double *fp = atom->f[0];
    const int klo = (int) ((long) nall * t / threads), khi = (int) ((long) nall * (t + 1) / threads);
    for (int s = 0; s < threads; s++) {
      const double *other = thread_force[s].data();
      for (int k = 3 * klo; k < 3 * khi; k++) fp[k] += other[k];
    }
  }
  if (tally_dissipation) energy_dissipated += dissipated_all;
}

/* ----------------------------------------------------------------------
   the compact bond lists: the intact bonds of each local particle with what depends only on
   the reference configuration (the influence function, the partial-volume factor and the
   partner's volume in one weight) computed once per reneighbouring, not per step, and the
   partner's local index looked up once (not atom->map() per bond and step).
   With kernel fast a bond between two local particles is listed once, so that its deformed
   length, extension, force and history are computed once for both ends (Newton's third law);
   with kernel generic every bond is listed from both ends.
------------------------------------------------------------------------- */

void PairPeriLPSVisco::refresh_bond_cache()
{
  store_bond_history();
  weight_r0_sq_current = false;
  bond_cache_generation = fix_family->partner_local_generation;
  bonds_broken_in_lists = 0;
  broken_bonds_unhanded = false;
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  const double *vfrac = atom->vfrac;
  const double half_lc = lattice_half_spacing();
  const int *npartner = fix_family->npartner;
  tagint **partner = fix_family->partner;
  int **local = fix_family->partner_local;
  double **r0 = fix_family->r0;

  // 1: listed once per pair; 0: from both ends (kernel generic); -1: not listed here
  auto kind = [&](int i, int jj) {
    const int j = local[i][jj];
    if (partner[i][jj] == 0 || j < 0) return -1;
    if (generic_kernel) return 0;
    return (j >= nlocal || i < j) ? 1 : -1;
  };

  // a pair list whose bonds all join particles of the same volume has the same weight at both
  // ends, omega beta V_j = omega beta V_i: it keeps one (8 bytes per bond less to stream in
  // each pass)
  size_t count[2] = {0, 0};
  bool same_volumes = true;
  for (int i = 0; i < nlocal; i++)
    for (int jj = 0; jj < npartner[i]; jj++) {
      const int k = kind(i, jj);
      if (k >= 0) count[k]++;
      if (k == 1 && vfrac[local[i][jj]] != vfrac[i]) same_volumes = false;
    }
  directed_bonds.resize(nlocal, count[0], false, false);
  pair_bonds.resize(nlocal, count[1], true, !same_volumes);

  size_t next[2] = {0, 0};
  BondList *lists[2] = {&directed_bonds, &pair_bonds};
  for (int i = 0; i < nlocal; i++) {
    for (int k = 0; k < 2; k++) lists[k]->start[i] = (int) next[k];
    // the pair list takes i's bonds with a viscoelastic half first, the elastic ones after
    // them, so that the force pass's SIMD loop finds the history bonds of a particle together
    // (and their history in the same order); the list from both ends keeps the family's order
    for (int pass = 0; pass < 2; pass++) {
      for (int jj = 0; jj < npartner[i]; jj++) {
        const int k = kind(i, jj);
        if (k < 0) continue;
        // pass 0: the list from both ends, the pair list's bonds with a viscoelastic half;
        // pass 1: the pair list's elastic bonds
        const bool second = k == 1 && deviatoric_half_empty(type[i], type[local[i][jj]]);
        if (second != (pass == 1)) continue;
        BondList &l = *lists[k];
        const size_t b = next[k]++;
        const int j = local[i][jj];
        const double bond0 = r0[i][jj];
        const double omega_beta = influence(bond0) *
            partial_volume_factor(bond0, horizon_pair[type[i]][type[j]], half_lc);
        l.partner[b] = j;
        l.slot[b] = jj;
        l.partner_type[b] = type[j];
        l.length0[b] = bond0;
        l.weight[b] = omega_beta * vfrac[j];
        if (k == 1 && !same_volumes) l.weight_partner[b] = omega_beta * vfrac[i];
      }
    }
  }
  for (int k = 0; k < 2; k++) lists[k]->start[nlocal] = (int) next[k];
  load_bond_history();
}

/* ----------------------------------------------------------------------
   the history of the pair list's bonds with a viscoelastic half, from the family's copies
   (of the lower index; both copies agree when the list is built), in list order: the bonds of
   i with history are history_first[i] .. history_first[i + 1] - 1, elastic bonds have none
------------------------------------------------------------------------- */

void PairPeriLPSVisco::load_bond_history()
{
  BondList &l = pair_bonds;
  history_first.clear();
  history_partner_slot.clear();
  pair_history.clear();
  dashpot_weight_r0_sq.clear();
  pair_history_unstored = false;
  const int per_bond = fix_family->history_per_bond;
  if (per_bond == 0) return;
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  history_first.assign(nlocal + 1, 0);
  for (int i = 0; i < nlocal; i++) {
    int count = 0;
    if (fix_family->has_bond_history(i))
      for (int b = l.start[i]; b < l.start[i + 1]; b++)
        if (!deviatoric_half_empty(type[i], l.partner_type[b])) count++;
    history_first[i + 1] = history_first[i] + count;
  }
  // the split history keeps eb here and e_old - fold eb as the bond's extension (see
  // lengths_and_terms), with the fold of the lists' build
  pair_history_split = split_history;
  history_fold.assign(atom->ntypes + 1, 0.0);
  if (pair_history_split && fold_back_extension) history_fold = back_fraction;
  const int stride = pair_history_split ? 1 : per_bond;
  pair_history.resize((size_t) history_first[nlocal] * stride);
  for_each_history_bond([&](int i, int b, int n) {
    const double *h = fix_family->bond_history[i].data() + (size_t) l.slot[b] * per_bond;
    if (pair_history_split) {
      pair_history[n] = h[1];
      l.extension[b] = h[0] - history_fold[type[i]] * h[1];
    } else {
      std::copy(h, h + per_bond, pair_history.data() + (size_t) n * per_bond);
    }
  });
  // the split history's sums of w r0^2 over each particle's bonds with history (its part of
  // the dashpots' work, PeriVisco::add_dashpot): constant until a bond breaks
  if (pair_history_split) {
    dashpot_weight_r0_sq.assign(nlocal, 0.0);
    for_each_history_bond([&](int i, int b, int) { add_dashpot_weight_r0_sq(i, b, 1.0); });
  }
  find_partner_slots();
}

/* ----------------------------------------------------------------------
   the sums of w r0^2 over each local particle's intact bonds of the pair list (both ends'
   weights; PeriVisco::DeviatoricEnergySum): on the first step that tallies energy after the
   lists were built, then kept by break_pair_bond(). Those of the bonds with the split history
   are the dashpots' (dashpot_weight_r0_sq)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::sum_weight_r0_sq()
{
  const BondList &l = pair_bonds;
  const int nlocal = atom->nlocal;
  const double *weight_partner = l.partner_weight();
  weight_r0_sq.assign(nlocal, 0.0);
  for (int i = 0; i < nlocal; i++)
    for (int b = l.start[i]; b < l.start[i + 1]; b++) {
      const double r0_sq = l.length0[b] * l.length0[b];
      const int j = l.partner[b];
      weight_r0_sq[i] += l.weight[b] * r0_sq;
      if (j < nlocal) weight_r0_sq[j] += weight_partner[b] * r0_sq;
    }
  weight_r0_sq_current = true;
}

/* ----------------------------------------------------------------------
   bond b of i's pair list (with the split history) into (sign 1) or out of (sign -1) both
   local ends' sums of w r0^2
------------------------------------------------------------------------- */

void PairPeriLPSVisco::add_dashpot_weight_r0_sq(int i, int b, double sign)
{
  const BondList &l = pair_bonds;
  const double r0_sq = l.length0[b] * l.length0[b];
  dashpot_weight_r0_sq[i] += sign * (l.weight[b] * r0_sq);
  const int j = l.partner[b];
  if (j < atom->nlocal) dashpot_weight_r0_sq[j] += sign * (l.partner_weight()[b] * r0_sq);
}

/* ----------------------------------------------------------------------
   f(i, b, n) for each bond b of the pair list with history, n its place in the history
------------------------------------------------------------------------- */

template <typename F> void PairPeriLPSVisco::for_each_history_bond(F f) const
{
  const BondList &l = pair_bonds;
  const int *type = atom->type;
  const int nlocal = (int) history_first.size() - 1;
  for (int i = 0; i < nlocal; i++) {
    int n = history_first[i];
    if (n == history_first[i + 1]) continue;
    for (int b = l.start[i]; b < l.start[i + 1]; b++)
      if (!deviatoric_half_empty(type[i], l.partner_type[b])) f(i, b, n++);
  }
}

/* ----------------------------------------------------------------------
   the pair list's history back into the family: i's copy as it is, j's (when local) with the
   halves swapped (the split history, [e_old, eb], has no halves: the same values)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::store_bond_history()
{
  if (!pair_history_unstored) return;
  pair_history_unstored = false;
  const BondList &l = pair_bonds;
  const int *type = atom->type;
  const int per_bond = fix_family->history_per_bond;
  const int half_size = per_bond / 2;
  for_each_history_bond([&](int i, int b, int n) {
    double split[2];
    const double *h = pair_history.data() + (size_t) n * per_bond;
    if (pair_history_split) {
      // [e_old, eb], the same from both ends
      split[0] = l.extension[b] + history_fold[type[i]] * pair_history[n];
      split[1] = pair_history[n];
      h = split;
    }
    const int slot_i = l.slot[b] >= 0 ? l.slot[b] : -1 - l.slot[b];
    std::copy(h, h + per_bond, fix_family->bond_history[i].data() + (size_t) slot_i * per_bond);
    if (history_partner_slot[n] < 0) return;
    double *hj = fix_family->bond_history[l.partner[b]].data() +
        (size_t) history_partner_slot[n] * per_bond;
    if (pair_history_split) {
      std::copy(h, h + per_bond, hj);
    } else {
      std::copy(h + half_size, h + per_bond, hj);
      std::copy(h, h + half_size, hj + half_size);
    }
  });
}

/* ----------------------------------------------------------------------
   the slot of i in the family of j for each pair (i, j) of local particles whose bond has a
   viscoelastic half, so that both ends' copies of its history can be written back: the pairs
   are grouped by partner j (counting sort), then j's family marks its partners
------------------------------------------------------------------------- */

void PairPeriLPSVisco::find_partner_slots()
{
  const BondList &l = pair_bonds;
  const int nlocal = atom->nlocal;
  const int *npartner = fix_family->npartner;
  int **local = fix_family->partner_local;
  history_partner_slot.assign(history_first[nlocal], -1);

  std::vector<int> first(nlocal + 1, 0);
  for_each_history_bond([&](int, int b, int) {
    if (l.partner[b] < nlocal) first[l.partner[b] + 1]++;
  });
  for (int j = 0; j < nlocal; j++) first[j + 1] += first[j];
  std::vector<int> owner(first[nlocal]), place(first[nlocal]), fill(first.begin(), first.end() - 1);
  for_each_history_bond([&](int i, int b, int n) {
    const int j = l.partner[b];
    if (j >= nlocal) return;
    owner[fill[j]] = i;
    place[fill[j]++] = n;
  });
  std::vector<int> slot_of(nlocal, -1), marked_by(nlocal, -1);
  for (int j = 0; j < nlocal; j++) {
    if (fill[j] == first[j]) continue;
    for (int kk = 0; kk < npartner[j]; kk++) {
      const int i = local[j][kk];
      if (i >= 0 && i < nlocal) {
        slot_of[i] = kk;
        marked_by[i] = j;
      }
    }
    for (int k = first[j]; k < fill[j]; k++)
      if (marked_by[owner[k]] == j) history_partner_slot[place[k]] = slot_of[owner[k]];
  }
}

/* ----------------------------------------------------------------------
   theta_i = (3 / m_i) sum_j omega r0 e V_j beta  (LPS dilatation), and the bulk term
   p_i = K_inf theta + sum_k K_k (theta - theta_b,k) with the volumetric history advanced;
   each bond's deformed length is kept for the force pass. Not itself a SIMD clone: the
   compiler would vectorize the gather of the partners' positions from scalar loads, slower
   than the scalar loop (the cylinder's dilatation pass 1.08x the time, measured)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::dilatation_pairs(int ilo, int ihi, double *theta_beyond,
                                        double *sum_beyond)
{
  const double *_noalias xp = atom->x[0];
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int *_noalias start = pair_bonds.start.data();
  const int *_noalias partner_index = pair_bonds.partner.data();
  const double *_noalias length0 = pair_bonds.length0.data();
  const double *_noalias weight = pair_bonds.weight.data();
  const double *weight_partner = pair_bonds.partner_weight();
  double *_noalias extension = pair_bonds.extension.data();
  double *_noalias inverse_length = pair_bonds.inverse_length.data();
  double *_noalias dilatation = theta;
  double *_noalias dilatation_other = theta_beyond;
  char *near_limit = bonds_near_limit.data();
  const double contact_max = 1.35 * lattice_spacing;
  // the split history advances here, with the extensions (relaxed = beta = 0 on a second
  // force call of the step); the dashpots' X and Y summed to both ends (add_dashpot)
  const bool split = pair_history_split && !pair_history.empty();
  const int *_noalias first_history = split ? history_first.data() : nullptr;
  double *_noalias history = split ? pair_history.data() : nullptr;
  const bool tally = split && tally_dissipation && history_advances;
  double *_noalias dashpot = tally ? dashpot_sum[0] : nullptr;
  double *_noalias dashpot_other = sum_beyond;
  const RelaxationStep step = history_advances ? split_step : RelaxationStep();
  // three loops per particle: the gather of the squared lengths, then their square roots and
  // inverses (no gather, no scatter: the compiler's SIMD loop), then the sums; the same
  // operations in the same order as one loop
  double squared_length[TERM_CHUNK], term[TERM_CHUNK];
  double dashpot_x[TERM_CHUNK], dashpot_y[TERM_CHUNK];
  double bond_e[TERM_CHUNK], bond_d[TERM_CHUNK];
  for (int i = ilo; i < ihi; i++) {
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    const int itype = type[i];
    double sum = 0.0;
    int near_limit_i = 0;
    // i's bonds with history come first in its list (refresh_bond_cache)
    const int history_end = split ? start[i] + first_history[i + 1] - first_history[i] : 0;
    const double fold_i = split ? history_fold[itype] : 0.0;
    for (int first = start[i]; first < start[i + 1]; first += TERM_CHUNK) {
      const int last = MIN(first + TERM_CHUNK, start[i + 1]);
      for (int b = first; b < last; b++) {
        const int j = partner_index[b];
        const double delx = xi - xp[3 * j];
        const double dely = yi - xp[3 * j + 1];
        const double delz = zi - xp[3 * j + 2];
        squared_length[b - first] = delx * delx + dely * dely + delz * delz;
      }
      // the chunk's bonds with the split history (first in i's list), then the others
      const int with_history = split ? MAX(0, MIN(history_end, last) - first) : 0;
      if (with_history) {
        const size_t n = (size_t) first_history[i] + first - start[i];
        const SplitHistoryChunk chunk = {step, fold_i, history + n, dashpot_x, dashpot_y,
                                         tally ? dashpot + DASHPOT_SUMS * i : nullptr};
        if (tally)
          near_limit_i |= lengths_and_terms_history_tallied(
              with_history, squared_length, length0 + first, weight + first,
              failure_screen_tension[itype], failure_screen_compression[itype], contact_max,
              extension + first, inverse_length + first, term, chunk);
        else
          near_limit_i |= lengths_and_terms_history(
              with_history, squared_length, length0 + first, weight + first,
              failure_screen_tension[itype], failure_screen_compression[itype], contact_max,
              extension + first, inverse_length + first, term, chunk);
      }
      if (first + with_history < last) {
        const int k = with_history;
        near_limit_i |= lengths_and_terms(
            last - first - k, squared_length + k, length0 + first + k, weight + first + k,
            failure_screen_tension[itype], failure_screen_compression[itype], contact_max,
            extension + first + k, inverse_length + first + k, term + k, SplitHistoryChunk());
      }
      if (energy_from_sums) {
        // i's parts of its deviatoric energy (bond_e, bond_d for the partners'), SIMD loops
        const double *_noalias e_list = extension + first;
        const double *_noalias w = weight + first;
        const double *_noalias r0 = length0 + first;
        const double *_noalias eb = split ? history + first_history[i] + first - start[i] : nullptr;
        double e_e = 0.0, d_d = 0.0, r0_d = 0.0;
#if defined(_OPENMP)
#pragma omp simd reduction(+ : e_e, d_d, r0_d)
#endif
        for (int k = 0; k < with_history; k++) {
          // the list's e - fold eb of a bond with history, plus fold eb
          const double e = e_list[k] + fold_i * eb[k], d = e - eb[k];
          bond_e[k] = e;
          bond_d[k] = d;
          e_e += w[k] * (e * e);
          d_d += w[k] * (d * d);
          r0_d += w[k] * (r0[k] * d);
        }
#if defined(_OPENMP)
#pragma omp simd reduction(+ : e_e)
#endif
        for (int k = with_history; k < last - first; k++) {
          const double e = e_list[k];
          bond_e[k] = e;
          e_e += w[k] * (e * e);
        }
        double *energy_i = deviatoric_energy_sum[i];
        energy_i[ENERGY_E_E] += e_e;
        energy_i[ENERGY_D_D] += d_d;
        energy_i[ENERGY_R0_D] += r0_d;
      }
      // the partners' terms, and their sums of the dashpots' work (i's are summed in
      // lengths_and_terms) and of their deviatoric energy; a broken bond's weights are 0
      const PartnerTerms partners = {partner_index + first,
                                     weight + first,
                                     weight_partner + first,
                                     length0 + first,
                                     term,
                                     dashpot_x,
                                     dashpot_y,
                                     bond_e,
                                     bond_d,
                                     with_history,
                                     energy_from_sums ? deviatoric_energy_sum[0] : nullptr};
      if (energy_from_sums)
        sum = partner_terms<true>(partners, last - first, tally ? with_history : 0, ihi, nlocal,
                                  sum, dilatation, dilatation_other, dashpot, dashpot_other);
      else
        sum = partner_terms<false>(partners, last - first, tally ? with_history : 0, ihi, nlocal,
                                   sum, dilatation, dilatation_other, dashpot, dashpot_other);
    }
    dilatation[i] += sum;
    near_limit[i] = (char) near_limit_i;
  }
}

void PairPeriLPSVisco::compute_dilatation(int threads)
{
  double **x = atom->x;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double *wvolume = fix_family->wvolume;

  for (int i = 0; i < nlocal; i++) theta[i] = 0.0;
  if ((int) bonds_near_limit.size() < nlocal) bonds_near_limit.resize(nmax);
  // the history advances once per timestep; a second force call on the same step (the setup
  // of a new run, a restart) leaves it where it is
  const bigint history_step = fix_family->history_step;
  history_advances = history_step >= 0 && update->ntimestep != history_step;
  const bool advance = history_advances;
  // the pair list's copy of the history moves on this call (the split one in
  // dilatation_pairs(), the general one in the bond loop): the family's copies are behind it
  if (!pair_history.empty()) pair_history_unstored = true;
  const bool tally_split = split_history && tally_dissipation && history_advances;
  // the pair list's dashpots' work is summed per particle (dilatation_pairs)
  const bool tally_pairs = tally_split && pair_history_split && !pair_history.empty();
  if (tally_pairs) {
    std::fill(dashpot_sum[0], dashpot_sum[0] + DASHPOT_SUMS * nlocal, 0.0);
    for (auto &v : thread_dashpot_sum)
      if ((int) v.size() < DASHPOT_SUMS * nlocal) v.resize(DASHPOT_SUMS * nmax);
  }

  // pairs: one length per bond, its term to both ends
  if (energy_from_sums) {
    std::fill(deviatoric_energy_sum[0], deviatoric_energy_sum[0] + DEVIATORIC_ENERGY_SUMS * nlocal, 0.0);
  }
  if (threads == 1) {
    dilatation_pairs(0, nlocal, nullptr, nullptr);
  } else {
#if defined(_OPENMP)
#pragma omp parallel num_threads(threads)
#endif
    {
      const int t = thread_number();
      double *own = thread_theta[t].data();
      std::fill(own, own + nlocal, 0.0);
      double *own_sum = tally_pairs ? thread_dashpot_sum[t].data() : nullptr;
      if (tally_pairs) std::fill(own_sum, own_sum + DASHPOT_SUMS * nlocal, 0.0);
      dilatation_pairs(thread_first[t], thread_first[t + 1], own, own_sum);
#if defined(_OPENMP)
#pragma omp barrier
#endif
      const int klo = (int) ((long) nlocal * t / threads);
      const int khi = (int) ((long) nlocal * (t + 1) / threads);
      for (int s = 0; s < threads; s++) {
        const double *other = thread_theta[s].data();
        for (int k = klo; k < khi; k++) theta[k] += other[k];
        if (!tally_pairs) continue;
        const double *other_sum = thread_dashpot_sum[s].data();
        double *sum = dashpot_sum[0];
        for (int k = DASHPOT_SUMS * klo; k < DASHPOT_SUMS * khi; k++) sum[k] += other_sum[k];
      }
    }
  }

  // the pair list's other parts of the deviatoric energy: theta's sum so far (the pair
  // bonds'), and the sums of w r0^2
  if (energy_from_sums) {
    if (!weight_r0_sq_current) sum_weight_r0_sq();
    for (int i = 0; i < nlocal; i++) {
      double *energy_i = deviatoric_energy_sum[i];
      energy_i[ENERGY_R0_E] = theta[i];
      energy_i[ENERGY_R0_R0] = weight_r0_sq[i];
      energy_i[ENERGY_R0_R0_BACK] = dashpot_weight_r0_sq.empty() ? 0.0 : dashpot_weight_r0_sq[i];
    }
  }

  // bonds listed from both ends
  {
    const int *start = directed_bonds.start.data();
    const int *partner_index = directed_bonds.partner.data();
    const double *length0 = directed_bonds.length0.data();
    const double *weight = directed_bonds.weight.data();
    double *length = directed_bonds.length.data();
    double *inverse_length = directed_bonds.inverse_length.data();
    for (int i = 0; i < nlocal; i++) {
      if (start[i] == start[i + 1]) continue;
      const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
      double sum = 0.0;
      for (int b = start[i]; b < start[i + 1]; b++) {
        const int j = partner_index[b];
        const double delx = xi - x[j][0];
        const double dely = yi - x[j][1];
        const double delz = zi - x[j][2];
        const double r = sqrt(delx * delx + dely * dely + delz * delz);
        length[b] = r;
        inverse_length[b] = inverse_or_zero(r);
        sum += weight[b] * length0[b] * bond_extension(r, length0[b]);
      }
      theta[i] += sum;
    }
  }

  for (int i = 0; i < nlocal; i++) {
    const int itype = type[i];
    // 0 marks a particle without bonds
    const double inv_m = (wvolume[i] > 0.0) ? 1.0 / wvolume[i] : 0.0;
    const double theta3 = theta[i] * inv_m;
    theta[i] = 3.0 * theta3;

    // volumetric Prony terms: history per particle [theta_old, theta_b,1 ... theta_b,n]
    const Material &m = materials[type_material[itype]];
    double p = m.bulk * theta[i];
    if (!m.volumetric_prony.empty()) {
      double *h = fix_family->atom_history[i];
      const auto &steps = volumetric_step[type_material[itype]];
      const double th = theta[i];
      for (size_t k = 0; k < m.volumetric_prony.size(); k++) {
        double &thb = h[1 + k];
        if (advance) {
          const double thb_new = steps[k].advance(h[0], th, thb);
          const double kk = m.volumetric_prony[k].fraction * m.bulk;
          if (tally_dissipation)
            energy_dissipated += kk * 0.5 * ((h[0] - thb) + (th - thb_new)) * (thb_new - thb);
          thb = thb_new;
        }
        p -= m.volumetric_prony[k].fraction * m.bulk * thb;
      }
      // positions changed between runs (displace_atoms, change_box) are a jump: the
      // dashpots do not move, the elastic part takes it
      h[0] = th;
    }
    double *c = particle_coef[i], *ce = bond_end_coef[i];
    c[THETA3] = theta3;
    c[INV_M] = inv_m;
    c[BULK_TERM] = 3.0 * p * inv_m;
    ce[SHEAR_TERM] = 15.0 * m.shear * inv_m;
    double back = 0.0;
    ce[BACK_TERM] = c[THETA3_BACK] = 0.0;
    if (split_history) {
      // the particle's part of the split history [theta_old / 3, thb]: the same update as a
      // bond's back extension (an elastic type's step moves nothing, its thb stays 0)
      double *hs = fix_family->atom_history[i] + fix_family->history_split_offset;
      const double modulus = deviatoric_half[itype].single_modulus;
      const RelaxationStep step = modulus > 0.0 ? split_step : RelaxationStep();
      const double theta3_old = hs[0], back_old = hs[1];
      back = advance ? step.advance(theta3_old, theta3, back_old) : back_old;
      if (tally_split) {
        // the particle's part of its dashpots' work over the step (dashpot_work): with its
        // bonds' sums for the pair list, kept for the bonds listed from both ends
        double *d = dashpot_coef[i];
        d[DASHPOT_X] = (theta3_old - back_old) + (theta3 - back);
        d[DASHPOT_Y] = back - back_old;
        d[DASHPOT_K] = 7.5 * modulus * inv_m;
        if (tally_pairs) {
          dashpot_sum[i][SUM_R0_R0] = dashpot_weight_r0_sq[i];
          energy_dissipated += dashpot_work(dashpot_sum[i], d);
        }
      }
      hs[0] = theta3;
      hs[1] = back;
      ce[BACK_TERM] = 15.0 * modulus * inv_m;
      c[THETA3_BACK] = back;
    }
    ce[SUM_TERM] = c[BULK_TERM] - ce[SHEAR_TERM] * theta3 + ce[BACK_TERM] * back;
  }
}

/* ----------------------------------------------------------------------
   the bond lists keep a bond broken since they were built (no weight, a negative slot), and
   its contact in the bond loop; the contact list just rebuilt holds it too (it excludes only
   intact bonds): a zero reference length takes it out of the bond loop's contact test
   (r < 0.9 r0), so that the pair's contact is counted once. Its other uses of r0 are
   multiplied by its zero weight or skipped for its slot.
------------------------------------------------------------------------- */

void PairPeriLPSVisco::hand_broken_bonds_to_contact()
{
  if (!broken_bonds_unhanded) return;
  broken_bonds_unhanded = false;
  for (BondList *l : {&pair_bonds, &directed_bonds})
    for (size_t b = 0; b < l->slot.size(); b++)
      if (l->slot[b] < 0) l->length0[b] = 0.0;
}

/* ----------------------------------------------------------------------
   bond b (of particle i) breaks: the family records it (damage, break records), the compact
   list keeps it with no weight and a negative slot, so that it neither acts nor breaks again.
   A bond of the pair list breaks at both ends when both are local.
------------------------------------------------------------------------- */

void PairPeriLPSVisco::break_bond(int i, int b, int kind, double partner_volume)
{
  fix_family->break_bond(i, directed_bonds.slot[b], kind, partner_volume);
  directed_bonds.slot[b] = -1 - directed_bonds.slot[b];
  directed_bonds.weight[b] = 0.0;
  bonds_broken_in_lists++;
  broken_bonds_unhanded = true;
  if (kind == 1) bonds_broken_tension += 0.5;
  else bonds_broken_compression += 0.5;
}

void PairPeriLPSVisco::break_pair_bond(int i, int b, int kind)
{
  BondList &l = pair_bonds;
  const int j = l.partner[b];
  const double *vfrac = atom->vfrac;
  fix_family->break_bond(i, l.slot[b], kind, vfrac[j]);
  double halves = 0.5;
  if (j < atom->nlocal) {
    // the partner's slot of i: searched only when a bond breaks
    const int *local_j = fix_family->partner_local[j];
    const tagint *partner_j = fix_family->partner[j];
    for (int kk = 0; kk < fix_family->npartner[j]; kk++)
      if (local_j[kk] == i && partner_j[kk] != 0) {
        fix_family->break_bond(j, kk, kind, vfrac[i]);
        halves += 0.5;
        break;
      }
  }
  // a bond with the split history leaves its ends' sums of w r0^2 (the dashpots' work)
  if (!dashpot_weight_r0_sq.empty() && b - l.start[i] < history_first[i + 1] - history_first[i])
    add_dashpot_weight_r0_sq(i, b, -1.0);
  if (weight_r0_sq_current) {
    // and its ends' sums of w r0^2 of the deviatoric energy (the subtraction of what was added)
    const double r0_sq = l.length0[b] * l.length0[b];
    weight_r0_sq[i] -= l.weight[b] * r0_sq;
    if (j < atom->nlocal) weight_r0_sq[j] -= l.partner_weight()[b] * r0_sq;
  }
  l.slot[b] = -1 - l.slot[b];
  l.weight[b] = 0.0;
  if (!l.weight_partner.empty()) l.weight_partner[b] = 0.0;
  bonds_broken_in_lists++;
  broken_bonds_unhanded = true;
  if (kind == 1) bonds_broken_tension += halves;
  else bonds_broken_compression += halves;
}

/* ----------------------------------------------------------------------
   the force states of particle i's bonds b0 .. b1 of the pair list where the dilatation pass
   found none near a threshold or in contact (most particles, most steps): the forces of
   compute_pair_bonds() and nothing else, the same operations in the same order, added to i's
   own force f_i. BACK: the bonds' back extensions eb (the split history not folded into e),
   back_extension[b - b0]. A loop of its own, so that the registers go to what it reads (in
   one loop with the failure, contact and history paths the compiler spilled and reloaded its
   array pointers on every bond)
------------------------------------------------------------------------- */

struct QuietBonds {
  const int *partner;
  const double *length0, *extension, *inverse_length, *weight, *weight_partner, *vfrac;
};

template <bool BACK, bool VIRIAL = false>
static PERI_VISCO_INLINE_BODY void quiet_pair_forces(const QuietBonds &l, int i, int b0, int b1,
                                                     const double *_noalias back_extension,
                                                     const double *_noalias end_coef,
                                                     const double *_noalias xp, int nlocal,
                                                     int ihi, double *_noalias fp,
                                                     double *_noalias f_other, double *f_i,
                                                     double *virial_i = nullptr)
{
  const int *_noalias partner_index = l.partner;
  const double *_noalias length0 = l.length0;
  const double *_noalias extension = l.extension;
  const double *_noalias inverse_length = l.inverse_length;
  const double *_noalias weight = l.weight;
  const double *_noalias weight_partner = l.weight_partner;
  const double *bi = end_coef + BOND_END_COEFFICIENTS * i;
  const double *_noalias vfrac = l.vfrac;
  const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
  double fx = f_i[0], fy = f_i[1], fz = f_i[2];
  double vxx = 0.0, vyy = 0.0, vzz = 0.0, vxy = 0.0, vxz = 0.0, vyz = 0.0;
  if (VIRIAL) {
    vxx = virial_i[0], vyy = virial_i[1], vzz = virial_i[2];
    vxy = virial_i[3], vxz = virial_i[4], vyz = virial_i[5];
  }
  const double volume_i = VIRIAL ? vfrac[i] : 0.0;
  for (int b = b0; b < b1; b++) {
    const int j = partner_index[b];
    const double *bj = end_coef + BOND_END_COEFFICIENTS * j;
    const double delx = xi - xp[3 * j];
    const double dely = yi - xp[3 * j + 1];
    const double delz = zi - xp[3 * j + 2];
    const double bond0 = length0[b], e = extension[b];
    const double t = BACK ? bond_force_state(bond0, e, back_extension[b - b0], bi, bj)
                          : bond_force_state(bond0, e, bi, bj);
    const double s = -t * inverse_length[b];
    const double force_i = s * weight[b];
    const double force_j = s * weight_partner[b];
    fx += delx * force_i;
    fy += dely * force_i;
    fz += delz * force_i;
    if (j < nlocal) {
      // j > i: a later particle of this share, one beyond it (another thread's)
      double *f_partner = (j < ihi) ? fp + 3 * j : f_other + 3 * j;
      f_partner[0] -= delx * force_j;
      f_partner[1] -= dely * force_j;
      f_partner[2] -= delz * force_j;
    }
    if (VIRIAL) {
      // both halves' virial, as the general loop sums it (ev_tally(i, i, ...) and (j, j, ...))
      const double fpair_i = 0.5 * force_i * volume_i;
      const double fpair_j = j < nlocal ? 0.5 * force_j * vfrac[j] : 0.0;
      const double fpair = fpair_i + fpair_j;
      vxx += delx * delx * fpair;
      vyy += dely * dely * fpair;
      vzz += delz * delz * fpair;
      vxy += delx * dely * fpair;
      vxz += delx * delz * fpair;
      vyz += dely * delz * fpair;
    }
  }
  f_i[0] = fx;
  f_i[1] = fy;
  f_i[2] = fz;
  if (VIRIAL) {
    virial_i[0] = vxx, virial_i[1] = vyy, virial_i[2] = vzz;
    virial_i[3] = vxy, virial_i[4] = vxz, virial_i[5] = vyz;
  }
}

/* ----------------------------------------------------------------------
   the bonds of the pair list: the same force state as the general loop below, computed once
   for both ends,
     f_i += -(t_ij + t_ji) w_i / r (x_i - x_j),  f_j -= -(t_ij + t_ji) w_j / r (x_i - x_j),
   w_i = omega beta V_j, w_j = omega beta V_i, with t_ij + t_ji = PeriVisco::bond_force_state
   (VISCO 1: with the split history's eb advanced once per bond; VISCO 2: both halves of the
   general series advanced once and kept in both ends' copies); energy and virial of each
   end's half as there
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   the per-atom virial of one bond's halves, as Pair::ev_tally(i, i, nlocal, 0, 0, 0, fpair_i,
   del) and ev_tally(j, j, ...) add it (0.5 v twice to each end; fpair_j 0 for a ghost j, whose
   owner tallies its half). The global virial is summed in the bond loop itself.
------------------------------------------------------------------------- */

void PairPeriLPSVisco::tally_bond_virial_atom(int i, int j, double fpair_i, double fpair_j,
                                              double delx, double dely, double delz)
{
  const double d[6] = {delx * delx, dely * dely, delz * delz, delx * dely, delx * delz,
                       dely * delz};
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k < 6; k++) vatom[i][k] += 0.5 * (d[k] * fpair_i);
  if (fpair_j != 0.0)
    for (int pass = 0; pass < 2; pass++)
      for (int k = 0; k < 6; k++) vatom[j][k] += 0.5 * (d[k] * fpair_j);
}

template <int VISCO, int EVFLAG>
PERI_VISCO_INLINE_BODY double PairPeriLPSVisco::compute_pair_bonds(int ilo, int ihi,
                                                                    double *f_beyond)
{
  // _noalias (LAMMPS's restrict): the force and history stores do not alias what the loop
  // reads, so that the compiler keeps the particle's coefficients and positions in registers
  double *_noalias fp = atom->f[0];
  double *_noalias f_other = f_beyond;
  const double *_noalias xp = atom->x[0];
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double *_noalias coef = particle_coef[0];
  const double *_noalias end_coef = bond_end_coef[0];
  const int *_noalias start = pair_bonds.start.data();
  const int *_noalias partner_index = pair_bonds.partner.data();
  const int *_noalias slot = pair_bonds.slot.data();
  const int *_noalias history_partner = history_partner_slot.data();
  const int *_noalias first_history = history_first.data();
  double *_noalias history = pair_history.data();
  const int *_noalias partner_type = pair_bonds.partner_type.data();
  const double *_noalias length0 = pair_bonds.length0.data();
  const double *_noalias weight = pair_bonds.weight.data();
  // the member's own pointer, the partner's weight chosen per bond (a restrict pointer chosen by
  // a condition loses its restrict, see partner_terms); quiet_pair_forces takes the pointer
  const double *_noalias weight_partner = pair_bonds.weight_partner.data();
  const bool same_weights = pair_bonds.weight_partner.empty();
  const double *_noalias extension = pair_bonds.extension.data();
  const char *near_limit = bonds_near_limit.data();
  const double *_noalias inverse_length = pair_bonds.inverse_length.data();
  const double contact_max = 1.35 * lattice_spacing;
  const DeviatoricHalf *half = deviatoric_half.data();
  // the history bonds' e is e - fold eb (lengths_and_terms); the failure test and the
  // energy take e from r. The split history's dashpots' work is summed by the dilatation pass
  const bool fold = VISCO == 1 && fold_back_extension;
  const QuietBonds quiet = {partner_index, length0, extension, inverse_length,
                            weight,        pair_bonds.partner_weight(), vfrac};

  const int per_bond = fix_family->history_per_bond;
  const int stride_half = per_bond / 2;
  // set by compute_dilatation() for this force call
  const bool advance = VISCO && history_advances;
  double dissipated = 0.0;
  // the global energy and virial summed in copies of their own (the members would be loaded
  // and stored at each bond), in the order the members would get them; where computes take the
  // pair tally callbacks (the compute .../tally styles), the calls themselves
  const bool callbacks = EVFLAG && num_tally_compute > 0;
  // the deviatoric energy per bond for the general series only: the others' comes from the
  // dilatation pass's sums (deviatoric_energy, with the volumetric one per particle)
  const bool energy_per_bond = EVFLAG && eflag_either && VISCO == 2;
  // with the energy and virial tallied, the particles away from their thresholds take the
  // quiet loop with its virial, where no per-atom virial or tally callback is asked for
  const bool quiet_tallied = EVFLAG && VISCO < 2 && !callbacks && !vflag_atom;
  double energy_sum = 0.0, virial_sum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (EVFLAG) {
    energy_sum = eng_vdwl;
    for (int k = 0; k < 6; k++) virial_sum[k] = virial[k];
  }

  for (int i = ilo; i < ihi; i++) {
    if (start[i] == start[i + 1]) continue;
    const double *ci = coef + PARTICLE_COEFFICIENTS * i;
    const double *bi = end_coef + BOND_END_COEFFICIENTS * i;
    const int itype = type[i];
    const TensionCompressionFailure *failure_i = failure[itype];
    // the bond loop's failure and contact tests where the dilatation pass found them needed
    // for a bond of i this step; energy and virial are tallied with them
    // with the energy and virial tallied (EVFLAG) and no quiet loop for them, every particle
    // takes the loop below, but only those that the dilatation pass found near a threshold or
    // in contact need its tests (r, contact, failure)
    const bool tests_i = near_limit[i] != 0;
    const bool near_limit_i = tests_i || (EVFLAG && !quiet_tallied);
    double fx = 0.0, fy = 0.0, fz = 0.0, energy_i = 0.0, dissipated_i = 0.0;
    // the virial of i's bonds (both halves) and the energy of their local partners' halves,
    // added to the global sums after them
    double virial_xx = 0.0, virial_yy = 0.0, virial_zz = 0.0, virial_xy = 0.0,
           virial_xz = 0.0, virial_yz = 0.0, energy_partners = 0.0;
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    // the bonds of i with history come first in its list (refresh_bond_cache): bond
    // start[i] + k has history first_history[i] + k
    const int with_history = VISCO ? first_history[i + 1] - first_history[i] : 0;
    const int history_end = start[i] + with_history;
    // the split history: eb per bond; the general one: both halves per bond
    const int stride = VISCO == 1 ? 1 : per_bond;
    double *_noalias history_i = VISCO ? history + (size_t) first_history[i] * stride : nullptr;

    if (VISCO < 2 && !near_limit_i) {
      // the bonds with the split history's eb (first in i's list), then the others: one sum
      // of i's force in bond order, as in the loop below; the virial where it is tallied, in
      // the loop's order
      const bool back = VISCO == 1 && !fold;
      const int b_back = back ? history_end : start[i];
      double f_i[3] = {0.0, 0.0, 0.0};
      if (EVFLAG && vflag_global) {
        double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        if (back)
          quiet_pair_forces<true, true>(quiet, i, start[i], history_end, history_i, end_coef, xp,
                                        nlocal, ihi, fp, f_other, f_i, v);
        quiet_pair_forces<false, true>(quiet, i, b_back, start[i + 1], nullptr, end_coef, xp,
                                       nlocal, ihi, fp, f_other, f_i, v);
        for (int k = 0; k < 6; k++) virial_sum[k] += v[k];
      } else {
        if (back)
          quiet_pair_forces<true>(quiet, i, start[i], history_end, history_i, end_coef, xp,
                                  nlocal, ihi, fp, f_other, f_i);
        quiet_pair_forces<false>(quiet, i, b_back, start[i + 1], nullptr, end_coef, xp, nlocal,
                                 ihi, fp, f_other, f_i);
      }
      fp[3 * i] += f_i[0];
      fp[3 * i + 1] += f_i[1];
      fp[3 * i + 2] += f_i[2];
      continue;
    }
    for (int b = start[i]; b < start[i + 1]; b++) {
      const int j = partner_index[b];
      const double *bj = end_coef + BOND_END_COEFFICIENTS * j;
      const double delx = xi - xp[3 * j];
      const double dely = yi - xp[3 * j + 1];
      const double delz = zi - xp[3 * j + 2];
      const double bond0 = length0[b];
      const double e = extension[b];
      // j's weight omega beta V_i
      const double weight_j = same_weights ? weight[b] : weight_partner[b];
      const bool local_j = j < nlocal;
      const bool with_history_b = VISCO && b < history_end;
      double *h = with_history_b ? history_i + (size_t) (b - start[i]) * stride : nullptr;
      double t;
      if (VISCO == 1 && with_history_b && !fold) {
        // the split history, advanced by the dilatation pass (a broken bond's too: nothing
        // reads it, its weights are 0): the bond's back extension (folded into e there when
        // both ends have the same G_1 / G: the elastic expression below)
        t = bond_force_state(bond0, e, h[0], bi, bj);
      } else if (VISCO == 2 && with_history_b && slot[b] >= 0) {
        // the general series, [i's half, j's half]; the dissipation of j's half here too
        // when j is local
        const int jtype = partner_type[b];
        const double *cj = coef + PARTICLE_COEFFICIENTS * j;
        const double scale_i = 15.0 * ci[INV_M] * weight[b];
        const int n = first_history[i] + b - start[i];
        const double scale_j = history_partner[n] >= 0 ? 15.0 * cj[INV_M] * weight_j : 0.0;
        double t_i = ci[BULK_TERM] * bond0 + bi[SHEAR_TERM] * (e - ci[THETA3] * bond0);
        double t_j = cj[BULK_TERM] * bond0 + bj[SHEAR_TERM] * (e - cj[THETA3] * bond0);
        t_i -= 15.0 * ci[INV_M] *
            half[itype].advance(h, e - ci[THETA3] * bond0, advance, scale_i, dissipated_i);
        t_j -= 15.0 * cj[INV_M] *
            half[jtype].advance(h + stride_half, e - cj[THETA3] * bond0, advance, scale_j,
                                dissipated_i);
        t = t_i + t_j;
      } else {
        t = bond_force_state(bond0, e, bi, bj);
      }
      const double s = -t * inverse_length[b];
      double f_i = s * weight[b];
      double f_j = s * weight_j;
      double e_bond = e;
      // the others' extension is the list's (the same bits as from r, but for a viscoelastic
      // bond's, which may hold e - fold eb)
      if (tests_i || (energy_per_bond && with_history_b)) {
        // the deformed length and extension as the dilatation pass computed them (the same
        // bits)
        const double r = sqrt(delx * delx + dely * dely + delz * delz);
        e_bond = bond_extension(r, bond0);
        if (r < contact_max && r < 0.9 * bond0) {
          // a bonded pair pressed together also gets the short-range contact force (as any
          // two particles do), along the bond like its own; its energy here, its virial with
          // the bond's
          double energy;
          const double c = contact_coefficient(itype, partner_type[b], r, bond0, energy);
          f_i += c * vfrac[j];
          f_j += c * vfrac[i];
          if (EVFLAG && eflag_either) {
            const double pair_energy = energy * vfrac[j];
            if (callbacks) {
              eng_vdwl = energy_sum;
              ev_tally(i, j, nlocal, 0, pair_energy, 0.0, 0.0, delx, dely, delz);
              energy_sum = eng_vdwl;
            } else {
              // ev_tally's sums of it (a zero virial changes none)
              const double half_energy = 0.5 * pair_energy;
              if (eflag_global) {
                energy_sum += half_energy;
                if (local_j) energy_sum += half_energy;
              }
              if (eflag_atom) {
                const double atom_half = 0.5 * (pair_energy + 0.0);
                eatom[i] += atom_half;
                if (local_j) eatom[j] += atom_half;
              }
            }
          }
        }
      }
      fx += delx * f_i;
      fy += dely * f_i;
      fz += delz * f_i;
      if (local_j) {
        // j > i: a later particle of this share, one beyond it (another thread's)
        double *f_partner = (j < ihi) ? fp + 3 * j : f_other + 3 * j;
        f_partner[0] -= delx * f_j;
        f_partner[1] -= dely * f_j;
        f_partner[2] -= delz * f_j;
      }
      // the failure test (and energy) only where the dilatation pass found a bond of i near
      // its threshold (or in contact) this step
      if (!near_limit_i) continue;
      if (EVFLAG && vflag_either) {
        if (callbacks) {
          ev_tally(i, i, nlocal, 0, 0.0, 0.0, 0.5 * f_i * vfrac[i], delx, dely, delz);
          if (local_j)
            ev_tally(j, j, nlocal, 0, 0.0, 0.0, 0.5 * f_j * vfrac[j], delx, dely, delz);
        } else {
          // the bond's virial, both halves (ev_tally(i, i, ...) and (j, j, ...): 0.5 v twice
          // each) in i's partial sums
          const double fpair_i = 0.5 * f_i * vfrac[i];
          const double fpair_j = local_j ? 0.5 * f_j * vfrac[j] : 0.0;
          const double fpair = fpair_i + fpair_j;
          virial_xx += delx * delx * fpair;
          virial_yy += dely * dely * fpair;
          virial_zz += delz * delz * fpair;
          virial_xy += delx * dely * fpair;
          virial_xz += delx * delz * fpair;
          virial_yz += dely * delz * fpair;
          if (vflag_atom) tally_bond_virial_atom(i, j, fpair_i, fpair_j, delx, dely, delz);
        }
      }
      if (slot[b] < 0) continue;
      const int jtype = partner_type[b];
      if (energy_per_bond) {
        // deviatoric strain energy density of each half (Silling et al. 2007, Eq. 95)
        const double *cj = coef + PARTICLE_COEFFICIENTS * j;
        const double ed_i = e_bond - ci[THETA3] * bond0, ed_j = e_bond - cj[THETA3] * bond0;
        double w_i, w_j;
        if (VISCO == 1 && h) {
          w_i = half[itype].energy_one_term(ed_i, h[0] - bond0 * ci[THETA3_BACK]);
          w_j = half[jtype].energy_one_term(ed_j, h[0] - bond0 * cj[THETA3_BACK]);
        } else {
          w_i = half[itype].energy(h, ed_i);
          w_j = half[jtype].energy(h ? h + stride_half : nullptr, ed_j);
        }
        energy_i += 7.5 * ci[INV_M] * w_i * weight[b];
        if (local_j) {
          const double energy_j = 7.5 * cj[INV_M] * w_j * weight_j;
          // summed over i's bonds, added to the global sum after them
          if (eflag_global) energy_partners += energy_j;
          if (eflag_atom) eatom[j] += energy_j;
        }
      }
      // (no bond of a particle away from its thresholds can break this step)
      if (!tests_i) continue;
      const int broken = failure_i[jtype].check(e_bond, bond0);
      if (broken) {
        // rare, and it writes both ends' family records
#if defined(_OPENMP)
#pragma omp critical(peri_visco_break_bond)
#endif
        break_pair_bond(i, b, broken);
      }
    }
    fp[3 * i] += fx;
    fp[3 * i + 1] += fy;
    fp[3 * i + 2] += fz;
    dissipated += dissipated_i;
    if (EVFLAG && eflag_either) {
      if (eflag_global) energy_sum += energy_i + energy_partners;
      if (eflag_atom) eatom[i] += energy_i;
    }
    if (EVFLAG && vflag_global && !callbacks) {
      virial_sum[0] += virial_xx;
      virial_sum[1] += virial_yy;
      virial_sum[2] += virial_zz;
      virial_sum[3] += virial_xy;
      virial_sum[4] += virial_xz;
      virial_sum[5] += virial_yz;
    }
  }
  if (EVFLAG) {
    eng_vdwl = energy_sum;
    if (!callbacks)
      for (int k = 0; k < 6; k++) virial[k] = virial_sum[k];
  }
  return dissipated;
}

// the steps without energy or virial, the bond loop compiled for each ISA of the SIMD clones:
// the scalar loop gains from AVX's three-operand forms and AVX-512's 32 registers (fewer
// copies and spills), and the clones give the same bits (no FMA, see above)
PERI_VISCO_SIMD_CLONES double PairPeriLPSVisco::pair_bond_steps(int visco, int ilo, int ihi,
                                                                double *f_beyond)
{
  if (visco == 1) return compute_pair_bonds<1, 0>(ilo, ihi, f_beyond);
  if (visco == 2) return compute_pair_bonds<2, 0>(ilo, ihi, f_beyond);
  return compute_pair_bonds<0, 0>(ilo, ihi, f_beyond);
}

// the steps with energy or virial (serial), compiled for each ISA the same way: the general
// loop with its tallies keeps more of its values in AVX-512's registers
PERI_VISCO_SIMD_CLONES double PairPeriLPSVisco::pair_bond_steps_tallied(int visco)
{
  const int nlocal = atom->nlocal;
  if (visco == 1) return compute_pair_bonds<1, 1>(0, nlocal, nullptr);
  if (visco == 2) return compute_pair_bonds<2, 1>(0, nlocal, nullptr);
  return compute_pair_bonds<0, 1>(0, nlocal, nullptr);
}

/* ----------------------------------------------------------------------
   bond forces, viscoelastic history and failure. Scalar force state of one half:
     t_ij = omega / m_i [3 p_i r0 + 15 (G_i ed_i - sum_k G_ik eb_ik)],  ed_i = e - theta_i r0 / 3
   (LPS, Silling et al. 2007 Eq. 96; Prony/SLS split of the deviatoric part, Mitchell 2011;
   paper Eqs. 13-19). Force density on i: (t_ij + t_ji) V_j beta along the bond.
   Written with the particle coefficients a = 3 p / m, b = 15 G / m and the bond weight
   w = omega beta V_j: f = -(a_i r0 + b_i ed_i - (15 / m_i) sum_k G_ik eb_ik + (j's half)) w / r.
   Bonds listed from both ends (a viscoelastic half, or kernel generic) take this loop; the
   elastic pairs take compute_pair_bonds().
------------------------------------------------------------------------- */

template <int VISCO, int EFLAG> void PairPeriLPSVisco::compute_directed_bonds()
{
  double **f = atom->f;
  double **x = atom->x;
  double *vfrac = atom->vfrac;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  double **coef = particle_coef;
  double **end_coef = bond_end_coef;
  const int *start = directed_bonds.start.data();
  const int *partner_index = directed_bonds.partner.data();
  int *slot = directed_bonds.slot.data();
  const int *partner_type = directed_bonds.partner_type.data();
  const double *length0 = directed_bonds.length0.data();
  double *weight = directed_bonds.weight.data();
  const double *length = directed_bonds.length.data();
  const double *inverse_length = directed_bonds.inverse_length.data();

  const double contact_max = 1.35 * lattice_spacing;
  const DeviatoricHalf *half = deviatoric_half.data();
  const bool bond_visco = VISCO && fix_family->history_per_bond > 0;
  const int per_bond = fix_family->history_per_bond;
  const int stride_half = per_bond / 2;
  // set by compute_dilatation() for this force call
  const bool advance = VISCO && history_advances;
  double dissipated = 0.0;

  for (int i = 0; i < nlocal; i++) {
    const double *ci = coef[i], *bi = end_coef[i];
    if (ci[INV_M] == 0.0) continue;
    // the volumetric energy below is per particle, also of particles with pair bonds only
    if (!EFLAG && start[i] == start[i + 1]) continue;
    const int itype = type[i];
    const int imat = type_material[itype];
    const Material &mi = materials[imat];
    const bool bond_visco_i = bond_visco && fix_family->has_bond_history(i);
    const PeriVisco::TensionCompressionFailure *failure_i = failure[itype];
    double fx = f[i][0], fy = f[i][1], fz = f[i][2];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];

    double energy_dev = 0.0;
    for (int b = start[i]; b < start[i + 1]; b++) {
      const int j = partner_index[b];
      const double *cj = coef[j], *bj = end_coef[j];
      if (cj[INV_M] == 0.0) continue;
      const int jj = slot[b] >= 0 ? slot[b] : -1 - slot[b];
      const int jtype = partner_type[b];

      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double r = length[b];
      const double bond0 = length0[b];
      const double e = bond_extension(r, bond0);
      const double w = weight[b];

      const double ed_i = e - ci[THETA3] * bond0;
      const double ed_j = e - cj[THETA3] * bond0;
      double t;
      double *h = nullptr;
      if (bond_visco_i && slot[b] >= 0) h = fix_family->bond_history[i].data() + jj * per_bond;
      if (h && split_history) {
        // the split history [e_old, eb] (i's copy); the dissipation of i's own half only
        const double e_old = h[0], eb_old = h[1];
        const double eb = advance ? split_step.advance(e_old, e, eb_old) : eb_old;
        if (advance && tally_dissipation)
          dissipated += dashpot_work(bond0, (e_old - eb_old) + (e - eb), eb - eb_old, w,
                                     dashpot_coef[i]);
        h[0] = e;
        h[1] = eb;
        t = bond_force_state(bond0, e, eb, bi, bj);
      } else if (h) {
        // h[0..stride_half): i's half [ed_old, eb_1..], then j's half; the dissipation of
        // i's own half only
        double t_i = ci[BULK_TERM] * bond0 + bi[SHEAR_TERM] * ed_i;
        double t_j = cj[BULK_TERM] * bond0 + bj[SHEAR_TERM] * ed_j;
        t_i -= 15.0 * ci[INV_M] *
            half[itype].advance(h, ed_i, advance, 15.0 * ci[INV_M] * w, dissipated);
        t_j -= 15.0 * cj[INV_M] * half[jtype].advance(h + stride_half, ed_j, advance, 0.0, dissipated);
        t = t_i + t_j;
      } else {
        t = bond_force_state(bond0, e, bi, bj);
      }

      double fbond = -t * w * inverse_length[b];
      if (r < contact_max && r < 0.9 * bond0) {
        // contact of a bonded pair pressed together, i's side (j takes its own), along the bond
        double energy;
        fbond += contact_coefficient(itype, jtype, r, bond0, energy) * vfrac[j];
        if (EFLAG) ev_tally(i, i, nlocal, 0, 0.5 * energy * vfrac[j], 0.0, 0.0, delx, dely, delz);
      }
      fx += delx * fbond;
      fy += dely * fbond;
      fz += delz * fbond;

      // deviatoric strain energy density of i's half (Silling et al. 2007, Eq. 95)
      if (EFLAG && slot[b] >= 0) {
        const double w_i = (h && split_history)
            ? half[itype].energy_one_term(ed_i, h[1] - bond0 * ci[THETA3_BACK])
            : half[itype].energy(h, ed_i);
        energy_dev += 7.5 * ci[INV_M] * w_i * w;
      }
      if (vflag_either) ev_tally(i, i, nlocal, 0, 0.0, 0.0, 0.5 * fbond * vfrac[i], delx, dely, delz);

      if (slot[b] < 0) continue;
      const int broken = failure_i[jtype].check(e, bond0);
      if (broken) break_bond(i, b, broken, vfrac[j]);
    }
    f[i][0] = fx;
    f[i][1] = fy;
    f[i][2] = fz;

    if (EFLAG) {
      // volumetric strain energy density
      const double theta_i = theta[i];
      double w_vol = 0.5 * mi.long_term_bulk() * theta_i * theta_i;
      if (!mi.volumetric_prony.empty()) {
        const double *h = fix_family->atom_history[i];
        for (size_t k = 0; k < mi.volumetric_prony.size(); k++) {
          const double x_k = theta_i - h[1 + k];
          w_vol += 0.5 * mi.volumetric_prony[k].fraction * mi.bulk * x_k * x_k;
        }
      }
      double w = w_vol + energy_dev;
      if (energy_from_sums) {
        // the pair list's bonds of i (both of its lists' halves are i's energy)
        const DeviatoricHalf &h = half[itype];
        w += deviatoric_energy(deviatoric_energy_sum[i], ci[THETA3], ci[THETA3_BACK], h.long_term_shear,
                               h.single_modulus, ci[INV_M]);
      }
      if (eflag_global) eng_vdwl += w;
      if (eflag_atom) eatom[i] += w;
    }
  }
  if (tally_dissipation) energy_dissipated += dissipated;
}

/* ---------------------------------------------------------------------- */

int PairPeriLPSVisco::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                        int * /*pbc*/)
{
  int m = 0;
  for (int i = 0; i < n; i++) {
    const int j = list[i];
    for (int k = 0; k < PARTICLE_COEFFICIENTS; k++) buf[m++] = particle_coef[j][k];
    for (int k = 0; k <= BACK_TERM; k++) buf[m++] = bond_end_coef[j][k];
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
    for (int k = 0; k <= BACK_TERM; k++) bond_end_coef[i][k] = buf[m++];
  }
}

/* ----------------------------------------------------------------------
   restart: materials are written as the keyword text they were read from, so that the
   same parser reads them back
------------------------------------------------------------------------- */

static std::string material_to_keywords(const Material &m)
{
  std::string s = fmt::format("bulk {:.17g} shear {:.17g} horizon {:.17g}", m.bulk, m.shear,
                              m.horizon);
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
  out << "kernel " << (generic_kernel ? "generic" : "fast") << "\n";
  const char *setting[] = {"auto", "yes", "no"};
  out << "dissipation " << setting[dissipation_setting] << "\n";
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
  if (in >> word >> kernel && word == "kernel") generic_kernel = (kernel == "generic");
  std::string tally;
  if (in >> word >> tally && word == "dissipation")
    dissipation_setting = tally == "auto" ? DISSIPATION_AUTO
        : tally == "yes"                  ? DISSIPATION_YES
                                          : DISSIPATION_NO;
}

/* ---------------------------------------------------------------------- */

double PairPeriLPSVisco::memory_usage()
{
  // theta, particle_coef, bond_end_coef, dashpot_coef, dashpot_sum, deviatoric_energy_sum
  double bytes = (1.0 + PARTICLE_COEFFICIENTS + BOND_END_COEFFICIENTS + DASHPOT_COEFFICIENTS +
                  DASHPOT_SUMS + DEVIATORIC_ENERGY_SUMS) * nmax * sizeof(double);
  for (const auto &v : thread_force) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_theta) bytes += v.capacity() * sizeof(double);
  for (const auto &v : thread_dashpot_sum) bytes += v.capacity() * sizeof(double);
  bytes += (pair_history.capacity() + dashpot_weight_r0_sq.capacity() + weight_r0_sq.capacity()) *
          sizeof(double) +
      (history_first.capacity() + history_partner_slot.capacity() + contact_start.capacity() +
       contact_partner.capacity() + contact_mark.capacity()) * sizeof(int) +
      contact_reference_x.capacity() * sizeof(double) +
      contact_found.capacity() * sizeof(std::pair<int, int>) + contact_search.memory_usage();
  for (const BondList *l : {&pair_bonds, &directed_bonds})
    bytes += (l->start.capacity() + l->partner.capacity() + l->slot.capacity() +
              l->partner_type.capacity()) * sizeof(int) +
        (l->length0.capacity() + l->weight.capacity() + l->weight_partner.capacity() +
         l->length.capacity() + l->extension.capacity() + l->inverse_length.capacity()) *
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
