/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: the compact bond lists built from the bond family
   (FixPeriNeighVisco), and what a broken bond changes in them.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "error.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

using namespace LAMMPS_NS;
using namespace PeriVisco;

/* ----------------------------------------------------------------------
   an array of a list being rebuilt, which writes all of it: one that grows is freed first and
   made at its new size. std::vector::resize would copy the old contents into an array of up
   to twice the size, both held at once: an array of the plate's pair list is 170-340 MB.
   It is made 1/64 larger than asked: late in the plate particles cross between the ranks at
   nearly every reneighbouring, and a list that grows by a few hundred bonds would be freed,
   made again and filled with zeros each time; the spare capacity is not written, so that it
   takes no memory until a list grows into it (nor do the per-step arrays' new elements,
   PeriVisco::StepValues, until a pass writes them)
------------------------------------------------------------------------- */

template <class Vector> static void size_for_rebuild(Vector &v, size_t count)
{
  if (count > v.capacity()) {
    Vector().swap(v);
    v.reserve(count + count / 64);
  }
  v.resize(count);
}

void PairPeriLPSVisco::BondList::resize(int nlocal, size_t count, bool pairs,
                                        bool partner_weights)
{
  size_for_rebuild(start, nlocal + 1);
  ghost_partner.assign(nlocal, 0);    // assign copies nothing when it grows
  size_for_rebuild(partner, count);
  size_for_rebuild(slot, count);
  size_for_rebuild(length0, count);
  size_for_rebuild(weight, count);
  size_for_rebuild(weight_partner, partner_weights ? count : 0);
  // no capacity kept: the plate's lists are hundreds of MB
  if (!partner_weights) weight_partner.shrink_to_fit();
  size_for_rebuild(length, pairs ? 0 : count);
  size_for_rebuild(extension, pairs ? count : 0);
  size_for_rebuild(inverse_length, count);
  if (poison_step_values)
    for (StepValues *v : {&length, &extension, &inverse_length})
      std::fill(v->begin(), v->end(), std::numeric_limits<double>::quiet_NaN());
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
  bond_list_builds++;
  store_bond_history();
  weight_r0_sq_current = false;
  bond_cache_generation = fix_family->atom_index_generation;
  ghost_cache_generation = fix_family->ghost_index_generation;
  bonds_broken_in_lists = 0;
  broken_pair_entries.clear();
  broken_pair_owners.clear();
  broken_directed_entries.clear();
  const int nlocal = atom->nlocal;
  const int *type = atom->type;
  const double *vfrac = atom->vfrac;
  const double half_lc = lattice_half_spacing();
  const int *npartner = fix_family->npartner;

  // the partners' local indices of particle i (looked up by the family, not stored there)
  const int family_size = fix_family->max_bond_count();
  std::vector<int> local(family_size);
  auto look_up_partners = [&](int i) { fix_family->local_partners(i, local.data()); };
  // 1: listed once per pair; 0: from both ends (kernel generic); -1: not listed here. Formed
  // with selects, not branches: half of a particle's local partners are listed by the
  // partner, in no order a branch predictor finds
  auto kind = [&](int i, int j) {
    const int listed = generic_kernel ? 0 : 1;
    const bool here = j >= 0 && (generic_kernel || j >= nlocal || i < j);
    return here ? listed : -1;
  };
  // per pair of types: its bonds are elastic, the pair list's second part
  const int ntypes = atom->ntypes;
  std::vector<unsigned char> elastic_pair((size_t) (ntypes + 1) * (ntypes + 1));
  for (int it = 1; it <= ntypes; it++)
    for (int jt = 1; jt <= ntypes; jt++)
      elastic_pair[it * (ntypes + 1) + jt] = deviatoric_half_empty(it, jt) ? 1 : 0;

  // a pair list whose bonds all join particles of the same volume has the same weight at both
  // ends, omega beta V_j = omega beta V_i: it keeps one (8 bytes per bond less to stream in
  // each pass)
  size_t count[2] = {0, 0};
  bool same_volumes = true;
  for (int i = 0; i < nlocal; i++) {
    look_up_partners(i);
    size_t here[2] = {0, 0};
    bool same = true;
    for (int jj = 0; jj < npartner[i]; jj++) {
      const int j = local[jj], k = kind(i, j);
      here[0] += k == 0;
      here[1] += k == 1;
      same &= vfrac[k == 1 ? j : i] == vfrac[i];
    }
    count[0] += here[0];
    count[1] += here[1];
    same_volumes = same_volumes && same;
  }
  directed_bonds.resize(nlocal, count[0], false, false);
  pair_bonds.resize(nlocal, count[1], true, !same_volumes);
  // the surface correction's factors of each bond, at its particle and at its partner
  const bool factors = surface != SURFACE_NONE;
  for (int k = 0; k < 2; k++) {
    BondList &l = k ? pair_bonds : directed_bonds;
    size_for_rebuild(l.factor, factors ? count[k] : 0);
    size_for_rebuild(l.factor_partner, factors ? count[k] : 0);
  }
  double **dilatation_factor = fix_family->dilatation_factor;

  // omega beta of a bond of coded reference length r0 between types it and jt, formed once per
  // code and pair of types (the same function of the same numbers: the same bits)
  const int codes = fix_family->bond_lengths_coded() ? fix_family->reference_length_count() : 0;
  std::vector<double> coded_omega_beta;
  if (codes > 0) {
    coded_omega_beta.assign((size_t) (ntypes + 1) * (ntypes + 1) * codes, 0.0);
    for (int it = 1; it <= ntypes; it++)
      for (int jt = 1; jt <= ntypes; jt++) {
        double *row = &coded_omega_beta[((size_t) it * (ntypes + 1) + jt) * codes];
        for (int c = 0; c < codes; c++) {
          const double bond0 = fix_family->reference_length(c);
          row[c] = influence(bond0) * partial_volume_factor(bond0, horizon_pair[it][jt], half_lc);
        }
      }
  }

  // kernel lattice: the elastic bonds in lattice order too, each particle's as soon as listed
  // (the surface correction's steps take the whole pair list: no lattice for them)
  const bool lattice = lattice_kernel && surface == SURFACE_NONE;
  std::vector<int> lattice_scratch(lattice ? 3 * (size_t) family_size : 0);
  std::vector<long> lattice_places(lattice ? family_size : 0);
  lattice_history_places.clear();
  if (lattice) begin_lattice_bonds();

  size_t next[2] = {0, 0};
  BondList *lists[2] = {&directed_bonds, &pair_bonds};
  pair_elastic_first.assign(nlocal, 0);
  // the family slots of particle i's listed bonds in the order they are listed: the list from
  // both ends in the family's order; the pair list's bonds with a viscoelastic half first, the
  // elastic ones after them, so that the force pass's SIMD loop finds the history bonds of a
  // particle together (and their history in the same order)
  std::vector<int> directed_slots(family_size), pair_slots(family_size),
      elastic_slots(family_size);
  // the arrays a list's bonds are written to (null: not kept)
  struct ListWriter {
    int *partner;
    BondList::Slot *slot;
    double *length0, *weight, *weight_partner, *factor, *factor_partner;
  };
  auto writer = [&](BondList &l, bool partner_weights) {
    return ListWriter{l.partner.data(), l.slot.data(), l.length0.data(), l.weight.data(),
                      partner_weights ? l.weight_partner.data() : nullptr,
                      factors ? l.factor.data() : nullptr,
                      factors ? l.factor_partner.data() : nullptr};
  };
  ListWriter directed = writer(directed_bonds, false), pairs = writer(pair_bonds, !same_volumes);
  for (int i = 0; i < nlocal; i++) {
    for (int k = 0; k < 2; k++) lists[k]->start[i] = (int) next[k];
    look_up_partners(i);
    const int itype = type[i];
    const unsigned char *elastic_with = &elastic_pair[itype * (ntypes + 1)];
    int ndirected = 0, npair = 0, nelastic = 0;
    for (int jj = 0; jj < npartner[i]; jj++) {
      const int j = local[jj], k = kind(i, j);
      const bool elastic = elastic_with[type[j < 0 ? i : j]];
      directed_slots[ndirected] = jj;
      pair_slots[npair] = jj;
      elastic_slots[nelastic] = jj;
      ndirected += k == 0;
      npair += k == 1 && !elastic;
      nelastic += k == 1 && elastic;
    }
    const double *coded = codes > 0 ? &coded_omega_beta[(size_t) itype * (ntypes + 1) * codes]
                                    : nullptr;
    const double vfrac_i = vfrac[i];
    auto list_bond = [&](ListWriter &w, size_t &b, int jj) {
      const int j = local[jj];
      const double bond0 = fix_family->bond_length0(i, jj);
      const double omega_beta = coded
          ? coded[(size_t) type[j] * codes + fix_family->bond_length_code(i, jj)]
          : influence(bond0) * partial_volume_factor(bond0, horizon_pair[itype][type[j]], half_lc);
      w.partner[b] = j;
      w.slot[b] = (BondList::Slot) jj;
      w.length0[b] = bond0;
      w.weight[b] = omega_beta * vfrac[j];
      if (w.weight_partner) w.weight_partner[b] = omega_beta * vfrac_i;
      if (w.factor) {
        w.factor[b] = dilatation_factor[i][2 * jj];
        w.factor_partner[b] = dilatation_factor[i][2 * jj + 1];
      }
      b++;
      return j >= nlocal;
    };
    bool ghost = false;
    for (int n = 0; n < ndirected; n++) ghost |= list_bond(directed, next[0], directed_slots[n]);
    if (ghost) directed_bonds.ghost_partner[i] = 1;
    ghost = false;
    for (int n = 0; n < npair; n++) ghost |= list_bond(pairs, next[1], pair_slots[n]);
    pair_elastic_first[i] = (int) next[1];
    for (int n = 0; n < nelastic; n++) ghost |= list_bond(pairs, next[1], elastic_slots[n]);
    if (ghost) pair_bonds.ghost_partner[i] = 1;
    if (lattice) {
      add_lattice_bonds(i, pair_elastic_first[i], (int) next[1], lattice_scratch.data());
      if (lattice_history)
        add_lattice_bonds(i, lists[1]->start[i], pair_elastic_first[i], lattice_scratch.data(),
                          lattice_places.data());
    }
  }
  for (int k = 0; k < 2; k++) lists[k]->start[nlocal] = (int) next[k];
  pair_list_history = false;
  for (int i = 0; i < nlocal && !pair_list_history; i++)
    pair_list_history = pair_elastic_first[i] > pair_bonds.start[i];
  // the correction's sum of w r0^2 over each particle's intact bonds (a pair bond's to both
  // local ends, with each end's weight): it moves only when one breaks (break_bond,
  // break_pair_bond), not each step
  surface_weight_r0_sq.assign(factors ? nlocal : 0, 0.0);
  for (int i = 0; factors && i < nlocal; i++) {
    for (int b = directed_bonds.start[i]; b < directed_bonds.start[i + 1]; b++)
      surface_weight_r0_sq[i] +=
          directed_bonds.weight[b] * directed_bonds.length0[b] * directed_bonds.length0[b];
    const BondList &l = pair_bonds;
    for (int b = l.start[i]; b < l.start[i + 1]; b++) {
      const double r0_sq = l.length0[b] * l.length0[b];
      surface_weight_r0_sq[i] += l.weight[b] * r0_sq;
      if (l.partner[b] < nlocal)
        surface_weight_r0_sq[l.partner[b]] += l.partner_weight()[b] * r0_sq;
    }
  }
  load_bond_history();
  if (lattice) finish_lattice_bonds();
}

