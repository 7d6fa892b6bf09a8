/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: the force pass, the second of a step's two passes over
   the bonds: the LPS force states (Silling et al. 2007, Eq. 96, with the Prony split), the
   failure test, bonded contact, energy and virial; on threads in the /omp styles.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "fix_peri_neigh_visco.h"
#include "peri_simd.h"
#include "peri_surface_correction.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;
using namespace PeriVisco;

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
    thread_surface_sums.resize(threads);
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
    if (lattice_step) {
      // the elastic bonds in lattice order, then the tests of those its screen found due; the
      // global energy from the force states (compute(): energy_from_forces), the virial
      double tally[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      const LatticeBonds::EndCoefficients coefficients = {
          bond_end_coef[0], BOND_END_COEFFICIENTS, SUM_TERM, SHEAR_TERM, BACK_TERM,
          BACK_ENERGY_TERM};
      lattice_bonds.forces(nlocal, coefficients, 1.35 * lattice_spacing, atom->f,
                           lattice_flagged, ev ? tally : nullptr, lattice_history_step);
      test_lattice_flagged(tally);
      // (with energy_from_sums the energy comes from the dilatation pass's sums)
      if (eflag_global && energy_from_forces) eng_vdwl += 0.5 * tally[0];
      if (vflag_global)
        for (int k = 0; k < 6; k++) virial[k] += tally[1 + k];
    }
    // (the pair list's loop has no bond to take where the lattice took them all, lists_idle)
    double dissipated = 0.0;
    if (!lists_idle)
      dissipated = ev ? pair_bond_steps_tallied(visco, 0, nlocal, nullptr, nullptr)
                      : pair_bond_steps(visco_steps, 0, nlocal, nullptr);
    if (tally_dissipation) energy_dissipated += dissipated;
    return;
  }
  // a tallied step on threads (compute(): global tallies only): each thread sums its share
  if (ev) thread_tallies.resize(threads);
  double dissipated_all = 0.0;
#if defined(_OPENMP)
#pragma omp parallel num_threads(threads) reduction(+ : dissipated_all)
#endif
  {
    const int t = thread_number();
    const int ilo = thread_first[t], ihi = thread_first[t + 1];
    double *own = thread_force[t].data();
    std::fill(own, own + 3 * nall, 0.0);
    ThreadTallies *tallies = ev ? &thread_tallies[t] : nullptr;
    if (tallies) {
      tallies->energy = 0.0;
      std::fill(tallies->virial, tallies->virial + 6, 0.0);
    }
    compute_contact_unbonded(ilo, ihi, ilo, ihi, own, eflag, tallies);
    if (!ev) dissipated_all += pair_bond_steps(visco_steps, ilo, ihi, own);
    else dissipated_all += pair_bond_steps_tallied(visco, ilo, ihi, own, tallies);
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
  if (ev)
    for (const ThreadTallies &tallies : thread_tallies) {
      eng_vdwl += tallies.energy;
      for (int k = 0; k < 6; k++) virial[k] += tallies.virial[k];
    }
  if (tally_dissipation) energy_dissipated += dissipated_all;
}

/* ----------------------------------------------------------------------
   the force states of particle i's bonds b0 .. b1 of the pair list where the dilatation pass
   found none near a threshold or in contact (most particles, most steps): the forces of
   compute_pair_bonds() and nothing else, the same operations in the same order, added to i's
   own force f_i. BACK: the bonds' back extensions eb (the split history not folded into e),
   back_extension[b - b0]; FOLDED (with ENERGY): eb folded into e, read for the energy alone
   (PeriVisco::folded_bond_energy_from_force, fold_product f (1 - f)). ENERGY: the form of
   the sum of w e t, BondEnergy. SURFACE: the surface correction's part of the force state,
   r0 ((q_ij - 1) P_i + (q_ji - 1) P_j) (see compute_directed_bonds). A loop of its own, so
   that the registers go to what it reads (in one loop with the failure, contact and history
   paths the compiler spilled and reloaded its array pointers on every bond)
------------------------------------------------------------------------- */

struct QuietBonds {
  const int *partner;
  const double *length0, *extension, *inverse_length, *weight, *weight_partner, *vfrac;
  // SURFACE: the bonds' factors q_ij, q_ji and the particles' P (surface_pressure)
  const double *factor, *factor_partner, *pressure;
};

