/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: the stable time step (Silling & Askari 2005; the
   paper's Eq. 27) and its report, and the checks of a run's state (densities, finite forces).
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "update.h"

#include <cfloat>
#include <cmath>

using namespace LAMMPS_NS;
using namespace PeriVisco;

/* ----------------------------------------------------------------------
   LAMMPS's PERI particles carry their mass density in rmass (set ... density); a material that
   names a density must agree with it, or the dynamics would silently be those of another
   density (create_atoms leaves rmass = 1)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::check_densities()
{
  const int nlocal = atom->nlocal;
  int *type = atom->type;
  double *rmass = atom->rmass;
  tagint *tag = atom->tag;

  // the lowest id of a particle whose density disagrees, and its type and density
  tagint bad = MAXTAGINT, bad_all;
  int ibad = -1;
  for (int i = 0; i < nlocal; i++) {
    const double rho = materials[type_material[type[i]]].density;
    if (rho > 0.0 && fabs(rmass[i] - rho) > 1.0e-6 * rho && tag[i] < bad) {
      bad = tag[i];
      ibad = i;
    }
  }
  MPI_Allreduce(&bad, &bad_all, 1, MPI_LMP_TAGINT, MPI_MIN, world);
  if (bad_all == MAXTAGINT) return;
  double info[2] = {0.0, 0.0}, info_all[2];
  if (ibad >= 0 && bad == bad_all) {
    info[0] = type[ibad];
    info[1] = rmass[ibad];
  }
  MPI_Allreduce(info, info_all, 2, MPI_DOUBLE, MPI_SUM, world);
  const int itype = static_cast<int>(info_all[0]);
  const Material &m = materials[type_material[itype]];
  error->all(FLERR, "Pair style {}: atom {} of type {} has density {:.6g} but its material '{}' "
             "has density {:.6g} (use 'set type {} density {:.6g}')", force->pair_style, bad_all,
             itype, info_all[1], m.name, m.density, itype, m.density);
}

/* ----------------------------------------------------------------------
   stable time step, reported at the setup of a run whenever dt changed:
     Silling & Askari (2005), Eq. 13: dt_i = sqrt(2 rho_i / sum_j V_j c_ij / r0),
       c_ij = (1 / m_i + 1 / m_j) max(9 K, 15 G) of the stiffer end: the LPS bond's deviatoric
       stiffness 15 G (1 / m_i + 1 / m_j) (influence 1/r), or its bond-based counterpart
       9 K (1 / m_i + 1 / m_j) where that is larger; in the bulk (m = pi delta^4) these are 30 G
       and 18 K over pi delta^4, the bond-based micromodulus. Near surfaces m is smaller and the
       bonds stiffer: a bound from the bulk micromodulus alone was exceeded in thin plates
       (3 layers thick) and by a K = G solid;
     paper Eq. 27: dt <= delta / c_d, c_d = sqrt((K + 4 G / 3) / rho)
------------------------------------------------------------------------- */

void PairPeriLPSVisco::report_stable_timestep()
{
  dt_reported = update->dt;
  const int ntypes = atom->ntypes;
  const int nlocal = atom->nlocal;
  int *type = atom->type;
  double *rmass = atom->rmass;
  double *vfrac = atom->vfrac;

  // with the surface correction the bond's dilatation terms are q_ij and q_ji times LPS's, and
  // a particle's dilatation couples all its bonds (a rank-one stiffness over the family, whose
  // row sum is |q_ij| times the family's mean |q| with the dilatation's weights w r0): the bulk
  // part of the bond's stiffness scaled by that at each end, at least LPS's (a ghost end's mean
  // taken as the local end's)
  double **factor = fix_family->dilatation_factor;
  const bool corrected = surface != SURFACE_NONE && factor != nullptr;
  std::vector<double> mean_q(corrected ? nlocal : 0, 1.0);
  for (int i = 0; i < (int) mean_q.size(); i++) {
    double sum_q = 0.0, sum_w = 0.0;
    for (int jj = 0; jj < fix_family->npartner[i]; jj++) {
      const int j = fix_family->local_partner(i, jj);
      if (fix_family->partner[i][jj] == 0 || j < 0) continue;
      sum_q += std::fabs(factor[i][2 * jj]) * vfrac[j];
      sum_w += vfrac[j];
    }
    if (sum_w > 0.0) mean_q[i] = sum_q / sum_w;
  }
  std::vector<double> silling(ntypes + 1, HUGE_VAL), silling_all(ntypes + 1);
  for (int i = 0; i < nlocal; i++) {
    const Material &mi = materials[type_material[type[i]]];
    double sum = 0.0;
    for (int jj = 0; jj < fix_family->npartner[i]; jj++) {
      if (fix_family->partner[i][jj] == 0) continue;
      const int j = fix_family->local_partner(i, jj);
      if (j < 0) continue;
      const Material &mj = materials[type_material[type[j]]];
      const double q = !corrected ? 1.0
          : MAX(1.0, MAX(std::fabs(factor[i][2 * jj]) * mean_q[i],
                         std::fabs(factor[i][2 * jj + 1]) * mean_q[j < nlocal ? j : i]));
      const double k = MAX(MAX(9.0 * q * mi.bulk, 15.0 * mi.shear),
                           MAX(9.0 * q * mj.bulk, 15.0 * mj.shear));
      const double c = (particle_coef[i][INV_M] + particle_coef[j][INV_M]) * k;
      sum += vfrac[j] * c / fix_family->bond_length0(i, jj);
    }
    if (sum > 0.0) silling[type[i]] = MIN(silling[type[i]], sqrt(2.0 * rmass[i] / sum));
  }
  MPI_Allreduce(silling.data(), silling_all.data(), ntypes + 1, MPI_DOUBLE, MPI_MIN, world);

  // the densities present, per type, for the wave bound
  std::vector<double> rho(ntypes + 1, 0.0), rho_all(ntypes + 1);
  for (int i = 0; i < nlocal; i++) rho[type[i]] = MAX(rho[type[i]], rmass[i]);
  MPI_Allreduce(rho.data(), rho_all.data(), ntypes + 1, MPI_DOUBLE, MPI_MAX, world);

  dt_stable_silling = dt_stable_wave = HUGE_VAL;
  std::string msg = fmt::format("{} stable time step (s):\n", force->pair_style);
  for (int t = 1; t <= ntypes; t++) {
    if (rho_all[t] <= 0.0) continue;
    const Material &m = materials[type_material[t]];
    const double wave = m.horizon / sqrt(m.p_wave_modulus() / rho_all[t]);
    dt_stable_wave = MIN(dt_stable_wave, wave);
    if (silling_all[t] < HUGE_VAL) dt_stable_silling = MIN(dt_stable_silling, silling_all[t]);
    msg += fmt::format("  type {} '{}': Silling-Askari {:.4g}, dilatational wave {:.4g}\n", t,
                       m.name, silling_all[t] < HUGE_VAL ? silling_all[t] : 0.0, wave);
  }
  const double bound = MIN(dt_stable_silling, dt_stable_wave);
  if (bound == HUGE_VAL) return;
  msg += fmt::format("  dt = {:.4g} is {:.3g} of the smallest bound {:.4g}\n", update->dt,
                     update->dt / bound, bound);
  if (comm->me == 0) {
    utils::logmesg(lmp, msg);
    if (update->dt > bound)
      error->warning(FLERR, "Pair style {}: time step {:.4g} is {:.3g} times the stable bound {:.4g} "
                     "(Silling & Askari 2005 / dilatational wave): the run may blow up",
                     force->pair_style, update->dt, update->dt / bound, bound);
  }
}

/* ----------------------------------------------------------------------
   the stable time step of the bonds combined with another bound (adhesion springs, impactor
   contact) on the same particle, worst case: 1 / dt^2 = 1 / dt_bonds^2 + 1 / dt_other^2
------------------------------------------------------------------------- */

double PairPeriLPSVisco::stable_timestep_with(double dt_other) const
{
  const double dt_bonds = MIN(dt_stable_silling, dt_stable_wave);
  if (!(dt_bonds > 0.0 && dt_bonds < HUGE_VAL)) return dt_other;
  return 1.0 / sqrt(1.0 / (dt_bonds * dt_bonds) + 1.0 / (dt_other * dt_other));
}

double PairPeriLPSVisco::report_fix_timestep(LAMMPS *lmp, const std::string &fix,
                                             const std::string &what, double dt_alone)
{
  auto *pair = dynamic_cast<PairPeriLPSVisco *>(lmp->force->pair);
  const double combined = pair ? pair->stable_timestep_with(dt_alone) : dt_alone;
  const double dt = lmp->update->dt;
  if (lmp->comm->me == 0) {
    utils::logmesg(lmp, "{}: stable dt of the {} alone {:.4g} s, with the bonds {:.4g} s; dt = "
                   "{:.4g} is {:.3g} of it\n", fix, what, dt_alone, combined, dt, dt / combined);
    if (dt > combined)
      lmp->error->warning(FLERR, "{}: time step {:.4g} is above the stable bound {:.4g} of bonds "
                          "and {}", fix, dt, combined, what);
  }
  return combined;
}

/* ----------------------------------------------------------------------
   a NaN or infinity in a position or force stops the run here, naming the step and the
   particle, before it spreads through the bonds and into dumps
------------------------------------------------------------------------- */

void PairPeriLPSVisco::check_finite()
{
  double **x = atom->x;
  double **f = atom->f;
  const int nlocal = atom->nlocal;
  // a bad position is where it started; its partners' forces go bad in the same step
  tagint bad[2] = {MAXTAGINT, MAXTAGINT};
  // first whether any is bad, in a loop without branches (|s| <= DBL_MAX is false for an
  // infinity and a NaN), which the compiler makes a SIMD loop; the particles only then
  const double *xp = nlocal > 0 ? x[0] : nullptr, *fp = nlocal > 0 ? f[0] : nullptr;
  bool any_bad = false;
  for (int i = 0; i < nlocal; i++) {
    const double sx = xp[3 * i] + xp[3 * i + 1] + xp[3 * i + 2];
    const double sf = fp[3 * i] + fp[3 * i + 1] + fp[3 * i + 2];
    any_bad |= !(std::fabs(sx) <= DBL_MAX) | !(std::fabs(sf) <= DBL_MAX);
  }
  for (int i = 0; any_bad && i < nlocal; i++) {
    if (!std::isfinite(x[i][0] + x[i][1] + x[i][2])) bad[0] = MIN(bad[0], atom->tag[i]);
    if (!std::isfinite(f[i][0] + f[i][1] + f[i][2])) bad[1] = MIN(bad[1], atom->tag[i]);
  }
  tagint bad_all[2];
  MPI_Allreduce(bad, bad_all, 2, MPI_LMP_TAGINT, MPI_MIN, world);
  if (bad_all[0] != MAXTAGINT || bad_all[1] != MAXTAGINT)
    error->all(FLERR, "Pair style {}: {} of atom {} is not finite at step {} (time step above the "
               "stable bound? see the stable time step report)", force->pair_style,
               bad_all[0] != MAXTAGINT ? "position" : "force",
               bad_all[0] != MAXTAGINT ? bad_all[0] : bad_all[1], update->ntimestep);
}
