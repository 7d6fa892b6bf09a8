/* PERI-VISCO tests: fix peri/adhesion, penalty springs between glass and PVB (paper Eq. 28). */

#include "peri_testing.h"

#include "fix_peri_adhesion.h"
#include "force.h"
#include "modify.h"
#include "my_page.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair_peri_lps_visco.h"

#include <cmath>
#include <cstdio>

using namespace PeriTesting;

namespace {

const double LC = 1.0e-3;
const double K_PVB = 2.6333e8;    // bulk modulus of the paper's PVB: the default k is 3 K

// a block of nx x ny x nz spacings, glass below z = 'split' lc, PVB above (without the
// particles of region 'pvb_region', where given), no bonds across: what springs must carry
std::string glass_below_pvb(int nx, int ny, int nz, double split,
                            const std::string &pvb_region = "")
{
  std::string d = block_deck(nx, ny, nz, LC, 2) +
      fmt::format("region upper block INF INF INF INF {} INF\n", split) +
      "set region upper type 2\n";
  if (!pvb_region.empty())
    d += "region cut block " + pvb_region + "\ndelete_atoms region cut\n";
  return d + "set type 2 density 1000\n"
             "group glass type 1\n"
             "group pvb type 2\n"
             "pair_style peri/lps-tc\n"
             "pair_coeff 1 1 youngs 74e9 poisson 0.2 horizon 0.003015\n" +
      fmt::format("pair_coeff 2 2 bulk {} shear 5.3e6 horizon 0.003015\n", K_PVB) +
      "pair_coeff 1 2 none\n"
      "timestep 1.0e-8\n";
}

// glass below z = 2.5 lc, PVB above, the interface carried by springs
std::string laminate(const std::string &fix_args = "", const std::string &pvb_region = "")
{
  std::string d = glass_below_pvb(6, 4, 6, 2.5, pvb_region);
  d += "fix adh glass peri/adhesion pvb " + fix_args + "\n"
      "thermo_style custom step pe f_adh f_adh[1] f_adh[2] f_adh[3]\n"
      "run 0\n";
  return d;
}

}    // namespace

// a rigid shift of the PVB block: bonds feel nothing, each interface spring pulls its glass
// particle by k h du and its PVB particle back by the same force
TEST(FixPeriAdhesion, TransmitsTheSpringForceExactly)
{
  Instance lmp;
  lmp.commands(laminate());
  EXPECT_DOUBLE_EQ(lmp.equal("f_adh[1]"), 7 * 5);
  EXPECT_DOUBLE_EQ(lmp.equal("f_adh[2]"), 0);
  const double du[3] = {1.0e-7, -2.0e-7, 3.0e-7};
  lmp.commands(fmt::format("displace_atoms pvb move {} {} {} units box\n", du[0], du[1], du[2]) +
               "fix_modify adh energy yes\nrun 0\n");
  auto x0 = lmp.gather("x0", 3), f = lmp.gather("f", 3), v = lmp.gather("vfrac", 1);
  const double k = 3.0 * K_PVB, h = LC;
  double net[3] = {0, 0, 0};
  int glass_tied = 0, pvb_tied = 0;
  for (size_t i = 0; i < v.size(); i++) {
    const double z = x0[3 * i + 2];
    double expected_sign = 0.0;
    if (fabs(z - 2.0 * LC) < 1e-9) expected_sign = 1.0, glass_tied++;
    if (fabs(z - 3.0 * LC) < 1e-9) expected_sign = -1.0, pvb_tied++;
    for (int c = 0; c < 3; c++) {
      EXPECT_NEAR(f[3 * i + c], expected_sign * k * h * du[c] / v[i], 1e-9 * k * h * 3e-7 / v[i])
          << "particle at z = " << z;
      net[c] += f[3 * i + c] * v[i];
    }
  }
  EXPECT_EQ(glass_tied, 35);
  EXPECT_EQ(pvb_tied, 35);
  for (double c : net) EXPECT_LT(fabs(c), 1e-12 * k * h * 3e-7 * 35);
  // fix_modify energy yes: 35 springs of energy k h |du|^2 / 2, as densities per particle
  const double du2 = du[0] * du[0] + du[1] * du[1] + du[2] * du[2];
  EXPECT_NEAR(lmp.equal("f_adh"), 35 * 0.5 * k * h * du2 / (LC * LC * LC), 1e-9 * lmp.equal("f_adh"));
  EXPECT_NEAR(lmp.equal("pe"), lmp.equal("f_adh"), 1e-9 * lmp.equal("f_adh"));
}