// the sum of w e t of the bonds' halves (PeriVisco::bond_energy_from_force): none, each half
// with its own weight (a ghost partner's half to its owner), or both with the bond's one weight
// (a ghost partner's bond half at each end)
enum BondEnergy { NO_ENERGY = 0, ENERGY_PER_HALF, ENERGY_EQUAL_WEIGHTS };

// the one bond's part of that sum; local_j: j is a local particle
template <int ENERGY, bool FOLDED>
static inline double bond_energy(double r0, double e, double eb, double t, const double *bi,
                                 const double *bj, double fold_product, double weight_i,
                                 double weight_j, bool local_j)
{
  if (ENERGY == ENERGY_EQUAL_WEIGHTS) {
    const double share = local_j ? 1.0 : 0.5;
    return share *
        (FOLDED ? folded_bond_energy_from_force(r0, e, eb, t, bi, bj, fold_product, weight_i)
                : bond_energy_from_force(e, t, weight_i));
  }
  const double weight_j_local = local_j ? weight_j : 0.0;
  return FOLDED ? folded_bond_energy_from_force(r0, e, eb, t, bi, bj, fold_product, weight_i,
                                                weight_j_local)
                : bond_energy_from_force(r0, e, t, bi, weight_i, weight_j_local);
}

template <bool SURFACE, bool BACK, bool VIRIAL = false, int ENERGY = NO_ENERGY,
          bool FOLDED = false>
static PERI_VISCO_INLINE_BODY void quiet_pair_forces(const QuietBonds &l, int i, int b0, int b1,
                                                     const double *_noalias back_extension,
                                                     const double *_noalias end_coef,
                                                     const double *_noalias xp, int nlocal,
                                                     int ihi, double *_noalias fp,
                                                     double *_noalias f_other, double *f_i,
                                                     double *virial_i = nullptr,
                                                     const double *arm_i = nullptr,
                                                     double *energy_i = nullptr,
                                                     double fold_product = 0.0)
{
  const int *_noalias partner_index = l.partner;
  const double *_noalias length0 = l.length0;
  const double *_noalias extension = l.extension;
  const double *_noalias inverse_length = l.inverse_length;
  const double *_noalias weight = l.weight;
  const double *_noalias weight_partner = l.weight_partner;
  const double *bi = end_coef + BOND_END_COEFFICIENTS * i;
  const double *_noalias vfrac = l.vfrac;
  const double *_noalias factor = l.factor;
  const double *_noalias factor_partner = l.factor_partner;
  const double *_noalias pressure = l.pressure;
  const double pressure_i = SURFACE ? pressure[i] : 0.0;
  const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
  double fx = f_i[0], fy = f_i[1], fz = f_i[2];
  // VIRIAL: the bonds with a ghost partner's part of the virial (add_ghost_bond_virial; the
  // others' follows from the forces after the loop), partial sums in a local copy
  double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (VIRIAL)
    for (int k = 0; k < 6; k++) v[k] = virial_i[k];
  const double volume_i = VIRIAL ? vfrac[i] : 0.0;
  // ENERGY: sum w e t of the bonds' halves (an elastic scene's, bond_energy_from_force)
  double energy = ENERGY ? *energy_i : 0.0;
  for (int b = b0; b < b1; b++) {
    const int j = partner_index[b];
    const double *bj = end_coef + BOND_END_COEFFICIENTS * j;
    const double delx = xi - xp[3 * j];
    const double dely = yi - xp[3 * j + 1];
    const double delz = zi - xp[3 * j + 2];
    const double bond0 = length0[b], e = extension[b];
    double t = BACK ? bond_force_state(bond0, e, back_extension[b - b0], bi, bj)
                    : bond_force_state(bond0, e, bi, bj);
    if (SURFACE)
      t += surface_force_term(bond0, factor[b], factor_partner[b], pressure_i, pressure[j]);
    const double s = -t * inverse_length[b];
    const double force_i = s * weight[b];
    const double force_j = s * weight_partner[b];
    fx += delx * force_i;
    fy += dely * force_i;
    fz += delz * force_i;
    if (ENERGY)
      energy += bond_energy<ENERGY, FOLDED>(bond0, e, FOLDED ? back_extension[b - b0] : 0.0, t,
                                            bi, bj, fold_product, weight[b], weight_partner[b],
                                            j < nlocal);
    if (j < nlocal) {
      // j > i: a later particle of this share, one beyond it (another thread's)
      double *f_partner = (j < ihi) ? fp + 3 * j : f_other + 3 * j;
      f_partner[0] -= delx * force_j;
      f_partner[1] -= dely * force_j;
      f_partner[2] -= delz * force_j;
    } else if (VIRIAL) {
      add_ghost_bond_virial(v, arm_i, delx, dely, delz, force_i * volume_i);
    }
  }
  f_i[0] = fx;
  f_i[1] = fy;
  f_i[2] = fz;
  if (ENERGY) *energy_i = energy;
  if (VIRIAL)
    for (int k = 0; k < 6; k++) virial_i[k] = v[k];
}

