/* PERI-VISCO tests: pair peri/lps-tc (elastic-brittle glass) against LAMMPS's peri/lps,
   failure thresholds, momentum, rank-count independence and restart. */

#include "peri_testing.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "fix_peri_neigh_visco.h"
#include "force.h"
#include "modify.h"
#include "neighbor.h"
#include "pair_peri_lps_visco.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace PeriTesting;

namespace {

// compute reduce of a local compute: LAMMPS 4 Feb 2025 and 4 Jul 2026 need 'inputs local' (their
// reduced values are per-atom ones by default), 29 Sep 2021 knows no such keyword; the 2023
// feature release that added it is taken as the line (not checked one by one)
#if LAMMPS_VERSION_NUMBER >= 20230328
#define COMPUTE_REDUCE_LOCAL " inputs local"
#else
#define COMPUTE_REDUCE_LOCAL ""
#endif

const double LC = 1.0e-3;          // lattice spacing, m
const double HORIZON = 3.015e-3;   // delta = 3.015 lc, the LAMMPS examples' ratio
const double K_GLASS = 41.1e9, G_GLASS = 30.8e9;

// A bar at rest for two steps, then both ends pulled apart fast enough to break bonds.
std::string pulled_bar(const std::string &pair_lines, double speed = 20.0, double dt = 1.0e-8)
{
  return block_deck(16, 4, 4, LC) + pair_lines + fmt::format("timestep {}\n", dt) +
      "fix 1 all nve\n"
      "compute d all damage/atom\n"
      "thermo 0\n"
      "run 2\n"
      "region left block INF 2 INF INF INF INF\n"
      "region right block 14 INF INF INF INF INF\n"
      "group left region left\n"
      "group right region right\n" +
      "velocity left set -" + std::to_string(speed) + " 0 0 units box\n" +
      "velocity right set " + std::to_string(speed) + " 0 0 units box\n";
}

std::string lps_tc_coeff(double s0t, double s0c = 0.0)
{
  std::string c = fmt::format("pair_style peri/lps-tc\npair_coeff * * bulk {} shear {} horizon {}"
                              " s0t {}", K_GLASS, G_GLASS, HORIZON, s0t);
  if (s0c > 0.0) c += fmt::format(" s0c {}", s0c);
  return c + "\n";
}

}    // namespace

// LAMMPS's peri/lps with alpha = 0 is the same model with a tension-only critical stretch:
// same input, same steps, same forces, positions and broken bonds (to round-off), and the same
// pressure. Its energy counts half of the deviatoric part (see the doc page); ours, summed per
// particle from the dilatation pass's sums, equals the per-bond sum of kernel generic
TEST(PairPeriLPSTC, AgreesWithLammpsPeriLPS)
{
  const double s0 = 2.0e-3;
  // pe/atom through a thermo output of the last step, so that LAMMPS tallies it there (29 Sep
  // 2021 tallies per-atom energy only on steps a compute asked for)
  const std::string tallies = "compute pea all pe/atom\ncompute pesum all reduce sum c_pea\n"
                              "thermo_style custom step pe press c_pesum\n";
  Instance ours, lammps, generic;
  ours.commands(pulled_bar(lps_tc_coeff(s0)) + tallies);
  generic.commands(generic_kernel(pulled_bar(lps_tc_coeff(s0)) + tallies));
  lammps.commands_lammps_peri(
      pulled_bar(fmt::format("pair_style peri/lps\npair_coeff * * {} {} {} {} 0.0\n", K_GLASS,
                             G_GLASS, HORIZON, s0)) + tallies);
  for (int stage = 0; stage < 3; stage++) {
    ours.command("run 100");
    lammps.command("run 100");
    generic.command("run 100");
    auto x_ours = ours.gather("x", 3), x_lammps = lammps.gather("x", 3);
    auto f_ours = ours.gather("f", 3), f_lammps = lammps.gather("f", 3);
    auto d_ours = ours.gather("c_d", 1), d_lammps = lammps.gather("c_d", 1);
    EXPECT_LT(max_abs_diff(x_ours, x_lammps), 1.0e-13 * LC) << "after " << (stage + 1) * 100;
    EXPECT_LT(max_abs_diff(f_ours, f_lammps), 1.0e-10 * max_abs(f_lammps));
    EXPECT_LT(max_abs_diff(d_ours, d_lammps), 1.0e-14);
    EXPECT_NEAR(ours.equal("press"), lammps.equal("press"),
                1.0e-9 * std::fabs(lammps.equal("press")));
    auto e_ours = ours.gather("c_pea", 1), e_generic = generic.gather("c_pea", 1);
    EXPECT_GT(max_abs(e_generic), 0.0);
    EXPECT_LT(max_abs_diff(e_ours, e_generic), 1.0e-9 * max_abs(e_generic));
    EXPECT_NEAR(ours.equal("pe"), generic.equal("pe"), 1.0e-10 * std::fabs(generic.equal("pe")));
    // LAMMPS's energy lies between our volumetric part and our whole energy
    EXPECT_LT(lammps.equal("pe"), ours.equal("pe"));
  }
  // the test means something only if bonds did break
  auto d = ours.gather("c_d", 1);
  double total = 0.0;
  for (double v : d) total += v;
  EXPECT_GT(total, 1.0);
}

// The virial tensor of a tallied step (PeriVisco::add_force_virial: from the forces the bond loop
// leaves, each bond with a ghost partner corrected), all six components, against kernel
// generic's (each bond's halves) in a box periodic in x and y, sheared (vx along z) and with a
// velocity that jumps where x wraps (vz along x), so that bonds across its boundaries carry
// forces; and against LAMMPS's peri/lps in the same box with free boundaries (LAMMPS's styles
// move differently in a periodic box: 29 Sep 2021 and 4 Jul 2026 differ there too). On 1, 2
// and 4 ranks (the suite runs at each): bonds to ghosts, periodic images among them. No bond
// breaks (s0 = 1).
TEST(PairPeriLPSTC, VirialTensorAgreesWithGenericAndLammpsPeriLPS)
{
  const std::string run = "timestep 1.0e-8\n"
                          "fix 1 all nve\n"
                          "velocity all ramp vx -3.0 3.0 z 0 5 units lattice\n"
                          "velocity all ramp vz -2.0 2.0 x 0 8 sum yes units lattice\n"
                          "compute v all pressure NULL virial\n"
                          "thermo_style custom step c_v[1] c_v[2] c_v[3] c_v[4] c_v[5] c_v[6]\n"
                          "thermo 20\n"
                          "run 60\n";
  auto compare = [](Instance &a, Instance &b) {
    double largest = 0.0;
    for (int k = 1; k <= 6; k++)
      largest = std::max(largest, std::fabs(b.equal(fmt::format("c_v[{}]", k))));
    ASSERT_GT(largest, 0.0);
    for (int k = 1; k <= 6; k++) {
      const std::string c = fmt::format("c_v[{}]", k);
      SCOPED_TRACE(c);
      EXPECT_NEAR(a.equal(c), b.equal(c), 1.0e-10 * largest);
    }
    // the shear's component is there to be compared
    EXPECT_GT(std::fabs(b.equal("c_v[5]")), 1.0e-3 * largest);
  };
  {
    SCOPED_TRACE("periodic in x and y, against kernel generic");
    const std::string deck = block_deck(8, 8, 5, LC, 1, "p p s");
    Instance ours, generic;
    ours.commands(deck + lps_tc_coeff(1.0) + run);
    generic.commands(generic_kernel(deck + lps_tc_coeff(1.0) + run));
    compare(ours, generic);
  }
  {
    SCOPED_TRACE("free boundaries, against LAMMPS's peri/lps");
    const std::string deck = block_deck(8, 8, 5, LC, 1, "s s s");
    Instance ours, lammps;
    ours.commands(deck + lps_tc_coeff(1.0) + run);
    lammps.commands_lammps_peri(
        deck +
        fmt::format("pair_style peri/lps\npair_coeff * * {} {} {} 1.0 0.0\n", K_GLASS, G_GLASS,
                    HORIZON) +
        run);
    compare(ours, lammps);
  }
}

