/* PERI-VISCO tests: fix peri/impactor, a rigid impactor with mass. */

#include "peri_testing.h"

#include "fix_peri_impactor.h"
#include "force.h"
#include "modify.h"
#include "pair_peri_lps_visco.h"

#include <cmath>
#include <cstdio>

using namespace PeriTesting;

namespace {
const double LC = 1.0e-3, DT = 2.0e-8;

// a glass block 11 x 11 x 5 particles, its top face at z = 4 lc
std::string block(const std::string &impactor, bool held = false)
{
  return block_deck(10, 10, 4, LC) +
      "pair_style peri/lps-tc\n"
      "pair_coeff * * youngs 74e9 poisson 0.2 horizon 0.003015\n" +
      fmt::format("timestep {}\n", DT) + (held ? "" : "fix 1 all nve\n") +
      "fix ball all peri/impactor " + impactor + "\n"
      "variable px equal vcm(all,x)\n"
      "thermo_style custom step f_ball[3] f_ball[7] f_ball[10] f_ball[11]\n"
      "run 0\n";
}

// total momentum of the particles, sum rho V v (kg m/s)
std::vector<double> particle_momentum(Instance &lmp)
{
  auto v = lmp.gather("v", 3), rho = lmp.gather("rmass", 1), vol = lmp.gather("vfrac", 1);
  std::vector<double> p(3, 0.0);
  for (size_t i = 0; i < vol.size(); i++)
    for (int k = 0; k < 3; k++) p[k] += rho[i] * vol[i] * v[3 * i + k];
  return p;
}
// total z momentum of particles and impactor minus its initial value (the impactor's)
double z_momentum_change(Instance &lmp, double mass, double v0)
{
  return particle_momentum(lmp)[2] + mass * lmp.equal("f_ball[10]") + mass * v0;
}
}    // namespace

// nothing in the way: free flight, with and without gravity (Verlet is exact for it)
TEST(FixPeriImpactor, FlightWithoutContact)
{
  Instance lmp;
  lmp.commands(block("sphere 0.002 mass 0.1 position 0.005 0.005 0.05 velocity 1.0 0 -3.0 "
                     "gravity 0 0 -9.81"));
  lmp.command("run 1000");
  const double t = 1000 * DT;
  EXPECT_NEAR(lmp.equal("f_ball[10]"), -3.0 - 9.81 * t, 1e-12);
  EXPECT_NEAR(lmp.equal("f_ball[7]"), 0.05 - 3.0 * t - 0.5 * 9.81 * t * t, 1e-12);
  EXPECT_NEAR(lmp.equal("f_ball[5]"), 0.005 + 1.0 * t, 1e-12);
  EXPECT_EQ(lmp.equal("f_ball[4]"), 0.0);
  EXPECT_NEAR(lmp.equal("f_ball[11]"), 0.5 * 0.1 * (1.0 + pow(3.0 + 9.81 * t, 2)), 1e-9);
}

// a sphere hits a free glass block: the momentum lost by the sphere is in the block
TEST(FixPeriImpactor, ConservesMomentumWithTheTarget)
{
  const double mass = 1.0e-3, v0 = 10.0;
  Instance lmp;
  lmp.commands(block(fmt::format("sphere 0.003 mass {} position 0.005 0.005 {:.17g} velocity 0 0 "
                                 "-{}", mass, 4 * LC + 0.003 + 1e-6, v0)));
  double peak = 0.0;
  for (int k = 0; k < 20; k++) {
    lmp.command("run 100");
    peak = std::fmax(peak, lmp.equal("f_ball[4]"));
    EXPECT_NEAR(z_momentum_change(lmp, mass, v0), 0.0, 1e-10 * mass * v0) << "after " << 100 * (k + 1);
    EXPECT_NEAR(particle_momentum(lmp)[0], 0.0, 1e-12 * mass * v0);
  }
  EXPECT_GT(peak, 10.0);                          // there was a contact
  EXPECT_GT(lmp.equal("f_ball[10]"), -0.9 * v0);  // and it slowed the sphere
}

// a sphere dropped on a rigid (unmoving) glass surface bounces back with the speed it came in:
// the contact law is elastic
TEST(FixPeriImpactor, ReboundsElasticallyFromARigidBlock)
{
  const double v0 = 2.0;
  Instance lmp;
  lmp.commands(block(fmt::format("sphere 0.003 mass 1.0e-3 position 0.005 0.005 {:.17g} velocity 0 0 "
                                 "-{}", 4 * LC + 0.003 + 1e-7, v0), true));
  lmp.command("run 20000");
  EXPECT_EQ(lmp.equal("f_ball[4]"), 0.0);    // contact is over
  EXPECT_NEAR(lmp.equal("f_ball[10]"), v0, 1e-4 * v0);
}

