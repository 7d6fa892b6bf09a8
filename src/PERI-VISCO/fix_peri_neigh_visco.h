/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS
// clang-format off
FixStyle(PERI_NEIGH/VISCO,FixPeriNeighVisco);
// clang-format on
#else

#ifndef LMP_FIX_PERI_NEIGH_VISCO_H
#define LMP_FIX_PERI_NEIGH_VISCO_H

#include "atom.h"
#include "domain.h"
#include "fix_peri_neigh.h"
#include "peri_bond_family_owner.h"
#include "peri_reference_lengths.h"

#include <string>
#include <vector>

namespace LAMMPS_NS {

// The bond family of the PERI-VISCO pair styles. It is a FixPeriNeigh, so LAMMPS's own
// compute damage/atom reads it (partner tags, 0 for a broken bond, vinter), but it builds the
// family with the per-material rules of the pair style (horizon per type pair, no bonds across
// an interface declared 'none'), stores partners sorted by bond vector so that a particle can
// sum its bonds in an order independent of the domain decomposition (kernel generic), computes
// the weighted volume with the pair style's influence function, and carries the per-bond
// viscoelastic history (see PairPeriLPSVisco::history_layout) with the atoms, through
// bond compaction and in restart files; the pair style's pair kernel keeps its own copy and
// stores it back when atoms are about to move (exchange, sorting) or be written. Created
// by the pair style; not meant to be given in an input script. It knows its pair style only
// as a PeriVisco::BondFamilyOwner (peri_bond_family_owner.h); the pair style reads and writes
// the family's state below, through no friendship.

class FixPeriNeighVisco : public FixPeriNeigh {
 public:
  FixPeriNeighVisco(class LAMMPS *, int, char **);
  ~FixPeriNeighVisco() override;
  void init() override;
  int setmask() override;
  void setup_pre_force(int) override;
  void setup_pre_exchange() override;
  void pre_exchange() override;
  void setup_post_neighbor() override { partners_checked = false; }
  void post_neighbor() override { partners_checked = false; }
  void min_post_neighbor() override { partners_checked = false; }
  void setup(int) override;
  void min_setup(int) override;
  void post_integrate() override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;

  // read access for other PERI-VISCO styles and tests
  int bond_count(int i) const { return npartner[i]; }
  int max_bond_count() const { return maxpartner; }
  tagint bond_partner(int i, int jj) const { return partner[i][jj]; }
  // the reference length r0 of bond jj of particle i (a code into reference_lengths, or the
  // double itself for a family of more distinct lengths than codes)
  double bond_length0(int i, int jj) const
  {
    return lengths_as_doubles ? r0[i][jj] : reference_lengths.value(length_code[i][jj]);
  }
  bool bond_lengths_coded() const { return !lengths_as_doubles; }
  // with coded lengths: bond jj's code, and the codes' count and values (bond_length0 is
  // reference_length(bond_length_code(i, jj)))
  int bond_length_code(int i, int jj) const { return length_code[i][jj]; }
  int reference_length_count() const { return (int) reference_lengths.size(); }
  double reference_length(int code) const { return reference_lengths.value(code); }
  double weighted_volume(int i) const { return wvolume[i]; }
  int history_values_per_bond() const { return history_per_bond; }
  bool family_built() const { return first == 0; }
  double initial_volume(int i) const { return vinter[i]; }
  // the local index of bond jj's partner (the closest image where there are several), -1
  // for a broken bond: looked up when asked (atom->map), not stored, since the family's
  // arrays have maxpartner entries per particle (4 bytes each, 0.43 GB of the paper's plate)
  int local_partner(int i, int jj) const
  {
    if (partner[i][jj] == 0) return -1;
    const int j = atom->map(partner[i][jj]);
    // images only in a periodic box: elsewhere the sametag load (a cache miss per bond in the
    // lists' rebuild) is skipped
    if (j < 0 || !(domain->xperiodic || domain->yperiodic || domain->zperiodic)) return j;
    return atom->sametag[j] >= 0 ? domain->closest_image(i, j) : j;
  }
  // atom->map(tag) is direct_map()[tag] where this is not null: atom_modify map array (and not
  // Kokkos's Atom), the array read without the call (Atom::map is virtual in current LAMMPS)
  static const int *direct_map(LAMMPS *lmp)
  {
    Atom *atom = lmp->atom;
    return (atom->map_style == Atom::MAP_ARRAY && !lmp->atomKK) ? atom->get_map_array() : nullptr;
  }
  // local_partner() of each of particle i's bonds, into local[0 .. npartner[i] - 1]: with
  // atom_modify map array and no periodic images a read of the map array per bond, where the
  // call of Atom::map and the tests above took more than half of the time of a pass over the
  // family in the bond lists' rebuild (doc/performance-experiments.md)
  void local_partners(int i, int *local) const
  {
    const int n = npartner[i];
    const tagint *tags = partner[i];
    const int *map = direct_map(lmp);
    if (map && !(domain->xperiodic || domain->yperiodic || domain->zperiodic)) {
      for (int jj = 0; jj < n; jj++) local[jj] = tags[jj] != 0 ? map[tags[jj]] : -1;
    } else
      for (int jj = 0; jj < n; jj++) local[jj] = local_partner(i, jj);
  }
  // the volume of particle i's intact partners present on this process, sum V_j in the
  // family's order (initial_volume(i) is the same sum over the family as built): the damage
  // D_i = 1 - intact_partner_volume(i) / initial_volume(i) of fix peri/damage; kept per
  // particle once the partners are checked, until a bond of i breaks or the local indices change
  double intact_partner_volume(int i) const;
  double lattice_spacing() const;