/* ----------------------------------------------------------------------
   the same local particles as at the lists' last build or renumbering, other ghosts
   (FixPeriNeighVisco::check_partners): the lists' ghost partners take their new indices, which
   leaves the lists as a rebuild would make them (the same bonds in the same order, each local
   particle's family walked in the same order), going through the rows of the particles with a
   ghost partner only (BondList::ghost_partner: on the plate's two ranks a few per cent of
   them). The lattice renumbers its ghost sites (LatticeBonds::renumber_ghosts). A listed
   partner gone (a broken bond's: an intact bond's partner gone is a lost bond, which rebuilds)
   or a check between two of these calls missed: false, the lists untouched (the rebuild's
   store_bond_history reads the partners' types), and the caller rebuilds
------------------------------------------------------------------------- */

bool PairPeriLPSVisco::renumber_ghost_partners()
{
  if (fix_family->ghost_index_generation != ghost_cache_generation + 1) return false;
  const int nlocal = atom->nlocal;
  const std::vector<int> &renumbering = fix_family->ghost_renumbering;
  // the ghost partners of list l, first checked (false), then renumbered (true)
  auto ghost_partners = [&](BondList &l, bool renumber) {
    for (int i = 0; i < nlocal && !l.start.empty(); i++) {
      if (!l.ghost_partner[i]) continue;
      for (int b = l.start[i]; b < l.start[i + 1]; b++) {
        int &j = l.partner[b];
        if (j < nlocal) continue;
        if (!renumber && renumbering[j - nlocal] < 0) return false;
        if (renumber) j = renumbering[j - nlocal];
      }
    }
    return true;
  };
  for (BondList *l : {&pair_bonds, &directed_bonds})
    if (!ghost_partners(*l, false)) return false;
  for (BondList *l : {&pair_bonds, &directed_bonds}) ghost_partners(*l, true);
  if (lattice_kernel && surface == SURFACE_NONE)
    lattice_bonds.renumber_ghosts(nlocal, renumbering, nlocal + atom->nghost);
  ghost_cache_generation = fix_family->ghost_index_generation;
  return true;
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
  // those broken since the last call, not every entry of the lists (late in the plate, a bond
  // breaks between nearly every two contact refreshes)
  for (size_t b : broken_pair_entries) pair_bonds.length0[b] = 0.0;
  for (size_t b : broken_directed_entries) directed_bonds.length0[b] = 0.0;
  broken_pair_entries.clear();
  broken_pair_owners.clear();
  broken_directed_entries.clear();
}