// normal and tangential stiffness act on their own components
TEST(FixPeriAdhesion, SplitsNormalAndTangential)
{
  Instance lmp;
  lmp.commands(laminate("stiffness_normal 1.0e9 stiffness_tangential 0.0"));
  lmp.commands("displace_atoms pvb move 1.0e-7 0 2.0e-7 units box\nrun 0\n");
  auto x0 = lmp.gather("x0", 3), f = lmp.gather("f", 3), v = lmp.gather("vfrac", 1);
  for (size_t i = 0; i < v.size(); i++)
    if (fabs(x0[3 * i + 2] - 2.0 * LC) < 1e-9) {
      EXPECT_NEAR(f[3 * i + 0], 0.0, 1e-6);
      EXPECT_NEAR(f[3 * i + 2], 1.0e9 * LC * 2.0e-7 / v[i], 1e-6 * 1.0e9 * LC * 2.0e-7 / v[i]);
    }
}

// glass particles whose PVB neighbour is beyond the tolerance are reported, not tied
TEST(FixPeriAdhesion, ReportsUntiedParticles)
{
  Instance lmp;
  // PVB only over x <= 4 lc: the glass column at x = 5 lc is 1.41 lc from the nearest PVB
  lmp.commands(laminate("", "4.5 INF INF INF 2.5 INF"));
  EXPECT_DOUBLE_EQ(lmp.equal("f_adh[1]"), 5 * 5);
  EXPECT_DOUBLE_EQ(lmp.equal("f_adh[2]"), 5);
  Instance wider;
  wider.commands(laminate("tolerance 1.5", "4.5 INF INF INF 2.5 INF"));
  EXPECT_DOUBLE_EQ(wider.equal("f_adh[1]"), 6 * 5);
}

// a spring breaks for good when the separation passes the threshold, not before
TEST(FixPeriAdhesion, DebondsAtTheThreshold)
{
  for (double factor : {1.0 - 1e-6, 1.0 + 1e-6}) {
    Instance lmp;
    lmp.commands(laminate("break_separation 1.0e-7"));
    lmp.commands(fmt::format("displace_atoms pvb move 0 0 {:.17g} units box\nrun 0\n", 1.0e-7 * factor));
    EXPECT_DOUBLE_EQ(lmp.equal("f_adh[3]"), factor > 1.0 ? 35 : 0);
    // back to the reference: broken springs stay broken and carry nothing
    lmp.commands(fmt::format("displace_atoms pvb move 0 0 {:.17g} units box\nrun 0\n", -1.0e-7 * factor));
    EXPECT_DOUBLE_EQ(lmp.equal("f_adh[3]"), factor > 1.0 ? 35 : 0);
  }
}

// the same result on any number of ranks, and through a restart, bit for bit (the bonds through
// kernel generic, whose sums do not depend on the decomposition)
TEST(FixPeriAdhesion, RankCountIndependentAndRestarts)
{
  const std::string deck = generic_kernel(laminate("break_separation 2.0e-6")) +
      "fix 1 all nve\n"
      "velocity pvb set 0 0 3.0 units box\n"
      "run 200\n";
  char file[64];
  snprintf(file, sizeof(file), "peri_adhesion_restart_%d.bin", world_size());
  std::vector<double> x_full, x_again;
  double broken_full;
  {
    Instance lmp;
    lmp.commands(deck);
    lmp.command(std::string("write_restart ") + file);
    lmp.command("run 200");
    x_full = lmp.gather_by_position("x", 3);
    broken_full = lmp.equal("f_adh[3]");
  }
  EXPECT_GT(broken_full, 0.0);
  {
    Instance again;
    again.commands(std::string("read_restart ") + file + "\n"
                   "group glass type 1\ngroup pvb type 2\n"
                   "fix adh glass peri/adhesion pvb break_separation 2.0e-6\n"
                   "fix 1 all nve\nthermo_style custom step f_adh[3]\nrun 200\n");
    x_again = again.gather_by_position("x", 3);
    EXPECT_DOUBLE_EQ(again.equal("f_adh[3]"), broken_full);
  }
  EXPECT_EQ(max_abs_diff(x_again, x_full), 0.0);
  on_serial_instance([&](Instance &serial) {
    serial.commands(deck + "run 200\n");
    EXPECT_EQ(max_abs_diff(serial.gather_by_position("x", 3), x_full), 0.0);
    remove(file);
  });
}

