/* PERI-VISCO tests: the material library in potentials/ and the pair_coeff file form. */

#include "peri_testing.h"

#include "force.h"
#include "pair_peri_lps_visco.h"
#include "peri_material.h"

#include <cmath>
#include <fstream>
#include <sstream>

using namespace PeriTesting;
using LAMMPS_NS::PeriVisco::Material;

namespace {
std::string library_path()
{
  const char *dir = getenv("LAMMPS_POTENTIALS");
  return std::string(dir ? dir : ".") + "/laminated-glass.materials";
}
}    // namespace

// the paper's Table 1 in the library, with K, G from E, nu and s0 from G0
TEST(MaterialFile, LibraryHoldsThePapersMaterials)
{
  std::ifstream in(library_path());
  ASSERT_TRUE(in.good()) << library_path();
  std::stringstream text;
  text << in.rdbuf();
  std::vector<Material> mats;
  std::string message;
  ASSERT_TRUE(LAMMPS_NS::PeriVisco::read_material_file(text.str(), "lib", mats, message))
      << message;
  auto find = [&](const std::string &name) -> const Material & {
    for (const auto &m : mats)
      if (m.name == name) return m;
    ADD_FAILURE() << name;
    return mats[0];
  };
  const Material &glass = find("glass");
  EXPECT_DOUBLE_EQ(glass.density, 2500.0);
  EXPECT_NEAR(glass.bulk, 74.0e9 / (3.0 * (1.0 - 0.4)), 1.0);
  EXPECT_NEAR(glass.shear, 74.0e9 / 2.4, 1.0);
  EXPECT_NEAR(glass.poisson(), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(glass.critical_stretch_tension, 1.0e-4);
  const Material &pvb = find("pvb");
  ASSERT_EQ(pvb.deviatoric_prony.size(), 1u);
  EXPECT_DOUBLE_EQ(pvb.deviatoric_prony[0].fraction, 0.5);
  EXPECT_DOUBLE_EQ(pvb.deviatoric_prony[0].tau, 2.0e-4);
  EXPECT_NEAR(pvb.youngs(), 15.8e6, 1e-3);
  EXPECT_NEAR(find("rubber").youngs(), 42.0e6, 1e-3);

  // s0 from G0 needs the horizon (Madenci & Oterkus 2014)
  Material g0 = find("glass-g0");
  EXPECT_EQ(g0.critical_stretch_tension, 0.0);
  g0.horizon = 4.5e-3;
  ASSERT_TRUE(LAMMPS_NS::PeriVisco::finalize_material(g0, message)) << message;
  const double k = g0.bulk, g = g0.shear;
  EXPECT_NEAR(g0.critical_stretch_tension,
              std::sqrt(8.0 / ((3.0 * g + std::pow(0.75, 4) * (k - 5.0 * g / 3.0)) * 4.5e-3)),
              1e-15);
}

// pair_coeff * * file name...: types get the file's materials, the pair_style horizon, and
// different materials are not bonded to each other
TEST(MaterialFile, PairCoeffMapsTypesToMaterials)
{
  Instance lmp;
  lmp.commands(block_deck(6, 4, 4, 1.0e-3, 3) +
               "region top block INF INF INF INF 2.5 INF\n"
               "set region top type 2\n"
               "set type 2 density 1000\n"
               "pair_style peri/lps-visco horizon 0.003015\n"
               "pair_coeff * * " + library_path() + " glass pvb glass\n"
               "run 0\n");
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  ASSERT_NE(pair, nullptr);
  EXPECT_EQ(pair->material_of_type(1).name, "glass");
  EXPECT_EQ(pair->material_of_type(2).name, "pvb");
  EXPECT_DOUBLE_EQ(pair->material_of_type(2).horizon, 0.003015);
  EXPECT_DOUBLE_EQ(pair->bond_horizon(1, 1), 0.003015);
  EXPECT_DOUBLE_EQ(pair->bond_horizon(1, 3), 0.003015);    // same material: bonded
  EXPECT_DOUBLE_EQ(pair->bond_horizon(1, 2), 0.0);         // glass/PVB: no bonds
}