/* ----------------------------------------------------------------------
   bond b (of particle i) breaks: the family records it (damage, break records), the compact
   list keeps it with no weight and a negative slot, so that it neither acts nor breaks again.
   A bond of the pair list breaks at both ends when both are local.
------------------------------------------------------------------------- */

void PairPeriLPSVisco::break_bond(int i, int b, int kind, double partner_volume)
{
  fix_family->break_bond(i, directed_bonds.slot[b], kind, partner_volume);
  if (!surface_weight_r0_sq.empty())
    surface_weight_r0_sq[i] -=
        directed_bonds.weight[b] * directed_bonds.length0[b] * directed_bonds.length0[b];
  directed_bonds.slot[b] = (BondList::Slot) (-1 - directed_bonds.slot[b]);
  directed_bonds.weight[b] = 0.0;
  bonds_broken_in_lists++;
  broken_directed_entries.push_back(b);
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
    // the partner's slot of i: searched only when a bond breaks (a family holds each partner
    // once, FixPeriNeighVisco::build_family)
    const tagint tag_i = atom->tag[i];
    const tagint *partner_j = fix_family->partner[j];
    for (int kk = 0; kk < fix_family->npartner[j]; kk++)
      if (partner_j[kk] == tag_i) {
        fix_family->break_bond(j, kk, kind, vfrac[i]);
        halves += 0.5;
        break;
      }
  }
  // a bond with the split history leaves its ends' sums of w r0^2 (the dashpots' work)
  if (!dashpot_weight_r0_sq.empty() && b - l.start[i] < history_first[i + 1] - history_first[i])
    add_dashpot_weight_r0_sq(i, b, -1.0);
  // and its ends' sums of w r0^2 of the deviatoric energy and of the surface correction's
  // cross sum (the subtraction of what was added)
  const double r0_sq = l.length0[b] * l.length0[b];
  auto lower = [&](std::vector<double> &sums) {
    sums[i] -= l.weight[b] * r0_sq;
    if (j < atom->nlocal) sums[j] -= l.partner_weight()[b] * r0_sq;
  };
  if (weight_r0_sq_current) lower(weight_r0_sq);
  if (lattice_kernel && surface == SURFACE_NONE) lattice_bonds.clear_bond(i, j);
  if (!surface_weight_r0_sq.empty()) lower(surface_weight_r0_sq);
  l.slot[b] = (BondList::Slot) (-1 - l.slot[b]);
  l.weight[b] = 0.0;
  if (!l.weight_partner.empty()) l.weight_partner[b] = 0.0;
  bonds_broken_in_lists++;
  broken_pair_entries.push_back(b);
  broken_pair_owners.push_back(i);
  if (kind == 1) bonds_broken_tension += halves;
  else bonds_broken_compression += halves;
}

