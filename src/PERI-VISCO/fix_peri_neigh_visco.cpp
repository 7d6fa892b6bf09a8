/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: the bond family of peri/lps-visco and peri/lps-tc.
------------------------------------------------------------------------- */

#include "fix_peri_neigh_visco.h"

#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair.h"
#include "peri_lps_kernel.h"
#include "peri_plane_cuts.h"
#include "peri_surface_correction.h"
#include "peri_visco_compat.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

using namespace LAMMPS_NS;

// relative tolerance on the squared horizon when bonds are made (see build_family)
static constexpr double HORIZON_TOLERANCE = 1.0e-12;
using namespace FixConst;
using namespace PeriVisco;

/* ---------------------------------------------------------------------- */

FixPeriNeighVisco::FixPeriNeighVisco(LAMMPS *lmp, int narg, char **arg) :
    FixPeriNeigh(lmp, narg, arg), history_per_bond(0), history_per_atom(0),
    history_split_offset(0), atom_history(nullptr), factors_per_bond(0),
    dilatation_factor(nullptr), breaks(nullptr), history_step(-1),
    partners_checked(false),
    neighbor_refreshes(0), atom_index_generation(0), ghost_index_generation(0),
    intact_volume_generation(-1), local_count(-1), owner(nullptr),
    length_code(nullptr), lengths_as_doubles(false), unstable_step_distance(0.0),
    dilatation_shape(nullptr), restart_mismatch(MAXTAGINT)
{
  if (narg != 3) error->all(FLERR, "Illegal fix PERI_NEIGH/VISCO command: it takes no arguments");
  owner = dynamic_cast<BondFamilyOwner *>(force->pair);
  if (owner == nullptr)
    error->all(FLERR, "Fix PERI_NEIGH/VISCO is created by pair style peri/lps-visco or "
               "peri/lps-tc; it cannot be used with pair style {}", force->pair_style);

  // none for purely elastic scenes (PairPeriLPSVisco::history_layout)
  owner->history_layout(history_per_bond, history_per_atom, history_split_offset);
  factors_per_bond = owner->surface_correction() != SURFACE_NONE ? 2 : 0;
  // the dilatation shapes of the ghosts, when the factors are built
  comm_forward = 6;

  // the base constructor allocated its own arrays; add ours at the same size, the reference
  // lengths as codes
  memory->destroy(r0);
  grow_arrays(atom->nmax);
  maxexchange_dynamic = 1;
  update_maxexchange();
}

/* ----------------------------------------------------------------------
   largest exchange record of one atom (see pack_exchange), so that Comm sizes its buffers
------------------------------------------------------------------------- */

void FixPeriNeighVisco::update_maxexchange()
{
  maxexchange = 4 + maxpartner * (2 + history_per_bond + factors_per_bond) + history_per_atom +
      BREAK_RECORD_SIZE;
}

/* ---------------------------------------------------------------------- */

FixPeriNeighVisco::~FixPeriNeighVisco()
{
  memory->destroy(atom_history);
  memory->destroy(dilatation_factor);
  memory->destroy(dilatation_shape);
  memory->destroy(breaks);
  memory->destroy(length_code);
}

/* ---------------------------------------------------------------------- */

int FixPeriNeighVisco::setmask()
{
  // PRE_FORCE for setup_pre_force: the family is built before the first force call, so that
  // step 0 already has bond forces (LAMMPS's PERI_NEIGH builds it after);
  // POST_NEIGHBOR: local indices of partners change only when lists are rebuilt;
  // POST_INTEGRATE: a particle thrown beyond its horizon in one step stops the run before the
  // neighbor lists are built from its position (see post_integrate).
  // The pair style keeps the history of its bond list and stores it back here only when it is
  // read: by the first copy_arrays(), pack_exchange() or pack_restart() (before any atom has
  // moved) and before the pair style rebuilds its lists; not at every reneighbouring, where
  // in a serial run no atom moves
  // PRE_EXCHANGE: the owner's cuts between planes of particles (pair_style ... cuts planes)
  return PRE_FORCE | POST_NEIGHBOR | MIN_POST_NEIGHBOR | POST_INTEGRATE | PRE_EXCHANGE;
}

/* ----------------------------------------------------------------------
   pair_style ... cuts planes: the processors' cuts moved between planes of particles before
   each exchange (a run's first included), so that round-off does not move a plane of particles
   from one process to the other at each reneighbouring (peri_plane_cuts.h)
------------------------------------------------------------------------- */

void FixPeriNeighVisco::setup_pre_exchange()
{
  pre_exchange();
}

void FixPeriNeighVisco::pre_exchange()
{
  const double spacing = owner ? owner->plane_cut_spacing() : 0.0;
  if (spacing > 0.0 && comm->nprocs > 1) PeriVisco::place_cuts_between_planes(lmp, spacing);
}

