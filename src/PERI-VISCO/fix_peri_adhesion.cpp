/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: penalty adhesion between glass and PVB particles
   (Wu et al. 2019, Eq. 28), with optional debonding (Ma, Wu, Huang 2022).
------------------------------------------------------------------------- */

#include "fix_peri_adhesion.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "group.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "pair_peri_lps_visco.h"
#include "peri_visco_compat.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { SPRINGS_TIED = 0, PARTICLES_UNTIED, SPRINGS_BROKEN, NCOUNTS };

/* ---------------------------------------------------------------------- */

FixPeriAdhesion::FixPeriAdhesion(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), other_group_name(nullptr), tolerance(1.05), stiffness_normal(0.0),
    stiffness_tangential(0.0), stiffness_given(false), normal_given(false), break_separation(0.0),
    break_force(0.0), tied(false), ntie(nullptr), tie(nullptr), list(nullptr), energy(0.0),
    springs_broken_local(0.0), counts_current(false), stable_dt(0.0)
{
  if (narg < 4) error->all(FLERR, "Illegal fix peri/adhesion command: fix ID group peri/adhesion group2 ...");
  other_group = group->find(arg[3]);
  if (other_group < 0) error->all(FLERR, "Fix peri/adhesion: group {} does not exist", arg[3]);
  if (other_group == igroup) error->all(FLERR, "Fix peri/adhesion: the two groups must differ");
  other_groupbit = group->bitmask[other_group];
  normal[0] = normal[1] = normal[2] = 0.0;

  auto value = [&](int iarg, const char *key) {
    if (iarg + 1 >= narg) error->all(FLERR, "Fix peri/adhesion: keyword '{}' needs a value", key);
    return utils::numeric(FLERR, arg[iarg + 1], false, lmp);
  };
  int iarg = 4;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "tolerance") == 0) {
      tolerance = value(iarg, "tolerance");
      if (tolerance <= 0.0) error->all(FLERR, "Fix peri/adhesion: tolerance must be > 0, got {}", tolerance);
      iarg += 2;
    } else if (strcmp(arg[iarg], "stiffness") == 0) {
      stiffness_normal = stiffness_tangential = value(iarg, "stiffness");
      if (stiffness_normal <= 0.0)
        error->all(FLERR, "Fix peri/adhesion: stiffness must be > 0, got {}", stiffness_normal);
      stiffness_given = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "normal") == 0) {
      if (iarg + 3 >= narg) error->all(FLERR, "Fix peri/adhesion: keyword 'normal' needs 3 values");
      for (int k = 0; k < 3; k++) normal[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
      const double n = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
      if (n <= 0.0) error->all(FLERR, "Fix peri/adhesion: the normal must not be zero");
      for (double &c : normal) c /= n;
      normal_given = true;
      iarg += 4;
    } else if (strcmp(arg[iarg], "stiffness_normal") == 0 ||
               strcmp(arg[iarg], "stiffness_tangential") == 0) {
      const bool is_normal = arg[iarg][10] == 'n';
      const double k = value(iarg, arg[iarg]);
      if (k < 0.0) error->all(FLERR, "Fix peri/adhesion: {} must be >= 0, got {}", arg[iarg], k);
      if (!stiffness_given) stiffness_normal = stiffness_tangential = -1.0;
      (is_normal ? stiffness_normal : stiffness_tangential) = k;
      stiffness_given = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "break_separation") == 0) {
      break_separation = value(iarg, "break_separation");
      if (break_separation <= 0.0)
        error->all(FLERR, "Fix peri/adhesion: break_separation must be > 0, got {}", break_separation);
      iarg += 2;
    } else if (strcmp(arg[iarg], "break_force") == 0) {
      break_force = value(iarg, "break_force");
      if (break_force <= 0.0)
        error->all(FLERR, "Fix peri/adhesion: break_force must be > 0, got {}", break_force);
      iarg += 2;
    } else {
      error->all(FLERR, "Fix peri/adhesion: unknown keyword '{}'", arg[iarg]);
    }
  }
  if (stiffness_given && (stiffness_normal < 0.0 || stiffness_tangential < 0.0))
    error->all(FLERR, "Fix peri/adhesion: give both stiffness_normal and stiffness_tangential");
  // allocated only once every argument is good: an error above leaves nothing behind
  other_group_name = utils::strdup(arg[3]);

  scalar_flag = 1;
  extscalar = 1;
  energy_global_flag = 1;
  virial_global_flag = 1;
  thermo_virial = 1;
  vector_flag = 1;
  size_vector = 3;
  extvector = 0;
  global_freq = 1;
  restart_global = 1;
  restart_peratom = 1;
  maxexchange = 1 + MAXTIE;
  for (double &c : counts) c = 0.0;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; i++) ntie[i] = 0;
}

