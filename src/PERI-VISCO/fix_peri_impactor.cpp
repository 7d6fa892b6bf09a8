/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: a rigid impactor with mass.
------------------------------------------------------------------------- */

#include "fix_peri_impactor.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "pair_peri_lps_visco.h"
#include "peri_lps_kernel.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { FX = 0, FY, FZ, FMAG, X, Y, Z, VX, VY, VZ, KE, NVALUES };

/* ----------------------------------------------------------------------
   fix ID group peri/impactor sphere|cylinder R mass M position x y z velocity vx vy vz
       [axis x|y|z] [gravity gx gy gz] [contact linear|indent K]
------------------------------------------------------------------------- */

FixPeriImpactor::FixPeriImpactor(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), shape(SPHERE), axis(1), law(LINEAR), radius(0.0), mass(0.0),
    stiffness(0.0), stiffness_given(false), contact_energy(0.0), stable_dt(0.0)
{
  if (narg < 5)
    error->all(FLERR, "Illegal fix peri/impactor command: fix ID group peri/impactor sphere|cylinder "
               "R mass M position x y z velocity vx vy vz");
  if (strcmp(arg[3], "sphere") == 0) shape = SPHERE;
  else if (strcmp(arg[3], "cylinder") == 0) shape = CYLINDER;
  else error->all(FLERR, "Fix peri/impactor: shape must be sphere or cylinder, got '{}'", arg[3]);
  radius = utils::numeric(FLERR, arg[4], false, lmp);
  if (radius <= 0.0) error->all(FLERR, "Fix peri/impactor: radius must be > 0, got {}", radius);

  for (int k = 0; k < 3; k++) position[k] = velocity[k] = gravity[k] = contact_force[k] = 0.0;
  bool has_mass = false, has_position = false, has_axis = false;
  auto need = [&](int iarg, int count) {
    if (iarg + count >= narg)
      error->all(FLERR, "Fix peri/impactor: keyword '{}' needs {} value{}", arg[iarg], count,
                 count > 1 ? "s" : "");
  };
  int iarg = 5;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "mass") == 0) {
      need(iarg, 1);
      mass = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (mass <= 0.0) error->all(FLERR, "Fix peri/impactor: mass must be > 0, got {}", mass);
      has_mass = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "position") == 0 || strcmp(arg[iarg], "velocity") == 0 ||
               strcmp(arg[iarg], "gravity") == 0) {
      need(iarg, 3);
      double *v = arg[iarg][0] == 'p' ? position : arg[iarg][0] == 'v' ? velocity : gravity;
      for (int k = 0; k < 3; k++) v[k] = utils::numeric(FLERR, arg[iarg + 1 + k], false, lmp);
      if (arg[iarg][0] == 'p') has_position = true;
      iarg += 4;
    } else if (strcmp(arg[iarg], "axis") == 0) {
      need(iarg, 1);
      if (strcmp(arg[iarg + 1], "x") == 0) axis = 0;
      else if (strcmp(arg[iarg + 1], "y") == 0) axis = 1;
      else if (strcmp(arg[iarg + 1], "z") == 0) axis = 2;
      else error->all(FLERR, "Fix peri/impactor: axis must be x, y or z, got '{}'", arg[iarg + 1]);
      has_axis = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "contact") == 0) {
      need(iarg, 1);
      if (strcmp(arg[iarg + 1], "linear") == 0) {
        law = LINEAR;
        iarg += 2;
        if (iarg < narg && utils::is_double(arg[iarg])) {
          stiffness = utils::numeric(FLERR, arg[iarg], false, lmp);
          stiffness_given = true;
          iarg++;
        }
      } else if (strcmp(arg[iarg + 1], "indent") == 0) {
        need(iarg, 2);
        law = INDENT;
        stiffness = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
        stiffness_given = true;
        iarg += 3;
      } else {
        error->all(FLERR, "Fix peri/impactor: contact law must be linear or indent, got '{}'",
                   arg[iarg + 1]);
      }
      if (stiffness_given && stiffness <= 0.0)
        error->all(FLERR, "Fix peri/impactor: contact stiffness must be > 0, got {}", stiffness);
    } else {
      error->all(FLERR, "Fix peri/impactor: unknown keyword '{}'", arg[iarg]);
    }
  }
  if (!has_mass) error->all(FLERR, "Fix peri/impactor: 'mass' is required");
  if (!has_position) error->all(FLERR, "Fix peri/impactor: 'position' is required");
  if (shape == SPHERE && has_axis) error->all(FLERR, "Fix peri/impactor: 'axis' is for a cylinder");

  scalar_flag = 1;
  extscalar = 1;
  energy_global_flag = 1;
  vector_flag = 1;
  size_vector = NVALUES;
  extvector = 0;
  global_freq = 1;
  restart_global = 1;
}