void FixPeriNeighVisco::store_pair_history()
{
  if (owner) owner->store_bond_history();
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::init()
{
  // a restart file's per-atom records of another layout (unpack_restart)
  tagint first_bad = MAXTAGINT;
  MPI_Allreduce(&restart_mismatch, &first_bad, 1, MPI_LMP_TAGINT, MPI_MIN, world);
  if (first_bad != MAXTAGINT)
    error->all(FLERR, "Restart file's bond family does not fit pair style {}: the record of atom "
               "{} (and perhaps others) has another size; restart with the surface correction "
               "(pair_style ... surface) the file was written with", force->pair_style,
               first_bad);
  // the base requests the occasional full list (portable across LAMMPS versions)
  FixPeriNeigh::init();
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::setup_pre_force(int /*vflag*/)
{
  if (first) build_family();
}

void FixPeriNeighVisco::setup(int /*vflag*/)
{
  if (first) build_family();
  // the smallest horizon of the types present (types without particles do not count)
  std::vector<int> present(atom->ntypes + 1, 0), present_all(atom->ntypes + 1);
  for (int i = 0; i < atom->nlocal; i++) present[atom->type[i]] = 1;
  MPI_Allreduce(present.data(), present_all.data(), atom->ntypes + 1, MPI_INT, MPI_MAX, world);
  unstable_step_distance = HUGE_VAL;
  for (int t = 1; t <= atom->ntypes; t++)
    if (present_all[t] && owner->type_horizon(t) > 0.0)
      unstable_step_distance = MIN(unstable_step_distance, owner->type_horizon(t));
}

void FixPeriNeighVisco::min_setup(int vflag)
{
  setup(vflag);
}

/* ----------------------------------------------------------------------
   after the positions moved (x += dt v in velocity Verlet, v at the half step): a particle
   that moved a horizon or more in one step has crossed its whole family, which no stable step
   does (the stable bounds keep a wave from crossing a horizon in a step). A blown-up run grows
   by a factor of tens per step, and the next thing to see it would be LAMMPS's neighbor binning
   of a shrink-wrapped box grown to the escaped particle ("Too many neighbor bins", through
   error->one), which names neither the particle nor the cause. This stops the run first, on
   every process (error->all, whose message reaches screen and log on every LAMMPS version,
   also in a library that catches it), naming the step, the particle and the stable bound.
   One pass over the local velocities and one reduction of a double per step.
------------------------------------------------------------------------- */

void FixPeriNeighVisco::post_integrate()
{
  const double dt = update->dt;
  if (!(unstable_step_distance < HUGE_VAL) || dt <= 0.0) return;
  double **v = atom->v;
  const int nlocal = atom->nlocal;
  struct {
    double speed_sq;
    int rank;
  } mine = {0.0, comm->me}, fastest;
  int local = -1;
  for (int i = 0; i < nlocal; i++) {
    const double vsq = v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2];
    // !(vsq <= ...) also takes a NaN, as the fastest of all
    if (!(vsq <= mine.speed_sq)) {
      local = i;
      mine.speed_sq = std::isfinite(vsq) ? vsq : HUGE_VAL;
      if (!std::isfinite(vsq)) break;
    }
  }
  MPI_Allreduce(&mine, &fastest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, world);
  const double limit = unstable_step_distance / dt;
  if (fastest.speed_sq <= limit * limit) return;

  // the particle, from the process that owns it
  double who[2] = {0.0, 0.0};
  if (comm->me == fastest.rank && local >= 0)
    who[0] = (double) atom->tag[local], who[1] = (double) atom->type[local];
  MPI_Bcast(who, 2, MPI_DOUBLE, fastest.rank, world);
  // a NaN or infinite velocity has made the position non-finite too (as the pair style's own
  // check after the force says it, PairPeriLPSVisco::check_finite)
  if (!(fastest.speed_sq < HUGE_VAL))
    error->all(FLERR, "Pair style {}: position of atom {} is not finite at step {} (time step "
               "above the stable bound? see the stable time step report)",
               force->pair_style, (tagint) who[0], update->ntimestep);
  const double moved = sqrt(fastest.speed_sq) * dt;
  const double bound = owner->stable_timestep_bound();
  std::string cause;
  if (bound > 0.0 && bound < HUGE_VAL && dt > bound)
    cause = fmt::format("the time step {:.4g} s is {:.3g} times the stable bound {:.4g} s that "
                        "pair style {} reported at setup: lower it",
                        dt, dt / bound, bound, force->pair_style);
  else if (bound > 0.0 && bound < HUGE_VAL)
    cause = fmt::format("the time step {:.4g} s is within the stable bound {:.4g} s of the "
                        "bonds: look at what else drives the particle (fixes, contact, velocity)",
                        dt, bound);
  else
    cause = fmt::format("time step {:.4g} s", dt);
  error->all(FLERR,
             "Pair style {}: particle {} (type {}) moved {:.3g} m in step {}, more than the "
             "horizon {:.4g} m: the run is unstable; {}",
             force->pair_style, (tagint) who[0], (int) who[1], moved, update->ntimestep,
             unstable_step_distance, cause);
}

/* ----------------------------------------------------------------------
   the family of i: every j with |X_j - X_i| <= horizon of the type pair (no bonds across an
   interface declared 'none'), sorted by reference bond vector
------------------------------------------------------------------------- */

void FixPeriNeighVisco::build_family()
{
  first = 0;
  neighbor->build_one(list);

  double **x = atom->x;
  // the reference configuration is the one the bonds are made in (their r0, below): the
  // short-range contact's distance of a pair without a bond, one broken among them, comes from
  // the reference positions x0 (LAMMPS's peri/lps), which create_atoms and read_data set but
  // displace_atoms does not move, so that a bond broken there would take another contact
  // distance in the contact loop than the bond loop gave it (0.9 r0)
  for (int k = 0; k < atom->nlocal + atom->nghost; k++)
    for (int d = 0; d < 3; d++) atom->x0[k][d] = x[k][d];
  double *vfrac = atom->vfrac;
  int *type = atom->type;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;

  std::vector<std::vector<int>> family_j(nlocal);
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    std::vector<std::pair<tagint, int>> found;
    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delta = owner->bond_horizon(type[i], type[j]);
      if (delta <= 0.0) continue;
      const double delx = x[i][0] - x[j][0];
      const double dely = x[i][1] - x[j][1];
      const double delz = x[i][2] - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      if (rsq == 0.0)
        PeriVisco::error_one(lmp, FLERR,
                             "Atoms {} and {} are at the same position: create each particle once",
                             tag[i], tag[j]);
      // a partner at the horizon (a horizon of a whole number of lattice spacings puts many
      // there) is in the family from both sides: x_i - x_j and a periodic image's x_j - x_i
      // round differently, and a bond kept by one end only would not conserve momentum
      if (rsq <= delta * delta * (1.0 + HORIZON_TOLERANCE)) found.emplace_back(tag[j], j);
    }
    std::sort(found.begin(), found.end());
    for (size_t k = 1; k < found.size(); k++)
      if (found[k].first == found[k - 1].first)
        PeriVisco::error_one(lmp, FLERR,
                             "Atom {} is bonded twice to atom {}: the periodic box is smaller than "
                             "twice the horizon",
                             tag[i], found[k].first);
    // bonds in the order of their reference bond vector: the sums over a family are then the
    // same on any number of processes and for any numbering of the atoms
    std::sort(found.begin(), found.end(), [&](const std::pair<tagint, int> &a,
                                              const std::pair<tagint, int> &b) {
      for (int k = 0; k < 3; k++) {
        const double da = x[a.second][k] - x[i][k], db = x[b.second][k] - x[i][k];
        if (da != db) return da < db;
      }
      return false;
    });
    for (const auto &p : found) family_j[i].push_back(p.second);
  }
  // the list is not needed again: its memory goes before the family's arrays are made
  PeriVisco::release_list_pages(lmp, list);

  int maxlocal = 0;
  for (int i = 0; i < nlocal; i++) maxlocal = MAX(maxlocal, (int) family_j[i].size());
  MPI_Allreduce(&maxlocal, &maxpartner, 1, MPI_INT, MPI_MAX, world);
  maxpartner = MAX(maxpartner, 1);
  update_maxexchange();

  // the second dimension changes: reallocate every per-bond array
  memory->destroy(partner);
  clear_bond_lengths();
  memory->destroy(npartner);
  memory->destroy(dilatation_factor);
  grow_arrays(atom->nmax);

  const double half_lc = owner->lattice_half_spacing();
  bigint nbonds = 0;
  for (int i = 0; i < nlocal; i++) {
    npartner[i] = 0;
    vinter[i] = 0.0;
    wvolume[i] = 0.0;
    for (int j : family_j[i]) {
      const double delx = x[i][0] - x[j][0];
      const double dely = x[i][1] - x[j][1];
      const double delz = x[i][2] - x[j][2];
      const double bond0 = sqrt(delx * delx + dely * dely + delz * delz);
      const int n = npartner[i]++;
      partner[i][n] = tag[j];
      set_bond_length0(i, n, bond0);
      vinter[i] += vfrac[j];
      // m_i = sum_j omega r0^2 V_j beta (Silling et al. 2007, Eq. 92)
      const double beta =
          partial_volume_factor(bond0, owner->bond_horizon(type[i], type[j]), half_lc);
      wvolume[i] += influence(bond0) * bond0 * bond0 * vfrac[j] * beta;
    }
    // history only where a bond has a viscoelastic half
    bool visco = history_per_bond > 0 && owner->type_viscoelastic(type[i]);
    for (int j : family_j[i])
      visco = visco || (history_per_bond > 0 && owner->type_viscoelastic(type[j]));
    bond_history[i].assign(visco ? npartner[i] * history_per_bond : 0, 0.0);
    for (int k = 0; k < BREAK_RECORD_SIZE; k++) breaks[i][k] = 0.0;
    breaks[i][FIRST_BREAK_TIME] = -1.0;
    for (int k = 0; k < history_per_atom; k++) atom_history[i][k] = 0.0;
    nbonds += npartner[i];
  }
  history_step = -1;
  partners_checked = false;
  if (factors_per_bond > 0) build_dilatation_factors(family_j);

  bigint nhist = 0;
  for (int i = 0; i < nlocal; i++) nhist += bond_history[i].size() / MAX(history_per_bond, 1);
  bigint mine[2] = {nbonds, nhist}, all[2];
  MPI_Allreduce(mine, all, 2, MPI_LMP_BIGINT, MPI_SUM, world);
  double bytes = memory_usage(), bytes_all;
  MPI_Allreduce(&bytes, &bytes_all, 1, MPI_DOUBLE, MPI_SUM, world);
  if (comm->me == 0)
    utils::logmesg(lmp, "Peridynamic bonds ({}):\n  total # of bonds = {}\n  bonds/atom = {:.6g}\n"
                   "  bonds with viscoelastic history = {} ({} values each)\n"
                   "  bond family memory = {:.4g} bytes/bond\n", style, all[0],
                   atom->natoms ? (double) all[0] / atom->natoms : 0.0, all[1], history_per_bond,
                   all[0] ? bytes_all / all[0] : 0.0);
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::break_bond(int i, int jj, int kind, double partner_volume)
{
  partner[i][jj] = 0;
  if (i < (int) intact_volume_known.size()) intact_volume_known[i] = -1.0;
  double *rec = breaks[i];
  rec[BROKEN_COUNT] += 1.0;
  rec[kind == 2 ? BROKEN_VOLUME_COMPRESSION : BROKEN_VOLUME_TENSION] += partner_volume;
  if (rec[FIRST_BREAK_TIME] < 0.0)
    rec[FIRST_BREAK_TIME] = update->atime + (update->ntimestep - update->atimestep) * update->dt;
}