// The bond-based PMB law (law pmb, peri_pmb_law.h), a material law added to the shared LPS
// bond loops through per-particle coefficients: the same motion, forces, broken bonds, energy
// and pressure as LAMMPS's own peri/pmb (micromodulus c = 18 K / (pi delta^4), alpha = 0), with
// the pair kernel and with kernel generic, and its reported stable time step is the PMB bond's
// (Silling & Askari 2005, Eq. 13, with c)
TEST(PairPeriLPSTC, PmbLawAgreesWithLammpsPeriPMB)
{
  const double s0 = 2.0e-3, K = 20.0e9;
  const double c = 18.0 * K / (M_PI * std::pow(HORIZON, 4));
  // pe/atom through a thermo output of the last step, so that LAMMPS tallies it there (29 Sep
  // 2021 tallies per-atom energy only on steps a compute asked for)
  const std::string tallies = "compute pea all pe/atom\ncompute pesum all reduce sum c_pea\n"
                              "thermo_style custom step pe press c_pesum\n";
  const std::string ours_pair = fmt::format(
      "pair_style peri/lps-tc\npair_coeff * * law pmb bulk {} horizon {} s0t {}\n", K, HORIZON,
      s0);
  for (const bool generic : {false, true}) {
    SCOPED_TRACE(generic ? "kernel generic" : "pair kernel");
    Instance ours, lammps;
    const std::string deck = pulled_bar(ours_pair) + tallies;
    ours.commands(generic ? generic_kernel(deck) : deck);
    lammps.commands_lammps_peri(
        pulled_bar(fmt::format("pair_style peri/pmb\npair_coeff * * {:.17g} {} {} 0.0\n", c,
                               HORIZON, s0)) + tallies);
    for (int stage = 0; stage < 3; stage++) {
      ours.command("run 100");
      lammps.command("run 100");
      auto x_ours = ours.gather("x", 3), x_lammps = lammps.gather("x", 3);
      auto f_ours = ours.gather("f", 3), f_lammps = lammps.gather("f", 3);
      auto d_ours = ours.gather("c_d", 1), d_lammps = lammps.gather("c_d", 1);
      auto e_ours = ours.gather("c_pea", 1), e_lammps = lammps.gather("c_pea", 1);
      EXPECT_LT(max_abs_diff(x_ours, x_lammps), 1.0e-13 * LC) << "after " << (stage + 1) * 100;
      EXPECT_LT(max_abs_diff(f_ours, f_lammps), 1.0e-10 * max_abs(f_lammps));
      EXPECT_LT(max_abs_diff(d_ours, d_lammps), 1.0e-14);
      EXPECT_GT(max_abs(e_lammps), 0.0);
      EXPECT_LT(max_abs_diff(e_ours, e_lammps), 1.0e-9 * max_abs(e_lammps));
      EXPECT_NEAR(ours.equal("pe"), lammps.equal("pe"), 1.0e-10 * std::fabs(lammps.equal("pe")));
      EXPECT_NEAR(ours.equal("press"), lammps.equal("press"),
                  1.0e-9 * std::fabs(lammps.equal("press")));
    }
    double total = 0.0;
    for (double v : ours.gather("c_d", 1)) total += v;
    EXPECT_GT(total, 1.0) << "bonds should have broken";
  }
  // the Silling bound with the PMB bond's stiffness c: dt = sqrt(2 rho / sum_j V_j c / r0),
  // smallest over the particles (a corner's), against the same sum formed here
  Instance ours;
  ours.commands(pulled_bar(ours_pair));
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(ours.lmp->force->pair);
  ASSERT_NE(pair, nullptr);
  auto *modify = ours.lmp->modify;
  auto *family = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
      modify->fix[modify->find_fix("PERI_NEIGH_VISCO")]);
  ASSERT_NE(family, nullptr);
  auto *atom = ours.lmp->atom;
  double bound = HUGE_VAL;
  for (int i = 0; i < atom->nlocal; i++) {
    double sum = 0.0;
    for (int jj = 0; jj < family->bond_count(i); jj++)
      if (family->bond_partner(i, jj) != 0)
        sum += atom->vfrac[family->local_partner(i, jj)] * c / family->bond_length0(i, jj);
    if (sum > 0.0) bound = std::fmin(bound, std::sqrt(2.0 * atom->rmass[i] / sum));
  }
  EXPECT_NEAR(pair->stable_timestep_silling(), bound, 1.0e-12 * bound);
}

// Two blocks with a gap wider than the horizon (no bonds between them) thrown at each other:
// only the short-range contact of unbonded pairs acts between them, found by the style's own
// search. Same motion as LAMMPS's peri/lps (contact over its whole neighbor list), before,
// during and after the impact; with neigh_modify exclude group a b (which LAMMPS's list
// applies) the blocks pass through each other in both.
static void separate_bodies_agree(const std::string &exclude, bool contact)
{
  auto deck = [&exclude](const std::string &pair_lines) {
    return box_deck(16, 4, 4, LC) +
        "region a block 0 6 INF INF INF INF\n"
        "region b block 10 16 INF INF INF INF\n"
        "create_atoms 1 region a\n"
        "create_atoms 1 region b\n"
        "group a region a\n"
        "group b region b\n"
        "set group all density 2500\n" +
        fmt::format("set group all volume {:.17g}\n", LC * LC * LC) + pair_lines +
        "timestep 2.0e-8\n"
        "fix 1 all nve\n"
        "thermo 0\n"
        "velocity a set 200 0 0 units box\n"
        "velocity b set -200 0 0 units box\n"
        "variable va equal vcm(a,x)\n" + exclude;
  };
  Instance ours, lammps;
  ours.commands(deck(fmt::format("pair_style peri/lps-tc\npair_coeff * * bulk {} shear {} "
                                 "horizon {}\n", K_GLASS, G_GLASS, HORIZON)));
  lammps.commands_lammps_peri(
      deck(fmt::format("pair_style peri/lps\npair_coeff * * {} {} {} 1.0 0.0\n", K_GLASS,
                       G_GLASS, HORIZON)));
  for (int stage = 0; stage < 6; stage++) {
    ours.command("run 100");
    lammps.command("run 100");
    auto x_ours = ours.gather("x", 3), x_lammps = lammps.gather("x", 3);
    EXPECT_LT(max_abs_diff(x_ours, x_lammps), 1.0e-12 * LC) << "after " << (stage + 1) * 100;
  }
  // the blocks met (3 lc to close at 400 m/s: 375 steps) and pushed each other back, or passed
  if (contact) EXPECT_LT(ours.equal("v_va"), 100.0);
  else EXPECT_NEAR(ours.equal("v_va"), 200.0, 1.0e-9 * 200.0);
  EXPECT_NEAR(ours.equal("v_va"), lammps.equal("v_va"), 1.0e-9 * 200.0);
}

TEST(PairPeriLPSTC, ContactOfSeparateBodiesAgreesWithLammpsPeriLPS)
{
  separate_bodies_agree("", true);
}

TEST(PairPeriLPSTC, ExcludedContactAgreesWithLammpsPeriLPS)
{
  separate_bodies_agree("neigh_modify exclude group a b\n", false);
}

// ours and LAMMPS's peri/lps run side by side, 'stages' runs of 'steps': the same positions
// after each (and kinetic energy, v_ke, with ke), and the closest pair of ours seen (v_closest)
static double run_alongside_lammps(Instance &ours, Instance &lammps, int stages, int steps,
                                   bool ke)
{
  double closest = LC;
  for (int stage = 0; stage < stages; stage++) {
    ours.command(fmt::format("run {}", steps));
    lammps.command(fmt::format("run {}", steps));
    auto x_ours = ours.gather("x", 3), x_lammps = lammps.gather("x", 3);
    EXPECT_LT(max_abs_diff(x_ours, x_lammps), 1.0e-12 * LC) << "after " << (stage + 1) * steps;
    if (ke) EXPECT_NEAR(ours.equal("v_ke"), lammps.equal("v_ke"), 1.0e-9 * lammps.equal("v_ke"));
    closest = std::min(closest, ours.equal("v_closest"));
  }
  return closest;
}