/* ---------------------------------------------------------------------- */

int FixPeriImpactor::setmask()
{
  return INITIAL_INTEGRATE | POST_FORCE | FINAL_INTEGRATE;
}

/* ---------------------------------------------------------------------- */

void FixPeriImpactor::init()
{
  if (!atom->peri_flag) error->all(FLERR, "Fix peri/impactor requires atom style peri");
  if (!stiffness_given && dynamic_cast<PairPeriLPSVisco *>(force->pair) == nullptr)
    error->all(FLERR, "Fix peri/impactor: without a contact stiffness it needs pair style "
               "peri/lps-tc or peri/lps-visco (the stiffness follows their contact law)");
  // linear law without a stiffness: per type, 15 x 18 K / (pi delta^4) / delta of the material,
  // times the particle volume in linear_stiffness()
  wall_stiffness.assign(atom->ntypes + 1, stiffness);
  if (law == LINEAR && !stiffness_given) {
    auto *pair = dynamic_cast<PairPeriLPSVisco *>(force->pair);
    for (int t = 1; t <= atom->ntypes; t++) {
      const auto &m = pair->material_of_type(t);
      wall_stiffness[t] = PeriVisco::short_range_stiffness(m.bulk, m.horizon) / m.horizon;
    }
  }
  reset_dt();
}

/* ---------------------------------------------------------------------- */

double FixPeriImpactor::linear_stiffness(int i) const
{
  return stiffness_given ? stiffness : wall_stiffness[atom->type[i]] * atom->vfrac[i];
}

void FixPeriImpactor::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt;
}

/* ---------------------------------------------------------------------- */

void FixPeriImpactor::setup(int /*vflag*/)
{
  report_stable_timestep();
  compute_contact();
}

/* ----------------------------------------------------------------------
   the linear contact in the stable time step: a particle in contact has K_eff = k, so
   dt_c = sqrt(2 rho / k), combined with the bonds as 1 / dt^2 = 1 / dt_bonds^2 + 1 / dt_c^2
   (indent law: its stiffness grows with the overlap, no estimate)
------------------------------------------------------------------------- */

void FixPeriImpactor::report_stable_timestep()
{
  if (law != LINEAR) return;
  double dt_contact = HUGE_VAL;
  for (int i = 0; i < atom->nlocal; i++)
    if (atom->mask[i] & groupbit)
      dt_contact = MIN(dt_contact, sqrt(2.0 * atom->rmass[i] / linear_stiffness(i)));
  double all;
  MPI_Allreduce(&dt_contact, &all, 1, MPI_DOUBLE, MPI_MIN, world);
  if (all == HUGE_VAL) return;
  stable_dt = PairPeriLPSVisco::report_fix_timestep(lmp, fmt::format("fix peri/impactor {}", id),
                                                    "contact", all);
}

/* ----------------------------------------------------------------------
   velocity Verlet of the impactor, the same half steps as fix nve
------------------------------------------------------------------------- */

void FixPeriImpactor::initial_integrate(int /*vflag*/)
{
  for (int k = 0; k < 3; k++) {
    velocity[k] += dtf * (contact_force[k] / mass + gravity[k]);
    position[k] += dtv * velocity[k];
  }
}