/* ----------------------------------------------------------------------
   the bonds b0 .. b1 of a particle i away from its thresholds, its bonds with history
   b0 .. b_history first: those with their eb (back, the split history not folded), or with
   their eb read for the energy (folded_energy), then the others; forces in bond order
------------------------------------------------------------------------- */

struct QuietParticle {
  int i, b0, b_history, b1;
  bool back, folded_energy;
  const double *history;
  double fold_product;
};

template <bool SURFACE, bool VIRIAL, int ENERGY>
static PERI_VISCO_INLINE_BODY void quiet_particle(const QuietBonds &l, const QuietParticle &p,
                                                  const double *end_coef, const double *xp,
                                                  int nlocal, int ihi, double *fp,
                                                  double *f_other, double *f_i, double *virial_i,
                                                  const double *arm_i, double *energy_i)
{
  const int i = p.i;
  if (p.back)
    quiet_pair_forces<SURFACE, true, VIRIAL>(l, i, p.b0, p.b_history, p.history, end_coef, xp,
                                             nlocal, ihi, fp, f_other, f_i, virial_i, arm_i);
  if (ENERGY && p.folded_energy)
    quiet_pair_forces<SURFACE, false, VIRIAL, ENERGY, true>(
        l, i, p.b0, p.b_history, p.history, end_coef, xp, nlocal, ihi, fp, f_other, f_i,
        virial_i, arm_i, energy_i, p.fold_product);
  const int b_rest = (p.back || (ENERGY && p.folded_energy)) ? p.b_history : p.b0;
  quiet_pair_forces<SURFACE, false, VIRIAL, ENERGY>(l, i, b_rest, p.b1, nullptr, end_coef, xp,
                                                    nlocal, ihi, fp, f_other, f_i, virial_i,
                                                    arm_i, energy_i);
}

