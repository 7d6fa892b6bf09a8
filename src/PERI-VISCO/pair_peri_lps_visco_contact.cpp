/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: short-range contact between particles that are not
   bonded (the pair search, when to refresh it, the forces); bonded pairs pressed together take
   theirs in the bond loops (PeriVisco::ShortRangeContact, contact_coefficient()).
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "domain.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "neighbor.h"
#include "peri_simd.h"
#include "peri_visco_compat.h"

#include <algorithm>
#include <cmath>

using namespace LAMMPS_NS;
using namespace PeriVisco;

/* ----------------------------------------------------------------------
   the contact loop's pairs: those closer than the contact distance plus contact_skin without an
   intact bond between them (all of them when there are no bonds yet: exclude_bonded false),
   found by the package's own binned search, with the positions they were found at. They stay
   complete until two particles (local or ghost: the loop sees both) that were farther apart
   than that come within the contact distance (contact_pairs_current), or other atoms sit at the
   indices. Each particle's partners in the order of their indices, so that the contact forces'
   sums do not depend on when the pairs were searched. In intact
   material every pair that near is an intact bond, which takes its contact in the bond loops,
   where its deformed length is known: the contact loop goes through the few pairs at cracks
   and surfaces. Each pair once: a
   pair of local particles from the lower index, a pair with a ghost from its local end (on one
   of the two processes that see it, when Newton's third law is on), as the pair list lists
   bonds, so that i's intact bonds among them are those of i's own list
------------------------------------------------------------------------- */

// compiled for each ISA of the SIMD clones (peri_simd.h): the search's distance loops
// (BinnedPairSearch::within) take most of a refresh, in AVX-512's or AVX2's wider registers
PERI_VISCO_SIMD_CLONES void PairPeriLPSVisco::refresh_contact_pairs(bool exclude_bonded)
{
  const int nlocal = atom->nlocal;
  const int nall = nlocal + atom->nghost;
  const double *xp = atom->x[0];
  const bool ghost_pairs_once = force->newton_pair;
  // one lattice spacing (not more than the neighbor skin, which the ghosts reach beyond the
  // contact distance). A wider skin refreshes less often but searches and loops over more
  // pairs; of 0.5, 1 and 1.5 lc, 1 was the fastest on the LAMMPS cylinder
  contact_skin = MIN(neighbor->skin, lattice_spacing);
  contact_refreshes++;
  contact_generation = fix_family->atom_index_generation;
  contact_ghost_generation = fix_family->ghost_index_generation;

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
  // the search's pairs that are intact bonds, left out as they are found rather than kept for
  // the filter below (the plate's search finds 4 million pairs per process, nearly all of them
  // intact bonds): a local particle's pairs are visited together, itself first, and those
  // with a partner of a higher index (or a ghost) are its own, whose intact bonds its lists
  // hold, marked with its index as the filter marks them. The others (in LAMMPS's sorted order,
  // which bins as the search does, few) and a ghost's go to the filter
  contact_mark.assign(nall, -1);
  int *bonded_to = contact_mark.data();
  int marked = -1;
  auto intact_bond = [&](int s, int other) {
    if (!exclude_bonded || s >= nlocal || other < s) return false;
    if (s != marked) {
      marked = s;
      for (const BondList *l : {&pair_bonds, &directed_bonds}) {
        if (l->start.empty()) continue;
        const int *partner = l->partner.data();
        const BondList::Slot *slot = l->slot.data();
        for (int b = l->start[s]; b < l->start[s + 1]; b++)
          if (slot[b] >= 0) bonded_to[partner[b]] = s;
      }
    }
    return bonded_to[other] == s;
  };
  // the pairs near enough, by the particle that takes them: local ones by the lower index
  contact_found.clear();
  contact_search.for_each_pair([&](int a, int b) {
    if (intact_bond(a, b)) return;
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
      const int *partner = l->partner.data();
      const BondList::Slot *slot = l->slot.data();
      for (int b = l->start[i]; b < l->start[i + 1]; b++)
        if (slot[b] >= 0) mark[partner[b]] = i;
    }
    for (int k = first; k < last; k++)
      if (mark[found[k]] != i) found[kept++] = found[k];
    // in the order of the partners' indices, which the search's order (its bins, made from
    // the positions of the moment) is not: the forces' sums the same whenever it was searched
    std::sort(found + contact_start[i], found + kept);
  }
  contact_start[nlocal] = kept;
  contact_partner.resize(kept);
  contact_reference_x.assign(xp, xp + 3 * nall);
  // the search's work, the tests' bound (contact_pairs_current)
  contact_search_work = contact_search.looked_at();
  contact_test_work = 0.0;
  // the bonds broken since the lists were built are contact pairs now
  hand_broken_bonds_to_contact();
}

