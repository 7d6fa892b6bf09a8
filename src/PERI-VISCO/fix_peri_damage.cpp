/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: damage output and crack measurements.
------------------------------------------------------------------------- */

#include "fix_peri_damage.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "math_const.h"
#include "memory.h"
#include "modify.h"
#include "peri_visco_compat.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { BROKEN_BONDS = 0, DAMAGED_PARTICLES, INITIATION_TIME, CRACK_LENGTH, RADIAL_CRACKS,
       SECTOR_FRACTION, CIRCULAR_CRACK, NRESULTS };

/* ---------------------------------------------------------------------- */

FixPeriDamage::FixPeriDamage(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), family(nullptr), threshold(0.0), has_length(false), length_radius(0.0),
    length_bins(0), has_ring(false), ring_radius(0.0), ring_sectors(72), circular_fraction(0.75),
    peratom(nullptr), nmax(0)
{
  if (narg < 4) error->all(FLERR, "Illegal fix peri/damage command: fix ID group peri/damage N ...");
  nevery = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nevery <= 0) error->all(FLERR, "Fix peri/damage: N must be > 0, got {}", nevery);

  auto unit = [&](double *v, const char *what) {
    const double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n <= 0.0) error->all(FLERR, "Fix peri/damage: the {} vector must not be zero", what);
    for (int k = 0; k < 3; k++) v[k] /= n;
  };
  auto need = [&](int iarg, int count, const char *key) {
    if (iarg + count >= narg)
      error->all(FLERR, "Fix peri/damage: keyword '{}' needs {} values", key, count);
  };

  int iarg = 4;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "threshold") == 0) {
      need(iarg, 1, "threshold");
      threshold = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (threshold < 0.0 || threshold >= 1.0)
        error->all(FLERR, "Fix peri/damage: threshold must be in [0, 1), got {}", threshold);
      iarg += 2;
    } else if (strcmp(arg[iarg], "length") == 0) {
      need(iarg, 6, "length");
      for (int k = 0; k < 3; k++) {
        length_origin[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
        length_direction[k] = utils::numeric(FLERR, arg[iarg + 4 + k], false, lmp);
      }
      unit(length_direction, "length direction");
      has_length = true;
      iarg += 7;
      if (iarg + 1 < narg && strcmp(arg[iarg], "radius") == 0) {
        length_radius = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (length_radius <= 0.0)
          error->all(FLERR, "Fix peri/damage: length radius must be > 0, got {}", length_radius);
        iarg += 2;
      }
    } else if (strcmp(arg[iarg], "ring") == 0) {
      need(iarg, 7, "ring");
      for (int k = 0; k < 3; k++) {
        ring_center[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
        ring_normal[k] = utils::numeric(FLERR, arg[iarg + 4 + k], false, lmp);
      }
      ring_radius = utils::numeric(FLERR, arg[iarg + 7], false, lmp);
      if (ring_radius <= 0.0)
        error->all(FLERR, "Fix peri/damage: ring radius must be > 0, got {}", ring_radius);
      unit(ring_normal, "ring normal");
      has_ring = true;
      iarg += 8;
    } else if (strcmp(arg[iarg], "sectors") == 0) {
      need(iarg, 1, "sectors");
      ring_sectors = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      if (ring_sectors < 4) error->all(FLERR, "Fix peri/damage: sectors must be >= 4, got {}", ring_sectors);
      iarg += 2;
    } else if (strcmp(arg[iarg], "circular") == 0) {
      need(iarg, 1, "circular");
      circular_fraction = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (circular_fraction <= 0.0 || circular_fraction > 1.0)
        error->all(FLERR, "Fix peri/damage: circular fraction must be in (0, 1], got {}",
                   circular_fraction);
      iarg += 2;
    } else {
      error->all(FLERR, "Fix peri/damage: unknown keyword '{}'", arg[iarg]);
    }
  }

  if (has_ring) {
    // an in-plane basis e1, e2 of the ring
    const double *n = ring_normal;
    double a[3] = {1.0, 0.0, 0.0};
    if (fabs(n[0]) > 0.9) a[0] = 0.0, a[1] = 1.0;
    const double d = a[0] * n[0] + a[1] * n[1] + a[2] * n[2];
    for (int k = 0; k < 3; k++) ring_e1[k] = a[k] - d * n[k];
    const double l = sqrt(ring_e1[0] * ring_e1[0] + ring_e1[1] * ring_e1[1] + ring_e1[2] * ring_e1[2]);
    for (int k = 0; k < 3; k++) ring_e1[k] /= l;
    ring_e2[0] = n[1] * ring_e1[2] - n[2] * ring_e1[1];
    ring_e2[1] = n[2] * ring_e1[0] - n[0] * ring_e1[2];
    ring_e2[2] = n[0] * ring_e1[1] - n[1] * ring_e1[0];
  }

  vector_flag = 1;
  size_vector = NRESULTS;
  global_freq = nevery;
  extvector = 0;
  peratom_flag = 1;
  size_peratom_cols = 4;
  peratom_freq = nevery;
  for (double &r : results) r = 0.0;

  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
}