double FixPeriNeighVisco::lattice_spacing() const
{
  return 2.0 * owner->lattice_half_spacing();
}

/* ----------------------------------------------------------------------
   the reference lengths (peri_reference_lengths.h): a code per bond while the table has room,
   else doubles from then on, until the arrays are made for another family (build, restart)
------------------------------------------------------------------------- */

void FixPeriNeighVisco::set_bond_length0(int i, int jj, double length)
{
  if (!lengths_as_doubles) {
    ReferenceLengthTable::Code code;
    if (reference_lengths.find_or_add(length, code)) {
      length_code[i][jj] = code;
      return;
    }
    store_lengths_as_doubles();
  }
  r0[i][jj] = length;
}

void FixPeriNeighVisco::store_lengths_as_doubles()
{
  memory->create(r0, atom->nmax, maxpartner, "peri_neigh:r0");
  // the rows that may hold bonds: the local particles', and the one being unpacked after them
  // (its entries not yet written read as 0, and are written next); counts not yet unpacked
  // are bounded
  const int rows = MIN(atom->nlocal + 1, atom->nmax);
  for (int i = 0; i < rows; i++)
    for (int jj = 0; jj < MIN(npartner[i], maxpartner); jj++)
      r0[i][jj] = reference_lengths.value(length_code[i][jj]);
  memory->destroy(length_code);
  reference_lengths.clear();
  lengths_as_doubles = true;
}

