/* PERI-VISCO tests: pair peri/lps-visco (Prony viscoelasticity, PVB) and laminated scenes. */

#include "peri_testing.h"

#include "domain.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_peri_lps_visco.h"
#include "peri_lps_kernel.h"
#include "update.h"

#include <cmath>
#include <cstdio>
#include <set>
#include <string>

using namespace PeriTesting;
using LAMMPS_NS::PeriVisco::RelaxationStep;
using LAMMPS_NS::PeriVisco::ramp_factor;

namespace {

const double LC = 1.0e-3;
const double HORIZON = 3.015e-3;
// a PVB-like material stiff enough to run at glass time steps: K, G of the paper's PVB x 100
const double K_PVB = 2.633e10, G_PVB = 5.302e8;

std::string visco_coeff(const std::string &prony, double s0t = 0.0)
{
  std::string c = fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} shear {} horizon "
                              "{} {}", K_PVB, G_PVB, HORIZON, prony);
  if (s0t > 0.0) c += fmt::format(" s0t {}", s0t);
  return c + "\n";
}

std::string elastic_coeff(double shear, double s0t = 0.0)
{
  std::string c = fmt::format("pair_style peri/lps-tc\npair_coeff * * bulk {} shear {} horizon {}",
                              K_PVB, shear, HORIZON);
  if (s0t > 0.0) c += fmt::format(" s0t {}", s0t);
  return c + "\n";
}

// a bar at rest for two steps, then both ends pulled apart
std::string pulled_bar(const std::string &pair_lines, double speed, double dt = 2.0e-8)
{
  return block_deck(16, 4, 4, LC) + pair_lines + fmt::format("timestep {}\n", dt) +
      "fix 1 all nve\n"
      "compute d all damage/atom\n"
      "compute p all pair " + std::string(pair_lines.find("visco") != std::string::npos ?
                                          "peri/lps-visco" : "peri/lps-tc") + "\n"
      "thermo_style custom step ke pe c_p[1] c_p[4]\n"
      "thermo 0\n"
      "run 2\n"
      "region left block INF 2 INF INF INF INF\n"
      "region right block 14 INF INF INF INF INF\n"
      "group left region left\n"
      "group right region right\n" +
      fmt::format("velocity left set -{} 0 0 units box\n", speed) +
      fmt::format("velocity right set {} 0 0 units box\n", speed);
}

}    // namespace

/* ---- the exponential update, alone ---------------------------------------------------------- */

// beta(x) = 1 - (1 - exp(-x)) / x in long double from its series or closed form
static long double ramp_reference(long double x)
{
  if (x < 2.0L) {
    long double term = x / 2.0L, sum = 0.0L;
    for (int n = 0; n < 60; n++) {
      sum += term;
      term *= -x / (n + 3);
    }
    return sum;
  }
  return (x - 1.0L + expl(-x)) / x;
}

TEST(RelaxationStep, RampFactorKeepsItsDigits)
{
  for (double x : {1e-14, 1e-10, 1e-6, 1e-3, 0.0999, 0.1001, 0.5, 1.0, 10.0, 1e3, 1e8, 1e15}) {
    const double ref = (double) ramp_reference(x);
    EXPECT_NEAR(ramp_factor(x), ref, 1e-14 * ref) << "x = " << x;
  }
}

// held deviatoric extension ed from eb = 0: eb(t) = ed (1 - exp(-t/tau)) exactly, so the bond
// force follows f0 [(1 - lambda) + lambda exp(-t/tau)] (Peridigm's twoPoint_SLS_Relaxation)
TEST(RelaxationStep, HeldExtensionRelaxesExactly)
{
  const double lambda = 0.5, tau = 2.0e-4, ed = 1.0e-3;
  for (double dt : {1.0e-9, 1.0e-6, 1.0e-4, 1.0e-2}) {
    RelaxationStep step;
    step.set(dt, tau);
    double eb = 0.0;
    for (int n = 1; n <= 200; n++) {
      eb = step.advance(ed, ed, eb);
      const double t = n * dt;
      const double f = (1.0 - lambda) * ed + lambda * (ed - eb);
      const double f_exact = ed * ((1.0 - lambda) + lambda * exp(-t / tau));
      ASSERT_NEAR(f, f_exact, 1e-6 * ed) << "dt " << dt << " step " << n;
    }
  }
}

// tau << dt: the dashpot is relaxed at once and stays bounded; tau >> dt: nothing relaxes
TEST(RelaxationStep, StableAtBothLimits)
{
  RelaxationStep fast, slow;
  fast.set(1.0e-6, 1.0e-18);
  slow.set(1.0e-6, 1.0e12);
  double eb_fast = 0.0, eb_slow = 0.0, ed = 0.0;
  for (int n = 1; n <= 1000; n++) {
    const double ed_new = 1.0e-3 * sin(0.01 * n);
    eb_fast = fast.advance(ed, ed_new, eb_fast);
    eb_slow = slow.advance(ed, ed_new, eb_slow);
    ed = ed_new;
    ASSERT_NEAR(eb_fast, ed, 1e-12 * 1e-3);
    ASSERT_LT(std::fabs(eb_slow), 1e-3 * 1e-6 * n);
  }
}

/* ---- the pair style ------------------------------------------------------------------------- */

// lambda = 0 is the elastic material, bit for bit, fracture included
TEST(PairPeriLPSVisco, LambdaZeroIsPeriLPSTC)
{
  Instance visco, elastic;
  visco.commands(pulled_bar(visco_coeff("lambda 0.0 tau 1.0e-7", 2.0e-3), 40.0) + "run 300\n");
  elastic.commands(pulled_bar(elastic_coeff(G_PVB, 2.0e-3), 40.0) + "run 300\n");
  EXPECT_EQ(max_abs_diff(visco.gather("x", 3), elastic.gather("x", 3)), 0.0);
  EXPECT_GT(visco.equal("c_p[1]"), 10.0);
}

// tau << dt behaves as the long-term material, tau >> dt as the instantaneous one
TEST(PairPeriLPSVisco, LimitsOfTheRelaxationTime)
{
  const double lambda = 0.6;
  struct Limit {
    double tau, shear;
  };
  for (const Limit &lim : {Limit{1.0e-16, (1.0 - lambda) * G_PVB}, Limit{1.0e6, G_PVB}}) {
    Instance visco, elastic;
    visco.commands(pulled_bar(visco_coeff(fmt::format("lambda {} tau {}", lambda, lim.tau)), 5.0) +
                   "run 300\n");
    elastic.commands(pulled_bar(elastic_coeff(lim.shear), 5.0) + "run 300\n");
    const auto x0 = elastic.gather("x0", 3);
    auto xv = visco.gather("x", 3), xe = elastic.gather("x", 3);
    double umax = 0.0;
    for (size_t i = 0; i < xe.size(); i++) umax = std::fmax(umax, std::fabs(xe[i] - x0[i]));
    EXPECT_LT(max_abs_diff(xv, xe), 1.0e-7 * umax) << "tau " << lim.tau;
  }
}

// Hold a uniaxial strain on a periodic block (no integrator): the stress relaxes from the
// instantaneous to the long-term modulus with the Prony series' own time history, and the
// strain energy lost is exactly the dissipated energy.
struct HeldStrain {
  std::vector<double> t, sigma, energy, dissipated;
};