/* ----------------------------------------------------------------------
   kernel lattice: the pair list's intact elastic bonds as PeriVisco::LatticeBonds, with the
   sites of all local and ghost particles, built with the lists (refresh_bond_cache: begin, each
   particle's bonds once listed, while they are in cache, finish). Each offset's omega beta is
   the list's for a bond of that length (one horizon for all of them: partial_volume_factor),
   and each bond's r0 and weights must be its offset's (the weights times the volumes), which
   add_lattice_bonds checks (once per reference-length code, pair of types and length class).
------------------------------------------------------------------------- */

void PairPeriLPSVisco::lattice_failure(const std::string &why) const
{
  error->one(FLERR, "Pair style {} kernel lattice: {} (kernel fast takes any particles)",
             force->pair_style, why);
}

void PairPeriLPSVisco::begin_lattice_bonds()
{
  const int nall = atom->nlocal + atom->nghost;
  const double lc = lattice_spacing;
  // the elastic bonds' one horizon, from the pairs of types whose bonds are elastic (no
  // deviatoric Prony term at either end); a scene without elastic bonds takes the stencil of
  // the largest horizon and holds none of its bits
  double horizon = 0.0, largest = 0.0;
  for (int it = 1; it <= atom->ntypes; it++)
    for (int jt = it; jt <= atom->ntypes; jt++) {
      const double h = horizon_pair[it][jt];
      largest = MAX(largest, h);
      if (h <= 0.0 || !deviatoric_half_empty(it, jt)) continue;
      if (horizon == 0.0) horizon = h;
      else if (h != horizon)
        lattice_failure(
            fmt::format("its elastic bonds have more than one horizon ({} and {})", horizon, h));
    }
  if (horizon == 0.0) horizon = largest;
  // the bonds with the split history (one deviatoric term of one time) in the lattice too where
  // they have the elastic bonds' horizon (the stencil's r0 and omega beta): folded into their
  // extensions where every such bond has the same G_1 / G at both ends (their force states
  // those of elastic bonds, lengths_and_terms_history), else with eb in the force state
  lattice_history = split_history && fix_family->history_per_bond > 0;
  lattice_history_back = !fold_back_extension;
  for (int it = 1; it <= atom->ntypes; it++)
    for (int jt = it; jt <= atom->ntypes; jt++) {
      const double h = horizon_pair[it][jt];
      if (h > 0.0 && !deviatoric_half_empty(it, jt) && h != horizon) lattice_history = false;
    }
  lattice_history_behind = list_history_behind = false;
  std::string why = lattice_bonds.place_sites(nall, atom->x0, lc);
  if (why.empty()) why = lattice_bonds.begin_bonds(MAX(horizon, lc) / lc);
  if (!why.empty()) lattice_failure(why);
  // the offsets' r0 and omega beta, and each one's length class: the first offset of its length
  // (the same r0 and omega beta)
  const double half_lc = lattice_half_spacing();
  const int offsets = lattice_bonds.offsets();
  lattice_length_class.assign(offsets, 0);
  for (int k = 0; k < offsets; k++) {
    int di, dj, dk;
    lattice_bonds.offset_vector(k, di, dj, dk);
    const double r0 = lc * std::sqrt((double) (di * di + dj * dj + dk * dk));
    lattice_bonds.length0[k] = r0;
    lattice_bonds.omega_beta[k] = influence(r0) * partial_volume_factor(r0, horizon, half_lc);
    lattice_length_class[k] = k;
    for (int c = 0; c < k && lattice_length_class[k] == k; c++)
      if (lattice_bonds.length0[c] == r0) lattice_length_class[k] = c;
  }
  // with coded reference lengths: per code and pair of types, the length class that a bond of
  // them was checked against (-1: none yet)
  const int ntypes = atom->ntypes;
  const int codes = fix_family->bond_lengths_coded() ? fix_family->reference_length_count() : 0;
  lattice_codes = codes;
  lattice_checked.assign((size_t) codes * (ntypes + 1) * (ntypes + 1), -1);
}