void FixPeriNeighVisco::clear_bond_lengths()
{
  memory->destroy(r0);
  memory->destroy(length_code);
  reference_lengths.clear();
  lengths_as_doubles = false;
}

/* ----------------------------------------------------------------------
   after a neighbor list build: bonds to partners that are no longer known on this process
   (moved beyond the ghost cutoff) are broken, and the bond lists are told (the generations)
   when a partner's local index may have changed: atom_index_generation when the local
   particles are others or in another order (the lists are built again), ghost_index_generation
   when only the ghosts are (particles crossing a ghost cutoff's edge): then every ghost of the
   last check that is still here has its new index in ghost_renumbering, and the lists renumber
   their ghost partners (the same lists as built again, in a fraction of the time)
------------------------------------------------------------------------- */

int FixPeriNeighVisco::check_partners()
{
  if (partners_checked) return 0;
  partners_checked = true;
  neighbor_refreshes++;
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  const int *sametag = atom->sametag;
  // the same atoms at the same local and ghost indices as at the last check, none with a
  // second image here: every partner keeps its local index and is still here (a serial run
  // without periodic images between sortings, particles that stay on their process), and the
  // bond lists stay as they are
  const int nall = nlocal + atom->nghost, last_nall = (int) index_tag.size();
  bool images = false;
  for (int k = 0; k < nall && !images; k++) images = sametag[k] >= 0;
  bool same_locals = !update->setupflag && !images && nlocal == local_count;
  for (int k = 0; same_locals && k < nlocal; k++) same_locals = index_tag[k] == tag[k];
  bool same_ghosts = same_locals && nall == last_nall;
  for (int k = nlocal; same_ghosts && k < nall; k++) same_ghosts = index_tag[k] == tag[k];
  if (same_ghosts) return 0;
  // the same local particles, other ghosts: each ghost of the last check at its new index (-1:
  // gone); a partner can be lost only if some ghost is gone
  bool ghost_gone = !same_locals;
  if (same_locals) {
    ghost_renumbering.resize(last_nall - nlocal);
    for (int k = nlocal; k < last_nall; k++) {
      const int j = atom->map(index_tag[k]);
      ghost_renumbering[k - nlocal] = j;
      if (j < 0) ghost_gone = true;
    }
  }
  local_count = nlocal;
  index_tag.assign(tag, tag + nall);
  int lost = 0;
  const int *map_array = direct_map(lmp);
  for (int i = 0; ghost_gone && i < nlocal; i++) {
    const tagint *partners = partner[i];
    // a bond broken since (by the pair style, which marked it in its lists) changes nothing
    // (its tag 0 reads map_array[0], which no atom sets); first whether any partner is gone, in
    // a loop without branches
    bool gone = false;
    if (map_array)
      for (int jj = 0; jj < npartner[i]; jj++)
        gone |= (partners[jj] != 0) & (map_array[partners[jj]] < 0);
    else
      gone = true;
    for (int jj = 0; gone && jj < npartner[i]; jj++)
      if (partners[jj] != 0 && atom->map(partners[jj]) < 0) {
        // moved beyond the ghost cutoff: broken in tension (its volume is not known here)
        break_bond(i, jj, 1, 0.0);
        lost++;
      }
  }
  if (same_locals && lost == 0) {
    ghost_index_generation++;
    return 0;
  }
  // else the lists are built again (the generation they follow moves): at a run's setup
  // (types, volumes, the family itself), after an exchange or a sort (other atoms at the local
  // indices), with periodic images (a partner's closest image) or a bond lost
  atom_index_generation++;
  return lost;
}