static HeldStrain hold_uniaxial_strain(const std::string &prony, double dt, int samples, int every)
{
  Instance lmp;
  lmp.commands(block_deck(8, 8, 8, LC, 1, "p p p") + "neighbor 1.0e-4 bin\n" +
               fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} shear {} horizon "
                           "{} {}\n", K_PVB, G_PVB, HORIZON, prony) +
               fmt::format("timestep {}\n", dt) +
               "compute p all pair peri/lps-visco\n"
               "compute s all pressure NULL virial\n"
               "thermo_style custom step pe c_s[1] c_p[4]\n"
               "run 0\n"
               "change_box all x scale 1.0001 remap\n");
  HeldStrain h;
  for (int k = 0; k <= samples; k++) {
    lmp.command(fmt::format("run {}", k == 0 ? 0 : every));
    h.t.push_back(lmp.lmp->update->ntimestep * dt);
    h.sigma.push_back(-lmp.equal("c_s[1]"));
    h.energy.push_back(lmp.equal("pe"));
    h.dissipated.push_back(lmp.equal("c_p[4]"));
  }
  return h;
}

TEST(PairPeriLPSVisco, StressRelaxesWithThePronySeries)
{
  // two deviatoric terms
  const double g1 = 0.3, tau1 = 2.0e-7, g2 = 0.5, tau2 = 2.0e-6;
  auto h = hold_uniaxial_strain(fmt::format("prony {} {} prony {} {}", g1, tau1, g2, tau2),
                                2.0e-8, 40, 25);
  auto hinf = hold_uniaxial_strain(fmt::format("prony {} {} prony {} {}", g1, tau1, g2, tau2),
                                   1.0e-5, 1, 1000);    // long after both times
  const double s0 = h.sigma.front(), sinf = hinf.sigma.back();
  ASSERT_GT(s0, sinf * 1.01);
  for (size_t k = 0; k < h.t.size(); k++) {
    const double shape = (g1 * exp(-h.t[k] / tau1) + g2 * exp(-h.t[k] / tau2)) / (g1 + g2);
    EXPECT_NEAR((h.sigma[k] - sinf) / (s0 - sinf), shape, 1e-9) << "t = " << h.t[k];
    // strain energy + dissipated energy = the energy put in at t = 0
    EXPECT_NEAR(h.energy[k] + h.dissipated[k], h.energy[0], 1e-9 * h.energy[0]);
    if (k > 0) EXPECT_GE(h.dissipated[k], h.dissipated[k - 1]);
  }
  // instantaneous and long-term uniaxial-strain moduli K + 4/3 G(t), to the discretisation
  const double strain = 1.0e-4;
  EXPECT_NEAR(s0 / strain, K_PVB + 4.0 / 3.0 * G_PVB, 0.05 * (K_PVB + 4.0 / 3.0 * G_PVB));
  const double g_inf = G_PVB * (1.0 - g1 - g2);
  EXPECT_NEAR(sinf / strain, K_PVB + 4.0 / 3.0 * g_inf, 0.05 * (K_PVB + 4.0 / 3.0 * g_inf));
}

TEST(PairPeriLPSVisco, VolumetricPronyRelaxesThePressure)
{
  const double g = 0.4, tau = 5.0e-7;
  auto h = hold_uniaxial_strain(fmt::format("prony_bulk {} {}", g, tau), 2.0e-8, 20, 25);
  auto hinf = hold_uniaxial_strain(fmt::format("prony_bulk {} {}", g, tau), 1.0e-5, 1, 1000);
  const double s0 = h.sigma.front(), sinf = hinf.sigma.back();
  for (size_t k = 0; k < h.t.size(); k++) {
    EXPECT_NEAR((h.sigma[k] - sinf) / (s0 - sinf), exp(-h.t[k] / tau), 1e-9) << h.t[k];
    EXPECT_NEAR(h.energy[k] + h.dissipated[k], h.energy[0], 1e-9 * h.energy[0]);
  }
  const double strain = 1.0e-4;
  EXPECT_NEAR(sinf / strain, (1.0 - g) * K_PVB + 4.0 / 3.0 * G_PVB,
              0.05 * ((1.0 - g) * K_PVB + 4.0 / 3.0 * G_PVB));
}

// Where the dilatation is uniform, LAMMPS's peri/ves is right and ours equals it. A regular
// tetrahedron vibrating along one of its axes keeps all four particles equivalent (uniform
// dilatation) while its bonds carry deviatoric extension. (A periodic block cannot serve:
// LAMMPS's PERI_NEIGH computes the weighted volume without the minimum image convention, so
// peri/ves and peri/lps are wrong for bonds that cross a periodic boundary.)
TEST(PairPeriLPSVisco, EqualsPeriVesUnderUniformDilatation)
{
  const double lambda = 0.5, tau = 4.0e-7, dt = 1.0e-8, a = 1.0e-3;
  auto deck = [&](const std::string &pair) {
    std::string d = "units si\nboundary s s s\natom_style peri\natom_modify map array\n"
                    "lattice sc 1.0e-3\nregion box block -2 3 -2 3 -2 3\ncreate_box 1 box\n";
    const double corners[4][3] = {{0, 0, 0}, {1, 1, 0}, {1, 0, 1}, {0, 1, 1}};
    for (const auto &c : corners)
      d += fmt::format("create_atoms 1 single {} {} {} units box\n", a * c[0], a * c[1], a * c[2]);
    d += "set group all density 2500\nset group all volume 1.0e-9\n" + pair +
        fmt::format("timestep {}\n", dt) +
        "fix 1 all nve\n"
        "thermo 0\n"
        "run 1\n"
        "region low block INF INF INF INF INF 0.5 units lattice\n"
        "group low region low\n"
        "group high subtract all low\n"
        "velocity low set 0 0 -2.0 units box\n"
        "velocity high set 0 0 2.0 units box\n";
    return d;
  };
  Instance ours, ves;
  ours.commands(deck(fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} shear {} "
                                 "horizon 3.0e-3 lambda {} tau {}\n", K_PVB, G_PVB, lambda, tau)));
  ves.commands_lammps_peri(
      deck(fmt::format("pair_style peri/ves\npair_coeff * * {} {} 3.0e-3 1.0 0.0 {} {}\n",
                       K_PVB, G_PVB, lambda, tau)));
  // one run: LAMMPS's peri/ves advances its history once more at the setup of every run
  ours.command("run 1000");
  ves.command("run 1000");
  auto xo = ours.gather("x", 3), xv = ves.gather("x", 3), x0 = ours.gather("x0", 3);
  auto fo = ours.gather("f", 3), fv = ves.gather("f", 3);
  double moved = 0.0;
  for (size_t i = 0; i < xo.size(); i++) moved = std::fmax(moved, std::fabs(xo[i] - x0[i]));
  EXPECT_LT(max_abs_diff(xo, xv), 1.0e-9 * moved);
  EXPECT_LT(max_abs_diff(fo, fv), 1.0e-9 * max_abs(fv));

  // ours does not care how the steps are split into runs
  Instance split;
  split.commands(deck(fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} shear {} "
                                  "horizon 3.0e-3 lambda {} tau {}\n", K_PVB, G_PVB, lambda, tau)) +
                 "run 300\nrun 200\nrun 500\n");
  EXPECT_EQ(max_abs_diff(split.gather("x", 3), xo), 0.0);
  EXPECT_GT(moved, 1.0e-7);
}

// With a nonuniform dilatation (random displacements) our forces still sum to zero; LAMMPS's
// peri/ves, which uses particle i's dilatation for both ends of a bond, does not.
TEST(PairPeriLPSVisco, ConservesMomentumWhereLammpsPeriVesDoesNot)
{
  auto net_force = [](const std::string &pair) {
    Instance lmp;
    lmp.commands(block_deck(8, 6, 6, LC) + pair +
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "run 1\n"
                 "displace_atoms all random 2.0e-6 2.0e-6 2.0e-6 8123 units box\n"
                 "run 20\n");
    return relative_net_force(lmp);
  };
  const double ours = net_force(fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} "
                                            "shear {} horizon {} lambda 0.5 tau 1e-7\n", K_PVB,
                                            G_PVB, HORIZON));
  const double ves = net_force(fmt::format("pair_style peri/ves\npair_coeff * * {} {} {} 1.0 0.0 "
                                           "0.5 1e-7\n", K_PVB, G_PVB, HORIZON));
  EXPECT_LT(ours, 1.0e-11);
  EXPECT_GT(ves, 1.0e-6);
}

