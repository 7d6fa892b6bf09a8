/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   pair peri/lps-visco and peri/lps-tc: the materials, from pair_coeff keywords or a material
   file (PeriVisco::Material, peri_material.h), and their report at setup.
------------------------------------------------------------------------- */

#include "pair_peri_lps_visco.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "peri_pmb_law.h"
#include "peri_visco_compat.h"
#include "tokenizer.h"

#include <cstring>

using namespace LAMMPS_NS;
using namespace PeriVisco;

/* ----------------------------------------------------------------------
   pair_coeff I J <material keywords>       material of types I..J (and bonds among them)
   pair_coeff I J none                      no bonds between types I and J (I != J)
   pair_coeff I J bonded [s0t x] [s0c y] [unbreakable]   bonds across an interface
   pair_coeff * * <file> <material per type>
------------------------------------------------------------------------- */

static bool is_material_keyword(const std::string &w)
{
  static const char *keys[] = {"density", "bulk",   "shear",   "youngs",      "E",
                               "poisson", "nu",     "horizon", "s0t",         "sigma_t",
                               "G0",      "s0c",    "sigma_c", "unbreakable", "lambda",
                               "tau",     "prony",  "prony_bulk", "wlf", "law"};
  for (const char *k : keys)
    if (w == k) return true;
  return false;
}