/* ----------------------------------------------------------------------
   the pair style must need the history layout that the family was built (or restarted) with
------------------------------------------------------------------------- */

void FixPeriNeighVisco::check_history_layout()
{
  owner = dynamic_cast<BondFamilyOwner *>(force->pair);
  if (owner == nullptr)
    error->all(FLERR, "Fix PERI_NEIGH/VISCO needs pair style peri/lps-visco or peri/lps-tc");
  int per_bond, per_atom, split_offset;
  owner->history_layout(per_bond, per_atom, split_offset);
  // a pair_style command naming the same style keeps the pair style (and this family) and
  // gives it its new settings
  const int factors = owner->surface_correction() != SURFACE_NONE ? 2 : 0;
  if (factors != factors_per_bond) {
    if (!first)
      error->all(FLERR, "Pair style {}: the surface correction cannot change once the bond "
                 "family is built", force->pair_style);
    factors_per_bond = factors;
    update_maxexchange();
    memory->destroy(dilatation_factor);
    grow_arrays(atom->nmax);
  }
  if (per_bond == history_per_bond && per_atom == history_per_atom) return;
  if (!first)
    error->all(FLERR, "Pair style {}: the materials now need {} history values per bond and {} "
               "per particle, the bond family holds {} and {}; the number of Prony terms cannot "
               "change once the family is built", force->pair_style, per_bond, per_atom,
               history_per_bond, history_per_atom);
  history_per_bond = per_bond;
  history_per_atom = per_atom;
  history_split_offset = split_offset;
  update_maxexchange();
  memory->destroy(atom_history);
  grow_arrays(atom->nmax);
}

/* ---------------------------------------------------------------------- */