// A vibrating viscoelastic bar: kinetic + strain + dissipated energy is conserved to the
// accuracy of velocity Verlet, and the dissipated part is substantial and never decreases.
TEST(PairPeriLPSVisco, EnergyBalances)
{
  Instance lmp;
  lmp.commands(pulled_bar(visco_coeff("lambda 0.5 tau 2.0e-6"), 5.0, 1.0e-8) +
               "thermo_style custom step ke pe c_p[4]\n"
               "run 0\n");
  const EnergyBalance balance = expect_energy_balance(lmp, 20, 50, 2.0e-3);
  EXPECT_GT(balance.dissipated, 0.05 * balance.initial);
}

// family of the instance's pair style
LAMMPS_NS::FixPeriNeighVisco *family(Instance &lmp)
{
  auto *modify = lmp.lmp->modify;
  return dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(modify->fix[modify->find_fix("PERI_NEIGH_VISCO")]);
}

// One Prony term keeps the split history (a bond's back extension and each particle's back
// dilatation); the same material written as two equal terms of half the fraction keeps both
// halves of every bond, term by term. Same motion, damage and dissipated energy to round-off
// while bonds break, and the strain energy of both agrees
TEST(PairPeriLPSVisco, SplitHistoryEqualsBothHalves)
{
  auto run = [](const std::string &prony, int per_bond) {
    Instance lmp;
    lmp.commands(pulled_bar(visco_coeff(prony, 2.0e-3), 40.0) + "run 300\n");
    EXPECT_EQ(family(lmp)->history_values_per_bond(), per_bond) << prony;
    return std::make_tuple(lmp.gather("x", 3), lmp.gather("c_d", 1), lmp.equal("c_p[4]"),
                           lmp.equal("pe"), lmp.equal("c_p[1]"));
  };
  const auto split = run("prony 0.5 2.0e-7", 2);
  const auto halves = run("prony 0.25 2.0e-7 prony 0.25 2.0e-7", 2 * (1 + 2));
  EXPECT_GT(std::get<4>(split), 10.0) << "bonds should have broken";
  EXPECT_LT(max_abs_diff(std::get<0>(split), std::get<0>(halves)), 1.0e-12 * LC);
  EXPECT_EQ(max_abs_diff(std::get<1>(split), std::get<1>(halves)), 0.0);
  EXPECT_GT(std::get<2>(split), 0.0);
  EXPECT_NEAR(std::get<2>(split), std::get<2>(halves), 1.0e-10 * std::get<2>(halves));
  EXPECT_NEAR(std::get<3>(split), std::get<3>(halves), 1.0e-10 * std::fabs(std::get<3>(halves)));
}

// 'dissipation no' leaves out the tally of the dashpots' work and nothing else: the same
// motion bit for bit, no dissipated energy; the setting goes through a restart file
TEST(PairPeriLPSVisco, DissipationNoMovesTheSame)
{
  auto run = [](const std::string &keyword) {
    std::string deck = pulled_bar(visco_coeff("lambda 0.5 tau 2.0e-7", 2.0e-3), 40.0);
    deck.insert(deck.find('\n', deck.find("pair_style")), keyword);
    Instance lmp;
    lmp.commands(deck + "run 200\n");
    return std::make_pair(lmp.gather("x", 3), lmp.equal("c_p[4]"));
  };
  const auto tallied = run("");
  const auto untallied = run(" dissipation no");
  EXPECT_GT(tallied.second, 0.0);
  EXPECT_EQ(untallied.second, 0.0);
  EXPECT_EQ(max_abs_diff(tallied.first, untallied.first), 0.0);

  Instance lmp;
  std::string deck = pulled_bar(visco_coeff("lambda 0.5 tau 2.0e-7", 2.0e-3), 40.0);
  deck.insert(deck.find('\n', deck.find("pair_style")), " dissipation no");
  const std::string file = "peri_visco_dissipation_" + std::to_string(world_size()) + ".restart";
  lmp.commands(deck + "write_restart " + file + "\n");
  Instance restarted;
  restarted.commands("read_restart " + file + "\n"
                     "fix 1 all nve\n"
                     "compute p all pair peri/lps-visco\n"
                     "thermo_style custom step c_p[4]\n"
                     "run 100\n");
  EXPECT_EQ(restarted.equal("c_p[4]"), 0.0);
  std::remove(file.c_str());
}

// 'dissipation auto' (the default) tallies the dashpots' work in the runs with a compute pair:
// without one, 200 steps leave it at 0 (a compute defined after them reads 0, with a warning);
// 'dissipation yes' tallies it anyway, the same value as with the compute from the start. The
// motion is the same in all three
TEST(PairPeriLPSVisco, DissipationAutoTalliesWithAComputePair)
{
  auto run = [](const std::string &keyword, bool compute) {
    std::string deck = pulled_bar(visco_coeff("lambda 0.5 tau 2.0e-7", 2.0e-3), 40.0);
    deck.insert(deck.find('\n', deck.find("pair_style")), keyword);
    if (!compute) {
      const std::string line = "compute p all pair peri/lps-visco\n";
      deck.erase(deck.find(line), line.size());
      deck.replace(deck.find("thermo_style custom step ke pe c_p[1] c_p[4]"), 44,
                   "thermo_style custom step ke pe");
    }
    Instance lmp;
    lmp.commands(deck + "run 200\n");
    if (!compute)
      lmp.commands("compute p all pair peri/lps-visco\nthermo_style custom step c_p[4]\nrun 0\n");
    return std::make_pair(lmp.gather("x", 3), lmp.equal("c_p[4]"));
  };
  const auto with_compute = run("", true);
  const auto without = run("", false);
  const auto forced = run(" dissipation yes", false);
  EXPECT_GT(with_compute.second, 0.0);
  EXPECT_EQ(without.second, 0.0);
  EXPECT_EQ(forced.second, with_compute.second);
  EXPECT_EQ(max_abs_diff(with_compute.first, without.first), 0.0);
  EXPECT_EQ(max_abs_diff(with_compute.first, forced.first), 0.0);
}

// Two viscoelastic materials with different relaxation times cannot share a bond's back
// extension: both halves are kept; the pair kernel agrees with kernel generic (every bond
// from both ends) to round-off, across the bonded interface
TEST(PairPeriLPSVisco, DifferentRelaxationTimesKeepBothHalves)
{
  auto run = [](bool generic) {
    const std::string pair =
        fmt::format("pair_style peri/lps-visco\n"
                    "pair_coeff 1 1 bulk {0} shear {1} horizon {2} lambda 0.5 tau 2.0e-7 s0t 2.0e-3\n"
                    "pair_coeff 2 2 bulk {0} shear {1} horizon {2} lambda 0.3 tau 5.0e-7 s0t 2.0e-3\n"
                    "pair_coeff 1 2 bonded\n", K_PVB, G_PVB, HORIZON);
    std::string deck = pulled_bar(pair, 40.0);
    // two types: the right half of the bar is the second material
    deck.replace(deck.find("create_box 1"), 12, "create_box 2");
    deck.insert(deck.find("pair_style"), "region second block 8 INF INF INF INF INF\n"
                                         "set region second type 2\n");
    Instance lmp;
    lmp.commands(generic ? generic_kernel(deck) : deck);
    lmp.command("run 300");
    EXPECT_EQ(family(lmp)->history_values_per_bond(), 2 * (1 + 1));
    return std::make_tuple(lmp.gather("x", 3), lmp.gather("c_d", 1), lmp.equal("c_p[4]"));
  };
  const auto fast = run(false);
  const auto generic = run(true);
  EXPECT_LT(max_abs_diff(std::get<0>(fast), std::get<0>(generic)), 1.0e-12 * LC);
  EXPECT_EQ(max_abs_diff(std::get<1>(fast), std::get<1>(generic)), 0.0);
  EXPECT_GT(std::get<2>(fast), 0.0);
  EXPECT_NEAR(std::get<2>(fast), std::get<2>(generic), 1.0e-10 * std::get<2>(generic));
}

