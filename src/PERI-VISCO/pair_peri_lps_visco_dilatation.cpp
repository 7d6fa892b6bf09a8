/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: the dilatation pass, the first of a step's two passes
   over the bonds: deformed lengths, extensions, the dilatation theta (Silling et al. 2007,
   Eq. 89), the split history's back extensions, the sums of the dashpots' work and of the
   strain energy, and each particle's coefficients for the force pass.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "fix_peri_neigh_visco.h"
#include "peri_pmb_law.h"
#include "peri_simd.h"
#include "peri_surface_correction.h"
#include "update.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;
using namespace PeriVisco;

// bonds per particle taken at a time by the SIMD loops of the dilatation pass (stack buffers)
static constexpr int TERM_CHUNK = 64;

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
  // of PeriVisco::DeviatoricEnergySum, in their rows (beyond this share: a thread's own rows,
  // in place of theta's, dilatation_other)
  const double *bond_e, *bond_d;
  int with_history;
  double *energy;
  // SURFACE: the bonds' factors q_ij, q_ji and the back extensions eb of the first
  // 'with_history' (advanced, or null: none), the ends' PeriVisco::SurfaceSum rows (local of
  // this share, local beyond it: surface_other), i's own continued in surface_i
  const double *factor, *factor_partner, *back_extension;
  double *surface, *surface_other, *surface_i;
};

// SURFACE: the corrected theta's term q w r0 e and the cross sum's w r0 eb of one bond end
static inline void add_surface_terms(double *_noalias sums, double factor, double weight,
                                     double length0, double term, const double *back_extension,
                                     int k, int with_history)
{
  sums[SURFACE_R0_E] += factor * (weight * term);
  if (back_extension && k < with_history)
    sums[SURFACE_R0_EB] += weight * (length0 * back_extension[k]);
}

// ENERGY: bond k's terms of its partner's PeriVisco::DeviatoricEnergySum, theta's with them
static inline void add_partner_energy(double *_noalias energy_j, const PartnerTerms &t, int k)
{
  const double w = t.weight_partner[k];
  energy_j[ENERGY_R0_E] += w * t.term[k];
  const double e = t.bond_e[k];
  energy_j[ENERGY_E_E] += w * (e * e);
  if (k < t.with_history) {
    const double d = t.bond_d[k];
    energy_j[ENERGY_D_D] += w * (d * d);
    energy_j[ENERGY_R0_D] += w * (t.length0[k] * d);
  }
}

template <bool ENERGY, bool SURFACE>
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
    if (SURFACE)
      add_surface_terms(t.surface_i, t.factor[k], weight[k], length0[k], term[k],
                        t.back_extension, k, t.with_history);
    // j > i: a later particle, of this share or beyond it
    if (j < ihi) {
      if (SURFACE)
        add_surface_terms(t.surface + SURFACE_SUMS * j, t.factor_partner[k], weight_partner[k],
                          length0[k], term[k], t.back_extension, k, t.with_history);
      // with ENERGY theta's sum goes to the partner's row of energy sums (ENERGY_R0_E: one
      // cache line per partner for all its sums), copied to theta after the pass
      if (ENERGY) add_partner_energy(t.energy + DEVIATORIC_ENERGY_SUMS * j, t, k);
      else dilatation[j] += weight_partner[k] * term[k];
      if (k < tallied)
        add_dashpot(dashpot + DASHPOT_SUMS * j, weight_partner[k], length0[k], dashpot_x[k],
                    dashpot_y[k]);
    } else if (j < nlocal) {
      // with ENERGY theta's sum and the energy sums to the thread's rows of them, added to the
      // partner's after the threads, as theta's are to theta
      if (ENERGY) add_partner_energy(dilatation_other + DEVIATORIC_ENERGY_SUMS * j, t, k);
      else dilatation_other[j] += weight_partner[k] * term[k];
      if (SURFACE)
        add_surface_terms(t.surface_other + SURFACE_SUMS * j, t.factor_partner[k],
                          weight_partner[k], length0[k], term[k], t.back_extension, k,
                          t.with_history);
      if (k < tallied)
        add_dashpot(dashpot_other + DASHPOT_SUMS * j, weight_partner[k], length0[k],
                    dashpot_x[k], dashpot_y[k]);
    }
  }
  return sum;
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
   theta_i = (3 / m_i) sum_j omega r0 e V_j beta  (LPS dilatation), and the bulk term
   p_i = K_inf theta + sum_k K_k (theta - theta_b,k) with the volumetric history advanced;
   each bond's deformed length is kept for the force pass. Not itself a SIMD clone: the
   compiler would vectorize the gather of the partners' positions from scalar loads, slower
   than the scalar loop (the cylinder's dilatation pass 1.08x the time, measured)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::dilatation_pairs(int ilo, int ihi, double *theta_beyond,
                                        double *sum_beyond, double *surface_beyond)
{
  if (energy_from_sums)
    dilatation_pair_forms<true>(ilo, ihi, theta_beyond, sum_beyond, surface_beyond);
  else
    dilatation_pair_forms<false>(ilo, ihi, theta_beyond, sum_beyond, surface_beyond);
}