void PairPeriLPSVisco::coeff(int narg, char **arg)
{
  if (narg < 3) error->all(FLERR, "Incorrect args for pair coefficients: pair_coeff I J <material>");
  if (!allocated) allocate();

  const int ntypes = atom->ntypes;
  if (strcmp(arg[0], "*") == 0 && strcmp(arg[1], "*") == 0 && !is_material_keyword(arg[2]) &&
      strcmp(arg[2], "none") != 0 && strcmp(arg[2], "bonded") != 0) {
    read_material_file_coeff(narg, arg);
    return;
  }

  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, ntypes, jlo, jhi, error);

  if (strcmp(arg[2], "none") == 0 || strcmp(arg[2], "bonded") == 0) {
    const bool none = strcmp(arg[2], "none") == 0;
    double s0t = 0.0, s0c = 0.0;
    int iarg = 3;
    while (iarg < narg) {
      if (none) error->all(FLERR, "pair_coeff {} {} none: unexpected argument '{}'", arg[0], arg[1], arg[iarg]);
      if (strcmp(arg[iarg], "unbreakable") == 0) {
        s0t = s0c = -1.0;
        iarg += 1;
      } else if (strcmp(arg[iarg], "s0t") == 0 || strcmp(arg[iarg], "s0c") == 0) {
        if (iarg + 1 >= narg) error->all(FLERR, "pair_coeff bonded: '{}' needs a value", arg[iarg]);
        double v = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (v <= 0.0) error->all(FLERR, "pair_coeff bonded: '{}' must be > 0, got {}", arg[iarg], v);
        (arg[iarg][2] == 't' ? s0t : s0c) = v;
        iarg += 2;
      } else {
        error->all(FLERR, "pair_coeff {} {} bonded: unknown keyword '{}'", arg[0], arg[1], arg[iarg]);
      }
    }
    int count = 0;
    for (int i = ilo; i <= ihi; i++)
      for (int j = MAX(jlo, i); j <= jhi; j++) {
        if (i == j) continue;
        interface_mode[i][j] = none ? NONE : BONDED;
        interface_s0t[i][j] = s0t;
        interface_s0c[i][j] = s0c;
        count++;
      }
    if (count == 0)
      error->all(FLERR, "pair_coeff {} {} {}: needs two different atom types", arg[0], arg[1], arg[2]);
    return;
  }

  Material m;
  m.name = fmt::format("pair_coeff {} {}", arg[0], arg[1]);
  parse_material_arguments(narg, arg, 2, m);
  materials.push_back(m);
  const int index = (int) materials.size() - 1;

  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      if (i == j) {
        set_material(i, index);
        count++;
      } else if (i >= jlo && i <= jhi && j >= ilo && j <= ihi) {
        // both types get this material here: bonds between them are bonds of the material
        interface_mode[i][j] = SAME;
        count++;
      }
    }
  if (count == 0)
    error->all(FLERR, "pair_coeff {} {}: a material is given for I = J; use 'none' or 'bonded' "
               "for an interface between two types", arg[0], arg[1]);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::parse_material_arguments(int narg, char **arg, int first, Material &m)
{
  std::vector<std::string> words(arg + first, arg + narg);
  std::string message;
  if (!parse_material_keywords(words, m, message))
    error->all(FLERR, "pair_coeff {} {}: {}", arg[0], arg[1], message);
  if (m.horizon == 0.0) m.horizon = default_horizon;
  if (!finalize_material(m, message))
    error->all(FLERR, "pair_coeff {} {}: {}", arg[0], arg[1], message);
  if (!viscoelastic_allowed && m.is_viscoelastic())
    error->all(FLERR, "pair_coeff {} {}: pair style {} is elastic; use peri/lps-visco for Prony "
               "terms", arg[0], arg[1], force->pair_style);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::read_material_file_coeff(int narg, char **arg)
{
  const int ntypes = atom->ntypes;
  if (narg != 3 + ntypes)
    error->all(FLERR, "pair_coeff * * {}: expected {} material names (one per atom type), got {}",
               arg[2], ntypes, narg - 3);

  // rank 0 reads the file (also from LAMMPS_POTENTIALS), every rank parses the same text
  std::string text;
  int length = 0;
  if (comm->me == 0) {
    FILE *fp = open_material_file(arg[2]);
    if (fp == nullptr) {
      length = -1;
    } else {
      char buffer[4096];
      size_t got;
      while ((got = fread(buffer, 1, sizeof(buffer), fp)) > 0) text.append(buffer, got);
      fclose(fp);
      length = (int) text.size();
    }
  }
  MPI_Bcast(&length, 1, MPI_INT, 0, world);
  if (length < 0) error->all(FLERR, "Cannot open material file {}: {}", arg[2], utils::getsyserror());
  text.resize(length);
  MPI_Bcast(&text[0], length, MPI_CHAR, 0, world);

  std::vector<Material> filemat;
  std::string message;
  if (!read_material_file(text, arg[2], filemat, message))
    error->all(FLERR, "Material file error: {}", message);

  std::vector<int> type_index(ntypes + 1, -1);
  for (int i = 1; i <= ntypes; i++) {
    const char *name = arg[2 + i];
    int found = -1;
    for (size_t k = 0; k < filemat.size(); k++)
      if (filemat[k].name == name) found = (int) k;
    if (found < 0)
      error->all(FLERR, "pair_coeff * * {}: material '{}' for atom type {} is not in the file",
                 arg[2], name, i);
    if (!viscoelastic_allowed && filemat[found].is_viscoelastic())
      error->all(FLERR, "pair_coeff * * {}: material '{}' is viscoelastic; pair style {} is "
                 "elastic, use peri/lps-visco", arg[2], name, force->pair_style);
    // one entry per material used, shared by the types that use it
    int index = -1;
    for (size_t k = 0; k < materials.size(); k++)
      if (materials[k].name == name) index = (int) k;
    if (index < 0) {
      Material m = filemat[found];
      if (m.horizon == 0.0) m.horizon = default_horizon;
      if (!finalize_material(m, message))
        error->all(FLERR, "pair_coeff * * {}: material '{}': {}{}", arg[2], name, message,
                   m.horizon > 0.0 ? "" : " (give it in the file or as 'pair_style " +
                   std::string(force->pair_style) + " horizon <delta>')");
      materials.push_back(m);
      index = (int) materials.size() - 1;
    }
    set_material(i, index);
    type_index[i] = index;
  }
  // types of one material are bonded to each other; different materials are not (the paper's
  // glass/PVB interface is carried by fix peri/adhesion): change with 'pair_coeff I J bonded'
  for (int i = 1; i <= ntypes; i++)
    for (int j = i + 1; j <= ntypes; j++)
      interface_mode[i][j] = (type_index[i] == type_index[j]) ? SAME : NONE;
}

/* ----------------------------------------------------------------------
   a material file as given, else in each folder of $LAMMPS_POTENTIALS, else this package's
   potentials folder, else wherever LAMMPS's own potential search finds it (Debian's LAMMPS
   patches that search to /usr/share/lammps/potentials and ignores $LAMMPS_POTENTIALS)
------------------------------------------------------------------------- */

FILE *PairPeriLPSVisco::open_material_file(const std::string &name)
{
  std::vector<std::string> candidates = {name};
  if (!name.empty() && name[0] != '/') {
    const char *env = getenv("LAMMPS_POTENTIALS");
    if (env) {
      for (const auto &dir : Tokenizer(env, ":").as_vector())
        candidates.push_back(PeriVisco::path_join(dir, name));
    }
#ifdef PERI_VISCO_POTENTIALS_DIR
    candidates.push_back(PeriVisco::path_join(PERI_VISCO_POTENTIALS_DIR, name));
#endif
  }
  for (const auto &path : candidates)
    if (PeriVisco::file_is_readable(path)) return fopen(path.c_str(), "r");
  return utils::open_potential(name, lmp, nullptr);
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::set_material(int itype, int index)
{
  type_material[itype] = index;
  setflag[itype][itype] = 1;
}

/* ---------------------------------------------------------------------- */

void PairPeriLPSVisco::report_materials()
{
  if (comm->me != 0) return;
  std::string msg = fmt::format("{} materials (SI units):\n", force->pair_style);
  for (int i = 1; i <= atom->ntypes; i++) {
    const Material &m = materials[type_material[i]];
    msg += fmt::format("  type {} '{}': K {:.6g} G {:.6g} E {:.6g} nu {:.4g} horizon {:.6g} "
                       "s0t {} s0c {}", i, m.name, m.bulk, m.shear, m.youngs(), m.poisson(),
                       m.horizon,
                       m.critical_stretch_tension > 0.0 ? fmt::format("{:.6g}", m.critical_stretch_tension) : "none",
                       m.critical_stretch_compression > 0.0 ? fmt::format("{:.6g}", m.critical_stretch_compression) : "none");
    if (m.law == LAW_PMB)
      msg += fmt::format(" law pmb (bond-based, c {:.6g})", pmb_micromodulus(m.bulk, m.horizon));
    for (const auto &t : m.deviatoric_prony)
      msg += fmt::format(" prony {:.6g} {:.6g}", t.fraction, t.tau * m.wlf.shift_factor());
    for (const auto &t : m.volumetric_prony)
      msg += fmt::format(" prony_bulk {:.6g} {:.6g}", t.fraction, t.tau * m.wlf.shift_factor());
    msg += "\n";
  }
  utils::logmesg(lmp, msg);
}