// the WLF shift scales every tau by a_T, nothing else
TEST(PairPeriLPSVisco, WLFShiftScalesRelaxationTimes)
{
  const double c1 = 17.44, c2 = 51.6, tref = 293.0, temp = 303.0;
  const double a_t = pow(10.0, -c1 * (temp - tref) / (c2 + temp - tref));
  Instance shifted, scaled;
  shifted.commands(pulled_bar(visco_coeff(fmt::format("prony 0.5 1e-6 prony 0.3 1e-5 wlf {} {} {} "
                                                      "{}", c1, c2, tref, temp)), 5.0) +
                   "run 200\n");
  scaled.commands(pulled_bar(visco_coeff(fmt::format("prony 0.5 {:.17g} prony 0.3 {:.17g}",
                                                     1e-6 * a_t, 1e-5 * a_t)), 5.0) +
                  "run 200\n");
  EXPECT_LT(max_abs_diff(shifted.gather("x", 3), scaled.gather("x", 3)), 1e-14 * LC);
}

// viscoelastic history on any number of ranks and through a restart: bit for bit with kernel
// generic, to round-off with the pair kernel (its sums follow the local order of the atoms)
TEST(PairPeriLPSVisco, HistoryIsRankCountIndependentAndRestarts)
{
  const std::string deck = pulled_bar(visco_coeff("prony 0.5 2e-7 prony 0.2 2e-6 prony_bulk 0.3 "
                                                  "1e-6", 1.5e-3), 30.0) +
      "neighbor 1.0e-4 bin\n"
      "neigh_modify every 1 delay 0 check yes\n"
      "velocity all set 100.0 0 0 sum yes units box\n"
      "run 150\n";
  for (const bool generic : {true, false}) {
    const std::string d = generic ? generic_kernel(deck) : deck;
    const double tolerance = generic ? 0.0 : 1.0e-12 * LC;
    char file[64];
    snprintf(file, sizeof(file), "peri_visco_restart_%d.bin", world_size());
    std::vector<double> x_world, x_restart;
    {
      Instance world;
      world.commands(d);
      world.command(std::string("write_restart ") + file);
      world.command("run 150");
      EXPECT_GT(world.equal("c_p[1]"), 10.0);
      x_world = world.gather_by_position("x", 3);
    }
    {
      Instance again;
      again.commands(std::string("read_restart ") + file + "\nfix 1 all nve\nrun 150\n");
      x_restart = again.gather_by_position("x", 3);
    }
    if (generic) EXPECT_EQ(max_abs_diff(x_restart, x_world), 0.0);
    else EXPECT_LT(max_abs_diff(x_restart, x_world), tolerance);

    on_serial_instance([&](Instance &serial) {
      serial.commands(d + "run 150\n");
      const double diff = max_abs_diff(serial.gather_by_position("x", 3), x_world);
      if (generic) EXPECT_EQ(diff, 0.0);
      else EXPECT_LT(diff, tolerance);
      remove(file);
    });
  }
}

// fix balance moves the cuts between the ranks during the run (every 20 steps, by a weight
// whose heavy end sweeps along the bar): atoms leave their rank with the history of their
// bonds, every rank rebuilds its pair lists, and the motion stays that of one rank without
// balancing (on 2 and 4 ranks; on one there is nothing to move). To round-off, with either
// kernel: LAMMPS's balancing itself moves positions by an ulp (a balance command on one rank
// does too, through the box's fractional coordinates)
TEST(PairPeriLPSVisco, HistoryFollowsAtomsThatLoadBalancingMoves)
{
  const std::string deck = pulled_bar(visco_coeff("prony 0.5 2e-7 prony_bulk 0.3 1e-6", 1.5e-3),
                                      30.0) +
      "neighbor 1.0e-4 bin\n"
      "neigh_modify every 1 delay 0 check yes\n";
  const std::string balancing =
      "variable heavy atom 1.0+8.0*(x>(0.002+4.0e-5*step))\n"
      "fix balance all balance 20 1.0 shift x 10 1.0 weight var heavy\n"
      "run 300\n";
  for (const bool generic : {true, false}) {
    std::vector<double> x_balanced;
    double cut_moved = 0.0;
    {
      Instance world;
      world.commands(generic ? generic_kernel(deck) : deck);
      const double *sub = world.lmp->domain->sublo;
      const double before[2] = {sub[0], world.lmp->domain->subhi[0]};
      world.commands(balancing);
      EXPECT_GT(world.equal("c_p[1]"), 10.0);
      x_balanced = world.gather_by_position("x", 3);
      // how far this rank's cuts went: the test means something only if they moved
      const double moved = std::fabs(sub[0] - before[0]) +
          std::fabs(world.lmp->domain->subhi[0] - before[1]);
      MPI_Allreduce(&moved, &cut_moved, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    }
    if (world_size() > 1) EXPECT_GT(cut_moved, 2.0 * LC);
    on_serial_instance([&](Instance &serial) {
      serial.commands((generic ? generic_kernel(deck) : deck) + "run 300\n");
      EXPECT_LT(max_abs_diff(serial.gather_by_position("x", 3), x_balanced), 1.0e-12 * LC);
    });
  }
}

/* ---- laminated scenes ----------------------------------------------------------------------- */

// the ends of a 16 lc long block pulled apart at 10 m/s each for 300 steps (of 1e-8 s): the
// glass breaks
static std::string pulled_apart()
{
  return "region left block INF 2 INF INF INF INF\n"
         "region right block 14 INF INF INF INF INF\n"
         "group left region left\n"
         "group right region right\n"
         "velocity left set -10 0 0 units box\n"
         "velocity right set 10 0 0 units box\n"
         "run 300\n";
}

// glass / PVB / glass layers of a block_deck of 3 types, 8 lattice spacings high: type 2 (the
// PVB, density 1000) from 2.5 to 5.5 lc, type 3 above
static std::string laminated_layers()
{
  return "region pvb block INF INF INF INF 2.5 5.5\n"
         "region top block INF INF INF INF 5.5 INF\n"
         "set region pvb type 2\n"
         "set region top type 3\n"
         "set type 2 density 1000\n";
}

// glass / PVB / glass in one pair style: no bonds across the glass-PVB interfaces (the paper's
// choice), the weighted volume counts only the bonds a material keeps, momentum is conserved,
// and an elastic-only scene carries no history at all
TEST(Laminated, OneStyleHoldsGlassAndPVB)
{
  Instance lmp;
  lmp.commands(block_deck(8, 4, 8, LC, 3) + laminated_layers() +
               "pair_style peri/lps-visco horizon 0.003015\n"
               "pair_coeff * * laminated-glass.materials glass pvb glass\n"
               "timestep 1.0e-8\n"
               "fix 1 all nve\n"
               "run 0\n");
  auto *fix = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
      lmp.lmp->modify->fix[lmp.lmp->modify->find_fix("PERI_NEIGH_VISCO")]);
  ASSERT_NE(fix, nullptr);
  // PVB's one Prony term: the split history, [e_old, eb] per bond
  EXPECT_EQ(fix->history_values_per_bond(), 2);
  auto *atom = lmp.lmp->atom;
  int interface_particles = 0;
  for (int i = 0; i < atom->nlocal; i++) {
    const bool pvb_i = atom->type[i] == 2;
    double m_ref = 0.0;
    int cross = 0;
    for (int jj = 0; jj < fix->bond_count(i); jj++) {
      const int j = atom->map(fix->bond_partner(i, jj));
      ASSERT_GE(j, 0);
      EXPECT_EQ(atom->type[j] == 2, pvb_i) << "bond across the glass/PVB interface";
      const double r0 = fix->bond_length0(i, jj);
      m_ref += r0 * atom->vfrac[j] *
          LAMMPS_NS::PeriVisco::partial_volume_factor(r0, 0.003015, 0.5e-3);
    }
    // glass carries no viscoelastic history, PVB does
    EXPECT_EQ(fix->has_bond_history(i), pvb_i);
    // particles next to the interface lost the bonds across it
    if (!pvb_i && std::fabs(atom->x0[i][2] - 2.0e-3) < 1e-9) interface_particles++;
    EXPECT_NEAR(fix->weighted_volume(i), m_ref, 1e-12 * m_ref);
    (void) cross;
  }
  if (world_size() == 1) EXPECT_EQ(interface_particles, 9 * 5);

  lmp.commands("displace_atoms all random 1.0e-8 1.0e-8 1.0e-8 77 units box\nrun 20\n");
  EXPECT_LT(relative_net_force(lmp), 1e-11);

  Instance glass;
  glass.commands(block_deck(4, 4, 4, LC) +
                 "pair_style peri/lps-tc horizon 0.003015\n"
                 "pair_coeff * * laminated-glass.materials glass\n"
                 "run 0\n");
  auto *gfix = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
      glass.lmp->modify->fix[glass.lmp->modify->find_fix("PERI_NEIGH_VISCO")]);
  ASSERT_NE(gfix, nullptr);
  EXPECT_EQ(gfix->history_values_per_bond(), 0);
}