/* ----------------------------------------------------------------------
   the bonds of the pair list: the same force state as the general loop below, computed once
   for both ends,
     f_i += -(t_ij + t_ji) w_i / r (x_i - x_j),  f_j -= -(t_ij + t_ji) w_j / r (x_i - x_j),
   w_i = omega beta V_j, w_j = omega beta V_i, with t_ij + t_ji = PeriVisco::bond_force_state
   (VISCO 1: with the split history's eb advanced once per bond; VISCO 2: both halves of the
   general series advanced once and kept in both ends' copies); energy and virial of each
   end's half as there. SURFACE: with the surface correction's part, as there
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

template <int VISCO, int EVFLAG, bool SURFACE>
PERI_VISCO_INLINE_BODY double PairPeriLPSVisco::compute_pair_bonds(int ilo, int ihi,
                                                                    double *f_beyond,
                                                                    ThreadTallies *tallies)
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
  // the end of each particle's bonds this loop takes (compute_dilatation's)
  const int *_noalias end = pair_list_end;
  const int *_noalias partner_index = pair_bonds.partner.data();
  const BondList::Slot *_noalias slot = pair_bonds.slot.data();
  const char *ghost_partner = pair_bonds.ghost_partner.data();
  const int *_noalias history_partner = history_partner_slot.data();
  const int *_noalias first_history = history_first.data();
  double *_noalias history = pair_history.data();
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
  const double *_noalias factor = pair_bonds.factor.data();
  const double *_noalias factor_partner = pair_bonds.factor_partner.data();
  const double *_noalias pressure = surface_pressure;
  const QuietBonds quiet = {partner_index,  length0, extension, inverse_length,
                            weight,         pair_bonds.partner_weight(), vfrac,
                            factor,         factor_partner, pressure};

  const int per_bond = fix_family->history_per_bond;
  const int stride_half = per_bond / 2;
  // set by compute_dilatation() for this force call
  const bool advance = VISCO && history_advances;
  // the general series' dashpots' work, formed only where it is tallied
  const bool tally = VISCO == 2 && tally_dissipation;
  double dissipated = 0.0;
  // the global energy and virial summed in copies of their own (the members would be loaded
  // and stored at each bond), in the order the members would get them; where computes take the
  // pair tally callbacks (the compute .../tally styles), the calls themselves
  const bool callbacks = EVFLAG && num_tally_compute > 0;
  // the deviatoric energy per bond for the general series only: the others' comes from the
  // dilatation pass's sums (deviatoric_energy, with the volumetric one per particle)
  const bool energy_per_bond = EVFLAG && eflag_either && VISCO == 2;
  // the global energy from the force states: sum w e t over the halves
  // (bond_energy_from_force), with the eb part of the bonds whose split history is folded into
  // e (folded_bond_energy_from_force)
  const bool energy_forces = EVFLAG && VISCO < 2 && energy_from_forces;
  const bool energy_back = energy_forces && fold;
  // with equal volumes, one weight for both halves of a bond: half the arithmetic
  const int energy_form =
      !energy_forces ? NO_ENERGY : same_weights ? ENERGY_EQUAL_WEIGHTS : ENERGY_PER_HALF;
  // with the energy and virial tallied, the particles away from their thresholds take the
  // quiet loop with its virial, where no per-atom virial or tally callback is asked for
  const bool quiet_tallied = EVFLAG && VISCO < 2 && !callbacks && !vflag_atom;
  double energy_sum = 0.0, virial_sum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (EVFLAG) {
    energy_sum = tallies ? tallies->energy : eng_vdwl;
    for (int k = 0; k < 6; k++) virial_sum[k] = tallies ? tallies->virial[k] : virial[k];
  }
  // the global virial from the forces the loop leaves (PeriVisco::add_force_virial), where no
  // per-atom virial or tally callback needs each bond's: the forces before it kept, and the
  // arms measured from the local particles' centre
  const bool force_virial = EVFLAG && vflag_global && !vflag_atom && !callbacks;
  double centre[3] = {0.0, 0.0, 0.0};
  // a thread's: also the forces it leaves on the local particles beyond its share (its own
  // array; the pair list's and the contact pairs' partners come after their particle)
  std::vector<double> &before = tallies ? tallies->force_before : force_before;
  if (force_virial) {
    before.assign(fp + 3 * ilo, fp + 3 * ihi);
    if (tallies) tallies->beyond_before.assign(f_other + 3 * ihi, f_other + 3 * nlocal);
    for (int i = ilo; i < ihi; i++)
      for (int d = 0; d < 3; d++) centre[d] += xp[3 * i + d];
    for (int d = 0; d < 3; d++) centre[d] /= MAX(ihi - ilo, 1);
  }

  for (int i = ilo; i < ihi; i++) {
    const int end_i = end[i];
    if (start[i] == end_i) continue;
    const double *ci = coef + PARTICLE_COEFFICIENTS * i;
    const double *bi = end_coef + BOND_END_COEFFICIENTS * i;
    const double pressure_i = SURFACE ? pressure[i] : 0.0;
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
    double virial_i[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, energy_partners = 0.0;
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    const double arm_i[3] = {xi - centre[0], yi - centre[1], zi - centre[2]};
    // the bonds of i with history come first in its list (refresh_bond_cache): bond
    // start[i] + k has history first_history[i] + k
    const int with_history = VISCO ? first_history[i + 1] - first_history[i] : 0;
    const int history_end = start[i] + with_history;
    const double fold_i = energy_back ? history_fold[itype] : 0.0;
    const double fold_product_i = fold_i * (1.0 - fold_i);
    // the split history: eb per bond; the general one: both halves per bond
    const int stride = VISCO == 1 ? 1 : per_bond;
    double *_noalias history_i = VISCO ? history + (size_t) first_history[i] * stride : nullptr;

    // (the general series' particles without a bond with history, the glass beside its PVB,
    // take it too: their bonds' force states are the elastic ones there as below)
    if ((VISCO < 2 || with_history == 0) && !near_limit_i) {
      // the bonds with the split history's eb (first in i's list), then the others: one sum
      // of i's force in bond order, as in the loop below; the virial where it is tallied, in
      // the loop's order
      const QuietParticle particle = {i,           start[i],        history_end,
                                      end_i,        VISCO == 1 && !fold, energy_back,
                                      history_i,    fold_product_i};
      double f_i[3] = {0.0, 0.0, 0.0};
      // the energy from the force states (energy_forces: no history, or the folded one)
      double w_e_t = 0.0;
      double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
#define QUIET_PARTICLE(VIRIAL, ENERGY)                                                           \
  quiet_particle<SURFACE, VIRIAL, ENERGY>(quiet, particle, end_coef, xp, nlocal, ihi, fp,         \
                                          f_other, f_i, v, arm_i, &w_e_t)
      // the virial of the forces after the loop; in the loop that of bonds to ghosts alone (the
      // loop without it for a particle with none: fewer registers taken, the same forces)
      if (force_virial && ghost_partner[i]) {
        if (energy_form == ENERGY_EQUAL_WEIGHTS) QUIET_PARTICLE(true, ENERGY_EQUAL_WEIGHTS);
        else if (energy_form == ENERGY_PER_HALF) QUIET_PARTICLE(true, ENERGY_PER_HALF);
        else QUIET_PARTICLE(true, NO_ENERGY);
        for (int k = 0; k < 6; k++) virial_sum[k] += v[k];
      } else {
        if (energy_form == ENERGY_EQUAL_WEIGHTS) QUIET_PARTICLE(false, ENERGY_EQUAL_WEIGHTS);
        else if (energy_form == ENERGY_PER_HALF) QUIET_PARTICLE(false, ENERGY_PER_HALF);
        else QUIET_PARTICLE(false, NO_ENERGY);
      }
#undef QUIET_PARTICLE
      if (energy_forces) energy_sum += 0.5 * w_e_t;
      fp[3 * i] += f_i[0];
      fp[3 * i + 1] += f_i[1];
      fp[3 * i + 2] += f_i[2];
      continue;
    }
    for (int b = start[i]; b < end_i; b++) {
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
        const int jtype = type[j];
        const double *cj = coef + PARTICLE_COEFFICIENTS * j;
        const double scale_i = tally ? 15.0 * ci[INV_M] * weight[b] : 0.0;
        const int n = first_history[i] + b - start[i];
        const double scale_j =
            (tally && history_partner[n] >= 0) ? 15.0 * cj[INV_M] * weight_j : 0.0;
        // with the surface correction P in place of 3 p / m (its r0 (q - 1) P below)
        const double a_i = SURFACE ? pressure_i : ci[BULK_TERM];
        const double a_j = SURFACE ? pressure[j] : cj[BULK_TERM];
        double t_i = a_i * bond0 + bi[SHEAR_TERM] * (e - ci[THETA3] * bond0);
        double t_j = a_j * bond0 + bj[SHEAR_TERM] * (e - cj[THETA3] * bond0);
        t_i -= 15.0 * ci[INV_M] *
            half[itype].advance(h, e - ci[THETA3] * bond0, advance, scale_i, dissipated_i);
        t_j -= 15.0 * cj[INV_M] *
            half[jtype].advance(h + stride_half, e - cj[THETA3] * bond0, advance, scale_j,
                                dissipated_i);
        t = t_i + t_j;
      } else {
        t = bond_force_state(bond0, e, bi, bj);
      }
      if (SURFACE)
        t += surface_force_term(bond0, factor[b], factor_partner[b], pressure_i, pressure[j]);
      const double s = -t * inverse_length[b];
      double f_i = s * weight[b];
      double f_j = s * weight_j;
      if (energy_forces) {
        // the quiet loop's forms (the same for a ghost partner's bond at both its ends), in
        // their folded form: a bond without a folded history has eb 0 there, no eb part
        const double eb = (energy_back && with_history_b) ? h[0] : 0.0;
        energy_i += 0.5 *
            (energy_form == ENERGY_EQUAL_WEIGHTS
                 ? bond_energy<ENERGY_EQUAL_WEIGHTS, true>(bond0, e, eb, t, bi, bj, fold_product_i,
                                                           weight[b], weight_j, local_j)
                 : bond_energy<ENERGY_PER_HALF, true>(bond0, e, eb, t, bi, bj, fold_product_i,
                                                      weight[b], weight_j, local_j));
      }
      // the bond's extension: from r where i's tests need it, else the list's, which the
      // dilatation pass formed from the same r (the same bits; the energy per bond below, the
      // general series', reads it). A bond whose split history is folded into the list's e
      // (e - fold eb) needs it from r only for the tests
      double e_bond = e;
      if (tests_i) {
        // the deformed length and extension as the dilatation pass computed them (the same
        // bits)
        const double r = sqrt(delx * delx + dely * dely + delz * delz);
        e_bond = bond_extension(r, bond0);
        if (r < contact_max && r < 0.9 * bond0) {
          // a bonded pair pressed together also gets the short-range contact force (as any
          // two particles do), along the bond like its own; its energy here, its virial with
          // the bond's
          double energy;
          const double c = contact_coefficient(itype, type[j], r, bond0, energy);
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
        } else if (force_virial) {
          // a local partner's from the forces after the loop
          if (!local_j) add_ghost_bond_virial(virial_i, arm_i, delx, dely, delz, f_i * vfrac[i]);
        } else {
          // the bond's virial, both halves (ev_tally(i, i, ...) and (j, j, ...): 0.5 v twice
          // each) in i's partial sums, f_i V_i = f_j V_j (w_i V_i = w_j V_j = omega beta V_i V_j)
          add_bond_virial(virial_i, delx, dely, delz,
                          f_i * (local_j ? vfrac[i] : 0.5 * vfrac[i]));
          if (vflag_atom)
            tally_bond_virial_atom(i, j, 0.5 * f_i * vfrac[i],
                                   local_j ? 0.5 * f_j * vfrac[j] : 0.0, delx, dely, delz);
        }
      }
      if (slot[b] < 0) continue;
      const int jtype = type[j];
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
      for (int k = 0; k < 6; k++) virial_sum[k] += virial_i[k];
    }
  }
  if (force_virial) {
    // the share's particles, then (a thread's) those beyond it
    auto add_forces_left = [&](int first, int last, const double *now, const double *was) {
      for (int i = first; i < last; i++) {
        const double arm[3] = {xp[3 * i] - centre[0], xp[3 * i + 1] - centre[1],
                               xp[3 * i + 2] - centre[2]};
        const double force[3] = {(now[3 * i] - was[3 * i]) * vfrac[i],
                                 (now[3 * i + 1] - was[3 * i + 1]) * vfrac[i],
                                 (now[3 * i + 2] - was[3 * i + 2]) * vfrac[i]};
        add_force_virial(virial_sum, arm, force);
      }
    };
    add_forces_left(ilo, ihi, fp, before.data() - 3 * ilo);
    if (tallies) add_forces_left(ihi, nlocal, f_other, tallies->beyond_before.data() - 3 * ihi);
  }
  if (EVFLAG && tallies) {
    tallies->energy = energy_sum;
    for (int k = 0; k < 6; k++) tallies->virial[k] = virial_sum[k];
  } else if (EVFLAG) {
    eng_vdwl = energy_sum;
    if (!callbacks)
      for (int k = 0; k < 6; k++) virial[k] = virial_sum[k];
  }
  return dissipated;
}

// the pair list's bond loop of the material kinds and the correction of this run
template <int EVFLAG>
PERI_VISCO_INLINE_BODY double PairPeriLPSVisco::pair_bond_forms(int visco, int ilo, int ihi,
                                                                 double *f_beyond,
                                                                 ThreadTallies *tallies)
{
  if (surface != SURFACE_NONE)
    return visco == 2 ? compute_pair_bonds<2, EVFLAG, true>(ilo, ihi, f_beyond, tallies)
        : visco       ? compute_pair_bonds<1, EVFLAG, true>(ilo, ihi, f_beyond, tallies)
                      : compute_pair_bonds<0, EVFLAG, true>(ilo, ihi, f_beyond, tallies);
  if (visco == 1) return compute_pair_bonds<1, EVFLAG, false>(ilo, ihi, f_beyond, tallies);
  if (visco == 2) return compute_pair_bonds<2, EVFLAG, false>(ilo, ihi, f_beyond, tallies);
  return compute_pair_bonds<0, EVFLAG, false>(ilo, ihi, f_beyond, tallies);
}

// the steps without energy or virial, the bond loop compiled for each ISA of the SIMD clones:
// the scalar loop gains from AVX's three-operand forms and AVX-512's 32 registers (fewer
// copies and spills), and the clones give the same bits (no FMA, see above)
PERI_VISCO_SIMD_CLONES double PairPeriLPSVisco::pair_bond_steps(int visco, int ilo, int ihi,
                                                                double *f_beyond)
{
  return pair_bond_forms<0>(visco, ilo, ihi, f_beyond, nullptr);
}

// the steps with energy or virial (one thread, or a thread's share with its tallies), compiled
// for each ISA the same way: the general loop with its tallies keeps more of its values in
// AVX-512's registers
PERI_VISCO_SIMD_CLONES double PairPeriLPSVisco::pair_bond_steps_tallied(int visco, int ilo,
                                                                        int ihi,
                                                                        double *f_beyond,
                                                                        ThreadTallies *tallies)
{
  return pair_bond_forms<1>(visco, ilo, ihi, f_beyond, tallies);
}

/* ----------------------------------------------------------------------
   bond forces, viscoelastic history and failure. Scalar force state of one half:
     t_ij = omega / m_i [3 p_i r0 + 15 (G_i ed_i - sum_k G_ik eb_ik)],  ed_i = e - theta_i r0 / 3
   (LPS, Silling et al. 2007 Eq. 96; Prony/SLS split of the deviatoric part, Mitchell 2011;
   paper Eqs. 13-19). Force density on i: (t_ij + t_ji) V_j beta along the bond.
   Written with the particle coefficients a = 3 p / m, b = 15 G / m and the bond weight
   w = omega beta V_j: f = -(a_i r0 + b_i ed_i - (15 / m_i) sum_k G_ik eb_ik + (j's half)) w / r.
   Bonds listed from both ends (kernel generic) take this loop; the pair list takes
   compute_pair_bonds().
   SURFACE: the surface correction's force state (peri_surface_correction.h), the halves'
   r0 q P instead of r0 P: r0 ((q_ij - 1) P_i + (q_ji - 1) P_j) more, P the particles'
   surface_pressure, whose SUM_TERM holds r0 P already.
------------------------------------------------------------------------- */