// the pair list's bonds first .. end - 1 of particle i, its elastic ones (or, with 'places', its
// bonds with history, their places appended to lattice_history_places; room for one per bond):
// those with a weight (all, as just listed, unless a partner has no volume) into the lattice,
// each checked against its offset; scratch holds 3 ints per bond. With coded reference lengths
// a bond's r0 and omega beta are its code's and pair of types' (refresh_bond_cache), its
// weights those times the volumes: the check of one bond of a code, pair of types and length
// class holds for the others (to the round-off of the products with the volumes), which are not
// checked again
void PairPeriLPSVisco::add_lattice_bonds(int i, int first, int end, int *scratch, long *places)
{
  const BondList &l = pair_bonds;
  const double *vfrac = atom->vfrac;
  const int *type = atom->type;
  const int ntypes = atom->ntypes;
  const size_t codes = lattice_codes;
  const double *weight_partner = l.partner_weight();
  int *bonds = scratch, *partners = scratch + (end - first), *offsets = partners + (end - first);
  int n = 0;
  for (int b = first; b < end; b++) {
    bonds[n] = b;
    partners[n] = l.partner[b];
    n += l.weight[b] > 0.0;
  }
  lattice_bonds.add_bonds(i, partners, n, offsets, places);
  // the history bonds' places in the lattice, in the order of their history (i's bonds with
  // history are its first, for_each_history_bond), -1 for a bond without weight
  if (places)
    for (int b = first, m = 0; b < end; b++)
      lattice_history_places.push_back(m < n && bonds[m] == b ? places[m++] : -1);
  for (int m = 0; m < n; m++) {
    const int b = bonds[m], j = partners[m], k = offsets[m];
    if (k < 0)
      lattice_failure(fmt::format("the bond of particles {} and {} is not a stencil offset of "
                                  "the lattice", atom->tag[i], atom->tag[j]));
    int *checked = nullptr;
    if (codes > 0) {
      checked = &lattice_checked[((size_t) type[i] * (ntypes + 1) + type[j]) * codes +
                                 fix_family->bond_length_code(i, l.slot[b])];
      if (*checked == lattice_length_class[k]) continue;
    }
    const double omega_beta = lattice_bonds.omega_beta[k];
    if (std::fabs(l.length0[b] - lattice_bonds.length0[k]) > 1.0e-12 * l.length0[b] ||
        std::fabs(omega_beta * vfrac[j] - l.weight[b]) > 1.0e-12 * l.weight[b] ||
        std::fabs(omega_beta * vfrac[i] - weight_partner[b]) > 1.0e-12 * weight_partner[b])
      lattice_failure(fmt::format("the bond of particles {} and {} has a reference length or "
                                  "weight other than its lattice offset's",
                                  atom->tag[i], atom->tag[j]));
    if (checked) *checked = lattice_length_class[k];
  }
}