double FixPeriNeighVisco::memory_usage()
{
  const double nmax = atom->nmax;
  double bytes = nmax * sizeof(int);
  const double length_bytes = lengths_as_doubles ? sizeof(double)
                                                 : sizeof(ReferenceLengthTable::Code);
  bytes += nmax * maxpartner * (sizeof(tagint) + length_bytes);
  bytes += reference_lengths.memory_usage();
  // the surface correction's two factors per bond
  bytes += nmax * maxpartner * factors_per_bond * sizeof(double);
  for (int i = 0; i < atom->nlocal; i++) bytes += bond_history[i].capacity() * sizeof(double);
  bytes += bond_history.capacity() * sizeof(std::vector<double>);
  bytes += nmax * (2 + history_per_atom + BREAK_RECORD_SIZE) * sizeof(double);
  return bytes;
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::grow_arrays(int nmax)
{
  memory->grow(npartner, nmax, "peri_neigh:npartner");
  memory->grow(partner, nmax, maxpartner, "peri_neigh:partner");
  if (lengths_as_doubles) memory->grow(r0, nmax, maxpartner, "peri_neigh:r0");
  else memory->grow(length_code, nmax, maxpartner, "peri_neigh:length_code");
  memory->grow(vinter, nmax, "peri_neigh:vinter");
  memory->grow(wvolume, nmax, "peri_neigh:wvolume");
  bond_history.resize(nmax);
  memory->grow(breaks, nmax, BREAK_RECORD_SIZE, "peri_neigh:breaks");
  if (history_per_atom > 0)
    memory->grow(atom_history, nmax, history_per_atom, "peri_neigh:atom_history");
  if (factors_per_bond > 0)
    memory->grow(dilatation_factor, nmax, factors_per_bond * maxpartner,
                 "peri_neigh:dilatation_factor");
  // local indices are stale once arrays move
  partners_checked = false;
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::copy_arrays(int i, int j, int /*delflag*/)
{
  store_pair_history();
  npartner[j] = npartner[i];
  for (int m = 0; m < npartner[i]; m++) {
    partner[j][m] = partner[i][m];
    if (lengths_as_doubles) r0[j][m] = r0[i][m];
    else length_code[j][m] = length_code[i][m];
    for (int k = factors_per_bond * m; k < factors_per_bond * (m + 1); k++)
      dilatation_factor[j][k] = dilatation_factor[i][k];
  }
  bond_history[j] = bond_history[i];
  for (int k = 0; k < BREAK_RECORD_SIZE; k++) breaks[j][k] = breaks[i][k];
  for (int k = 0; k < history_per_atom; k++) atom_history[j][k] = atom_history[i][k];
  vinter[j] = vinter[i];
  wvolume[j] = wvolume[i];
  partners_checked = false;
}

/* ----------------------------------------------------------------------
   exchange: broken bonds are dropped (compaction) together with their history
------------------------------------------------------------------------- */

int FixPeriNeighVisco::pack_exchange(int i, double *buf)
{
  store_pair_history();
  const bool hist = !bond_history[i].empty();
  int m = 2, count = 0;
  for (int n = 0; n < npartner[i]; n++) {
    if (partner[i][n] == 0) continue;
    buf[m++] = ubuf(partner[i][n]).d;
    buf[m++] = bond_length0(i, n);
    if (hist)
      for (int k = 0; k < history_per_bond; k++) buf[m++] = bond_history[i][n * history_per_bond + k];
    for (int k = 0; k < factors_per_bond; k++)
      buf[m++] = dilatation_factor[i][factors_per_bond * n + k];
    count++;
  }
  buf[0] = count;
  buf[1] = hist ? 1.0 : 0.0;
  buf[m++] = vinter[i];
  buf[m++] = wvolume[i];
  for (int k = 0; k < history_per_atom; k++) buf[m++] = atom_history[i][k];
  for (int k = 0; k < BREAK_RECORD_SIZE; k++) buf[m++] = breaks[i][k];
  return m;
}

/* ---------------------------------------------------------------------- */

int FixPeriNeighVisco::unpack_exchange(int nlocal, double *buf)
{
  int m = 0;
  npartner[nlocal] = static_cast<int>(buf[m++]);
  const bool hist = buf[m++] > 0.5;
  bond_history[nlocal].assign(hist ? npartner[nlocal] * history_per_bond : 0, 0.0);
  for (int n = 0; n < npartner[nlocal]; n++) {
    partner[nlocal][n] = (tagint) ubuf(buf[m++]).i;
    set_bond_length0(nlocal, n, buf[m++]);
    if (hist)
      for (int k = 0; k < history_per_bond; k++)
        bond_history[nlocal][n * history_per_bond + k] = buf[m++];
    for (int k = 0; k < factors_per_bond; k++)
      dilatation_factor[nlocal][factors_per_bond * n + k] = buf[m++];
  }
  vinter[nlocal] = buf[m++];
  wvolume[nlocal] = buf[m++];
  for (int k = 0; k < history_per_atom; k++) atom_history[nlocal][k] = buf[m++];
  for (int k = 0; k < BREAK_RECORD_SIZE; k++) breaks[nlocal][k] = buf[m++];
  partners_checked = false;
  return m;
}

/* ----------------------------------------------------------------------
   global state: family built?, layout, history time stamp, and the pair style's running
   totals of broken bonds and dissipated energy (summed over processes)
------------------------------------------------------------------------- */

void FixPeriNeighVisco::write_restart(FILE *fp)
{
  store_pair_history();
  double mine[BondFamilyOwner::RESTART_TOTALS], total[BondFamilyOwner::RESTART_TOTALS];
  owner->restart_totals(mine);
  MPI_Allreduce(mine, total, BondFamilyOwner::RESTART_TOTALS, MPI_DOUBLE, MPI_SUM, world);
  double list[9] = {(double) first, (double) maxpartner, (double) history_per_bond,
                    (double) history_per_atom, (double) history_step,
                    total[0], total[1], total[2], total[3]};
  if (comm->me == 0) {
    int size = 9 * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), 9, fp);
  }
}