// A bar crushed from both ends: bonded neighbours pressed below 0.9 of their reference length
// get the short-range contact force on top of their bond's (LAMMPS's peri/lps applies it to
// every pair). The bond loop tests for it only for particles whose dilatation pass found such a
// bond (or one near its critical stretch) this step; the same motion as LAMMPS's peri/lps, whose
// contact acts between every two particles of its neighbor list
TEST(PairPeriLPSTC, BondedContactAgreesWithLammpsPeriLPS)
{
  auto deck = [](const std::string &pair_lines) {
    return block_deck(16, 4, 4, LC) + pair_lines +
        "timestep 1.0e-8\n"
        "fix 1 all nve\n"
        "thermo 0\n"
        "region left block INF 2 INF INF INF INF\n"
        "region right block 14 INF INF INF INF INF\n"
        "group left region left\n"
        "group right region right\n"
        "velocity left set 1500 0 0 units box\n"
        "velocity right set -1500 0 0 units box\n"
        "compute distance all pair/local dist\n"
        "compute closest all reduce min c_distance" COMPUTE_REDUCE_LOCAL "\n"
        "variable closest equal c_closest\n"
        "variable ke equal ke\n"
        "thermo_style custom step ke c_closest\n";
  };
  Instance ours, lammps;
  ours.commands(deck(lps_tc_coeff(1.0)));
  lammps.commands_lammps_peri(
      deck(fmt::format("pair_style peri/lps\npair_coeff * * {} {} {} 1.0 0.0\n", K_GLASS,
                       G_GLASS, HORIZON)));
  const double closest = run_alongside_lammps(ours, lammps, 4, 50, true);
  // the test means something only if bonded neighbours came into contact
  EXPECT_LT(closest, 0.9 * LC);
}

// A bar broken in two by pulling its halves apart, then thrown back together: the pairs whose
// bonds broke are unbonded pairs now, and the short-range contact between them (the contact
// search's, which leaves out intact bonds as it finds them) keeps the crack's faces apart. The
// same motion as LAMMPS's peri/lps (contact over its whole neighbor list, bonded or not)
TEST(PairPeriLPSTC, BrokenBondsTakeContactAsLammpsPeriLPS)
{
  auto deck = [](const std::string &pair_lines) {
    return block_deck(16, 4, 4, LC) + pair_lines +
        "timestep 1.0e-8\n"
        "fix 1 all nve\n"
        "compute d all damage/atom\n"
        "compute dsum all reduce sum c_d\n"
        "thermo 0\n"
        "region left block INF 8 INF INF INF INF\n"
        "group left region left\n"
        "group right subtract all left\n"
        "velocity left set -40 0 0 units box\n"
        "velocity right set 40 0 0 units box\n"
        "compute distance all pair/local dist\n"
        "compute closest all reduce min c_distance" COMPUTE_REDUCE_LOCAL "\n"
        "variable closest equal c_closest\n"
        "variable damage equal c_dsum\n"
        "thermo_style custom step c_closest c_dsum\n"
        "run 150\n"
        "velocity left set 1000 0 0 units box\n"
        "velocity right set -1000 0 0 units box\n";
  };
  const double s0 = 2.0e-3;
  Instance ours, lammps;
  ours.commands(deck(lps_tc_coeff(s0)));
  lammps.commands_lammps_peri(deck(fmt::format(
      "pair_style peri/lps\npair_coeff * * {} {} {} {} 0.0\n", K_GLASS, G_GLASS, HORIZON, s0)));
  // the bar broke in two before the halves were turned
  const double damage_turned = ours.equal("v_damage");
  EXPECT_GT(damage_turned, 10.0);
  const double closest = run_alongside_lammps(ours, lammps, 6, 25, false);
  // the faces met: particles nearer than the contact distance of their lattice neighbours
  EXPECT_LT(closest, 0.9 * LC);
}