template <int VISCO, int EFLAG, int SURFACE> void PairPeriLPSVisco::compute_directed_bonds()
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
  const BondList::Slot *slot = directed_bonds.slot.data();
  const double *length0 = directed_bonds.length0.data();
  double *weight = directed_bonds.weight.data();
  const double *length = directed_bonds.length.data();
  const double *inverse_length = directed_bonds.inverse_length.data();
  const double *factor = directed_bonds.factor.data();
  const double *factor_partner = directed_bonds.factor_partner.data();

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
    // P_i of the surface correction's force state (read once: f may alias it to the compiler)
    const double pressure_i = SURFACE ? surface_pressure[i] : 0.0;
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
      const int jtype = type[j];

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
        // i's own half only. With the surface correction P in place of 3 p / m (its
        // r0 (q - 1) P below)
        const double a_i = SURFACE ? pressure_i : ci[BULK_TERM];
        const double a_j = SURFACE ? surface_pressure[j] : cj[BULK_TERM];
        double t_i = a_i * bond0 + bi[SHEAR_TERM] * ed_i;
        double t_j = a_j * bond0 + bj[SHEAR_TERM] * ed_j;
        const double scale_i = tally_dissipation ? 15.0 * ci[INV_M] * w : 0.0;
        t_i -= 15.0 * ci[INV_M] * half[itype].advance(h, ed_i, advance, scale_i, dissipated);
        t_j -= 15.0 * cj[INV_M] * half[jtype].advance(h + stride_half, ed_j, advance, 0.0, dissipated);
        t = t_i + t_j;
      } else {
        t = bond_force_state(bond0, e, bi, bj);
      }
      if (SURFACE)
        t += surface_force_term(bond0, factor[b], factor_partner[b], pressure_i,
                                surface_pressure[j]);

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
      // volumetric strain energy density (none in the bond-based PMB law, whose energy is its
      // bonds', the deviatoric expression with theta / 3 = 0: peri_pmb_law.h)
      const double theta_i = theta[i];
      double w_vol = mi.law == LAW_PMB ? 0.0 : 0.5 * mi.long_term_bulk() * theta_i * theta_i;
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
        w += deviatoric_energy(deviatoric_energy_sum[i], ci[THETA3], ci[THETA3_BACK],
                               h.long_term_shear, h.single_modulus, ci[INV_M]);
      }
      if (eflag_global) eng_vdwl += w;
      if (eflag_atom) eatom[i] += w;
    }
  }
  if (tally_dissipation) energy_dissipated += dissipated;
}