TEST(FixPeriImpactor, BadArgumentsAreNamed)
{
  struct Case {
    std::string args, expected;
  };
  for (const Case &c : std::vector<Case>{
           {"cube 0.01 mass 1 position 0 0 0", "shape must be sphere or cylinder, got 'cube'"},
           {"sphere -0.01 mass 1 position 0 0 0", "radius must be > 0, got -0.01"},
           {"sphere 0.01 position 0 0 0", "'mass' is required"},
           {"sphere 0.01 mass 0 position 0 0 0", "mass must be > 0, got 0"},
           {"sphere 0.01 mass 1", "'position' is required"},
           {"sphere 0.01 mass 1 position 0 0", "keyword 'position' needs 3 values"},
           {"sphere 0.01 mass 1 position 0 0 0 axis y", "'axis' is for a cylinder"},
           {"cylinder 0.01 mass 1 position 0 0 0 axis w", "axis must be x, y or z, got 'w'"},
           {"sphere 0.01 mass 1 position 0 0 0 contact hertz", "contact law must be linear or indent"},
           {"sphere 0.01 mass 1 position 0 0 0 contact indent -5", "contact stiffness must be > 0"},
           {"sphere 0.01 mass 1 position 0 0 0 spin 3", "unknown keyword 'spin'"},
       }) {
    Instance lmp;
    const std::string message = lmp.error_of(block(c.args));
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.args << " -> " << message;
  }
}

// the impactor's state goes into restart files: the continued run is the uninterrupted one
TEST(FixPeriImpactor, RestartContinues)
{
  const std::string fix = fmt::format("sphere 0.003 mass 1.0e-3 position 0.005 0.005 {:.17g} "
                                      "velocity 0 0 -10", 4 * LC + 0.003 + 1e-6);
  char file[64];
  snprintf(file, sizeof(file), "peri_impactor_restart_%d.bin", world_size());
  double z_full, v_full;
  std::vector<double> x_full;
  {
    Instance lmp;
    lmp.commands(block(fix) + "run 300\n");
    lmp.command(std::string("write_restart ") + file);
    lmp.command("run 300");
    z_full = lmp.equal("f_ball[7]");
    v_full = lmp.equal("f_ball[10]");
    x_full = lmp.gather_by_position("x", 3);
  }
  Instance again;
  again.commands(std::string("read_restart ") + file + "\nfix 1 all nve\n"
                 "fix ball all peri/impactor " + fix + "\n"
                 "thermo_style custom step f_ball[7] f_ball[10]\nrun 300\n");
  EXPECT_EQ(again.equal("f_ball[7]"), z_full);
  EXPECT_EQ(again.equal("f_ball[10]"), v_full);
  EXPECT_EQ(max_abs_diff(again.gather_by_position("x", 3), x_full), 0.0);
  if (world_rank() == 0) remove(file);
}

// a cylinder across the block (axis y) pushes it along -z over the whole width: momentum is
// exchanged exactly and the contact force has no component along the axis
TEST(FixPeriImpactor, CylinderExchangesMomentum)
{
  const double mass = 2.0e-3, v0 = 8.0;
  Instance lmp;
  lmp.commands(block(fmt::format("cylinder 0.003 mass {} position 0.005 0 {:.17g} axis y "
                                 "velocity 0 0 -{}", mass, 4 * LC + 0.003 + 1e-6, v0)));
  double peak = 0.0;
  for (int k = 0; k < 10; k++) {
    lmp.command("run 100");
    peak = std::fmax(peak, lmp.equal("f_ball[4]"));
    EXPECT_EQ(lmp.equal("f_ball[2]"), 0.0);
    EXPECT_NEAR(z_momentum_change(lmp, mass, v0), 0.0, 1e-10 * mass * v0);
  }
  EXPECT_GT(peak, 10.0);
}

// the contact enters the stable time step with the stiffness of the linear law
TEST(FixPeriImpactor, EntersTheStableTimeStep)
{
  Instance lmp;
  lmp.commands(block("sphere 0.002 mass 0.1 position 0.005 0.005 0.05 velocity 0 0 -1"));
  auto *fix = dynamic_cast<LAMMPS_NS::FixPeriImpactor *>(
      lmp.lmp->modify->fix[lmp.lmp->modify->find_fix("ball")]);
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  ASSERT_NE(fix, nullptr);
  const double bulk = 74e9 / (3.0 * (1.0 - 0.4)), delta = 0.003015, vol = LC * LC * LC;
  const double k = 15.0 * 18.0 * bulk / (M_PI * pow(delta, 4)) * vol / delta;
  const double dt_contact = sqrt(2.0 * 2500.0 / k);
  const double dt_bonds = std::fmin(pair->stable_timestep_silling(), pair->stable_timestep_wave());
  EXPECT_NEAR(fix->stable_timestep(),
              1.0 / sqrt(1.0 / (dt_bonds * dt_bonds) + 1.0 / (dt_contact * dt_contact)),
              1e-9 * dt_bonds);
}