/* ---------------------------------------------------------------------- */

FixPeriAdhesion::~FixPeriAdhesion()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(ntie);
  memory->destroy(tie);
  delete[] other_group_name;
}

/* ---------------------------------------------------------------------- */

int FixPeriAdhesion::setmask()
{
  // PRE_FORCE for setup_pre_force() alone (no pre_force() of its own)
  return PRE_FORCE | POST_FORCE | MIN_POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixPeriAdhesion::init()
{
  if (!atom->peri_flag) error->all(FLERR, "Fix peri/adhesion requires atom style peri");
  if (dynamic_cast<PairPeriLPSVisco *>(force->pair) == nullptr)
    error->all(FLERR, "Fix peri/adhesion requires pair style peri/lps-tc or peri/lps-visco");
  other_group = group->find(other_group_name);
  if (other_group < 0) error->all(FLERR, "Fix peri/adhesion: group {} does not exist", other_group_name);
  other_groupbit = group->bitmask[other_group];
  if (!tied) PeriVisco::request_occasional_full_list(lmp, this, instance_me);
}

void FixPeriAdhesion::init_list(int /*id*/, NeighList *ptr)
{
  list = ptr;
}

double FixPeriAdhesion::spacing() const
{
  return 2.0 * static_cast<PairPeriLPSVisco *>(force->pair)->lattice_half_spacing();
}

/* ----------------------------------------------------------------------
   tie every particle of the group to its nearest particle of group2 within tolerance x lattice
   spacing in the reference configuration (ties broken by the smaller tag). The group2 particle
   finds the same springs from its side: the candidates of a tied particle lie within
   2 x tolerance spacings of it, inside its own neighbor list.
------------------------------------------------------------------------- */

void FixPeriAdhesion::make_springs()
{
  auto *pair = static_cast<PairPeriLPSVisco *>(force->pair);
  const double lc = spacing();
  const double tie_distance = tolerance * lc;
  double cutmax = 0.0;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = 1; j <= atom->ntypes; j++) cutmax = MAX(cutmax, sqrt(pair->cutsq[i][j]));
  if (cutmax < 2.0 * tie_distance)
    error->all(FLERR, "Fix peri/adhesion: tolerance {} spacings needs a pair cutoff of at least {}, "
               "the pair style's is {}", tolerance, 2.0 * tie_distance, cutmax);

  neighbor->build_one(list);
  double **x0 = atom->x0;
  int *mask = atom->mask;
  tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const int periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;

  auto dist2 = [&](int a, int b) {
    double d[3] = {x0[b][0] - x0[a][0], x0[b][1] - x0[a][1], x0[b][2] - x0[a][2]};
    if (periodic) PeriVisco::minimum_image(domain, FLERR, d[0], d[1], d[2]);
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  };
  // nearest group2 particle of a among 'pool' (and 'extra'), within the tie distance
  auto nearest = [&](int a, const int *pool, int npool, int extra, double limit2) {
    int best = -1;
    double best_d2 = 0.0;
    auto consider = [&](int b) {
      if (!(mask[b] & other_groupbit)) return;
      const double d2 = dist2(a, b);
      if (d2 > limit2) return;
      if (best < 0 || d2 < best_d2 || (d2 == best_d2 && tag[b] < tag[best])) {
        best = b;
        best_d2 = d2;
      }
    };
    for (int k = 0; k < npool; k++) consider(pool[k] & NEIGHMASK);
    if (extra >= 0) consider(extra);
    return best;
  };

  for (int i = 0; i < nlocal; i++)
    if ((mask[i] & groupbit) && (mask[i] & other_groupbit))
      PeriVisco::error_one(lmp, FLERR, "Fix peri/adhesion: particle {} is in both groups {} and {}",
                           tag[i], group->names[igroup], other_group_name);

  int untied = 0;
  for (int ii = 0; ii < list->inum; ii++) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    const int jnum = list->numneigh[i];
    ntie[i] = 0;
    if (mask[i] & groupbit) {
      const int b = nearest(i, jlist, jnum, -1, tie_distance * tie_distance);
      if (b >= 0) tie[i][ntie[i]++] = tag[b];
      else if (nearest(i, jlist, jnum, -1, 2.25 * tie_distance * tie_distance) >= 0) untied++;
    }
    if (mask[i] & other_groupbit) {
      for (int k = 0; k < jnum; k++) {
        const int a = jlist[k] & NEIGHMASK;
        if (!(mask[a] & groupbit) || dist2(a, i) > tie_distance * tie_distance) continue;
        if (nearest(a, jlist, jnum, i, tie_distance * tie_distance) != i) continue;
        if (ntie[i] == MAXTIE)
          PeriVisco::error_one(lmp, FLERR,
                               "Fix peri/adhesion: particle {} of group {} would be tied to more "
                               "than {} particles: lower the tolerance",
                               tag[i], other_group_name, MAXTIE);
        tie[i][ntie[i]++] = tag[a];
      }
    }
  }
  tied = true;
  // the springs are made once: the list's memory goes
  PeriVisco::release_list_pages(lmp, list);

  int mine[2] = {0, untied}, all[2];
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) mine[0] += ntie[i];
  MPI_Allreduce(mine, all, 2, MPI_INT, MPI_SUM, world);
  counts[SPRINGS_TIED] = all[0];
  counts[PARTICLES_UNTIED] = all[1];
  if (all[0] == 0)
    error->all(FLERR, "Fix peri/adhesion: no particle of group {} is within {} lattice spacings "
               "of group {}: the interface has no pairs", group->names[igroup], tolerance,
               other_group_name);

  // the paper's k = E / (1 - 2 nu) = 3 K of the group2 material
  if (!stiffness_given) {
    double kmin = HUGE_VAL, kmax = 0.0;
    for (int i = 0; i < nlocal; i++)
      if (mask[i] & other_groupbit) {
        const double k = 3.0 * pair->material_of_type(atom->type[i]).bulk;
        kmin = MIN(kmin, k);
        kmax = MAX(kmax, k);
      }
    double kall[2] = {-kmin, kmax}, kred[2];
    MPI_Allreduce(kall, kred, 2, MPI_DOUBLE, MPI_MAX, world);
    if (-kred[0] != kred[1])
      error->all(FLERR, "Fix peri/adhesion: group {} holds more than one material; give 'stiffness'",
                 other_group_name);
    stiffness_normal = stiffness_tangential = kred[1];
  }
  if (comm->me == 0)
    utils::logmesg(lmp, "fix peri/adhesion {}: {} springs between groups {} and {}, {} particles "
                   "near the interface left untied, stiffness normal {:.6g} tangential {:.6g} Pa\n",
                   id, all[0], group->names[igroup], other_group_name, all[1], stiffness_normal,
                   stiffness_tangential);
}