void FixPeriNeighVisco::restart(char *buf)
{
  auto *list = (double *) buf;
  first = static_cast<int>(list[0]);
  maxpartner = static_cast<int>(list[1]);
  const int per_bond = static_cast<int>(list[2]);
  const int per_atom = static_cast<int>(list[3]);
  history_step = static_cast<bigint>(list[4]);
  update_maxexchange();
  if (per_bond != history_per_bond || per_atom != history_per_atom)
    error->all(FLERR, "Restart file holds {} history values per bond and {} per particle, pair "
               "style {} needs {} and {}: restart with the same materials (files of versions "
               "before the split history hold 4 per bond and none per particle for one shared "
               "Prony term)", per_bond, per_atom, force->pair_style, history_per_bond,
               history_per_atom);
  // the totals summed over the processes that wrote them, kept by rank 0
  if (comm->me == 0) owner->set_restart_totals(list + 5);
  memory->destroy(partner);
  clear_bond_lengths();
  grow_arrays(atom->nmax);
}

/* ---------------------------------------------------------------------- */

int FixPeriNeighVisco::pack_restart(int i, double *buf)
{
  store_pair_history();
  const bool hist = !bond_history[i].empty();
  int m = 0;
  buf[m++] = size_restart(i);
  buf[m++] = npartner[i];
  buf[m++] = hist ? 1.0 : 0.0;
  for (int n = 0; n < npartner[i]; n++) {
    buf[m++] = ubuf(partner[i][n]).d;
    buf[m++] = bond_length0(i, n);
    if (hist)
      for (int k = 0; k < history_per_bond; k++) buf[m++] = bond_history[i][n * history_per_bond + k];
    for (int k = 0; k < factors_per_bond; k++)
      buf[m++] = dilatation_factor[i][factors_per_bond * n + k];
  }
  buf[m++] = vinter[i];
  buf[m++] = wvolume[i];
  for (int k = 0; k < history_per_atom; k++) buf[m++] = atom_history[i][k];
  for (int k = 0; k < BREAK_RECORD_SIZE; k++) buf[m++] = breaks[i][k];
  return m;
}

/* ---------------------------------------------------------------------- */

void FixPeriNeighVisco::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  const int size = static_cast<int>(extra[nlocal][m++]);
  npartner[nlocal] = static_cast<int>(extra[nlocal][m++]);
  const bool hist = extra[nlocal][m++] > 0.5;
  // a record written with or without the surface correction's factors has another size: the
  // global record (restart()) cannot tell, so each atom's does
  const int per_bond = 2 + (hist ? history_per_bond : 0) + factors_per_bond;
  const int expected = 5 + npartner[nlocal] * per_bond + history_per_atom + BREAK_RECORD_SIZE;
  if (size != expected) {
    // reported by every process at the run's init (restart_mismatch), not here, where only
    // the processes with such atoms know of it; the atom keeps no bonds meanwhile
    restart_mismatch = MIN(restart_mismatch, atom->tag[nlocal]);
    npartner[nlocal] = 0;
    bond_history[nlocal].clear();
    partners_checked = false;
    return;
  }
  bond_history[nlocal].assign(hist ? npartner[nlocal] * history_per_bond : 0, 0.0);
  for (int n = 0; n < npartner[nlocal]; n++) {
    partner[nlocal][n] = (tagint) ubuf(extra[nlocal][m++]).i;
    set_bond_length0(nlocal, n, extra[nlocal][m++]);
    if (hist)
      for (int k = 0; k < history_per_bond; k++)
        bond_history[nlocal][n * history_per_bond + k] = extra[nlocal][m++];
    for (int k = 0; k < factors_per_bond; k++)
      dilatation_factor[nlocal][factors_per_bond * n + k] = extra[nlocal][m++];
  }
  vinter[nlocal] = extra[nlocal][m++];
  wvolume[nlocal] = extra[nlocal][m++];
  for (int k = 0; k < history_per_atom; k++) atom_history[nlocal][k] = extra[nlocal][m++];
  for (int k = 0; k < BREAK_RECORD_SIZE; k++) breaks[nlocal][k] = extra[nlocal][m++];
  partners_checked = false;
}

/* ---------------------------------------------------------------------- */

int FixPeriNeighVisco::size_restart(int nlocal)
{
  const int hist = bond_history[nlocal].empty() ? 0 : history_per_bond;
  return 5 + npartner[nlocal] * (2 + hist + factors_per_bond) + history_per_atom +
      BREAK_RECORD_SIZE;
}

int FixPeriNeighVisco::maxsize_restart()
{
  return 5 + maxpartner * (2 + history_per_bond + factors_per_bond) + history_per_atom +
      BREAK_RECORD_SIZE;
}

