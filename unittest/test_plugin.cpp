/* PERI-VISCO tests: the plugin build. `plugin load` registers the styles in a LAMMPS that
   has them built in too (the only PLUGIN-enabled LAMMPS here), replacing the built-in ones,
   and the loaded styles give the same results. */

#include "peri_testing.h"

#include "force.h"

using namespace PeriTesting;

namespace {
std::string deck()
{
  return block_deck(8, 4, 4, 1.0e-3) +
      "pair_style peri/lps-tc\n"
      "pair_coeff * * bulk 41.1e9 shear 30.8e9 horizon 0.003015 s0t 2.0e-3\n"
      "timestep 1.0e-8\nfix 1 all nve\ncompute d all damage/atom\nrun 2\n"
      "region left block INF 2 INF INF INF INF\ngroup left region left\n"
      "velocity left set -30 0 0\nrun 200\n";
}
}    // namespace

TEST(Plugin, LoadsAndRunsTheSameStyles)
{
  Instance builtin;
  builtin.commands(deck());
  auto x_builtin = builtin.gather("x", 3);

  Instance loaded;
  loaded.command(std::string("plugin load ") + PERI_VISCO_PLUGIN_PATH);
  loaded.command("plugin list");
  loaded.commands(deck());
  auto x_loaded = loaded.gather("x", 3);
  EXPECT_EQ(max_abs_diff(x_builtin, x_loaded), 0.0);
  EXPECT_STREQ(loaded.lmp->force->pair_style, "peri/lps-tc");
}