  // Breaks bond jj of particle i for good (kind 1: tension, 2: compression) and records it for
  // fix peri/damage; partner_volume is V_j. The partner's half is broken by its own owner.
  void break_bond(int i, int jj, int kind, double partner_volume);
  // per particle: [0] bonds broken, [1] volume of partners lost in tension, [2] in compression,
  // [3] time of the first broken bond (-1: none)
  const double *break_record(int i) const { return breaks[i]; }
  enum { BROKEN_COUNT = 0, BROKEN_VOLUME_TENSION, BROKEN_VOLUME_COMPRESSION, FIRST_BREAK_TIME,
         BREAK_RECORD_SIZE };
  bool has_bond_history(int i) const { return !bond_history[i].empty(); }

  // ---- the family's state, read and written by the pair style that owns it ----
  // LAMMPS's FixPeriNeigh arrays: partners' tags (0: broken), weighted volumes m, partner
  // counts (the reference lengths: bond_length0)
  using FixPeriNeigh::npartner;
  using FixPeriNeigh::partner;
  using FixPeriNeigh::wvolume;
  // doubles of viscoelastic history per bond (PairPeriLPSVisco::history_layout: the split
  // history's [e_old, eb], or both halves' [ed_old, eb_1 .. eb_n]), 0: elastic
  int history_per_bond;
  // doubles of history per particle: the volumetric terms', then from history_split_offset
  // the split history's [theta_old / 3, thb]
  int history_per_atom, history_split_offset;
  // [atom][bond * history_per_bond + k], empty for particles whose bonds are all elastic
  // (glass in a laminated scene carries no viscoelastic history)
  std::vector<std::vector<double>> bond_history;
  double **atom_history;    // [atom][k]
  // with a surface correction (BondFamilyOwner::surface_correction), 2 per bond, else 0:
  // [atom][2 jj] the bond's dilatation factor q_ij at i, [2 jj + 1] q_ji at its partner
  // (peri_surface_correction.h), from the reference family when it is built, fixed after
  int factors_per_bond;
  double **dilatation_factor;
  double **breaks;          // [atom][BREAK_RECORD_SIZE]
  bigint history_step;      // timestep the stored history belongs to, -1 before the first force

  // the partners are checked once after every neighbor list build (atoms are exchanged,
  // sorted and ghosted only then): check_partners
  bool partners_checked;
  // neighbor_refreshes counts the checks (one per neighbor list build); atom_index_generation
  // those that found other atoms or periodic images at the local indices, or a bond lost, or
  // began a run: the pair style's bond lists and contact pairs follow it; ghost_index_generation
  // those that found the same local particles and other ghosts, none of them a partner lost:
  // the ghosts of the check before at their new indices in ghost_renumbering (-1: gone), for
  // the bond lists to renumber their partners (check_partners)
  bigint neighbor_refreshes, atom_index_generation, ghost_index_generation;
  // intact_partner_volume's sums by local index (-1: not known) and the atom_index_generation
  // they follow: the plate's three damage fixes measure every 25 steps, each of its particles'
  // partners looked up again each time (2.5 % of its run), where a sum moves only when a bond
  // breaks (break_bond; a partner gone is a bond lost, check_partners)
  mutable std::vector<double> intact_volume_known;
  mutable bigint intact_volume_generation;
  std::vector<int> ghost_renumbering;
  // the atom at each local and ghost index when last checked, the number of local ones
  std::vector<tagint> index_tag;
  int local_count;

  int check_partners();    // returns the number of partners lost (bonds broken)
  // the owner must need the history layout that the family was built (or restarted) with
  void check_history_layout();

 protected:
  PeriVisco::BondFamilyOwner *owner;
  // the reference lengths: [atom][bond] a code into the table of this process's distinct
  // lengths (peri_reference_lengths.h), or, once a family has more than the codes tell,
  // LAMMPS's r0 array of doubles (lengths_as_doubles)
  PeriVisco::ReferenceLengthTable reference_lengths;
  PeriVisco::ReferenceLengthTable::Code **length_code;
  bool lengths_as_doubles;
  void set_bond_length0(int i, int jj, double length);
  void store_lengths_as_doubles();
  // both forms freed and the table emptied, before the arrays are made for another family
  void clear_bond_lengths();
  // the smallest horizon of the particle types present: a particle that moves that far in one
  // step has left its family behind (post_integrate), set at each run's setup
  double unstable_step_distance;

  // the owner's copy of the viscoelastic history back into the family (when it is read)
  void store_pair_history();
  void build_family();
  // the dilatation factors of the family just built (factors_per_bond > 0)
  void build_dilatation_factors(const std::vector<std::vector<int>> &family_j);
  // the particles' dilatation shapes while the factors are built, ghosts' by forward comm
  double **dilatation_shape;
  // the smallest atom id of this process's per-atom restart records of another layout
  // (MAXTAGINT: none), reported at init
  tagint restart_mismatch;
  void update_maxexchange();
};

}    // namespace LAMMPS_NS

#endif
#endif