/* ---------------------------------------------------------------------- */

// the springs are made before the first force call of a run: before the pair style's bond
// lists are made, and before the bond family is built (its fix, which the pair style adds at
// its first init, comes after the fixes of the input script), so that the neighbor list that
// finds them holds its pages while nothing else of that size is there (the paper's plate at
// dx 0.3 mm: 0.5 GB on one rank, on top of 4.2 GB of bonds when they were made in setup())
void FixPeriAdhesion::setup_pre_force(int /*vflag*/)
{
  if (!tied) make_springs();
}

void FixPeriAdhesion::setup(int vflag)
{
  // (a minimization, which has no setup_pre_force for this fix)
  if (!tied) make_springs();
  report_stable_timestep();
  post_force(vflag);
}

/* ----------------------------------------------------------------------
   the springs in the stable time step: a particle with springs of stiffness k has
   K_eff = sum k h / V (force density per metre), so dt_s = sqrt(2 rho / K_eff) in the form of
   Silling & Askari's bound; with the bonds, 1 / dt^2 = 1 / dt_bonds^2 + 1 / dt_s^2 (worst
   case: the stiffest bonds and springs on one particle)
------------------------------------------------------------------------- */

void FixPeriAdhesion::report_stable_timestep()
{
  const double h = spacing();
  const double k = MAX(stiffness_normal, stiffness_tangential);
  double dt_springs = HUGE_VAL;
  for (int i = 0; i < atom->nlocal; i++) {
    int n = 0;
    for (int t = 0; t < ntie[i]; t++)
      if (tie[i][t] != 0) n++;
    if (n == 0) continue;
    const double keff = n * k * h / atom->vfrac[i];
    dt_springs = MIN(dt_springs, sqrt(2.0 * atom->rmass[i] / keff));
  }
  double all;
  MPI_Allreduce(&dt_springs, &all, 1, MPI_DOUBLE, MPI_MIN, world);
  if (all == HUGE_VAL) return;
  stable_dt = PairPeriLPSVisco::report_fix_timestep(lmp, fmt::format("fix peri/adhesion {}", id),
                                                    "springs", all);
}