// the glass / PVB / glass bar of laminated_layers() with bonds across the interfaces, pulled
// apart until the glass breaks: a run of expect_kernels_agree_for_volumes, its PVB's material
// from the file or from the pair_coeff line 'pvb'
static KernelRun laminated_pulled_apart(const std::string &kernel, const std::string &volumes,
                                        const std::string &style, const std::string &package,
                                        const std::string &pvb = std::string())
{
  Instance lmp;
  lmp.commands(package + block_deck(16, 4, 8, LC, 3) + laminated_layers() + volumes +
               "pair_style " + style + " horizon 0.003015 " + kernel + "\n"
               "pair_coeff * * laminated-glass.materials glass pvb glass\n" + pvb +
               "pair_coeff 1 2 bonded\n"
               "timestep 1.0e-8\n"
               "fix 1 all nve\n" +
               kernel_run_outputs(style) + pulled_apart());
  return kernel_run(lmp);
}

// The pair kernel (each bond once, both ends' forces and history) computes what the general
// loop computes (every bond from both ends), to round-off: a glass / PVB / glass bar pulled apart
// until the glass breaks, with bonds across the glass / PVB interface, breaks the same bonds;
// with particles of one volume (the pair list keeps one weight per bond) and with smaller PVB
// particles (both ends' weights)
TEST(Laminated, PairKernelEqualsGenericKernel)
{
  // the /omp style on 3 threads (shares of different sizes, bonds and contact across them,
  // the partners' dashpot sums beyond a thread's share); the dashpots' work per particle
  // from the dilatation pass's sums (fast) and per bond half (generic), the strain energy
  // from the dilatation pass's sums of the split and elastic bonds (fast) and per bond half
  expect_kernels_agree_for_volumes(
      [](const std::string &kernel, const std::string &volumes, const std::string &style,
         const std::string &package) {
        return laminated_pulled_apart(kernel, volumes, style, package);
      },
      LC);
}

// The same with the general Prony series in the PVB (two terms of other times: both halves of
// each PVB bond and of each glass / PVB bond keep their back extensions, [ed_old, eb_1, eb_2]),
// where the glass particles without such a bond take the quiet loop of the elastic force states
// on the steps that tally no energy, the others the general loop
TEST(Laminated, GeneralSeriesPairKernelEqualsGenericKernel)
{
  const std::string pvb = fmt::format(
      "pair_coeff 2 2 bulk {} shear {} prony 0.3 2.0e-7 prony 0.2 1.0e-6 density 1000\n", K_PVB,
      G_PVB);
  {
    Instance lmp;
    lmp.commands(block_deck(4, 4, 8, LC, 3) + laminated_layers() +
                 "pair_style peri/lps-visco horizon 0.003015\n"
                 "pair_coeff * * laminated-glass.materials glass pvb glass\n" + pvb +
                 "run 0\n");
    EXPECT_EQ(family(lmp)->history_values_per_bond(), 2 * (1 + 2));
  }
  expect_kernels_agree_for_volumes(
      [&pvb](const std::string &kernel, const std::string &volumes, const std::string &style,
             const std::string &package) {
        return laminated_pulled_apart(kernel, volumes, style, package, pvb);
      },
      LC);
}

// kernel lattice (PeriVisco::LatticeBonds: the pair list's elastic bonds in lattice order, the
// viscoelastic ones in the list, as a compute pair tallies their dashpots' work: else they come
// too, LatticeKernelTakesTheSplitHistory) computes what the pair kernel computes, to round-off
// (the sums in another order, the offsets' r0): the glass / PVB / glass bar pulled apart until
// the glass breaks, with one volume and with smaller PVB particles (both ends' weights), breaks
// the same bonds. Its thermo steps tally pe/atom (the whole list), the others not (the lattice)
TEST(Laminated, LatticeKernelEqualsPairKernel)
{
  char smaller[128];
  snprintf(smaller, sizeof(smaller), "set type 2 volume %.17g\n", 0.8 * LC * LC * LC);
  for (const std::string volumes : {std::string(), std::string(smaller)}) {
    SCOPED_TRACE(volumes.empty() ? "one volume" : "smaller type-2 particles");
    const KernelRun fast = laminated_pulled_apart("", volumes, "peri/lps-visco", "");
    expect_runs_agree(fast,
                      laminated_pulled_apart("kernel lattice", volumes, "peri/lps-visco", ""),
                      LC);
  }
  // a scene of one viscoelastic material of one Prony term has no elastic bond: the lattice
  // takes its bonds with their split history folded into the extensions, to round-off
  // (LatticeKernelTakesTheSplitHistory)
  auto stretched = [](const std::string &kernel) {
    Instance lmp;
    lmp.commands(block_deck(8, 4, 4, LC) + "pair_style peri/lps-visco horizon 0.003015 " +
                 kernel + "\npair_coeff * * laminated-glass.materials mitchell\n"
                 "set group all density 2200\n"
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "velocity all ramp vx -2.0 2.0 x 0 8 units lattice\n"
                 "run 100\n");
    auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
    EXPECT_EQ(pair && pair->lattice_takes_history(), kernel == "kernel lattice");
    return lmp.gather_by_position("x", 3);
  };
  const std::vector<double> x_fast = stretched(""), x_lattice = stretched("kernel lattice");
  EXPECT_GT(max_abs_diff(x_fast, x_lattice), 0.0) << "the lattice should take the bonds";
  EXPECT_LT(max_abs_diff(x_fast, x_lattice), 1.0e-12 * LC);
}