void FixPeriImpactor::post_force(int /*vflag*/)
{
  compute_contact();
}

void FixPeriImpactor::final_integrate()
{
  for (int k = 0; k < 3; k++) velocity[k] += dtf * (contact_force[k] / mass + gravity[k]);
}

/* ----------------------------------------------------------------------
   penalty contact: a particle at distance r < R from the centre (sphere) or the axis
   (cylinder) gets the force density f = c(R - r) along the outward normal, with
     linear: c(d) = k d,   k = 15 x 18 K / (pi delta^4) x V / delta by default: the short-range
             force of a particle of the target's own material (pair peri/lps-tc contact), so the
             impactor acts as a rigid wall of such particles;
     indent: c(d) = K d^2  (the form of fix indent).
   The impactor gets minus the sum of f V (N): momentum is exchanged exactly.
------------------------------------------------------------------------- */

void FixPeriImpactor::compute_contact()
{
  double **x = atom->x;
  double **f = atom->f;
  double *vfrac = atom->vfrac;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  double mine[4] = {0.0, 0.0, 0.0, 0.0};
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double d[3] = {x[i][0] - position[0], x[i][1] - position[1], x[i][2] - position[2]};
    if (shape == CYLINDER) d[axis] = 0.0;
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    if (r2 >= radius * radius) continue;
    const double r = sqrt(r2);
    if (r <= 0.0) continue;
    const double overlap = radius - r;
    double c, e;
    if (law == INDENT) {
      c = stiffness * overlap * overlap;
      e = stiffness * overlap * overlap * overlap / 3.0;
    } else {
      const double k = linear_stiffness(i);
      c = k * overlap;
      e = 0.5 * k * overlap * overlap;
    }
    for (int k = 0; k < 3; k++) {
      const double fk = c * d[k] / r;
      f[i][k] += fk;
      mine[k] -= fk * vfrac[i];
    }
    mine[3] += e;
  }
  double all[4];
  MPI_Allreduce(mine, all, 4, MPI_DOUBLE, MPI_SUM, world);
  for (int k = 0; k < 3; k++) contact_force[k] = all[k];
  contact_energy = all[3];
}

/* ---------------------------------------------------------------------- */

double FixPeriImpactor::compute_scalar()
{
  return contact_energy;
}

/* ----------------------------------------------------------------------
   1-3 contact force on the impactor (N), 4 its magnitude, 5-7 position (m), 8-10 velocity
   (m/s), 11 kinetic energy (J)
------------------------------------------------------------------------- */

double FixPeriImpactor::compute_vector(int n)
{
  switch (n) {
    case FX:
    case FY:
    case FZ:
      return contact_force[n];
    case FMAG:
      return sqrt(contact_force[0] * contact_force[0] + contact_force[1] * contact_force[1] +
                  contact_force[2] * contact_force[2]);
    case X:
    case Y:
    case Z:
      return position[n - X];
    case VX:
    case VY:
    case VZ:
      return velocity[n - VX];
    default:
      return 0.5 * mass *
          (velocity[0] * velocity[0] + velocity[1] * velocity[1] + velocity[2] * velocity[2]);
  }
}

/* ---------------------------------------------------------------------- */

void FixPeriImpactor::write_restart(FILE *fp)
{
  double list[7] = {position[0], position[1], position[2], velocity[0], velocity[1], velocity[2],
                    mass};
  if (comm->me == 0) {
    int size = 7 * sizeof(double);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), 7, fp);
  }
}

void FixPeriImpactor::restart(char *buf)
{
  auto *list = (double *) buf;
  for (int k = 0; k < 3; k++) {
    position[k] = list[k];
    velocity[k] = list[3 + k];
  }
  if (list[6] != mass)
    error->all(FLERR, "Fix peri/impactor: the restart file's impactor has mass {}, this command "
               "gives {}", list[6], mass);
}