/* ----------------------------------------------------------------------
   the surface correction's dilatation factors of the family just built (positions are the
   reference configuration, ghosts their closest images): each local particle's dilatation
   shape L_i from its family (PeriVisco::DilatationShapeSystem), the ghosts' by forward
   communication, then per bond q_ij = n.L_i.n and q_ji = n.L_j.n. A family too flat for a
   solution keeps LPS's dilatation (q = 1), and rank 0 says how many
------------------------------------------------------------------------- */

void FixPeriNeighVisco::build_dilatation_factors(const std::vector<std::vector<int>> &family_j)
{
  double **x = atom->x;
  double *vfrac = atom->vfrac;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  const double half_lc = owner->lattice_half_spacing();
  memory->destroy(dilatation_shape);
  memory->create(dilatation_shape, atom->nmax, 6, "peri_neigh:dilatation_shape");
  bigint flat = 0;
  for (int i = 0; i < nlocal; i++) {
    DilatationShapeSystem system;
    for (int j : family_j[i]) {
      const double d[3] = {x[j][0] - x[i][0], x[j][1] - x[i][1], x[j][2] - x[i][2]};
      const double bond0 = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double n[3] = {d[0] / bond0, d[1] / bond0, d[2] / bond0};
      const double beta =
          partial_volume_factor(bond0, owner->bond_horizon(type[i], type[j]), half_lc);
      system.add_bond(influence(bond0) * vfrac[j] * beta, bond0, n);
    }
    if (family_j[i].empty() || !system.solve(wvolume[i], dilatation_shape[i])) {
      for (int k = 0; k < 6; k++) dilatation_shape[i][k] = k < 3 ? 1.0 : 0.0;
      if (!family_j[i].empty()) flat++;
    }
  }
  PeriVisco::forward_comm(lmp, this);
  for (int i = 0; i < nlocal; i++) {
    int n = 0;
    for (int j : family_j[i]) {
      const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], dz = x[j][2] - x[i][2];
      double *factors = dilatation_factor[i] + 2 * n;
      factors[0] = PeriVisco::dilatation_factor(dilatation_shape[i], dx, dy, dz);
      factors[1] = PeriVisco::dilatation_factor(dilatation_shape[j], dx, dy, dz);
      n++;
    }
  }
  memory->destroy(dilatation_shape);
  bigint flat_all = 0;
  MPI_Allreduce(&flat, &flat_all, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (flat_all > 0 && comm->me == 0)
    error->warning(FLERR, "Pair style {} surface pals-theta: {} particles have a family too flat "
                   "for the dilatation shape (one layer of particles?); they keep LPS's "
                   "dilatation", force->pair_style, flat_all);
}

/* ---------------------------------------------------------------------- */

int FixPeriNeighVisco::pack_forward_comm(int n, int *list, double *buf, int /*pbc_flag*/,
                                         int * /*pbc*/)
{
  int m = 0;
  for (int i = 0; i < n; i++)
    for (int k = 0; k < 6; k++) buf[m++] = dilatation_shape[list[i]][k];
  return m;
}

void FixPeriNeighVisco::unpack_forward_comm(int n, int first, double *buf)
{
  int m = 0;
  for (int i = first; i < first + n; i++)
    for (int k = 0; k < 6; k++) dilatation_shape[i][k] = buf[m++];
}

/* ----------------------------------------------------------------------
   sum V_j over the intact partners of i that this process has, in the family's order. Any
   image of a partner has its volume (ghosts carry vfrac), so the first one the map gives will
   do: the same sum as over local_partner()'s closest images, without the search for them. With
   atom_modify map array the map itself is read (one load per partner, not a call), but for the
   KOKKOS package's atom, which keeps a map of its own behind atom->map. A broken bond or an
   absent partner adds +0.0, which leaves the sum (never -0.0) as it is, so that the loop is
   written with selects, not branches
------------------------------------------------------------------------- */

double FixPeriNeighVisco::intact_partner_volume(int i) const
{
  // the sums kept while the local indices are those check_partners saw
  const bool keep = partners_checked;
  if (keep && (intact_volume_generation != atom_index_generation ||
               (int) intact_volume_known.size() != atom->nlocal)) {
    intact_volume_known.assign(atom->nlocal, -1.0);
    intact_volume_generation = atom_index_generation;
  }
  if (keep && i < (int) intact_volume_known.size() && intact_volume_known[i] >= 0.0)
    return intact_volume_known[i];
  const int *map_array = direct_map(lmp);
  const double *vfrac = atom->vfrac;
  const tagint *partner_tag = partner[i];
  double intact = 0.0;
  for (int jj = 0; jj < npartner[i]; jj++) {
    const tagint tag = partner_tag[jj];
    const int j = tag == 0 ? -1 : map_array ? map_array[tag] : atom->map(tag);
    intact += j >= 0 ? vfrac[j] : 0.0;
  }
  if (keep && i < (int) intact_volume_known.size()) intact_volume_known[i] = intact;
  return intact;
}