void PairPeriLPSVisco::finish_lattice_bonds()
{
  const int nlocal = atom->nlocal, nall = nlocal + atom->nghost;
  const int *type = atom->type;
  std::vector<double> screen_tension(nall), screen_compression(nall);
  for (int a = 0; a < nall; a++) {
    screen_tension[a] = failure_screen_tension[type[a]];
    screen_compression[a] = failure_screen_compression[type[a]];
  }
  // the history bonds' fold G_1 / G (the same at both ends; 0 where it does not fold: the list's
  // history_fold of its build, load_bond_history), their history from the list's,
  // just loaded (load_bond_history); every bond with a viscoelastic half has history
  // (FixPeriNeighVisco::build_family)
  std::vector<double> fold;
  if (lattice_history) {
    fold.resize(nall);
    for (int a = 0; a < nall; a++) fold[a] = history_fold[type[a]];
    for (int i = 0; i < nlocal; i++)
      if (history_first[i + 1] - history_first[i] != pair_elastic_first[i] - pair_bonds.start[i])
        lattice_failure(fmt::format("particle {} has bonds with a viscoelastic half but no "
                                    "history", atom->tag[i]));
  }
  lattice_bonds.finish_bonds(nlocal, atom->vfrac, screen_tension.data(),
                             screen_compression.data(), lattice_history ? fold.data() : nullptr,
                             lattice_history_back);
  if (lattice_history) lattice_history_from_list();
}

/* ----------------------------------------------------------------------
   the pair list's index of the bond of particles i and j (local or ghost) and the particle
   'owner' that lists it: i where j is a ghost or i < j (refresh_bond_cache); -1 if it is not
   listed
------------------------------------------------------------------------- */

int PairPeriLPSVisco::pair_bond_index(int i, int j, int &owner) const
{
  const int nlocal = atom->nlocal;
  owner = (j >= nlocal || (i < nlocal && i < j)) ? i : j;
  const int other = owner == i ? j : i;
  if (owner >= nlocal) return -1;
  for (int b = pair_bonds.start[owner]; b < pair_bonds.start[owner + 1]; b++)
    if (pair_bonds.partner[b] == other) return b;
  return -1;
}
