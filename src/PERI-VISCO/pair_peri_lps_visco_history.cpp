/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco: the viscoelastic history, the relaxation steps of the Prony terms
   (PeriVisco::RelaxationStep) and the pair list's copy of the bonds' history, loaded from and
   stored back into the bond family's.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "fix_peri_neigh_visco.h"
#include "update.h"

#include <algorithm>

using namespace LAMMPS_NS;
using namespace PeriVisco;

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
  deviatoric_back_weight.assign(atom->ntypes + 1, {});
  for (int t = 1; t <= atom->ntypes; t++) {
    const int k = type_material[t];
    DeviatoricHalf &half = deviatoric_half[t];
    half.n = (int) materials[k].deviatoric_prony.size();
    half.step = deviatoric_step[k].data();
    half.modulus = deviatoric_modulus[k].data();
    half.long_term_shear = materials[k].long_term_shear();
    if (half.n == 1) half.single_modulus = half.modulus[0];
    half.set_back_weights(deviatoric_back_weight[t]);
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
        if (!deviatoric_half_empty(type[i], type[l.partner[b]])) count++;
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
  // kernel lattice: the lattice's copy where the pair list's is behind it, read in place (the
  // list's is brought up to date before a step that takes it, not here)
  const long *lattice_place = list_history_behind ? lattice_history_places.data() : nullptr;
  for_each_history_bond([&](int i, int b, int n) {
    double split[2];
    const double *h = pair_history.data() + (size_t) n * per_bond;
    if (pair_history_split) {
      // [e_old, eb], the same from both ends
      double back = pair_history[n], folded = l.extension[b];
      if (lattice_place && lattice_place[n] >= 0)
        lattice_bonds.get_history(lattice_place[n], back, folded);
      split[0] = folded + history_fold[type[i]] * back;
      split[1] = back;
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
  std::vector<int> local(fix_family->max_bond_count());
  for (int j = 0; j < nlocal; j++) {
    if (fill[j] == first[j]) continue;
    fix_family->local_partners(j, local.data());
    for (int kk = 0; kk < npartner[j]; kk++) {
      const int i = local[kk];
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
   kernel lattice with the history bonds in the lattice (lattice_history): the split history of
   the pair list's bonds, eb (pair_history) and e - fold eb (the list's extension), copied into
   the lattice's copy, and back (only the bonds intact in the lattice: a broken bond's history
   is read by nothing)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::lattice_history_from_list()
{
  const BondList &l = pair_bonds;
  for_each_history_bond([&](int, int b, int n) {
    const long place = lattice_history_places[n];
    if (place >= 0) lattice_bonds.set_history(place, pair_history[n], l.extension[b]);
  });
  lattice_history_behind = false;
  lattice_history_copies[0]++;
}

void PairPeriLPSVisco::lattice_history_to_list()
{
  BondList &l = pair_bonds;
  // (a bond broken since the build keeps its place: its history is read by nothing)
  for_each_history_bond([&](int, int b, int n) {
    const long place = lattice_history_places[n];
    if (place >= 0) lattice_bonds.get_history(place, pair_history[n], l.extension[b]);
  });
  list_history_behind = false;
  lattice_history_copies[1]++;
}