// the forms that compute() calls: with or without history, energy, surface correction
void PairPeriLPSVisco::directed_bond_steps(bool visco, bool eflag)
{
  if (surface != SURFACE_NONE) {
    if (visco) eflag ? compute_directed_bonds<1, 1, 1>() : compute_directed_bonds<1, 0, 1>();
    else eflag ? compute_directed_bonds<0, 1, 1>() : compute_directed_bonds<0, 0, 1>();
  } else if (visco) {
    eflag ? compute_directed_bonds<1, 1, 0>() : compute_directed_bonds<1, 0, 0>();
  } else {
    eflag ? compute_directed_bonds<0, 1, 0>() : compute_directed_bonds<0, 0, 0>();
  }
}

/* ----------------------------------------------------------------------
   kernel lattice: the tests of the bonds the lattice's force pass found near a threshold or
   pressed into contact, as the pair list's loop makes them for a particle the dilatation pass
   found so (compute_pair_bonds): the contact force of a bonded pair along the bond (its energy
   and virial into 'tally', as LatticeBonds::forces sums them), and the failure test, which
   breaks the bond in the pair list, the family and the lattice. The bond's own force is the
   lattice pass's (it acts on the step it breaks, as in the list)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::test_lattice_flagged(double *tally)
{
  if (lattice_flagged.empty()) return;
  double **x = atom->x;
  double **f = atom->f;
  const int *type = atom->type;
  const double *vfrac = atom->vfrac;
  const int nlocal = atom->nlocal;
  const double contact_max = 1.35 * lattice_spacing;
  for (const LatticeBonds::Flagged &flagged : lattice_flagged) {
    const int i = lattice_bonds.atom_at(flagged.site);
    const int j = lattice_bonds.atom_at(lattice_bonds.partner_site(flagged.site, flagged.offset));
    const double bond0 = lattice_bonds.length0[flagged.offset];
    const double delx = x[i][0] - x[j][0];
    const double dely = x[i][1] - x[j][1];
    const double delz = x[i][2] - x[j][2];
    const double r = sqrt(delx * delx + dely * dely + delz * delz);
    if (r < contact_max && r < 0.9 * bond0) {
      double energy;
      const double c = contact_coefficient(type[i], type[j], r, bond0, energy);
      if (i < nlocal) {
        const double c_i = c * vfrac[j];
        f[i][0] += delx * c_i;
        f[i][1] += dely * c_i;
        f[i][2] += delz * c_i;
      }
      if (j < nlocal) {
        const double c_j = c * vfrac[i];
        f[j][0] -= delx * c_j;
        f[j][1] -= dely * c_j;
        f[j][2] -= delz * c_j;
      }
      // its energy and virial as the list's tallies take them (0.5 per local end; the energy
      // in compute_pair_forces's 0.5 tally[0]: twice it here)
      const double share = 0.5 * ((i < nlocal ? 1.0 : 0.0) + (j < nlocal ? 1.0 : 0.0));
      tally[0] += 2.0 * share * energy * vfrac[j];
      add_bond_virial(tally + 1, delx, dely, delz, (c * vfrac[j]) * vfrac[i] * share);
    }
    const int broken = failure[type[i]][type[j]].check(bond_extension(r, bond0), bond0);
    if (!broken) continue;
    int owner;
    const int b = pair_bond_index(i, j, owner);
    if (b >= 0) break_pair_bond(owner, b, broken);
  }
  lattice_flagged.clear();
}
