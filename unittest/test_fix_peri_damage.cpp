/* PERI-VISCO tests: fix peri/damage on cracks of known position and length, made by breaking
   chosen bonds. */

#include "peri_testing.h"

#include "fix_peri_neigh_visco.h"
#include "modify.h"
#include "update.h"

#include <cmath>
#include <cstdio>
#include <functional>

using namespace PeriTesting;
using LAMMPS_NS::FixPeriNeighVisco;

namespace {

const double LC = 1.0e-3, HORIZON = 3.015e-3, DT = 1.0e-8;

using BondRule = std::function<bool(const double *xi, const double *xj)>;

// breaks, on every rank, the bonds of its particles that the rule selects (in tension)
void break_bonds(Instance &lmp, const BondRule &rule)
{
  auto *atom = lmp.lmp->atom;
  auto *fix = dynamic_cast<FixPeriNeighVisco *>(
      lmp.lmp->modify->fix[lmp.lmp->modify->find_fix("PERI_NEIGH_VISCO")]);
  ASSERT_NE(fix, nullptr);
  for (int i = 0; i < atom->nlocal; i++)
    for (int jj = 0; jj < fix->bond_count(i); jj++) {
      if (fix->bond_partner(i, jj) == 0) continue;
      const int j = atom->map(fix->bond_partner(i, jj));
      ASSERT_GE(j, 0);
      if (rule(atom->x0[i], atom->x0[j])) fix->break_bond(i, jj, 1, atom->vfrac[j]);
    }
}

// the same rule applied to all pairs of reference positions: broken bonds and damaged particles
void count_expected(const std::vector<double> &x0, const BondRule &rule, int &bonds, int &particles)
{
  const size_t n = x0.size() / 3;
  std::vector<int> hit(n, 0);
  bonds = 0;
  for (size_t i = 0; i < n; i++)
    for (size_t j = i + 1; j < n; j++) {
      double r2 = 0.0;
      for (int k = 0; k < 3; k++) r2 += pow(x0[3 * i + k] - x0[3 * j + k], 2);
      if (r2 > HORIZON * HORIZON) continue;
      if (rule(&x0[3 * i], &x0[3 * j])) {
        bonds++;
        hit[i] = hit[j] = 1;
      }
    }
  particles = 0;
  for (int h : hit) particles += h;
}

std::string glass(int nx, int ny, int nz)
{
  return block_deck(nx, ny, nz, LC) + "pair_style peri/lps-tc\n" +
      fmt::format("pair_coeff * * bulk 41.1e9 shear 30.8e9 horizon {}\n", HORIZON) +
      fmt::format("timestep {}\n", DT) + "compute d all damage/atom\nrun 0\nrun 10\n";
}

// a crack across the bar at x = 10.5 lc, from the bottom face up to z = 2 lc (3 layers)
const BondRule bar_crack = [](const double *a, const double *b) {
  const double plane = 10.5 * LC;
  return (a[0] - plane) * (b[0] - plane) < 0.0 && a[2] < 2.5 * LC && b[2] < 2.5 * LC;
};

}    // namespace

TEST(FixPeriDamage, CrackAcrossABar)
{
  Instance lmp;
  lmp.commands(glass(20, 4, 6));
  break_bonds(lmp, bar_crack);
  lmp.commands(fmt::format("fix dmg all peri/damage 5 length {} 0.0 0.0 0 0 1\n", 10.5 * LC) +
               "thermo_style custom step f_dmg[1] f_dmg[2] f_dmg[3] f_dmg[4]\n"
               "run 0\n");
  int bonds, particles;
  count_expected(lmp.gather("x0", 3), bar_crack, bonds, particles);
  ASSERT_GT(bonds, 0);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[1]"), bonds);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[2]"), particles);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[3]"), 10 * DT);    // broken after 10 steps
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[4]"), 3 * LC);     // 3 damaged layers from the bottom

  // per particle: the damage of compute damage/atom, all of it in tension, the time it started
  auto d = lmp.gather("c_d", 1);
  auto mine = lmp.gather("f_dmg", 4);
  int damaged = 0;
  for (size_t i = 0; i < d.size(); i++) {
    EXPECT_DOUBLE_EQ(mine[4 * i], d[i]);
    EXPECT_NEAR(mine[4 * i + 1], d[i], 1e-13);
    EXPECT_EQ(mine[4 * i + 2], 0.0);
    EXPECT_EQ(mine[4 * i + 3], d[i] > 0.0 ? 10 * DT : -1.0);
    if (d[i] > 0.0) damaged++;
  }
  EXPECT_EQ(damaged, particles);

  // a threshold above the damage of the crack's edge particles drops them
  lmp.commands("unfix dmg\n"
               "fix dmg all peri/damage 5 threshold 0.2 length 0.0105 0.0 0.0 0 0 1\n"
               "run 0\n");
  int above = 0;
  for (double v : d) above += v > 0.2;
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[2]"), above);
  EXPECT_LT(above, particles);
}