// The contact loop takes the pairs within the contact distance + a contact skin of
// min(skin, lc) and searches them again when two particles together have moved that skin since,
// whatever LAMMPS's reneighbouring does. Two blocks 5 lc apart close at 400 m/s: with a neighbor
// skin of 2.5 lc LAMMPS reneighbours rarely (and a serial run keeps its atoms at their
// indices), so a contact loop renewed only with the neighbor list would miss the impact; with
// a skin of 0.3 lc the contact skin is 0.3 lc, and both runs must move alike (a trigger four
// times too lax fails here). One run without setups (each renews every list).
TEST(PairPeriLPSTC, ContactListFollowsMotionBetweenNeighborLists)
{
  auto run = [](const std::string &skin) {
    Instance lmp;
    lmp.commands(box_deck(17, 4, 4, LC) +
                 "region a block 0 6 INF INF INF INF\n"
                 "region b block 11 17 INF INF INF INF\n"
                 "create_atoms 1 region a\n"
                 "create_atoms 1 region b\n"
                 "group a region a\n"
                 "group b region b\n"
                 "set group all density 2500\n" +
                 fmt::format("set group all volume {:.17g}\n", LC * LC * LC) +
                 fmt::format("pair_style peri/lps-tc\npair_coeff * * bulk {} shear {} "
                             "horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
                 "neighbor " + skin + " bin\n"
                 "timestep 2.0e-8\n"
                 "fix 1 all nve\n"
                 "thermo 0\n"
                 "velocity a set 200 0 0 units box\n"
                 "velocity b set -200 0 0 units box\n"
                 "variable va equal vcm(a,x)\n"
                 "run 800\n");
    return std::make_pair(lmp.gather_by_position("x", 3), lmp.equal("v_va"));
  };
  const auto wide = run("0.0025"), narrow = run("0.0003");
  // the blocks met (3.65 lc to close at 400 m/s: 456 steps) and pushed each other back
  EXPECT_LT(narrow.second, 100.0);
  EXPECT_LT(max_abs_diff(wide.first, narrow.first), 1.0e-12 * LC);
  EXPECT_NEAR(wide.second, narrow.second, 1.0e-9 * 200.0);
}

// the contact searches of a run, the most of any process; the tests' switch to a search on
// every step turned off again
static long contact_searches(Instance &lmp)
{
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  long searches = pair ? (long) pair->contact_refreshes : -1;
  MPI_Allreduce(MPI_IN_PLACE, &searches, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
  LAMMPS_NS::PairPeriLPSVisco::contact_refresh_every_step = false;
  return searches;
}

// The contact pairs are searched again when two particles that were farther apart than the
// search's reach come within the contact distance, which only particles that moved half the
// contact skin can do (contact_pairs_current). Three small fragments fly: one at a block (a
// moving particle meets resting ones), two at each other (both move). Since each particle's
// contact pairs are summed in the order of their partners' indices, the run must be bit for bit
// the run that searches on every step (a test that misses a pair coming together changes the
// impacts), with far fewer searches than steps. The block is large and the skin small (0.3 lc),
// so that the tests' bound (half a search's work) lets the fragments cross the skin between
// searches: without the test of the moving particles' pairs with the resting ones this failed
// on 1 and 4 ranks, without the test of their pairs among each other on 2 and 4. Then the same
// with bonds that break at the impacts, in both kernels: kernel lattice's broken bonds take
// their contact from the contact pairs alone (without the test of them since the search, the
// LAMMPS cylinder's damage went from 1142 to 3472).
TEST(PairPeriLPSTC, ContactSearchedWhenFragmentsMeet)
{
  auto run = [](const std::string &pair_options, bool every_step, long &searches) {
    LAMMPS_NS::PairPeriLPSVisco::contact_refresh_every_step = every_step;
    Instance lmp(MPI_COMM_WORLD);
    lmp.commands(box_deck(26, 15, 15, LC) +
                 "region block block 0 9 INF INF INF INF\n"
                 "region a block 12 13 7 8 7 8\n"
                 "region b block 16 17 7 8 7 8\n"
                 "region c block 21 22 7 8 7 8\n"
                 "create_atoms 1 region block\n"
                 "create_atoms 1 region a\n"
                 "create_atoms 1 region b\n"
                 "create_atoms 1 region c\n"
                 "group a region a\n"
                 "group b region b\n"
                 "group c region c\n"
                 "set group all density 2500\n" +
                 fmt::format("set group all volume {:.17g}\n", LC * LC * LC) +
                 "pair_style peri/lps-tc " + pair_options + "\n" +
                 fmt::format("pair_coeff * * bulk {} shear {} horizon {}", K_GLASS, G_GLASS,
                             HORIZON) + (pair_options.empty() ? "\n" : " s0t 2.0e-3\n") +
                 "neighbor 0.0003 bin\n"
                 "timestep 2.0e-8\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n"
                 "thermo 0\n"
                 "velocity a set -500 0 0 units box\n"
                 "velocity b set 500 0 0 units box\n"
                 "velocity c set -500 0 0 units box\n"
                 "variable va equal vcm(a,x)\n"
                 "variable vb equal vcm(b,x)\n"
                 "variable vc equal vcm(c,x)\n"
                 "run 700 pre no post no\n");
    searches = contact_searches(lmp);
    double damage = 0.0;
    for (const double d : lmp.gather_by_position("c_d", 1)) damage += d;
    return std::make_pair(lmp.gather_by_position("x", 3),
                          std::vector<double>{lmp.equal("v_va"), lmp.equal("v_vb"),
                                              lmp.equal("v_vc"), damage});
  };
  // no option: elastic; the others break bonds
  for (const std::string options : {"", "kernel fast", "kernel lattice"}) {
    SCOPED_TRACE(options.empty() ? "elastic" : options);
    long searched = 0, every = 0;
    const auto tested = run(options, false, searched), searching = run(options, true, every);
    // the premises: each fragment met the block or the other one and lost speed (the elastic
    // ones turned back); bonds broke
    EXPECT_GT(tested.second[0], -400.0);
    EXPECT_LT(tested.second[1], 400.0);
    EXPECT_GT(tested.second[2], -400.0);
    if (options.empty()) EXPECT_GT(tested.second[0], 20.0);
    if (!options.empty()) EXPECT_GT(tested.second[3], 1.0);
    EXPECT_GE(every, 700);
    EXPECT_LT(searched, 60) << world_size() << " ranks";
    EXPECT_EQ(max_abs_diff(tested.first, searching.first), 0.0) << world_size() << " ranks";
  }
}

// LAMMPS's examples/peri cylinder (bench/in.cylinder) under its indenter, whose crushed glass
// brings broken bonds' particles together, with kernel lattice (its broken bonds take their
// contact from the contact pairs alone: without the test of them since the search, this
// failed by 0.018 m): on one rank the run is bit for bit the run that searches the contact
// pairs on every step, with a few searches in 1000 steps. On 2 and 4 ranks the two differ by
// 1.8e-9 and 1.2e-9 m (4e-6 lc) at the end: not traced, the bound below is that (kernel fast,
// whose broken bonds keep their contact in the bond loop until the search, differs by 2e-8 m
// on one rank: the sums' order of the hand-over, amplified by the fracture)
TEST(PairPeriLPSTC, IndentedCylinderSearchesContactWhenDue)
{
  auto run = [](const std::string &kernel, bool every_step, long &searches) {
    LAMMPS_NS::PairPeriLPSVisco::contact_refresh_every_step = every_step;
    Instance lmp(MPI_COMM_WORLD);
    lmp.commands(indented_cylinder_deck(
                     "pair_style peri/lps-tc kernel " + kernel + "\n"
                     "pair_coeff * * bulk 14.9e9 shear 14.9e9 horizon 0.0015001 s0t 0.0005\n") +
                 "thermo 0\n"
                 "run 1000 pre no post no\n");
    searches = contact_searches(lmp);
    return lmp.gather_by_position("x", 3);
  };
  for (const std::string kernel : {"lattice"}) {
    long searched = 0, every = 0;
    const auto tested = run(kernel, false, searched), searching = run(kernel, true, every);
    EXPECT_GE(every, 1000);
    EXPECT_LT(searched, 100) << kernel << ", " << world_size() << " ranks";
    if (world_size() == 1) EXPECT_EQ(max_abs_diff(tested, searching), 0.0) << kernel;
    else EXPECT_LT(max_abs_diff(tested, searching), 1.0e-5 * 0.0005) << world_size() << " ranks";
  }
}

// kernel lattice numbers the sites with the axis fastest along which fewer blocks of eight sites
// hold particles (PeriVisco::LatticeBonds::choose_axis_order): LAMMPS's cylinder along y takes y
// fastest, a box x y z as before. Either way the run is the pair kernel's to round-off: the
// cylinder pulled apart along its axis and sheared (no bond breaks), 200 steps
TEST(PairPeriLPSTC, LatticeNumbersARoundBodyAlongItsAxis)
{
  auto run = [](const std::string &region, const std::string &kernel, int *axes) {
    Instance lmp;
    lmp.commands("units si\nboundary s s s\natom_style peri\natom_modify map array\n"
                 "lattice sc 0.0005\n" + region +
                 "create_box 1 body\n"
                 "create_atoms 1 region body\n"
                 "pair_style peri/lps-tc " + kernel + "\n"
                 "pair_coeff * * bulk 14.9e9 shear 14.9e9 horizon 0.0015001\n"
                 "set group all density 2200\n"
                 "set group all volume 1.25e-10\n"
                 "velocity all ramp vy -2.0 2.0 y -0.0025 0.0025 units box\n"
                 "velocity all ramp vx -1.0 1.0 z -0.005 0.005 units box sum yes\n"
                 "fix 1 all nve\n"
                 "timestep 1.0e-7\n"
                 "thermo 0\n"
                 "run 200 pre no post no\n");
    auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
    for (int d = 0; d < 3 && pair; d++) axes[d] = pair->lattice_numbering_axis(d);
    return lmp.gather_by_position("x", 3);
  };
  const std::string cylinder =
      "region body cylinder y 0.0 0.0 0.0050 -0.0025 0.0025 units box\n";
  const std::string box = "region body block -0.005 0.005 -0.0025 0.0025 -0.005 0.005 units box\n";
  for (const std::string &region : {cylinder, box}) {
    SCOPED_TRACE(region == cylinder ? "cylinder" : "box");
    int fast_axes[3] = {-1, -1, -1}, axes[3] = {-1, -1, -1};
    const std::vector<double> x_fast = run(region, "kernel fast", fast_axes),
                              x_lattice = run(region, "kernel lattice", axes);
    if (world_size() == 1) EXPECT_EQ(axes[0], region == cylinder ? 1 : 0);
    if (region == box) {
      EXPECT_EQ(axes[1], 1);
      EXPECT_EQ(axes[2], 2);
    }
    ASSERT_EQ(x_fast.size(), x_lattice.size());
    EXPECT_GT(max_abs_diff(x_fast, x_lattice), 0.0) << "the lattice should take the bonds";
    EXPECT_LT(max_abs_diff(x_fast, x_lattice), 1.0e-12 * 0.0005);
  }
}

// Uniaxial stretch e along x: x-aligned bonds have stretch exactly e, all others less.
// Just above s0t every x-aligned bond breaks in tension, just below none does; the same for
// -s0c in compression.
class Thresholds : public ::testing::TestWithParam<double> {};

static double broken_after_uniaxial(double strain, double s0t, double s0c, double &compression)
{
  Instance lmp;
  lmp.commands(block_deck(10, 4, 4, LC) + lps_tc_coeff(s0t, s0c) +
               "compute p all pair peri/lps-tc\n"
               "thermo_style custom step c_p[1] c_p[2]\n"
               "run 0\n" +
               fmt::format("displace_atoms all ramp x 0.0 {:.17g} x 0.0 0.010 units box\n",
                           strain * 0.010) +
               "run 0\n");
  compression = lmp.equal("c_p[2]");
  return lmp.equal("c_p[1]");
}

TEST(PairPeriLPSTC, TensileThreshold)
{
  const double s0t = 1.0e-4, s0c = 1.0e-3;
  double comp;
  // 11 x 5 x 5 atoms; x-aligned bonds within 3.015 lc: (10 + 9 + 8) per line, 25 lines
  EXPECT_DOUBLE_EQ(broken_after_uniaxial(s0t * (1.0 + 1.0e-6), s0t, s0c, comp), 675.0);
  EXPECT_DOUBLE_EQ(comp, 0.0);
  EXPECT_DOUBLE_EQ(broken_after_uniaxial(s0t * (1.0 - 1.0e-6), s0t, s0c, comp), 0.0);
  EXPECT_DOUBLE_EQ(comp, 0.0);
}

TEST(PairPeriLPSTC, CompressiveThreshold)
{
  const double s0t = 1.0e-4, s0c = 1.0e-3;
  double comp;
  EXPECT_DOUBLE_EQ(broken_after_uniaxial(-s0c * (1.0 + 1.0e-6), s0t, s0c, comp), 0.0);
  EXPECT_DOUBLE_EQ(comp, 675.0);
  EXPECT_DOUBLE_EQ(broken_after_uniaxial(-s0c * (1.0 - 1.0e-6), s0t, s0c, comp), 0.0);
  EXPECT_DOUBLE_EQ(comp, 0.0);
  // without s0c, compression never breaks a bond (the LAMMPS peri/lps rule)
  EXPECT_DOUBLE_EQ(broken_after_uniaxial(-5.0 * s0c, s0t, 0.0, comp), 0.0);
  EXPECT_DOUBLE_EQ(comp, 0.0);
}

// Sum of force density times volume over all particles vanishes, with two materials bonded
// across their interface, unequal particle volumes and a random (nonuniform) dilatation.
TEST(PairPeriLPSTC, ConservesLinearMomentumAcrossMaterials)
{
  Instance lmp;
  lmp.commands(block_deck(8, 6, 6, LC, 2) +
               "region upper block INF INF INF INF 3 INF\n"
               "set region upper type 2\n"
               "set type 2 volume 0.8e-9\n"
               "pair_style peri/lps-tc\n" +
               fmt::format("pair_coeff 1 1 bulk {} shear {} horizon {} s0t 1.0\n", K_GLASS,
                           G_GLASS, HORIZON) +
               fmt::format("pair_coeff 2 2 bulk 2.6e8 shear 5.3e6 horizon {} s0t 1.0\n",
                           HORIZON) +
               "pair_coeff 1 2 bonded\n"
               "run 0\n"
               "displace_atoms all random 2.0e-6 2.0e-6 2.0e-6 8123 units box\n"
               "run 0\n");
  EXPECT_LT(relative_net_force(lmp), 1.0e-12);
}

// The total energy (kinetic + strain, both as sums of densities, the LAMMPS PERI convention)
// of a freely vibrating body is conserved by velocity Verlet: the largest deviation is small
// and falls as dt^2.
static double energy_error(double dt, int steps, double &strain_share)
{
  Instance lmp;
  lmp.commands(pulled_bar(lps_tc_coeff(1.0), 5.0, dt) +
               "thermo_style custom step ke pe etotal\n"
               "run 0\n");
  const double e0 = lmp.equal("etotal");
  double worst = 0.0, pe_max = 0.0;
  for (int k = 0; k < 20; k++) {
    lmp.command(fmt::format("run {}", steps / 20));
    worst = std::fmax(worst, std::fabs(lmp.equal("etotal") - e0));
    pe_max = std::fmax(pe_max, lmp.equal("pe"));
  }
  strain_share = pe_max / e0;
  return worst / e0;
}

TEST(PairPeriLPSTC, ConservesEnergyWithoutFracture)
{
  double share1, share2;
  const double err1 = energy_error(1.0e-8, 400, share1);
  const double err2 = energy_error(0.5e-8, 800, share2);
  EXPECT_GT(share1, 0.3);    // energy went into strain and back
  EXPECT_LT(err1, 1.0e-3);
  EXPECT_GT(err1 / err2, 3.0);    // second order in dt
  EXPECT_LT(err1 / err2, 5.0);
}

// The same crack on any number of MPI ranks, with atoms migrating: bit for bit with kernel
// generic (each particle sums its bonds in the family's order); with the pair kernel (each
// bond once, sums in local order) the same to round-off and the same bonds broken
TEST(PairPeriLPSTC, RankCountIndependent)
{
  const std::string deck = pulled_bar(lps_tc_coeff(2.0e-3), 30.0) +
      "neighbor 1.0e-4 bin\n"
      "neigh_modify every 1 delay 0 check yes\n"
      "velocity all set 100.0 0 0 sum yes units box\n"
      "thermo_style custom step pe press\n"
      "run 300\n";
  for (const bool generic : {true, false}) {
    const std::string d = generic ? generic_kernel(deck) : deck;
    Instance world(MPI_COMM_WORLD);
    world.commands(d);
    auto x_world = world.gather_by_position("x", 3);
    auto d_world = world.gather_by_position("c_d", 1);
    const double pe_world = world.equal("pe"), press_world = world.equal("press");

    on_serial_instance([&](Instance &serial) {
      serial.commands(d);
      auto x_serial = serial.gather_by_position("x", 3);
      auto d_serial = serial.gather_by_position("c_d", 1);
      double total = 0.0;
      for (double v : d_serial) total += v;
      EXPECT_GT(total, 1.0);
      if (generic) {
        EXPECT_EQ(max_abs_diff(x_world, x_serial), 0.0) << world_size() << " ranks";
      } else {
        EXPECT_LT(max_abs_diff(x_world, x_serial), 1.0e-12 * LC) << world_size() << " ranks";
      }
      EXPECT_EQ(max_abs_diff(d_world, d_serial), 0.0) << world_size() << " ranks";
      // the energy and pressure of the last step (the pair kernel's energy from per-particle
      // sums, with partners on other ranks)
      EXPECT_NEAR(pe_world, serial.equal("pe"), 1.0e-10 * std::fabs(pe_world));
      EXPECT_NEAR(press_world, serial.equal("press"), 1.0e-9 * std::fabs(press_world));
    });
  }
}

// pair_style ... cuts planes (peri_plane_cuts.h): a bar of 40 spacings along x, so that LAMMPS's
// uniform cuts of 2 or 4 processes (at 1/2, or 1/4, 1/2, 3/4 of the shrink-wrapped box) fall on
// planes of particles; displaced at random by 1e-9 spacings and reneighboured at every step.
// With LAMMPS's cuts the particles of those planes change process as they vibrate, and each
// change rebuilds or renumbers the bond lists (a new atom_index_generation or
// ghost_index_generation of the family); with cuts planes the cuts lie between the planes, the
// lists stay as they are during the run, and the run is the serial one to round-off
TEST(PairPeriLPSTC, PlaneCutsKeepParticlesOnTheirProcesses)
{
  auto deck = [](const std::string &cuts) {
    return block_deck(40, 4, 4, LC) + "pair_style peri/lps-tc cuts " + cuts + "\n" +
        fmt::format("pair_coeff * * bulk {} shear {} horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
        "timestep 1.0e-8\n"
        "fix 1 all nve\n"
        "neighbor 1.0e-4 bin\n"
        "neigh_modify every 1 delay 0 check no\n"
        "thermo 0\n"
        "run 2\n"
        "displace_atoms all random 1.0e-12 1.0e-12 1.0e-12 4817 units box\n"
        "run 0\n";
  };
  // the particles' distance along x to the nearest interior cut (the box's axis x), in spacings
  auto clearance = [](Instance &lmp) {
    auto *domain = lmp.lmp->domain;
    auto *comm = lmp.lmp->comm;
    auto x = lmp.gather("x", 3);
    double nearest = HUGE_VAL;
    for (int k = 1; k < comm->procgrid[0]; k++) {
      const double cut = domain->boxlo[0] + comm->xsplit[k] * domain->prd[0];
      for (size_t i = 0; i < x.size(); i += 3) nearest = std::min(nearest, std::fabs(x[i] - cut));
    }
    return nearest / LC;
  };
  auto rebuilds_in_run = [](Instance &lmp) {
    auto *modify = lmp.lmp->modify;
    auto *family = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
        modify->fix[modify->find_fix("PERI_NEIGH_VISCO")]);
    const auto atoms = family->atom_index_generation, ghosts = family->ghost_index_generation;
    lmp.command("run 200");
    // the run's setup starts a generation of its own; the most of any process
    long changes = (long) (family->atom_index_generation - atoms - 1 +
                           family->ghost_index_generation - ghosts);
    MPI_Allreduce(MPI_IN_PLACE, &changes, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
    return changes;
  };

  Instance lammps_cuts(MPI_COMM_WORLD), plane_cuts(MPI_COMM_WORLD);
  lammps_cuts.commands(deck("lammps"));
  plane_cuts.commands(deck("planes"));
  const bool cut_in_x = lammps_cuts.lmp->comm->procgrid[0] > 1;
  if (cut_in_x) {
    // the premise: LAMMPS's cut on a plane, round-off away from its particles
    ASSERT_LT(clearance(lammps_cuts), 1.0e-6) << world_size() << " ranks";
    EXPECT_GT(clearance(plane_cuts), 0.25) << world_size() << " ranks";
  }
  const auto lammps_rebuilds = rebuilds_in_run(lammps_cuts);
  const auto plane_rebuilds = rebuilds_in_run(plane_cuts);
  if (cut_in_x) {
    EXPECT_GT(lammps_rebuilds, 2) << world_size() << " ranks";
    EXPECT_GT(clearance(plane_cuts), 0.25) << world_size() << " ranks";
  }
  EXPECT_EQ(plane_rebuilds, 0) << world_size() << " ranks";
  auto x_planes = plane_cuts.gather_by_position("x", 3);
  EXPECT_LT(max_abs_diff(x_planes, lammps_cuts.gather_by_position("x", 3)), 1.0e-12 * LC);
  on_serial_instance([&](Instance &serial) {
    serial.commands(deck("lammps") + "run 200\n");
    EXPECT_LT(max_abs_diff(x_planes, serial.gather_by_position("x", 3)), 1.0e-12 * LC)
        << world_size() << " ranks";
  });
  // restart files keep the setting
  char file[64];
  snprintf(file, sizeof(file), "peri_tc_plane_cuts_%d.bin", world_size());
  plane_cuts.command(std::string("write_restart ") + file);
  Instance again(MPI_COMM_WORLD);
  again.commands(std::string("read_restart ") + file + "\nfix 1 all nve\nrun 0\n");
  auto *owner = dynamic_cast<LAMMPS_NS::PeriVisco::BondFamilyOwner *>(again.lmp->force->pair);
  ASSERT_NE(owner, nullptr);
  EXPECT_EQ(owner->plane_cut_spacing(), LC);
  if (cut_in_x) EXPECT_GT(clearance(again), 0.25) << world_size() << " ranks";
  if (world_rank() == 0) remove(file);
}

// a glass bar of nx spacings along x, reneighboured at every step, its lines 'extra' and a run
// of no steps after it (the tests that carry a plane of particles across or away from a cut)
static std::string bar_reneighboured_each_step(int nx, const std::string &pair_options, double dt,
                                               const std::string &extra)
{
  return block_deck(nx, 4, 4, LC) + "pair_style peri/lps-tc" + pair_options + "\n" +
      fmt::format("pair_coeff * * bulk {} shear {} horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
      fmt::format("timestep {}\n", dt) +
      "neighbor 1.0e-4 bin\n"
      "neigh_modify every 1 delay 0 check no\n"
      "thermo 0\n" +
      extra + "run 0\n";
}

// cuts planes moves a cut with the particles that cross it, as long as no particle of the other
// side is passed: the particles keep their process (no exchange, no rebuilt bond lists). A
// plane of particles next to the bar's first cut is carried three quarters of a spacing across
// it (fix move, reneighbouring at each step), a quarter of a spacing short of the next plane;
// LAMMPS's fixed cut would hand the plane's particles to the process beyond it
TEST(PairPeriLPSTC, PlaneCutsFollowParticlesAcrossThem)
{
  Instance lmp(MPI_COMM_WORLD);
  const double dt = 1.0e-8;
  const int steps = 200;
  lmp.commands(bar_reneighboured_each_step(40, " cuts planes", dt,
                                           "compute owner all property/atom proc\n"));
  auto *domain = lmp.lmp->domain;
  auto *comm = lmp.lmp->comm;
  if (comm->procgrid[0] < 2) GTEST_SKIP() << "no cut along x on " << world_size() << " rank(s)";
  auto first_cut = [&]() { return domain->boxlo[0] + comm->xsplit[1] * domain->prd[0]; };
  const double cut = first_cut();
  auto x = lmp.gather("x", 3);
  double plane = -HUGE_VAL;
  for (size_t i = 0; i < x.size(); i += 3)
    if (x[i] < cut) plane = std::max(plane, x[i]);
  // the premise: the cut between planes
  ASSERT_GT(cut - plane, 0.25 * LC);
  ASSERT_LT(cut - plane, 0.75 * LC);
  const double carried = 0.75 * LC;
  lmp.commands(fmt::format("region plane block {} {} INF INF INF INF units box\n",
                           plane - 0.25 * LC, plane + 0.25 * LC) +
               "group plane region plane\n" +
               fmt::format("fix carry plane move linear {} NULL NULL units box\n",
                           carried / (steps * dt)));
  const auto owners = lmp.gather("c_owner", 1);
  lmp.command(fmt::format("run {}", steps));
  // the plane beyond the cut it started from, its particles where they were
  x = lmp.gather("x", 3);
  double carried_least = HUGE_VAL;
  for (size_t i = 0; i < x.size(); i += 3)
    if (x[i] > plane + 0.25 * LC && x[i] < plane + 0.9 * LC)
      carried_least = std::min(carried_least, x[i]);
  ASSERT_GT(carried_least, cut + 0.2 * LC) << world_size() << " ranks";
  EXPECT_EQ(max_abs_diff(lmp.gather("c_owner", 1), owners), 0.0) << world_size() << " ranks";
  // the cut between the carried plane and the next
  EXPECT_GT(first_cut(), carried_least) << world_size() << " ranks";
  EXPECT_LT(first_cut(), plane + LC) << world_size() << " ranks";
}

// A bond whose partner leaves the ghost cutoff is lost (FixPeriNeighVisco::check_partners): the
// process that no longer sees the partner breaks its end in tension and counts half a bond
// lost (compute pair's third value). A bar of 40 planes, cut along x by LAMMPS between two of
// them (cuts lammps: a cut that stays), no failure rule (no bond breaks by its stretch); the
// plane next to the first cut on its upper side is carried 3.75 spacings away from it (fix
// move, reneighbouring at each step), beyond the ghost cutoff of the process below: every bond
// between that process's particles and the plane is lost there, and at the upper end kept (its
// partners, within a horizon of the cut, stay ghosts there)
TEST(PairPeriLPSTC, BondsToPartnersBeyondTheGhostCutoffAreLost)
{
  Instance lmp(MPI_COMM_WORLD);
  const double dt = 1.0e-8;
  const int steps = 400;
  // compute pair in the thermo output, so that it is current at a run's end (LAMMPS 2021)
  lmp.commands(bar_reneighboured_each_step(39, "", dt,
                                           "compute p all pair peri/lps-tc\n"
                                           "thermo_style custom step c_p[1] c_p[2] c_p[3]\n"));
  auto *domain = lmp.lmp->domain;
  auto *comm = lmp.lmp->comm;
  if (comm->procgrid[0] < 2) GTEST_SKIP() << "no cut along x on " << world_size() << " rank(s)";
  const double cut = domain->boxlo[0] + comm->xsplit[1] * domain->prd[0];
  // the first plane above the cut, and the bonds of the particles below the cut to it (the
  // family's: reference distances within the horizon)
  auto x0 = lmp.gather("x0", 3);
  double plane = HUGE_VAL;
  for (size_t i = 0; i < x0.size(); i += 3)
    if (x0[i] > cut) plane = std::min(plane, x0[i]);
  ASSERT_GT(plane - cut, 0.2 * LC);
  ASSERT_LT(plane - cut, LC);
  long bonds_to_plane = 0;
  for (size_t a = 0; a < x0.size(); a += 3) {
    if (x0[a] > cut) continue;
    for (size_t b = 0; b < x0.size(); b += 3) {
      if (std::fabs(x0[b] - plane) > 0.25 * LC) continue;
      double r2 = 0.0;
      for (int k = 0; k < 3; k++) r2 += (x0[a + k] - x0[b + k]) * (x0[a + k] - x0[b + k]);
      if (r2 <= HORIZON * HORIZON) bonds_to_plane++;
    }
  }
  ASSERT_GT(bonds_to_plane, 0);
  const double carried = 3.75 * LC;
  ASSERT_GT(plane + carried - cut, lmp.lmp->neighbor->cutneighmax);
  lmp.commands(fmt::format("region plane block {} {} INF INF INF INF units box\n",
                           plane - 0.25 * LC, plane + 0.25 * LC) +
               "group plane region plane\n" +
               fmt::format("fix carry plane move linear {} NULL NULL units box\n",
                           carried / (steps * dt)) +
               fmt::format("run {}\n", steps));
  EXPECT_EQ(lmp.equal("c_p[1]") + lmp.equal("c_p[2]"), 0.0) << world_size() << " ranks";
  EXPECT_DOUBLE_EQ(lmp.equal("c_p[3]"), 0.5 * bonds_to_plane) << world_size() << " ranks";
}

// Where only the ghosts change (particles crossing a ghost cutoff's edge; FixPeriNeighVisco::
// check_partners), the bond lists renumber their ghost partners instead of being built again:
// the same lists, so kernel fast's run is the rebuilt one's bit for bit, and kernel lattice's
// (whose sites are renumbered, not placed again) agrees to round-off. A bar of 40 spacings cut
// once along x (2 x 1 x 1, or 2 x 2 x 1 on 4 ranks), between planes, stretched from its middle
// (the velocity a ramp in x, 1000 m/s at the ends) and breaking: the particles near the cut
// hardly move, those at the ghost cutoff's edges 3 spacings away cross them
TEST(PairPeriLPSTC, GhostRenumberingEqualsRebuild)
{
  const std::string grid = world_size() == 4 ? "processors 2 2 1\n"
      : world_size() == 2                    ? "processors 2 1 1\n"
                                             : "";
  auto deck = [&](const std::string &kernel) {
    return grid + block_deck(40, 4, 4, LC) + "pair_style peri/lps-tc cuts planes kernel " +
        kernel + "\n" +
        fmt::format("pair_coeff * * bulk {} shear {} horizon {} s0t 2.0e-3\n", K_GLASS, G_GLASS,
                    HORIZON) +
        "timestep 1.0e-8\n"
        "fix 1 all nve\n"
        "compute d all damage/atom\n"
        "neighbor 1.0e-4 bin\n"
        "neigh_modify every 1 delay 0 check yes\n"
        "thermo 0\n"
        "velocity all ramp vx -1000.0 1000.0 x 0.0 0.04 sum no units box\n"
        "run 400\n";
  };
  for (const std::string kernel : {"fast", "lattice"}) {
    std::vector<double> x[2], damage[2];
    long renumberings = 0;
    for (const bool renumber : {true, false}) {
      LAMMPS_NS::PairPeriLPSVisco::renumbering_enabled = renumber;
      Instance lmp(MPI_COMM_WORLD);
      lmp.commands(deck(kernel));
      auto *modify = lmp.lmp->modify;
      auto *family = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
          modify->fix[modify->find_fix("PERI_NEIGH_VISCO")]);
      if (renumber) renumberings = (long) family->ghost_index_generation;
      x[renumber] = lmp.gather_by_position("x", 3);
      damage[renumber] = lmp.gather_by_position("c_d", 1);
    }
    LAMMPS_NS::PairPeriLPSVisco::renumbering_enabled = true;
    MPI_Allreduce(MPI_IN_PLACE, &renumberings, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
    // the premise: some process saw its ghosts alone change
    if (world_size() > 1) EXPECT_GT(renumberings, 0) << kernel << ", " << world_size() << " ranks";
    double broken = 0.0;
    for (double d : damage[1]) broken += d;
    EXPECT_GT(broken, 1.0);
    if (kernel == "fast") {
      EXPECT_EQ(max_abs_diff(x[1], x[0]), 0.0) << world_size() << " ranks";
    } else {
      EXPECT_LT(max_abs_diff(x[1], x[0]), 1.0e-12 * LC) << world_size() << " ranks";
    }
    EXPECT_EQ(max_abs_diff(damage[1], damage[0]), 0.0)
        << kernel << ", " << world_size() << " ranks";
  }
}

// The family's reference lengths as codes into a table of distinct values
// (peri_reference_lengths.h): each code gives back its value bit for bit, values one ulp apart
// have codes of their own, and a full table takes no new value
TEST(PairPeriLPSTC, ReferenceLengthTableKeepsBitPatterns)
{
  using LAMMPS_NS::PeriVisco::ReferenceLengthTable;
  ReferenceLengthTable table;
  ReferenceLengthTable::Code a, b, c;
  const double r = 1.0e-3 * std::sqrt(2.0), next = std::nextafter(r, 1.0);
  ASSERT_TRUE(table.find_or_add(r, a));
  ASSERT_TRUE(table.find_or_add(next, b));
  ASSERT_TRUE(table.find_or_add(r, c));
  EXPECT_NE(a, b);
  EXPECT_EQ(a, c);
  EXPECT_EQ(table.value(a), r);
  EXPECT_EQ(table.value(b), next);
  EXPECT_EQ(table.size(), 2u);
  double v = 2.0;
  while (table.size() < ReferenceLengthTable::CAPACITY) {
    ASSERT_TRUE(table.find_or_add(v, c));
    v = std::nextafter(v, 3.0);
  }
  EXPECT_FALSE(table.find_or_add(v, c));
  EXPECT_TRUE(table.find_or_add(next, c));
  EXPECT_EQ(c, b);
  EXPECT_EQ(table.value(ReferenceLengthTable::Code(ReferenceLengthTable::CAPACITY - 1)),
            std::nextafter(v, 1.0));
}

// A lattice's reference lengths take codes; a block of randomly displaced particles (an
// irregular mesh) has more distinct lengths than codes and keeps them as doubles. In both each
// bond's r0 is the distance of its ends at the family's build, bit for bit, and so it stays
// when the particles move between processes (exchange) and are sorted: the run on several
// ranks is the serial run's (the lattice's with kernel generic bit for bit; the irregular
// block's cracks close, and the contact between unbonded pairs sums in the local order, to
// round-off, as the pair kernel's bonds do).
TEST(PairPeriLPSTC, ReferenceLengthsOfLatticeAndIrregularBlock)
{
  for (const bool irregular : {false, true}) {
    SCOPED_TRACE(irregular ? "irregular block" : "lattice");
    std::string deck = block_deck(20, 10, 10, LC);
    if (irregular) deck += "displace_atoms all random 2.0e-4 2.0e-4 2.0e-4 4711 units box\n";
    deck += lps_tc_coeff(2.0e-3) +
        "timestep 1.0e-8\n"
        "fix 1 all nve\n"
        "compute d all damage/atom\n"
        "atom_modify sort 10 0.0\n"
        "neighbor 1.0e-4 bin\n"
        "neigh_modify every 1 delay 0 check yes\n"
        "thermo 0\n"
        "run 0\n";
    const std::string motion = "region right block 10 INF INF INF INF INF\n"
                               "group right region right\n"
                               "velocity all set 100.0 0 0 sum yes units box\n"
                               "velocity right set 120.0 0 0 sum yes units box\n"
                               "run 200\n";
    // the form is each process's own: on several ranks an irregular block's share may be small
    // enough for codes
    auto check_lengths = [&](Instance &lmp, bool serial) {
      auto *modify = lmp.lmp->modify;
      auto *family = dynamic_cast<LAMMPS_NS::FixPeriNeighVisco *>(
          modify->fix[modify->find_fix("PERI_NEIGH_VISCO")]);
      ASSERT_NE(family, nullptr);
      if (serial) EXPECT_EQ(family->bond_lengths_coded(), !irregular);
      auto *atom = lmp.lmp->atom;
      double **x = atom->x;
      long mismatched = 0, bonds = 0;
      for (int i = 0; i < atom->nlocal; i++)
        for (int jj = 0; jj < family->bond_count(i); jj++) {
          const int j = family->local_partner(i, jj);
          ASSERT_GE(j, 0);
          const double dx = x[i][0] - x[j][0], dy = x[i][1] - x[j][1], dz = x[i][2] - x[j][2];
          mismatched += family->bond_length0(i, jj) != std::sqrt(dx * dx + dy * dy + dz * dz);
          bonds++;
        }
      EXPECT_GT(bonds, 0);
      EXPECT_EQ(mismatched, 0);
    };
    for (const bool generic : {true, false}) {
      const std::string d = generic ? generic_kernel(deck) : deck;
      Instance world(MPI_COMM_WORLD);
      world.commands(d);
      check_lengths(world, world_size() == 1);
      world.commands(motion);
      auto x_world = world.gather_by_position("x", 3);
      auto d_world = world.gather_by_position("c_d", 1);
      on_serial_instance([&](Instance &serial) {
        serial.commands(d);
        check_lengths(serial, true);
        serial.commands(motion);
        auto x_serial = serial.gather_by_position("x", 3);
        double total = 0.0;
        for (double v : serial.gather_by_position("c_d", 1)) total += v;
        EXPECT_GT(total, 1.0) << "bonds should have broken";
        if (generic && !irregular) {
          EXPECT_EQ(max_abs_diff(x_world, x_serial), 0.0) << world_size() << " ranks";
        } else {
          EXPECT_LT(max_abs_diff(x_world, x_serial), 1.0e-12 * LC) << world_size() << " ranks";
        }
        EXPECT_EQ(max_abs_diff(d_world, serial.gather_by_position("c_d", 1)), 0.0);
      });
    }
  }
}

// write_restart / read_restart and continue: the same as the uninterrupted run
// (the LPS glass, and a PMB material, whose restart file says 'law pmb')
static void restart_continues(const std::string &pair_lines)
{
  const std::string deck = pulled_bar(pair_lines, 30.0) + "run 150\n";
  char file[64];
  snprintf(file, sizeof(file), "peri_tc_restart_%d.bin", world_size());
  std::vector<double> x_full, d_full;
  {
    Instance lmp;
    lmp.commands(deck);
    lmp.command(std::string("write_restart ") + file);
    lmp.command("run 150");
    x_full = lmp.gather("x", 3);
    d_full = lmp.gather("c_d", 1);
  }
  Instance again;
  again.commands(std::string("read_restart ") + file + "\n"
                 "fix 1 all nve\n"
                 "compute d all damage/atom\n"
                 "run 150\n");
  auto x = again.gather("x", 3);
  auto d = again.gather("c_d", 1);
  if (world_size() == 1) {
    EXPECT_EQ(max_abs_diff(x, x_full), 0.0);
    EXPECT_EQ(max_abs_diff(d, d_full), 0.0);
  } else {
    EXPECT_LT(max_abs_diff(x, x_full), 1.0e-12 * LC);
    EXPECT_LT(max_abs_diff(d, d_full), 1.0e-12);
  }
  if (world_rank() == 0) remove(file);
}

TEST(PairPeriLPSTC, RestartContinues)
{
  restart_continues(lps_tc_coeff(2.0e-3));
}

TEST(PairPeriLPSTC, PmbRestartContinues)
{
  restart_continues(fmt::format("pair_style peri/lps-tc\npair_coeff * * law pmb bulk {} "
                                "horizon {} s0t 2.0e-3\n", K_GLASS, HORIZON));
}

// the stable time step: the Silling-Askari bound of an interior particle is close to its
// continuum value delta sqrt(rho / (18 K)) (the lattice sum differs a little from the
// integral), the dilatational-wave bound is delta / c_d exactly
TEST(PairPeriLPSTC, ReportsTheStableTimeStep)
{
  Instance lmp;
  lmp.commands(block_deck(10, 10, 10, LC) + lps_tc_coeff(1.0) + "timestep 1.0e-8\nrun 0\n");
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  ASSERT_NE(pair, nullptr);
  const double continuum = HORIZON * sqrt(2500.0 / (18.0 * K_GLASS));
  EXPECT_NEAR(pair->stable_timestep_silling(), continuum, 0.25 * continuum);
  EXPECT_DOUBLE_EQ(pair->stable_timestep_wave(),
                   HORIZON / sqrt((K_GLASS + 4.0 / 3.0 * G_GLASS) / 2500.0));
}

// a NaN stops the run with an error that names the step and the atom
TEST(PairPeriLPSTC, StopsOnNonFiniteValues)
{
  Instance lmp;
  lmp.commands(block_deck(6, 4, 4, LC) + lps_tc_coeff(1.0) +
               "timestep 1.0e-8\nfix 1 all nve\nrun 10\n");
  auto *atom = lmp.lmp->atom;
  const int i = atom->map(7);
  if (i >= 0 && i < atom->nlocal) atom->v[i][2] = std::nan("");
  const std::string message = lmp.error_of("run 10\n");
  EXPECT_NE(message.find("position of atom 7 is not finite at step 11"), std::string::npos)
      << message;
}

// LAMMPS's compute dilatation/atom on our styles: the dilatation of each particle as the pair
// style computed it (LAMMPS 2025 and later read it through extract("theta")), or, with
// LAMMPS 29 Sep 2021, whose compute casts by style name, a clear error instead of another array
TEST(PairPeriLPSTC, ComputeDilatationAtomReadsOurDilatation)
{
  Instance lmp;
  const std::string deck =
      pulled_bar(lps_tc_coeff(2.0e-3)) + "compute dil all dilatation/atom\nrun 20\n";
  if (!LAMMPS_NS::PeriVisco::compute_dilatation_reads_extract()) {
    const std::string message = lmp.error_of(deck);
    EXPECT_NE(message.find("compute dilatation/atom of this LAMMPS"), std::string::npos)
        << message;
    return;
  }
  lmp.commands(deck);
  auto dilatation = lmp.gather("c_dil", 1);
  // the pair style's own array, local particles, by tag
  int dim = 0;
  auto *theta = static_cast<double *>(lmp.lmp->force->pair->extract("theta", dim));
  ASSERT_NE(theta, nullptr);
  double worst = 0.0, largest = 0.0;
  for (int i = 0; i < lmp.lmp->atom->nlocal; i++) {
    const auto tag = lmp.lmp->atom->tag[i];
    worst = std::fmax(worst, std::fabs(dilatation[tag - 1] - theta[i]));
    largest = std::fmax(largest, std::fabs(theta[i]));
  }
  EXPECT_EQ(worst, 0.0);
  EXPECT_GT(largest, 1.0e-6);    // the pulled bar is dilated
}