// ENERGY: with the pair list's deviatoric-energy sums (energy_from_sums), a function of its own,
// so that the steps without them keep their registers and layout (one function for both took the
// plate's steps 1.04x their time, its dilatation pass 1.06x, once the threads' energy rows were
// added to it)
template <bool ENERGY>
void PairPeriLPSVisco::dilatation_pair_forms(int ilo, int ihi, double *theta_beyond,
                                             double *sum_beyond, double *surface_beyond)
{
  const double *_noalias xp = atom->x[0];
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int *_noalias start = pair_bonds.start.data();
  // the end of each particle's bonds this pass takes (compute(): its viscoelastic ones alone on
  // a lattice step, whose elastic ones PeriVisco::LatticeBonds takes)
  const int *_noalias end = pair_list_end;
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
  // the surface correction's sums (peri_surface_correction.h) to both ends
  const bool corrected = surface != SURFACE_NONE;
  double *surface = corrected ? surface_sums.data() : nullptr;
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
    double surface_i[SURFACE_SUMS] = {0.0, 0.0};
    for (int first = start[i]; first < end[i]; first += TERM_CHUNK) {
      const int last = MIN(first + TERM_CHUNK, end[i]);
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
      if (ENERGY) {
        // i's parts of its deviatoric energy (bond_e, bond_d for the partners'), SIMD loops
        const double *_noalias e_list = extension + first;
        const double *_noalias w = weight + first;
        const double *_noalias r0 = length0 + first;
        const double *_noalias eb =
            split ? history + first_history[i] + first - start[i] : nullptr;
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
                                     ENERGY ? deviatoric_energy_sum[0] : nullptr,
                                     corrected ? pair_bonds.factor.data() + first : nullptr,
                                     corrected ? pair_bonds.factor_partner.data() + first
                                               : nullptr,
                                     split ? history + first_history[i] + first - start[i]
                                           : nullptr,
                                     surface,
                                     surface_beyond,
                                     surface_i};
      const int count = last - first, tallied = tally ? with_history : 0;
#define PARTNER_TERMS(ENERGY, SURFACE)                                                           \
  partner_terms<ENERGY, SURFACE>(partners, count, tallied, ihi, nlocal, sum, dilatation,         \
                                 dilatation_other, dashpot, dashpot_other)
      if (corrected)
        sum = PARTNER_TERMS(ENERGY, true);
      else
        sum = PARTNER_TERMS(ENERGY, false);
#undef PARTNER_TERMS
    }
    if (ENERGY) deviatoric_energy_sum[i][ENERGY_R0_E] += sum;
    else dilatation[i] += sum;
    if (corrected)
      for (int k = 0; k < SURFACE_SUMS; k++) surface[SURFACE_SUMS * i + k] += surface_i[k];
    near_limit[i] = (char) near_limit_i;
  }
}

