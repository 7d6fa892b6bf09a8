/* PERI-VISCO tests: every bad input gives a LAMMPS error that names what is wrong. */

#include "peri_testing.h"

#include <cstdio>
#include <fstream>
#include <string>

using namespace PeriTesting;

namespace {

struct BadCase {
  const char *name;
  std::string setup;       // commands before pair_style (empty: the glass block)
  std::string pair;        // pair_style and pair_coeff lines
  std::string expected;    // a part of the error message
};

const std::string GLASS = "bulk 41.1e9 shear 30.8e9 horizon 0.003015";

std::string block() { return block_deck(6, 4, 4, 1.0e-3); }

std::vector<BadCase> cases()
{
  const std::string tc = "pair_style peri/lps-tc\n";
  const std::string visco = "pair_style peri/lps-visco\n";
  return {
      {"WrongAtomStyle", "units si\natom_style atomic\nlattice sc 0.001\nregion b block 0 4 0 4 0 4\n"
       "create_box 1 b\ncreate_atoms 1 box\nmass 1 1.0\n", tc + "pair_coeff * * " + GLASS + "\n",
       "requires atom style peri"},
      {"WrongUnits", "units metal\natom_style peri\natom_modify map array\nlattice sc 1.0\n"
       "region b block 0 4 0 4 0 4\ncreate_box 1 b\ncreate_atoms 1 box\n",
       tc + "pair_coeff * * " + GLASS + "\n", "requires units si"},
      {"MissingLattice", block() + "lattice none 1.0\n", tc + "pair_coeff * * " + GLASS + "\n",
       "requires a lattice"},
      {"NegativeBulk", "", tc + "pair_coeff * * bulk -1 shear 30.8e9 horizon 0.003\n",
       "bulk modulus must be > 0, got -1"},
      {"ZeroShear", "", tc + "pair_coeff * * bulk 41e9 shear 0 horizon 0.003\n",
       "shear modulus must be > 0, got 0"},
      {"PoissonTooLarge", "", tc + "pair_coeff * * youngs 74e9 poisson 0.6 horizon 0.003\n",
       "'poisson' must be in (-1, 0.5)"},
      {"PoissonTooSmall", "", tc + "pair_coeff * * youngs 74e9 poisson -1.0 horizon 0.003\n",
       "'poisson' must be in (-1, 0.5)"},
      {"MixedElasticInputs", "", tc + "pair_coeff * * bulk 41e9 poisson 0.2 horizon 0.003\n",
       "not both"},
      {"MissingHorizon", "", tc + "pair_coeff * * bulk 41e9 shear 30e9\n",
       "'horizon' must be given and > 0"},
      {"ZeroHorizon", "", tc + "pair_coeff * * bulk 41e9 shear 30e9 horizon 0\n",
       "'horizon' must be given and > 0"},
      {"HorizonBelowLattice", "", tc + "pair_coeff * * bulk 41e9 shear 30e9 horizon 0.0005\n",
       "smaller than the lattice spacing"},
      {"NegativeS0t", "", tc + "pair_coeff * * " + GLASS + " s0t -1e-4\n", "'s0t' must be > 0"},
      {"ZeroS0c", "", tc + "pair_coeff * * " + GLASS + " s0c 0\n", "'s0c' must be > 0"},
      {"TwoTensionRules", "", tc + "pair_coeff * * " + GLASS + " s0t 1e-4 G0 8.0\n",
       "only one of 's0t', 'sigma_t', 'G0'"},
      {"NotANumber", "", tc + "pair_coeff * * bulk 41e9x shear 30e9 horizon 0.003\n",
       "'41e9x' is not a number"},
      {"MissingValue", "", tc + "pair_coeff * * shear 30e9 horizon 0.003 bulk\n",
       "keyword 'bulk' needs 1 value"},
      {"UnknownKeyword", "", tc + "pair_coeff * * " + GLASS + " hardness 3\n",
       "unknown keyword 'hardness'"},
      {"UnknownLaw", "", tc + "pair_coeff * * law eps " + GLASS + "\n",
       "keyword 'law': 'eps' is not lps or pmb"},
      {"LawWithoutValue", "", tc + "pair_coeff * * " + GLASS + " law\n",
       "keyword 'law' needs a value (lps or pmb)"},
      {"PmbWithShear", "", tc + "pair_coeff * * law pmb " + GLASS + "\n",
       "give 'bulk' without 'shear'"},
      {"PmbWithPoisson", "", tc + "pair_coeff * * law pmb youngs 74e9 poisson 0.2 horizon 0.003\n",
       "a bond-based material has Poisson's ratio 1/4, got 0.2"},
      {"PmbViscoelastic", "", visco + "pair_coeff * * law pmb bulk 41e9 horizon 0.003 lambda 0.5 "
       "tau 1e-4\n", "'law pmb' is elastic: no Prony terms"},
      {"TooFewArgs", "", tc + "pair_coeff * *\n", "Incorrect args for pair coefficients"},
      {"ExtraStyleArg", "", "pair_style peri/lps-tc 2.0\n", "unexpected argument '2.0'"},
      {"BadKernel", "", "pair_style peri/lps-tc kernel quick\n",
       "kernel must be fast, generic or lattice, got 'quick'"},
      {"KernelWithoutValue", "", "pair_style peri/lps-tc kernel\n",
       "'kernel' needs fast, generic or lattice"},
      {"LatticeKernelPeriodic", block_deck(6, 4, 4, 1.0e-3, 1, "p s s"),
       "pair_style peri/lps-tc kernel lattice\npair_coeff * * " + GLASS + "\n",
       "kernel lattice needs shrink-wrapped or fixed boundaries"},
      {"LatticeKernelOffLattice",
       "units si\nboundary s s s\natom_style peri\natom_modify map array\nlattice sc 0.001\n"
       "region b block 0 6 0 4 0 4\ncreate_box 1 b\ncreate_atoms 1 random 60 4821 b\n"
       "set group all density 2500\nset group all volume 1.0e-9\n",
       "pair_style peri/lps-tc kernel lattice\npair_coeff * * " + GLASS + "\n",
       "is not a site of a simple cubic lattice of spacing 0.001"},
      // particles moved off the lattice's sites before the first run: the reference positions
      // x0 are those at the family's build
      {"LatticeKernelDisplacedOffTheSites",
       block() + "displace_atoms all random 2e-5 2e-5 2e-5 4821 units box\n",
       "pair_style peri/lps-tc kernel lattice\npair_coeff * * " + GLASS + "\n",
       "reference position is not a site of a simple cubic lattice"},
      {"LatticeKernelTwoElasticHorizons",
       block_deck(6, 4, 4, 1.0e-3, 2) + "region half block 0 3 INF INF INF INF\n" +
           "set region half type 2\n",
       "pair_style peri/lps-tc kernel lattice\npair_coeff 1 1 " + GLASS +
       "\npair_coeff 2 2 bulk 41.1e9 shear 30.8e9 horizon 0.002015\npair_coeff 1 2 bonded\n",
       "its elastic bonds have more than one horizon"},
      {"BadCuts", "", "pair_style peri/lps-tc cuts middle\n",
       "cuts must be lammps or planes, got 'middle'"},
      {"CutsWithoutValue", "", "pair_style peri/lps-tc cuts\n", "'cuts' needs lammps or planes"},
      {"PlaneCutsTiled", block() + "comm_style tiled\n",
       "pair_style peri/lps-tc cuts planes\npair_coeff * * " + GLASS + "\n",
       "cuts planes needs comm_style brick and an orthogonal box, got comm_style tiled"},
      {"BadDissipation", "", "pair_style peri/lps-visco dissipation maybe\n",
       "dissipation must be auto, yes or no, got 'maybe'"},
      {"DissipationWithoutValue", "", "pair_style peri/lps-visco dissipation\n",
       "'dissipation' needs auto, yes or no"},
      {"DissipationOfElasticStyle", "", "pair_style peri/lps-tc dissipation no\n",
       "'dissipation' is a keyword of peri/lps-visco"},
      {"ViscoInElasticStyle", "", tc + "pair_coeff * * " + GLASS + " lambda 0.5 tau 2e-4\n",
       "is elastic; use peri/lps-visco"},
      {"LambdaWithoutTau", "", visco + "pair_coeff * * " + GLASS + " lambda 0.5\n",
       "'lambda' and 'tau' go together"},
      {"LambdaOutOfRange", "", visco + "pair_coeff * * " + GLASS + " lambda 1.5 tau 1e-4\n",
       "'lambda' must be in [0, 1]"},
      {"NegativeTau", "", visco + "pair_coeff * * " + GLASS + " lambda 0.5 tau -1e-4\n",
       "'tau' must be > 0"},
      {"PronyFractionsAbove1", "", visco + "pair_coeff * * " + GLASS +
       " prony 0.6 1e-3 prony 0.6 1e-2\n", "add up to 1.2 > 1"},
      {"PronyZeroTau", "", visco + "pair_coeff * * " + GLASS + " prony 0.5 0\n",
       "'prony' tau must be > 0"},
      {"UnsetType", block_deck(6, 4, 4, 1.0e-3, 2), tc + "pair_coeff 1 1 " + GLASS + "\n",
       "No material (pair_coeff 2 2) for atom type 2"},
      {"UndeclaredInterface", block_deck(6, 4, 4, 1.0e-3, 2),
       tc + "pair_coeff 1 1 " + GLASS + "\npair_coeff 2 2 bulk 2e8 shear 5e6 horizon 0.003\n",
       "say whether they are bonded"},
      {"InterfaceNeedsTwoTypes", "", tc + "pair_coeff 1 1 none\n", "needs two different atom types"},
      {"TypeOutOfRange", "", tc + "pair_coeff 1 3 none\n", "3"},
      {"DensityDisagreesWithMaterial", "", tc + "pair_coeff * * " + GLASS + " density 1000\n",
       "of type 1 has density 2500 but its material"},
      {"MissingMaterialFile", "", tc + "pair_coeff * * no_such_file.materials glass\n",
       "Cannot open material file no_such_file.materials"},
  };
}

}    // namespace

class BadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadInput, NamesTheProblem)
{
  const BadCase &c = GetParam();
  Instance lmp;
  const std::string setup = c.setup.empty() ? block() : c.setup;
  const std::string message = lmp.error_of(setup + c.pair + "run 0\n");
  EXPECT_NE(message.find(c.expected), std::string::npos)
      << "expected '" << c.expected << "' in: '" << message << "'";
}

INSTANTIATE_TEST_SUITE_P(PeriVisco, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<BadCase> &info) {
                           return std::string(info.param.name);
                         });

// material files: errors name the file, the line and the field
TEST(MaterialFile, ErrorsNameFileLineAndField)
{
  const std::string file = "bad_" + std::to_string(world_size()) + ".materials";
  struct FileCase {
    std::string text, material, expected;
  };
  const std::vector<FileCase> files = {
      {"# glass\nglass density 2500 youngs 74e9 poisson 0.2 horizon 0.003 &\n  s0t abc\n",
       "glass", ":2: material 'glass': keyword 's0t': 'abc' is not a number"},
      {"glass youngs 74e9 poisson 0.2 horizon 0.003\n", "glass",
       ":1: material 'glass': 'density' is missing"},
      {"glass density 2500 youngs 74e9 poisson 0.2 horizon 0.003\n"
       "glass density 2500 youngs 74e9 poisson 0.2 horizon 0.003\n", "glass",
       ":2: material 'glass' is defined twice"},
      {"glass density 2500 youngs 74e9 poisson 0.2 horizon 0.003 &\n", "glass",
       "file ends after a continuation"},
      {"glass density 2500 youngs 74e9 poisson 0.2 horizon 0.003\n", "steel",
       "material 'steel' for atom type 1 is not in the file"},
  };
  for (const auto &fc : files) {
    if (world_rank() == 0) std::ofstream(file) << fc.text;
    MPI_Barrier(MPI_COMM_WORLD);
    Instance lmp;
    const std::string message = lmp.error_of(block() + "pair_style peri/lps-tc\npair_coeff * * " +
                                             file + " " + fc.material + "\n");
    EXPECT_NE(message.find(fc.expected), std::string::npos)
        << "expected '" << fc.expected << "' in: '" << message << "'";
    MPI_Barrier(MPI_COMM_WORLD);
  }
  if (world_rank() == 0) remove(file.c_str());
}