// The contact pairs hold every pair that was nearer than the search's reach (the contact
// distance 1.35 lc plus contact_skin) at the search and not an intact bond (a bond that breaks
// since takes its contact in the bond loops until the next search). They are current while no
// two particles nearer than the contact distance now were the reach apart or more then. Such a
// pair's displacements since differ by more than the skin: while the two largest displacements
// add up to less, no pair can be such a one; else one of its two has moved more than half the
// skin, and the test looks at the pairs of those particles alone, with the others (at their
// positions then, in the search's bins: nearer than the contact distance plus half the skin to
// where the particle is now) and among each other (binned where they are now). So a fragment
// that flies off, or material that moves with an impactor, does not search again; fragments
// that meet do. The tests since the search may together look at half as many positions as
// the search did; past that, searching again costs less (the LAMMPS cylinder of bench/, 1000
// steps: 83 searches with the two largest displacements alone, 13 with this test, 12 of them
// after the bond lists' rebuilds)
bool PairPeriLPSVisco::contact_pairs_current()
{
  const int nall = atom->nlocal + atom->nghost;
  if (fix_family->atom_index_generation != contact_generation ||
      fix_family->ghost_index_generation != contact_ghost_generation)
    return false;
  if ((int) contact_reference_x.size() != 3 * nall) return false;
  const double *xp = atom->x[0];
  const double *x_ref = contact_reference_x.data();
  const double contact_max = 1.35 * lattice_spacing;
  // kernel lattice: a bond of the lattice that broke since the search takes its contact in no
  // bond loop (the lattice drops it, and the pair list's passes leave the elastic bonds to the
  // lattice), so such a pair within its contact distance needs the search (its ends may have
  // moved less than half the skin)
  if (lattice_kernel) {
    for (size_t n = 0; n < broken_pair_entries.size(); n++) {
      const size_t b = broken_pair_entries[n];
      const int i = broken_pair_owners[n], j = pair_bonds.partner[b];
      const double dx = xp[3 * i] - xp[3 * j], dy = xp[3 * i + 1] - xp[3 * j + 1],
                   dz = xp[3 * i + 2] - xp[3 * j + 2];
      const double r = sqrt(dx * dx + dy * dy + dz * dz);
      if (r < contact_max && r < 0.9 * pair_bonds.length0[b]) return false;
    }
  }
  // moved half the skin or more (less a margin: two that moved less are nearer at the search
  // than the reach by more than the distances' rounding)
  const double half_skin = 0.5 * contact_skin * (1.0 - 1.0e-9);
  const double half_skin_sq = half_skin * half_skin;
  auto moved_sq = [xp, x_ref](int k) {
    const double dx = xp[3 * k] - x_ref[3 * k];
    const double dy = xp[3 * k + 1] - x_ref[3 * k + 1];
    const double dz = xp[3 * k + 2] - x_ref[3 * k + 2];
    return dx * dx + dy * dy + dz * dz;
  };
  double first_sq = 0.0, second_sq = 0.0;
  for (int k = 0; k < nall; k++) {
    const double m = moved_sq(k);
    if (m > second_sq) {
      second_sq = MIN(m, first_sq);
      first_sq = MAX(m, first_sq);
    }
  }
  if (sqrt(first_sq) + sqrt(second_sq) < contact_skin) return true;
  // (a second pass, on the steps the first test fails only)
  contact_fast.clear();
  for (int k = 0; k < nall; k++)
    if (moved_sq(k) >= half_skin_sq) contact_fast.push_back(k);

  // a pair nearer than the contact distance now (as the contact loop compares) that the search
  // did not take then (the reach's square as the search compares, less a margin)
  const double contact_max_sq = contact_max * contact_max * (1.0 + 1.0e-12);
  const double reach = contact_max + contact_skin;
  const double searched_sq = reach * reach * (1.0 - 1.0e-12);
  auto distance_sq = [](const double *p, const double *q) {
    const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return dx * dx + dy * dy + dz * dz;
  };
  bool current = true;
  auto check = [&](int a, int b) {
    if (distance_sq(xp + 3 * a, xp + 3 * b) < contact_max_sq &&
        distance_sq(x_ref + 3 * a, x_ref + 3 * b) >= searched_sq)
      current = false;
  };
  const double budget = 0.5 * contact_search_work;
  const double before = contact_search.looked_at();
  const double near_then = (contact_max + 0.5 * contact_skin) * (1.0 + 1.0e-12);
  const int fast = (int) contact_fast.size();
  for (int m = 0; m < fast && current; m++) {
    const int a = contact_fast[m];
    contact_search.for_each_near(xp + 3 * a, near_then, [&](int b) {
      if (moved_sq(b) < half_skin_sq) check(a, b);
    });
    if (contact_test_work + contact_search.looked_at() - before > budget) return false;
  }
  contact_test_work += contact_search.looked_at() - before;
  if (!current) return false;
  contact_fast_x.resize(3 * (size_t) fast);
  for (int m = 0; m < fast; m++)
    for (int d = 0; d < 3; d++) contact_fast_x[3 * m + d] = xp[3 * contact_fast[m] + d];
  if (contact_fast_search.bin(contact_fast_x.data(), fast, contact_max * (1.0 + 1.0e-12)) >= 0)
    return false;    // a position that is not finite: the search reports it
  contact_fast_search.for_each_pair(
      [&](int s, int t) { check(contact_fast[s], contact_fast[t]); });
  contact_test_work += fast + contact_fast_search.looked_at();
  return current;
}