// kernel lattice takes the bonds with the split history (one deviatoric Prony term) in lattice
// order with their eb and e - fold eb: folded into the extensions where every such bond has the
// same G_1 / G at both ends (the PVB of glass / PVB / glass without bonds across the
// interfaces), with eb in the force state where not (with glass / PVB bonds). Each gives the
// pair kernel's run to round-off: the glass breaks while every step tallies the global energy
// (folded: from the force states, with the history bonds' eb part; not folded: from the
// dilatation pass's sums, with their d = e - eb) and the pressure (their virial); then the steps
// of a dump of pe/atom take the pair list, whose copy of the history is brought up to date from
// the lattice's before them, and the lattice's from it after them. The lane-by-lane loops give
// the AVX-512 loops' bits, a restart continues the run, and one rank gives what several do
TEST(Laminated, LatticeKernelTakesTheSplitHistory)
{
  for (const std::string interface : {std::string(), std::string("pair_coeff 1 2 bonded\n")}) {
    SCOPED_TRACE(interface.empty() ? "folded (no glass / PVB bonds)" : "glass / PVB bonds");
    const std::string deck = block_deck(16, 4, 8, LC, 3) + laminated_layers() +
        "pair_style peri/lps-visco horizon 0.003015 ";
    // (no per-atom compute while the fix vector follows variables: LAMMPS 4 Jul 2026 then has
    // every compute tallied on every step)
    const std::string tallied =
        "\npair_coeff * * laminated-glass.materials glass pvb glass\n" + interface +
        "timestep 1.0e-8\n"
        "neighbor 1.0e-4 bin\n"
        "neigh_modify every 1 delay 0 check yes\n"
        "fix 1 all nve\n"
        "variable pe equal pe\n"
        "variable press equal press\n"
        "fix e all vector 1 v_pe v_press\n"
        "thermo_style custom step pe press\n"
        "thermo 50\n" +
        pulled_apart();
    const std::string per_atom = "compute d all damage/atom\n"
                                 "compute pea all pe/atom\n"
                                 "dump pea all custom 10 /dev/null id c_pea\n"
                                 "run 100\n";
    struct Run {
      std::vector<double> x, damage, pe, press;
      long copies[2];
    };
    auto run = [&](const std::string &kernel, const std::string &restart = std::string()) {
      Instance lmp;
      lmp.commands(deck + kernel + tallied);
      Run r;
      for (int k = 1; k <= 300; k += 13) {
        r.pe.push_back(lmp.equal(fmt::format("f_e[{}][1]", k)));
        r.press.push_back(lmp.equal(fmt::format("f_e[{}][2]", k)));
      }
      lmp.command("unfix e");
      if (!restart.empty()) lmp.command("write_restart " + restart);
      lmp.commands(per_atom);
      r.x = lmp.gather_by_position("x", 3);
      r.damage = lmp.gather_by_position("c_d", 1);
      auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
      EXPECT_EQ(pair && pair->lattice_takes_history(), kernel == "kernel lattice");
      for (int k = 0; k < 2; k++) {
        r.copies[k] = pair ? (long) pair->lattice_history_copies[k] : -1;
        MPI_Allreduce(MPI_IN_PLACE, &r.copies[k], 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
      }
      return r;
    };
    const Run fast = run(""), lattice = run("kernel lattice");
    double damage = 0.0;
    for (double d : fast.damage) damage += d;
    EXPECT_GT(damage, 1.0) << "the glass should have broken";
    // every process copied the history both ways, on the dump's steps (and at the lists'
    // builds)
    EXPECT_GE(lattice.copies[0], 10);
    EXPECT_GE(lattice.copies[1], 10);
    EXPECT_GT(max_abs_diff(fast.x, lattice.x), 0.0) << "the lattice should take the bonds";
    EXPECT_LT(max_abs_diff(fast.x, lattice.x), 1.0e-12 * LC);
    EXPECT_EQ(max_abs_diff(fast.damage, lattice.damage), 0.0);
    ASSERT_GT(max_abs(fast.pe), 0.0);
    EXPECT_LT(max_abs_diff(fast.pe, lattice.pe), 1.0e-10 * max_abs(fast.pe));
    EXPECT_LT(max_abs_diff(fast.press, lattice.press), 1.0e-9 * max_abs(fast.press));

    LAMMPS_NS::PeriVisco::LatticeBonds::lanes_only = true;
    const Run lanes = run("kernel lattice");
    LAMMPS_NS::PeriVisco::LatticeBonds::lanes_only = false;
    EXPECT_EQ(max_abs_diff(lanes.x, lattice.x), 0.0);
    EXPECT_EQ(max_abs_diff(lanes.pe, lattice.pe), 0.0);
    EXPECT_EQ(max_abs_diff(lanes.press, lattice.press), 0.0);

    // the passes write the lists' per-step values before they read them (a rebuild leaves them
    // unwritten, PeriVisco::StepValues): NaN in all of them at every rebuild changes no bit, in
    // the lattice's runs (whose pair list takes the dump's steps) and the pair lists' alone
    LAMMPS_NS::PairPeriLPSVisco::poison_step_values = true;
    const Run poisoned_fast = run(""), poisoned_lattice = run("kernel lattice"),
              poisoned_generic = run("kernel generic");
    LAMMPS_NS::PairPeriLPSVisco::poison_step_values = false;
    const Run generic = run("kernel generic");
    EXPECT_EQ(max_abs_diff(poisoned_fast.x, fast.x), 0.0);
    EXPECT_EQ(max_abs_diff(poisoned_fast.pe, fast.pe), 0.0);
    EXPECT_EQ(max_abs_diff(poisoned_lattice.x, lattice.x), 0.0);
    EXPECT_EQ(max_abs_diff(poisoned_lattice.pe, lattice.pe), 0.0);
    EXPECT_EQ(max_abs_diff(poisoned_generic.x, generic.x), 0.0);
    EXPECT_EQ(max_abs_diff(poisoned_generic.press, generic.press), 0.0);

    // the restart file carries the lattice's history (through the family's copies)
    const std::string file =
        "peri_visco_lattice_history_" + std::to_string(world_size()) + ".restart";
    const Run written = run("kernel lattice", file);
    Instance again;
    again.commands("read_restart " + file + "\nfix 1 all nve\n" + per_atom);
    EXPECT_LT(max_abs_diff(again.gather_by_position("x", 3), written.x), 1.0e-12 * LC);

    on_serial_instance([&](Instance &serial) {
      serial.commands(deck + "kernel lattice" + tallied + per_atom);
      EXPECT_LT(max_abs_diff(serial.gather_by_position("x", 3), lattice.x), 1.0e-12 * LC);
      remove(file.c_str());
    });
  }
}

// Where kernel lattice takes every bond (the split history too, lists_idle), the bonds that
// break cost the lists' loops nothing, and the lists are not built again for them (only for an
// exchange or a sort): LAMMPS's cylinder of bench/ under its indenter, one Prony term, 700
// steps, whose crushed glass broke 1/32 of the listed bonds between reneighbourings 6 times.
// The run is the one that rebuilds to round-off (a build copies the history through the
// family's e_old = (e - fold eb) + fold eb, whose rounding the fracture amplifies), with the
// same damage
TEST(Laminated, LatticeStepsKeepTheListsThroughBrokenBonds)
{
  auto run = [](bool keep, long &builds, double &damage) {
    LAMMPS_NS::PairPeriLPSVisco::idle_lists_keep_broken_bonds = keep;
    Instance lmp(MPI_COMM_WORLD);
    lmp.commands(indented_cylinder_deck("pair_style peri/lps-visco kernel lattice\n"
                                        "pair_coeff * * bulk 14.9e9 shear 14.9e9 horizon "
                                        "0.0015001 s0t 0.0005 lambda 0.5 tau 0.001\n") +
                 "compute d all damage/atom\n"
                 "compute dsum all reduce sum c_d\n"
                 "thermo_style custom step c_dsum\n"
                 "thermo 0\n"
                 "run 700 pre no post no\n");
    LAMMPS_NS::PairPeriLPSVisco::idle_lists_keep_broken_bonds = true;
    auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
    builds = pair ? (long) pair->bond_list_builds : -1;
    damage = lmp.equal("c_dsum");
    EXPECT_TRUE(pair && pair->lattice_takes_history());
    return lmp.gather_by_position("x", 3);
  };
  long kept = 0, rebuilt = 0;
  double damage_kept = 0.0, damage_rebuilt = 0.0;
  const std::vector<double> x_kept = run(true, kept, damage_kept),
                            x_rebuilt = run(false, rebuilt, damage_rebuilt);
  // the premises: bonds broke, and on one rank the run that rebuilds for them did (on several
  // the exchanges of particles between them rebuild the lists every 30 steps or so); then one
  // rank's run builds them at the setup alone (no exchange; the sort is every 1000 steps)
  EXPECT_GT(damage_rebuilt, 100.0);
  if (world_size() == 1) {
    EXPECT_GE(rebuilt, kept + 3);
    EXPECT_EQ(kept, 1);
  }
  EXPECT_LT(max_abs_diff(x_kept, x_rebuilt), 1.0e-6 * 0.0005);
  EXPECT_NEAR(damage_kept, damage_rebuilt, 1.0e-9 * damage_rebuilt);
}

// The same where every step tallies the global energy and pressure (thermo 1), bonds breaking
// in tension: elastic glass alone (peri/lps-tc: every bond in lattice order; the energy from the
// force states, the lattice's sums A sum w r0 e + b sum w e^2, and its bonds' virial) and the
// laminated bar (the energy from the dilatation pass's sums, to which the lattice adds its
// bonds'); and the lattice's loops lane by lane (a processor without AVX-512) give the AVX-512
// loops' bits
TEST(Laminated, LatticeKernelTalliesEqualPairKernel)
{
  // the scene's deck before the pair style's keywords, and after them
  struct Scene {
    const char *name;
    std::string deck, coeff;
  };
  const Scene scenes[] = {
      {"glass (the energy from the force states)",
       block_deck(16, 4, 8, LC) + "pair_style peri/lps-tc horizon 0.003015 ",
       "pair_coeff * * laminated-glass.materials glass\n"},
      {"laminated (the energy from the dilatation pass's sums)",
       block_deck(16, 4, 8, LC, 3) + laminated_layers() +
           "pair_style peri/lps-visco horizon 0.003015 ",
       "pair_coeff * * laminated-glass.materials glass pvb glass\npair_coeff 1 2 bonded\n"}};
  auto run = [](const Scene &scene, const std::string &kernel, std::vector<double> &pe,
                std::vector<double> &press) {
    Instance lmp;
    lmp.commands(scene.deck + kernel + "\n" + scene.coeff +
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n"
                 "variable pe equal pe\n"
                 "variable press equal press\n"
                 "fix e all vector 1 v_pe v_press\n"
                 "thermo_style custom step pe press\n"
                 "thermo 1\n" + pulled_apart());
    pe.clear();
    press.clear();
    for (int k = 1; k <= 300; k += 23) {
      pe.push_back(lmp.equal(fmt::format("f_e[{}][1]", k)));
      press.push_back(lmp.equal(fmt::format("f_e[{}][2]", k)));
    }
    return KernelRun{lmp.gather_by_position("x", 3), lmp.gather_by_position("c_d", 1), {}, 0.0,
                     lmp.equal("pe"), lmp.equal("press")};
  };
  for (const Scene &scene : scenes) {
    SCOPED_TRACE(scene.name);
    std::vector<double> pe_fast, press_fast, pe_lattice, press_lattice;
    const KernelRun fast = run(scene, "", pe_fast, press_fast);
    const KernelRun lattice = run(scene, "kernel lattice", pe_lattice, press_lattice);
    double damage = 0.0;
    for (double d : fast.damage) damage += d;
    EXPECT_GT(damage, 1.0) << "the glass should have broken";
    EXPECT_LT(max_abs_diff(fast.x, lattice.x), 1.0e-12 * LC);
    EXPECT_EQ(max_abs_diff(fast.damage, lattice.damage), 0.0);
    ASSERT_GT(max_abs(pe_fast), 0.0);
    EXPECT_LT(max_abs_diff(pe_fast, pe_lattice), 1.0e-10 * max_abs(pe_fast));
    EXPECT_LT(max_abs_diff(press_fast, press_lattice), 1.0e-9 * max_abs(press_fast));

    // the lane-by-lane loops of a processor without AVX-512 give the vector loops' bits
    LAMMPS_NS::PeriVisco::LatticeBonds::lanes_only = true;
    std::vector<double> pe_lanes, press_lanes;
    const KernelRun lanes = run(scene, "kernel lattice", pe_lanes, press_lanes);
    LAMMPS_NS::PeriVisco::LatticeBonds::lanes_only = false;
    EXPECT_EQ(max_abs_diff(lanes.x, lattice.x), 0.0);
    EXPECT_EQ(max_abs_diff(pe_lanes, pe_lattice), 0.0);
    EXPECT_EQ(max_abs_diff(press_lanes, press_lattice), 0.0);
  }
}

// A step that tallies the global energy alone (thermo pe, no pe/atom, no tally compute): for
// elastic glass (peri/lps-tc) and a viscoelastic material whose history folds into the
// extensions from the bond loop's force states and the family terms
// (PeriVisco::bond_energy_from_force, folded_bond_energy_from_force), else the pair list's
// deviatoric energy from the dilatation pass's sums (deviatoric_energy), against kernel
// generic's per-bond sum, averaged over every step of a run that breaks bonds (the steps that
// break some among them), for the glass, the laminated block (the split history with its eb:
// glass and PVB differ in G_1 / G), one viscoelastic material (the history folded into the
// extensions), also with a volumetric Prony term, with one and two volumes
TEST(Laminated, GlobalEnergyEqualsGenericKernel)
{
  struct Scene {
    const char *name, *style, *coeff, *layers;
  };
  const Scene scenes[] = {
      {"glass", "peri/lps-tc", "pair_coeff * * laminated-glass.materials glass glass glass\n", ""},
      {"laminated", "peri/lps-visco",
       "pair_coeff * * laminated-glass.materials glass pvb glass\npair_coeff 1 2 bonded\n", "l"},
      {"one viscoelastic material", "peri/lps-visco",
       "pair_coeff * * laminated-glass.materials mitchell mitchell mitchell\nset group all density 2200\n",
       ""},
      {"one viscoelastic material with a volumetric term", "peri/lps-visco",
       "pair_coeff * * bulk 14.9e9 shear 14.9e9 lambda 0.5 tau 1.0e-7 prony_bulk 0.3 2.0e-7 "
       "s0t 1.0e-3 density 2200\nset group all density 2200\n",
       ""}};
  auto run = [](const Scene &scene, const std::string &kernel, const std::string &volumes) {
    Instance lmp;
    lmp.commands(block_deck(16, 4, 8, LC, 3) + (scene.layers[0] ? laminated_layers() : "") +
                 volumes + "pair_style " + scene.style + " horizon 0.003015 " + kernel + "\n" +
                 scene.coeff +
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n"
                 "variable pe equal pe\n"
                 "fix pe all ave/time 1 300 300 v_pe\n"
                 "thermo_style custom step pe\n"
                 "thermo 50\n" +
                 pulled_apart());
    return std::make_pair(lmp.equal("f_pe"), lmp.gather_by_position("c_d", 1));
  };
  for (const Scene &scene : scenes)
    for (const std::string &volumes :
         {std::string(), fmt::format("set type 2 volume {:.17g}\n", 0.8 * LC * LC * LC)}) {
      SCOPED_TRACE(std::string(scene.name) + (volumes.empty() ? ", one volume" : ", two"));
      const auto fast = run(scene, "", volumes);
      const auto generic = run(scene, "kernel generic", volumes);
      EXPECT_GT(std::fabs(fast.first), 0.0);
      EXPECT_NEAR(fast.first, generic.first, 1.0e-10 * std::fabs(generic.first));
      EXPECT_EQ(max_abs_diff(fast.second, generic.second), 0.0);
    }
}

// The /omp style on 3 threads on steps that tally the global energy and virial (thermo pe and
// press, no per-atom tally: LAMMPS 4 Jul 2026 asks for them on every step of a run with a fix
// that follows a variable): each thread sums its share (its contact pairs' ev_tally sums, its
// bonds' energy from the force states or per bond, the virial from the forces it leaves, on its
// own particles and on those beyond its share), against one thread, averaged over every step of
// a run that breaks bonds. The tallies move nothing: the threads' run with them moves as the
// threads' run without them, bit for bit. For the glass and one viscoelastic material (the
// history folded into the extensions: the energy from the force states), the general series
// (energy per bond), and the laminated block with the split history unfolded (its energy from
// the dilatation pass's sums, a thread's beyond its share in rows of its own)
TEST(Laminated, GlobalTalliesOnThreadsEqualOneThread)
{
  struct Scene {
    const char *name, *style, *coeff;
    bool layers;
  };
  const Scene scenes[] = {
      {"glass", "peri/lps-tc", "pair_coeff * * laminated-glass.materials glass glass glass\n",
       false},
      {"one viscoelastic material with a volumetric term", "peri/lps-visco",
       "pair_coeff * * bulk 14.9e9 shear 14.9e9 lambda 0.5 tau 1.0e-7 prony_bulk 0.3 2.0e-7 "
       "s0t 1.0e-3 density 2200\nset group all density 2200\n",
       false},
      {"the general series", "peri/lps-visco",
       "pair_coeff * * laminated-glass.materials glass pvb glass\npair_coeff 1 2 bonded\n"
       "pair_coeff 2 2 bulk 263.33e6 shear 5.302e6 prony 0.3 2.0e-7 prony 0.2 1.0e-6 "
       "density 1000\n", true},
      {"laminated", "peri/lps-visco",
       "pair_coeff * * laminated-glass.materials glass pvb glass\npair_coeff 1 2 bonded\n", true}};
  // tallied: pe and press on every step, and the virial's pressure alone
  auto run = [](const Scene &scene, int threads, bool tallied) {
    const std::string style = std::string(scene.style) + (threads > 1 ? "/omp" : "");
    Instance lmp;
    lmp.commands((threads > 1 ? fmt::format("package omp {}\n", threads) : std::string()) +
                 block_deck(16, 4, 8, LC, 3) + (scene.layers ? laminated_layers() : "") +
                 "pair_style " + style + " horizon 0.003015\n" + scene.coeff +
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n" +
                 (tallied ? "compute virial all pressure NULL virial\n"
                            "variable pe equal pe\nvariable virial equal c_virial\n"
                            "fix ave all ave/time 1 300 300 v_pe v_virial\n"
                            "thermo_style custom step pe press\nthermo 50\n"
                          : "thermo 0\n") +
                 pulled_apart());
    return std::make_tuple(lmp.gather_by_position("x", 3), lmp.gather_by_position("c_d", 1),
                           tallied ? lmp.equal("f_ave[1]") : 0.0,
                           tallied ? lmp.equal("f_ave[2]") : 0.0);
  };
  for (const Scene &scene : scenes) {
    SCOPED_TRACE(scene.name);
    const auto one = run(scene, 1, true);
    const auto threads = run(scene, 3, true);
    const auto quiet = run(scene, 3, false);
    double damage = 0.0;
    for (double d : std::get<1>(one)) damage += d;
    EXPECT_GT(damage, 1.0) << "the glass should have broken";
    EXPECT_GT(std::fabs(std::get<2>(one)), 0.0);
    EXPECT_NEAR(std::get<2>(threads), std::get<2>(one), 1.0e-10 * std::fabs(std::get<2>(one)));
    EXPECT_NEAR(std::get<3>(threads), std::get<3>(one), 1.0e-9 * std::fabs(std::get<3>(one)));
    EXPECT_LT(max_abs_diff(std::get<0>(threads), std::get<0>(one)), 1.0e-12 * LC);
    EXPECT_EQ(max_abs_diff(std::get<1>(threads), std::get<1>(one)), 0.0);
    EXPECT_EQ(max_abs_diff(std::get<0>(threads), std::get<0>(quiet)), 0.0);
  }
}

// The bond lists are rebuilt only when a local index changes; sorting the atoms every few
// steps moves every index and forces the rebuilds (with the viscoelastic history carried
// through them) that an unsorted serial run skips: both must move the same
TEST(Laminated, BondListsFollowSortedAtoms)
{
  auto run = [](const std::string &sort) {
    Instance lmp;
    lmp.commands(block_deck(16, 4, 8, LC, 3) + "atom_modify sort " + sort + "\n" +
                 laminated_layers() +
                 "pair_style peri/lps-visco horizon 0.003015\n"
                 "pair_coeff * * laminated-glass.materials glass pvb glass\n"
                 "pair_coeff 1 2 bonded\n"
                 "neighbor 0.000005 bin\nneigh_modify every 1 delay 0 check yes\n"
                 "timestep 1.0e-8\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n"
                 "compute e all pair peri/lps-visco\n"
                 "thermo_style custom step c_e[4]\n"
                 "thermo 300\n" +
                 pulled_apart());
    return std::make_tuple(lmp.gather_by_position("x", 3), lmp.gather_by_position("c_d", 1),
                           lmp.equal("c_e[4]"),
                           (double) lmp.lmp->neighbor->ncalls);
  };
  const auto kept = run("0 0.0");
  const auto sorted = run("5 0.0");
  EXPECT_GT(std::get<3>(kept), 3.0) << "the neighbor lists should have been rebuilt";
  EXPECT_LT(max_abs_diff(std::get<0>(kept), std::get<0>(sorted)), 1.0e-12 * LC);
  EXPECT_EQ(max_abs_diff(std::get<1>(kept), std::get<1>(sorted)), 0.0);
  // the energy the dashpots dissipated: the history went through the rebuilds
  EXPECT_GT(std::get<2>(kept), 0.0);
  EXPECT_NEAR(std::get<2>(kept), std::get<2>(sorted), 1.0e-9 * std::get<2>(kept));
}

// Bonds are pairs: if j is in i's family, i is in j's. A horizon of exactly 3 lattice spacings
// puts many partners at exactly the horizon, where the rounding of x_i - x_j (and of periodic
// images) could include a bond from one side only; the family must still be symmetric
TEST(Family, BondsAreSymmetricAtTheHorizon)
{
  for (const std::string boundary : {"s s s", "s p s", "p s s", "p p s"}) {
    Instance lmp;
    lmp.commands("units si\nboundary " + boundary + "\natom_style peri\natom_modify map array\n"
                 "lattice sc 1.5e-3 origin 0.5 0.5 0.5\n"
                 "region box block 0 20 0 7 0 2\ncreate_box 1 box\ncreate_atoms 1 box\n"
                 "set group all density 2200\nset group all volume 3.375e-9\n"
                 "pair_style peri/lps-visco horizon 4.5e-3\n"
                 "pair_coeff * * bulk 14.9e9 shear 14.9e9 density 2200\n"
                 "run 0\n");
    if (world_size() > 1) continue;
    auto *fix = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
        lmp.lmp->modify->fix[lmp.lmp->modify->find_fix("PERI_NEIGH_VISCO")]);
    ASSERT_NE(fix, nullptr);
    auto *atom = lmp.lmp->atom;
    std::set<std::pair<LAMMPS_NS::tagint, LAMMPS_NS::tagint>> bonds;
    for (int i = 0; i < atom->nlocal; i++)
      for (int jj = 0; jj < fix->bond_count(i); jj++)
        bonds.insert({atom->tag[i], fix->bond_partner(i, jj)});
    int one_sided = 0;
    for (const auto &b : bonds)
      if (!bonds.count({b.second, b.first})) one_sided++;
    EXPECT_EQ(one_sided, 0) << boundary << ": " << bonds.size() << " bonds";
  }
}