/* ---------------------------------------------------------------------- */

FixPeriDamage::~FixPeriDamage()
{
  atom->delete_callback(id, Atom::GROW);
  memory->destroy(peratom);
}

/* ---------------------------------------------------------------------- */

int FixPeriDamage::setmask()
{
  return END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixPeriDamage::init()
{
  family = dynamic_cast<FixPeriNeighVisco *>(PeriVisco::find_fix(lmp, "PERI_NEIGH_VISCO"));
  if (family == nullptr)
    error->all(FLERR, "Fix peri/damage requires pair style peri/lps-tc or peri/lps-visco");
  if (has_ring && comm->me == 0 &&
      2.0 * MathConst::MY_PI * ring_radius / ring_sectors < family->lattice_spacing())
    error->warning(FLERR, "Fix peri/damage: {} sectors on a ring of radius {} are narrower than "
                   "the lattice spacing {}: some sectors hold no particle", ring_sectors,
                   ring_radius, family->lattice_spacing());
}

/* ---------------------------------------------------------------------- */

void FixPeriDamage::setup(int /*vflag*/)
{
  measure();
}

void FixPeriDamage::end_of_step()
{
  measure();
}

/* ---------------------------------------------------------------------- */

void FixPeriDamage::grow_arrays(int n)
{
  if (n <= nmax) return;
  nmax = n;
  memory->grow(peratom, nmax, 4, "peri/damage:peratom");
  array_atom = peratom;
}

void FixPeriDamage::copy_arrays(int i, int j, int /*delflag*/)
{
  for (int k = 0; k < 4; k++) peratom[j][k] = peratom[i][k];
}

/* ----------------------------------------------------------------------
   damage D_i = 1 - sum_intact V_j / sum_family V_j (MODEL.md; as compute damage/atom), its parts
   broken in tension and compression, and the global measurements of the group
------------------------------------------------------------------------- */

void FixPeriDamage::measure()
{
  if (!family->family_built()) return;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;

  double broken = 0.0, first_time = -1.0;
  int ndamaged = 0;
  std::vector<int> damaged;
  for (int i = 0; i < nlocal; i++) {
    double *out = peratom[i];
    out[0] = out[1] = out[2] = 0.0;
    out[3] = -1.0;
    if (!(mask[i] & groupbit)) continue;
    const double *rec = family->break_record(i);
    const double vinter = family->initial_volume(i);
    if (vinter > 0.0) {
      out[0] = 1.0 - family->intact_partner_volume(i) / vinter;
      out[1] = rec[FixPeriNeighVisco::BROKEN_VOLUME_TENSION] / vinter;
      out[2] = rec[FixPeriNeighVisco::BROKEN_VOLUME_COMPRESSION] / vinter;
    }
    out[3] = rec[FixPeriNeighVisco::FIRST_BREAK_TIME];
    broken += rec[FixPeriNeighVisco::BROKEN_COUNT];
    if (out[0] > threshold) {
      ndamaged++;
      damaged.push_back(i);
      if (out[3] >= 0.0 && (first_time < 0.0 || out[3] < first_time)) first_time = out[3];
    }
  }

  double sum[2] = {broken, (double) ndamaged}, sum_all[2];
  MPI_Allreduce(sum, sum_all, 2, MPI_DOUBLE, MPI_SUM, world);
  // each broken bond is recorded by both of its particles
  results[BROKEN_BONDS] = 0.5 * sum_all[0];
  results[DAMAGED_PARTICLES] = sum_all[1];
  // earliest first break among damaged particles (-1: none); a min over ranks of t >= 0
  double t = first_time < 0.0 ? HUGE_VAL : first_time, t_all;
  MPI_Allreduce(&t, &t_all, 1, MPI_DOUBLE, MPI_MIN, world);
  results[INITIATION_TIME] = (t_all == HUGE_VAL) ? -1.0 : t_all;
  results[CRACK_LENGTH] = has_length ? crack_length(damaged) : 0.0;
  if (has_ring) {
    int runs;
    double fraction;
    ring_sectors_damaged(damaged, runs, fraction);
    results[RADIAL_CRACKS] = runs;
    results[SECTOR_FRACTION] = fraction;
    results[CIRCULAR_CRACK] = fraction >= circular_fraction ? 1.0 : 0.0;
  }
}

/* ----------------------------------------------------------------------
   extent of the damaged region along the direction, from the origin: the reference positions
   of damaged particles (within 'radius' of the axis) are binned by lattice spacing along the
   direction, and the crack length is the number of consecutive occupied bins from the bin of
   the origin times the spacing (resolution: one lattice spacing)
------------------------------------------------------------------------- */

double FixPeriDamage::crack_length(const std::vector<int> &damaged)
{
  const double dx = family->lattice_spacing();
  double **x0 = atom->x0;
  const int *mask = atom->mask;
  auto project = [&](int i, double &along, double &lateral) {
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = x0[i][k] - length_origin[k];
    along = d[0] * length_direction[0] + d[1] * length_direction[1] + d[2] * length_direction[2];
    double l2 = 0.0;
    for (int k = 0; k < 3; k++) {
      const double c = d[k] - along * length_direction[k];
      l2 += c * c;
    }
    lateral = sqrt(l2);
  };
  if (length_bins == 0) {
    // extent of the group along the direction, once
    double pmax = 0.0, along, lateral;
    for (int i = 0; i < atom->nlocal; i++)
      if (mask[i] & groupbit) {
        project(i, along, lateral);
        pmax = MAX(pmax, along);
      }
    double pall;
    MPI_Allreduce(&pmax, &pall, 1, MPI_DOUBLE, MPI_MAX, world);
    length_bins = static_cast<int>(pall / dx + 0.5) + 2;
  }
  std::vector<int> occupied(length_bins, 0), occupied_all(length_bins, 0);
  for (int i : damaged) {
    double along, lateral;
    project(i, along, lateral);
    if (length_radius > 0.0 && lateral > length_radius) continue;
    const int bin = static_cast<int>(floor(along / dx + 0.5));
    if (bin >= 0 && bin < length_bins) occupied[bin] = 1;
  }
  MPI_Allreduce(occupied.data(), occupied_all.data(), length_bins, MPI_INT, MPI_MAX, world);
  int n = 0;
  while (n < length_bins && occupied_all[n]) n++;
  return n * dx;
}

/* ----------------------------------------------------------------------
   damaged particles in the band |r - R| <= lc around the ring, by angular sector; radial
   cracks = separate runs of damaged sectors around the ring (0 if every sector is damaged)
------------------------------------------------------------------------- */

void FixPeriDamage::ring_sectors_damaged(const std::vector<int> &damaged, int &runs,
                                         double &fraction)
{
  const double dx = family->lattice_spacing();
  double **x0 = atom->x0;
  std::vector<int> hit(ring_sectors, 0), hit_all(ring_sectors, 0);
  for (int i : damaged) {
    double d[3];
    for (int k = 0; k < 3; k++) d[k] = x0[i][k] - ring_center[k];
    const double a = d[0] * ring_e1[0] + d[1] * ring_e1[1] + d[2] * ring_e1[2];
    const double b = d[0] * ring_e2[0] + d[1] * ring_e2[1] + d[2] * ring_e2[2];
    const double r = sqrt(a * a + b * b);
    if (fabs(r - ring_radius) > dx) continue;
    double phi = atan2(b, a);
    if (phi < 0.0) phi += 2.0 * MathConst::MY_PI;
    int s = static_cast<int>(phi / (2.0 * MathConst::MY_PI) * ring_sectors);
    hit[MIN(s, ring_sectors - 1)] = 1;
  }
  MPI_Allreduce(hit.data(), hit_all.data(), ring_sectors, MPI_INT, MPI_MAX, world);
  int count = 0;
  runs = 0;
  for (int s = 0; s < ring_sectors; s++) {
    count += hit_all[s];
    const int prev = hit_all[(s + ring_sectors - 1) % ring_sectors];
    if (hit_all[s] && !prev) runs++;
  }
  fraction = (double) count / ring_sectors;
}

/* ---------------------------------------------------------------------- */

double FixPeriDamage::compute_vector(int n)
{
  return results[n];
}

/* ---------------------------------------------------------------------- */

double FixPeriDamage::memory_usage()
{
  return 4.0 * nmax * sizeof(double);
}