/* ----------------------------------------------------------------------
   short-range contact over the pairs without an intact bond (see refresh_contact_pairs), of
   the particles ilo .. ihi - 1; forces on particles jlo .. jhi - 1 go to f, the others to
   f_other (a thread's own array); a thread's global energy and virial to its tallies, as
   Pair::ev_tally() sums them (no per-atom tallies then)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::compute_contact_unbonded(int ilo, int ihi, int jlo, int jhi,
                                                double *f_other, int eflag,
                                                ThreadTallies *tallies)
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

  const double *xp = x[0];
  const double contact_max_sq = contact_max * contact_max;
  for (int i = ilo; i < ihi; i++) {
    const int itype = type[i];
    // (i's position read once: the stores to the forces below could alias it, for all the
    // compiler knows; most pairs are beyond the contact distance, the loop's test alone)
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    for (int k = start[i]; k < start[i + 1]; k++) {
      const int j = partner_index[k];
      const double delx = xi - xp[3 * j];
      const double dely = yi - xp[3 * j + 1];
      const double delz = zi - xp[3 * j + 2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq >= contact_max_sq) continue;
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
      if (evflag && tallies) {
        // ev_tally's global sums: the whole pair with Newton's third law or a local partner,
        // else this end's half
        const double share = (newton_pair || j < nlocal) ? 1.0 : 0.5;
        if (eflag_global && eflag) tallies->energy += share * (energy * vfrac[j]);
        if (vflag_global) {
          const double fpair = share * (fi * vfrac[i]);
          const double d[6] = {delx * delx, dely * dely, delz * delz,
                               delx * dely, delx * delz, dely * delz};
          for (int k = 0; k < 6; k++) tallies->virial[k] += d[k] * fpair;
        }
      } else if (evflag) {
        ev_tally(i, j, nlocal, newton_pair, eflag ? energy * vfrac[j] : 0.0, 0.0, fi * vfrac[i],
                 delx, dely, delz);
      }
    }
  }
}