void FixPeriAdhesion::min_setup(int vflag)
{
  setup(vflag);
}

void FixPeriAdhesion::post_force(int vflag)
{
  apply(vflag);
}

void FixPeriAdhesion::min_post_force(int vflag)
{
  apply(vflag);
}

/* ----------------------------------------------------------------------
   F_a = h [kn (du.n) n + kt (du - (du.n) n)], du = u_b - u_a, on the group particle a and -F_a
   on its group2 partner b, as force densities F/V (the LAMMPS PERI convention); h is the
   lattice spacing, so that a particle of tributary area h^2 gets the paper's stress k du / h
------------------------------------------------------------------------- */

void FixPeriAdhesion::apply(int vflag)
{
  v_init(vflag);
  energy = 0.0;
  double **x = atom->x;
  double **x0 = atom->x0;
  double **f = atom->f;
  double *vfrac = atom->vfrac;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const int periodic = domain->xperiodic || domain->yperiodic || domain->zperiodic;
  const double h = spacing();
  const int *map_array = FixPeriNeighVisco::direct_map(lmp);

  for (int i = 0; i < nlocal; i++) {
    const bool i_is_a = (mask[i] & groupbit) != 0;
    for (int t = 0; t < ntie[i]; t++) {
      if (tie[i][t] == 0) continue;
      int j = map_array ? map_array[tie[i][t]] : atom->map(tie[i][t]);
      if (j < 0)
        PeriVisco::error_one(lmp, FLERR,
                             "Fix peri/adhesion: the partner {} of particle {} is not on this "
                             "process any more",
                             tie[i][t], atom->tag[i]);
      // images only in a periodic box (as FixPeriNeighVisco::local_partner)
      if (periodic) j = domain->closest_image(i, j);
      const int a = i_is_a ? i : j, b = i_is_a ? j : i;
      double ref[3] = {x0[b][0] - x0[a][0], x0[b][1] - x0[a][1], x0[b][2] - x0[a][2]};
      if (periodic) PeriVisco::minimum_image(domain, FLERR, ref[0], ref[1], ref[2]);
      double du[3], n[3];
      for (int k = 0; k < 3; k++) du[k] = (x[b][k] - x[a][k]) - ref[k];
      if (normal_given) {
        for (int k = 0; k < 3; k++) n[k] = normal[k];
      } else {
        const double l = sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
        for (int k = 0; k < 3; k++) n[k] = ref[k] / l;
      }
      const double dun = du[0] * n[0] + du[1] * n[1] + du[2] * n[2];
      double force[3];
      for (int k = 0; k < 3; k++)
        force[k] = h * (stiffness_normal * dun * n[k] + stiffness_tangential * (du[k] - dun * n[k]));

      auto norm = [](const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); };
      if ((break_separation > 0.0 && norm(du) > break_separation) ||
          (break_force > 0.0 && norm(force) > break_force)) {
        // debonded for good, from this step on
        tie[i][t] = 0;
        counts_current = false;
        continue;
      }
      const double sign = i_is_a ? 1.0 : -1.0;
      for (int k = 0; k < 3; k++) f[i][k] += sign * force[k] / vfrac[i];
      // half of the spring's energy and virial on each particle
      const double e = 0.5 * (force[0] * du[0] + force[1] * du[1] + force[2] * du[2]);
      energy += 0.5 * e / vfrac[i];
      if (evflag) {
        double d[3] = {x[a][0] - x[b][0], x[a][1] - x[b][1], x[a][2] - x[b][2]};
        double v[6] = {0.5 * force[0] * d[0], 0.5 * force[1] * d[1], 0.5 * force[2] * d[2],
                       0.5 * force[0] * d[1], 0.5 * force[0] * d[2], 0.5 * force[1] * d[2]};
        v_tally(i, v);
      }
    }
  }
  counts_current = false;
}