TEST(FixPeriAdhesion, BadArgumentsAreNamed)
{
  struct Case {
    std::string args, expected;
  };
  for (const Case &c : std::vector<Case>{
           {"nosuch", "group nosuch does not exist"},
           {"glass", "the two groups must differ"},
           {"pvb stiffness -1", "stiffness must be > 0, got -1"},
           {"pvb tolerance 0", "tolerance must be > 0"},
           {"pvb stiffness_normal 1e9", "give both stiffness_normal and stiffness_tangential"},
           {"pvb break_separation 0", "break_separation must be > 0"},
           {"pvb glue 3", "unknown keyword 'glue'"},
           {"pvb normal 0 0 0", "the normal must not be zero"},
       }) {
    Instance lmp;
    std::string deck = laminate();
    deck = deck.substr(0, deck.find("fix adh")) + "fix adh2 glass peri/adhesion " + c.args + "\nrun 0\n";
    const std::string message = lmp.error_of(deck);
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.args << " -> " << message;
  }
  // two groups far apart: an interface with no pairs
  Instance far;
  std::string deck = laminate();
  deck = deck.substr(0, deck.find("fix adh")) +
      "region a block INF INF INF INF INF 0.5\ngroup bottom region a\n"
      "region b block INF INF INF INF 5.5 INF\ngroup top region b\n"
      "fix adh2 bottom peri/adhesion top\nrun 0\n";
  EXPECT_NE(far.error_of(deck).find("the interface has no pairs"), std::string::npos);
}

// the springs enter the stable time step: 1 / dt^2 = 1 / dt_bonds^2 + 1 / dt_springs^2
TEST(FixPeriAdhesion, EntersTheStableTimeStep)
{
  Instance lmp;
  lmp.commands(laminate());
  auto *fix = dynamic_cast<LAMMPS_NS::FixPeriAdhesion *>(
      lmp.lmp->modify->fix[lmp.lmp->modify->find_fix("adh")]);
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  ASSERT_NE(fix, nullptr);
  const double k = 3.0 * K_PVB, h = LC, vol = LC * LC * LC;
  // the lightest tied particle (PVB, rho 1000) with one spring
  const double dt_springs = sqrt(2.0 * 1000.0 * vol / (k * h));
  const double dt_bonds = std::fmin(pair->stable_timestep_silling(), pair->stable_timestep_wave());
  EXPECT_NEAR(fix->stable_timestep(), 1.0 / sqrt(1.0 / (dt_bonds * dt_bonds) +
                                                 1.0 / (dt_springs * dt_springs)),
              1e-12 * dt_bonds);
  EXPECT_LT(fix->stable_timestep(), dt_bonds);
}

// The occasional neighbor lists that made the springs and the bond family are emptied once used
// (PeriVisco::release_list_pages): after the run's setup each holds one page, where the family's
// pairs of this block take several; the springs and bonds they made stay, and a second run
// (whose setup builds nothing again) moves the same as one run of both lengths
TEST(FixPeriAdhesion, NeighborListsAreReleasedOnceUsed)
{
  const std::string deck = glass_below_pvb(14, 14, 8, 3.5) +
      "fix adh glass peri/adhesion pvb\n"
      "fix 1 all nve\n"
      "velocity pvb set 0.5 0 0 units box\n";
  Instance lmp;
  lmp.commands(deck + "run 20\n");
  auto *neighbor = lmp.lmp->neighbor;
  int occasional = 0;
  for (int k = 0; k < neighbor->nlist; k++) {
    const auto *list = neighbor->lists[k];
    if (!list->occasional || list->copy) continue;
    occasional++;
    EXPECT_LE(list->ipage[0].size(), (double) list->pgsize * sizeof(int)) << "list " << k;
    EXPECT_EQ(list->inum, 0) << "list " << k;
  }
  EXPECT_EQ(occasional, 2);    // the springs' and the family's
  EXPECT_GT(lmp.equal("f_adh[1]"), 100.0);
  lmp.command("run 20");
  Instance once;
  once.commands(deck + "run 40\n");
  EXPECT_LT(max_abs_diff(lmp.gather_by_position("x", 3), once.gather_by_position("x", 3)),
            1.0e-12 * LC);
}
