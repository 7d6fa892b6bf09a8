/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: plugin entry point (plugin load peri-visco.so).
   The same styles are compiled into the lmp that this project builds.
------------------------------------------------------------------------- */

#include "lammpsplugin.h"
#include "version.h"

#include "fix_peri_adhesion.h"
#include "fix_peri_damage.h"
#include "fix_peri_impactor.h"
#include "fix_peri_neigh_visco.h"
#include "pair_peri_lps_tc.h"
#include "pair_peri_lps_tc_omp.h"
#include "pair_peri_lps_visco.h"
#include "pair_peri_lps_visco_omp.h"

using namespace LAMMPS_NS;

static Pair *lps_visco_creator(LAMMPS *lmp)
{
  return new PairPeriLPSVisco(lmp);
}

static Pair *lps_tc_creator(LAMMPS *lmp)
{
  return new PairPeriLPSTC(lmp);
}

static Pair *lps_visco_omp_creator(LAMMPS *lmp)
{
  return new PairPeriLPSViscoOMP(lmp);
}

static Pair *lps_tc_omp_creator(LAMMPS *lmp)
{
  return new PairPeriLPSTCOMP(lmp);
}

static Fix *family_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPeriNeighVisco(lmp, argc, argv);
}

static Fix *damage_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPeriDamage(lmp, argc, argv);
}

static Fix *adhesion_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPeriAdhesion(lmp, argc, argv);
}

static Fix *impactor_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPeriImpactor(lmp, argc, argv);
}

extern "C" __attribute__((visibility("default"))) void lammpsplugin_init(void *lmp, void *handle,
                                                                         void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = LAMMPS_VERSION;
  plugin.author = "PERI-VISCO developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "peri/lps-visco";
  plugin.info = "ordinary state-based viscoelastic (Prony) peridynamics with tension/compression failure";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &lps_visco_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/lps-tc";
  plugin.info = "ordinary state-based elastic-brittle peridynamics with tension/compression failure";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &lps_tc_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/lps-visco/omp";
  plugin.info = "peri/lps-visco with its bond loops on OpenMP threads";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &lps_visco_omp_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/lps-tc/omp";
  plugin.info = "peri/lps-tc with its bond loops on OpenMP threads";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &lps_tc_omp_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "PERI_NEIGH/VISCO";
  plugin.info = "bond family and viscoelastic bond history of the PERI-VISCO pair styles";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &family_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/damage";
  plugin.info = "per-particle damage and crack measurements of a group";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &damage_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/adhesion";
  plugin.info = "penalty springs between glass and PVB particles, with debonding";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &adhesion_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "peri/impactor";
  plugin.info = "rigid impactor with mass and penalty contact";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &impactor_creator;
  (*register_plugin)(&plugin, lmp);
}