/* ----------------------------------------------------------------------
   the surface correction's cross sum with the general Prony series (peri_surface_correction.h):
     C_i = sum_j w r0 (ed - sum_k (G_k / G) eb_k'),  ed = e - theta_i r0 / 3,
   eb_k' i's half's back extensions as the force pass advances them this step. The advance is
   linear in this step's ed, which needs the corrected theta this pass is forming, so
   (DeviatoricHalf::back_sum_before, back_rate)
     sum_j w r0 sum_k G_k eb_k' = B_i + R_i (sum w r0 e - theta_i / 3 sum w r0^2),
   B_i = sum_j w r0 back_sum_before (the history before the force pass moves it), R_i =
   back_rate. The list from both ends sums B_i with theta's terms; this adds the pair list's to
   both local ends of each of its bonds with history (a broken bond has no weights)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::add_general_back_sums()
{
  if (pair_history.empty() || pair_history_split) return;
  const BondList &l = pair_bonds;
  const double *weight_partner = l.partner_weight();
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int per_bond = fix_family->history_per_bond;
  const bool advance = history_advances;
  double *sums = surface_sums.data();
  for_each_history_bond([&](int i, int b, int n) {
    // [i's half, j's half]
    const double *h = pair_history.data() + (size_t) n * per_bond;
    const double r0 = l.length0[b];
    sums[SURFACE_SUMS * i + SURFACE_R0_EB] +=
        l.weight[b] * (r0 * deviatoric_half[type[i]].back_sum_before(h, advance));
    const int j = l.partner[b];
    if (j < nlocal)
      sums[SURFACE_SUMS * j + SURFACE_R0_EB] += weight_partner[b] *
          (r0 * deviatoric_half[type[j]].back_sum_before(h + per_bond / 2, advance));
  });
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
    std::fill(deviatoric_energy_sum[0],
              deviatoric_energy_sum[0] + DEVIATORIC_ENERGY_SUMS * nlocal, 0.0);
  }
  // the surface correction's sums (SurfaceSum), of both lists
  const bool corrected = surface != SURFACE_NONE;
  if (corrected) {
    surface_sums.assign(SURFACE_SUMS * (size_t) nlocal, 0.0);
    if (threads > 1)
      for (auto &v : thread_surface_sums)
        if (v.size() < SURFACE_SUMS * (size_t) nlocal) v.resize(SURFACE_SUMS * (size_t) nmax);
  }
  if (energy_from_sums && threads > 1) {
    thread_energy_sums.resize(threads);
    for (auto &v : thread_energy_sums)
      if (v.size() < DEVIATORIC_ENERGY_SUMS * (size_t) nlocal)
        v.resize(DEVIATORIC_ENERGY_SUMS * (size_t) nmax);
  }
  if (threads == 1) {
    // (where the lattice takes every bond, lists_idle, the pair list's pass has none to take)
    if (!lists_idle) dilatation_pairs(0, nlocal, nullptr, nullptr, nullptr);
    // with the global energy from the force states (compute(): energy_from_forces), the sums
    // it takes from this pass; with the energy from the pair list's sums (energy_from_sums),
    // theta's and w e^2 into their rows (DeviatoricEnergySum), theta's copied from there below
    if (lattice_step) {
      const bool sums = energy_from_sums || (energy_from_forces && eflag_global);
      const RelaxationStep step = history_advances ? split_step : RelaxationStep();
      lattice_bonds.dilatation(nlocal, atom->x, energy_from_sums ? nullptr : theta, sums,
                               lattice_history_step, &step);
      if (energy_from_sums)
        lattice_bonds.add_energy_sums(nlocal, deviatoric_energy_sum[0], DEVIATORIC_ENERGY_SUMS,
                                      ENERGY_R0_E, ENERGY_E_E, ENERGY_D_D, ENERGY_R0_D);
    }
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
      double *own_surface = corrected ? thread_surface_sums[t].data() : nullptr;
      if (corrected) std::fill(own_surface, own_surface + SURFACE_SUMS * nlocal, 0.0);
      // with the energy sums, the rows of them beyond the share in place of theta's
      double *own_energy = energy_from_sums ? thread_energy_sums[t].data() : nullptr;
      if (energy_from_sums)
        std::fill(own_energy, own_energy + DEVIATORIC_ENERGY_SUMS * nlocal, 0.0);
      dilatation_pairs(thread_first[t], thread_first[t + 1], energy_from_sums ? own_energy : own,
                       own_sum, own_surface);
#if defined(_OPENMP)
#pragma omp barrier
#endif
      const int klo = (int) ((long) nlocal * t / threads);
      const int khi = (int) ((long) nlocal * (t + 1) / threads);
      for (int s = 0; s < threads; s++) {
        const double *other = thread_theta[s].data();
        for (int k = klo; k < khi; k++) theta[k] += other[k];
        if (energy_from_sums) {
          // theta's sum is the rows' ENERGY_R0_E there (copied to theta below)
          const double *other_energy = thread_energy_sums[s].data();
          double *sums = deviatoric_energy_sum[0];
          for (int k = DEVIATORIC_ENERGY_SUMS * klo; k < DEVIATORIC_ENERGY_SUMS * khi; k++)
            sums[k] += other_energy[k];
        }
        if (corrected) {
          const double *other_surface = thread_surface_sums[s].data();
          double *sums = surface_sums.data();
          for (int k = SURFACE_SUMS * klo; k < SURFACE_SUMS * khi; k++)
            sums[k] += other_surface[k];
        }
        if (!tally_pairs) continue;
        const double *other_sum = thread_dashpot_sum[s].data();
        double *sum = dashpot_sum[0];
        for (int k = DASHPOT_SUMS * klo; k < DASHPOT_SUMS * khi; k++) sum[k] += other_sum[k];
      }
    }
  }

  // theta's sum so far (the pair bonds'), which the pass kept with the energy sums, and the
  // pair list's other parts of the deviatoric energy, the sums of w r0^2
  if (energy_from_sums) {
    if (!weight_r0_sq_current) sum_weight_r0_sq();
    for (int i = 0; i < nlocal; i++) {
      double *energy_i = deviatoric_energy_sum[i];
      theta[i] = energy_i[ENERGY_R0_E];
      energy_i[ENERGY_R0_R0] = weight_r0_sq[i];
      energy_i[ENERGY_R0_R0_BACK] = dashpot_weight_r0_sq.empty() ? 0.0 : dashpot_weight_r0_sq[i];
    }
  }
  // the pair list's corrected sum for theta, its plain sum w r0 e for the cross sum
  if (corrected)
    for (int i = 0; i < nlocal; i++) std::swap(theta[i], surface_sums[SURFACE_SUMS * i]);

  // bonds listed from both ends; with the surface correction (peri_surface_correction.h)
  // theta's terms take their bond's factor q_ij, and each particle sums what its cross sum
  // needs: sum w r0 e and, where its bonds have history, the split one's sum w r0 eb with eb
  // advanced as the force pass will advance it (the same operation on the same values), the
  // general series' sum w r0 B (add_general_back_sums); its sum w r0^2 is kept with the list
  // (surface_weight_r0_sq)
  {
    const int *start = directed_bonds.start.data();
    const int *partner_index = directed_bonds.partner.data();
    const BondList::Slot *slot = directed_bonds.slot.data();
    const double *length0 = directed_bonds.length0.data();
    const double *weight = directed_bonds.weight.data();
    const double *factor = directed_bonds.factor.data();
    double *length = directed_bonds.length.data();
    double *inverse_length = directed_bonds.inverse_length.data();
    const int per_bond = fix_family->history_per_bond;
    for (int i = 0; i < nlocal; i++) {
      if (start[i] == start[i + 1]) continue;
      const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
      double sum = 0.0;
      const double *history_i = (corrected && per_bond > 0 && fix_family->has_bond_history(i))
          ? fix_family->bond_history[i].data() : nullptr;
      const DeviatoricHalf &half_i = deviatoric_half[type[i]];
      double r0_e = 0.0, r0_eb = 0.0;
      for (int b = start[i]; b < start[i + 1]; b++) {
        const int j = partner_index[b];
        const double delx = xi - x[j][0];
        const double dely = yi - x[j][1];
        const double delz = zi - x[j][2];
        const double r = sqrt(delx * delx + dely * dely + delz * delz);
        length[b] = r;
        inverse_length[b] = inverse_or_zero(r);
        const double e = bond_extension(r, length0[b]);
        if (!corrected) {
          sum += weight[b] * length0[b] * e;
          continue;
        }
        const double w_r0 = weight[b] * length0[b];
        sum += factor[b] * (w_r0 * e);
        r0_e += w_r0 * e;
        if (history_i && slot[b] >= 0) {
          const double *h = history_i + slot[b] * per_bond;
          if (split_history) r0_eb += w_r0 * (advance ? split_step.advance(h[0], e, h[1]) : h[1]);
          else r0_eb += w_r0 * half_i.back_sum_before(h, advance);
        }
      }
      theta[i] += sum;
      if (!corrected) continue;
      double *sums = surface_sums.data() + SURFACE_SUMS * i;
      sums[SURFACE_R0_E] = r0_e;
      sums[SURFACE_R0_EB] = r0_eb;
    }
  }

  // the general series' part of the cross sum from the pair list (the split history's and the
  // list from both ends' are summed above)
  const bool general_back = corrected && !split_history && fix_family->history_per_bond > 0;
  if (general_back) add_general_back_sums();

  // each particle's coefficients of its bonds' force states (the constitutive law's part per
  // particle, PeriVisco::BondEndCoefficient): the LPS material's, or the bond-based PMB
  // material's (peri_pmb_law.h: no dilatation term, no pressure, b = c / 2 through its 1 / m)
  for (int i = 0; i < nlocal; i++) {
    const int itype = type[i];
    const Material &m = materials[type_material[itype]];
    const bool pmb = m.law == LAW_PMB;
    // 0 marks a particle without bonds
    const double inv_m_family = (wvolume[i] > 0.0) ? 1.0 / wvolume[i] : 0.0;
    // theta of every particle (extract "theta"); a PMB particle's law does not use it
    theta[i] *= inv_m_family;
    const double theta3 = pmb ? 0.0 : theta[i];
    theta[i] *= 3.0;
    const double inv_m =
        pmb ? pmb_inverse_weighted_volume(m.bulk, m.horizon, wvolume[i] > 0.0) : inv_m_family;

    // volumetric Prony terms: history per particle [theta_old, theta_b,1 ... theta_b,n]
    double p = pmb ? 0.0 : m.bulk * theta[i];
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
    ce[BACK_TERM] = ce[BACK_ENERGY_TERM] = c[THETA3_BACK] = 0.0;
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
      // the eb part of the energy from the force states (fold 0: none), on the steps that
      // take it (compute(): energy_from_forces); the bond loop reads it on no other
      if (energy_from_forces) {
        const double fold_i = history_fold.empty() ? 0.0 : history_fold[itype];
        ce[BACK_ENERGY_TERM] =
            back_energy_coefficient(fold_i, c[BULK_TERM], ce[SHEAR_TERM], theta3, back);
      }
    }
    // P_i of the corrected force state, where it has a dilatation (not the PMB law's)
    double pressure_term = c[BULK_TERM];
    if (corrected && !pmb) {
      const double *sums = surface_sums.data() + SURFACE_SUMS * i;
      // the split history: f (sum w r0 eb - thb sum w r0^2); the general series (above):
      // (1 / G) (B + R (sum w r0 e - theta / 3 sum w r0^2)), in the same form
      double fraction = back_fraction[itype], back3 = back, back_sum = sums[SURFACE_R0_EB];
      if (general_back && m.shear > 0.0) {
        const double rate = deviatoric_half[itype].back_rate(advance);
        fraction = 1.0 / m.shear;
        back3 = rate * theta3;
        back_sum += rate * sums[SURFACE_R0_E];
      }
      pressure_term = surface_pressure_term(c[BULK_TERM], ce[SHEAR_TERM], fraction, inv_m,
                                            theta3, back3, sums[SURFACE_R0_E],
                                            surface_weight_r0_sq[i], back_sum);
    }
    surface_pressure[i] = pressure_term;
    ce[SUM_TERM] = pressure_term - ce[SHEAR_TERM] * theta3 + ce[BACK_TERM] * back;
  }
}