// the records of broken bonds go into restart files
TEST(FixPeriDamage, SurvivesARestart)
{
  char file[64];
  snprintf(file, sizeof(file), "peri_damage_restart_%d.bin", world_size());
  std::vector<double> before;
  {
    Instance lmp;
    lmp.commands(glass(20, 4, 6));
    break_bonds(lmp, bar_crack);
    lmp.commands("fix dmg all peri/damage 1 length 0.0105 0.0 0.0 0 0 1\nrun 0\n");
    before = lmp.gather_by_position("f_dmg", 4);
    lmp.command(std::string("write_restart ") + file);
  }
  Instance again;
  again.commands(std::string("read_restart ") + file + "\n"
                 "fix dmg all peri/damage 1 length 0.0105 0.0 0.0 0 0 1\n"
                 "thermo_style custom step f_dmg[4]\nrun 0\n");
  EXPECT_EQ(max_abs_diff(again.gather_by_position("f_dmg", 4), before), 0.0);
  EXPECT_DOUBLE_EQ(again.equal("f_dmg[4]"), 3 * LC);
  if (world_rank() == 0) remove(file);
}

// a plate with four radial cracks from its centre, and a circular one
TEST(FixPeriDamage, RadialAndCircularCracksOnAPlate)
{
  // 41 x 41 x 3 particles centred on the origin
  auto deck = [] {
    return std::string("units si\nboundary s s s\natom_style peri\natom_modify map array\n") +
        "lattice sc 1.0e-3\nregion box block -20 20 -20 20 0 2\ncreate_box 1 box\n"
        "create_atoms 1 box\nset group all density 2500\nset group all volume 1.0e-9\n"
        "pair_style peri/lps-tc\n" +
        fmt::format("pair_coeff * * bulk 41.1e9 shear 30.8e9 horizon {}\n", HORIZON) +
        "timestep 1.0e-8\nrun 0\n";
  };
  // rays from the centre, shifted half a spacing off the lattice rows, beyond 2 lc
  const BondRule radial = [](const double *a, const double *b) {
    const double h = 0.5 * LC, start = 2.0 * LC;
    auto crosses = [&](double a_across, double b_across, double a_along, double b_along, double sign) {
      if ((a_across - h * sign) * (b_across - h * sign) >= 0.0) return false;
      const double t = (h * sign - a_across) / (b_across - a_across);
      return sign * (a_along + t * (b_along - a_along)) > start;
    };
    return crosses(a[1], b[1], a[0], b[0], 1.0) || crosses(a[1], b[1], a[0], b[0], -1.0) ||
        crosses(a[0], b[0], a[1], b[1], 1.0) || crosses(a[0], b[0], a[1], b[1], -1.0);
  };
  {
    Instance lmp;
    lmp.commands(deck());
    break_bonds(lmp, radial);
    lmp.commands("fix dmg all peri/damage 1 ring 0 0 0 0 0 1 0.010 sectors 36\n"
                 "thermo_style custom step f_dmg[5] f_dmg[6] f_dmg[7]\nrun 0\n");
    EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[5]"), 4.0);
    EXPECT_LT(lmp.equal("f_dmg[6]"), 0.5);
    EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[7]"), 0.0);
  }
  const BondRule circle = [](const double *a, const double *b) {
    const double r = 15.2 * LC;
    return (hypot(a[0], a[1]) - r) * (hypot(b[0], b[1]) - r) < 0.0;
  };
  Instance lmp;
  lmp.commands(deck());
  break_bonds(lmp, circle);
  lmp.commands("fix dmg all peri/damage 1 ring 0 0 0 0 0 1 0.015 sectors 36\n"
               "thermo_style custom step f_dmg[5] f_dmg[6] f_dmg[7]\nrun 0\n");
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[6]"), 1.0);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[7]"), 1.0);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[5]"), 0.0);
}