/* ---------------------------------------------------------------------- */

double FixPeriAdhesion::compute_scalar()
{
  double all;
  MPI_Allreduce(&energy, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

/* ----------------------------------------------------------------------
   1: springs made, 2: particles of the group on the interface (a group2 particle within 1.5 x
   the tie distance) left untied, 3: springs broken (debonded)
------------------------------------------------------------------------- */

double FixPeriAdhesion::compute_vector(int n)
{
  if (!counts_current) {
    double broken = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit)
        for (int t = 0; t < ntie[i]; t++)
          if (tie[i][t] == 0) broken += 1.0;
    MPI_Allreduce(&broken, &counts[SPRINGS_BROKEN], 1, MPI_DOUBLE, MPI_SUM, world);
    counts_current = true;
  }
  return counts[n];
}

/* ---------------------------------------------------------------------- */

double FixPeriAdhesion::memory_usage()
{
  return (double) atom->nmax * (sizeof(int) + MAXTIE * sizeof(tagint));
}

void FixPeriAdhesion::grow_arrays(int nmax)
{
  memory->grow(ntie, nmax, "peri/adhesion:ntie");
  memory->grow(tie, nmax, MAXTIE, "peri/adhesion:tie");
}

void FixPeriAdhesion::copy_arrays(int i, int j, int /*delflag*/)
{
  ntie[j] = ntie[i];
  for (int t = 0; t < ntie[i]; t++) tie[j][t] = tie[i][t];
}

int FixPeriAdhesion::pack_exchange(int i, double *buf)
{
  buf[0] = ntie[i];
  for (int t = 0; t < ntie[i]; t++) buf[1 + t] = ubuf(tie[i][t]).d;
  return 1 + ntie[i];
}

int FixPeriAdhesion::unpack_exchange(int nlocal, double *buf)
{
  ntie[nlocal] = static_cast<int>(buf[0]);
  for (int t = 0; t < ntie[nlocal]; t++) tie[nlocal][t] = (tagint) ubuf(buf[1 + t]).i;
  return 1 + ntie[nlocal];
}

/* ---------------------------------------------------------------------- */

void FixPeriAdhesion::write_restart(FILE *fp)
{
  double list[5] = {tied ? 1.0 : 0.0, counts[SPRINGS_TIED], counts[PARTICLES_UNTIED],
                    stiffness_normal, stiffness_tangential};
  if (comm->me == 0) {
    int size = 5 * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), 5, fp);
  }
}

void FixPeriAdhesion::restart(char *buf)
{
  auto *list = (double *) buf;
  tied = list[0] > 0.5;
  counts[SPRINGS_TIED] = list[1];
  counts[PARTICLES_UNTIED] = list[2];
  if (!stiffness_given) {
    stiffness_normal = list[3];
    stiffness_tangential = list[4];
  }
}

int FixPeriAdhesion::pack_restart(int i, double *buf)
{
  buf[0] = 2 + ntie[i];
  buf[1] = ntie[i];
  for (int t = 0; t < ntie[i]; t++) buf[2 + t] = ubuf(tie[i][t]).d;
  return 2 + ntie[i];
}

void FixPeriAdhesion::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; i++) m += static_cast<int>(extra[nlocal][m]);
  m++;
  ntie[nlocal] = static_cast<int>(extra[nlocal][m++]);
  for (int t = 0; t < ntie[nlocal]; t++) tie[nlocal][t] = (tagint) ubuf(extra[nlocal][m++]).i;
}

int FixPeriAdhesion::size_restart(int nlocal)
{
  return 2 + ntie[nlocal];
}

int FixPeriAdhesion::maxsize_restart()
{
  return 2 + MAXTIE;
}