// a real crack: the bar pulled apart breaks in tension, never in compression, and the
// fix's count equals the pair style's
TEST(FixPeriDamage, CountsWhatThePairStyleBreaks)
{
  Instance lmp;
  lmp.commands(block_deck(16, 4, 4, LC) +
               "pair_style peri/lps-tc\n" +
               fmt::format("pair_coeff * * bulk 41.1e9 shear 30.8e9 horizon {} s0t 2e-3 s0c 5e-2\n",
                           HORIZON) +
               "timestep 1.0e-8\nfix 1 all nve\ncompute p all pair peri/lps-tc\n"
               "compute d all damage/atom\n"
               "fix dmg all peri/damage 50\n"
               "thermo_style custom step c_p[1] c_p[2] f_dmg[1] f_dmg[3]\nthermo 50\n"
               "run 2\n"
               "region left block INF 2 INF INF INF INF\ngroup left region left\n"
               "velocity left set -30 0 0 units box\nrun 298\n");
  const double tension = lmp.equal("c_p[1]");
  EXPECT_GT(tension, 10.0);
  EXPECT_DOUBLE_EQ(lmp.equal("f_dmg[1]"), tension + lmp.equal("c_p[2]"));
  EXPECT_GT(lmp.equal("f_dmg[3]"), 2.0e-8);
  EXPECT_LT(lmp.equal("f_dmg[3]"), 300.0e-8);
  auto mine = lmp.gather("f_dmg", 4);
  for (size_t i = 0; i < mine.size() / 4; i++) EXPECT_EQ(mine[4 * i + 2], 0.0);
  // the damage the fix keeps per particle between its measurements (the family's sums, which a
  // broken bond clears) is that of compute damage/atom at the run's last step, which measured
  auto d = lmp.gather("c_d", 1);
  int damaged = 0;
  for (size_t i = 0; i < d.size(); i++) {
    EXPECT_DOUBLE_EQ(mine[4 * i], d[i]);
    damaged += d[i] > 0.0;
  }
  EXPECT_GT(damaged, 0);
}

TEST(FixPeriDamage, BadArgumentsAreNamed)
{
  const std::string setup = glass(4, 4, 4);
  struct Case {
    std::string fix, expected;
  };
  for (const Case &c : std::vector<Case>{
           {"fix d all peri/damage 0", "N must be > 0, got 0"},
           {"fix d all peri/damage", "fix ID group peri/damage N"},
           {"fix d all peri/damage 10 size 3", "unknown keyword 'size'"},
           {"fix d all peri/damage 10 threshold 1.5", "threshold must be in [0, 1), got 1.5"},
           {"fix d all peri/damage 10 length 0 0 0 0 0 0", "length direction vector must not be zero"},
           {"fix d all peri/damage 10 length 0 0 0", "keyword 'length' needs 6 values"},
           {"fix d all peri/damage 10 ring 0 0 0 0 0 1 -1", "ring radius must be > 0"},
           {"fix d all peri/damage 10 ring 0 0 0 0 0 1 0.01 sectors 2", "sectors must be >= 4"},
           {"fix d nosuchgroup peri/damage 10", "group"},
       }) {
    Instance lmp;
    const std::string message = lmp.error_of(setup + c.fix + "\nrun 0\n");
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.fix << " -> " << message;
  }
  Instance other;
  const std::string message = other.error_of(
      block_deck(4, 4, 4, LC) + "pair_style peri/lps\npair_coeff * * 1e9 1e9 0.003015 1 0\n"
      "fix d all peri/damage 10\nrun 0\n");
  EXPECT_NE(message.find("requires pair style peri/lps-tc or peri/lps-visco"), std::string::npos)
      << message;
}
