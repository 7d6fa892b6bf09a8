/* ----------------------------------------------------------------------
   PERI-VISCO tests: the surface correction pals-theta (peri_surface_correction.h; pair_style
   ... surface pals-theta). Its dilatation is exact for linear fields on cut families, its
   force state is the derivative of its energy (the cross sum included), momentum and the
   viscoelastic energy balance hold (one Prony term and the general series, whose cross sum
   gives what one term gives where two terms share a time), restart files carry its factors,
   and a bad keyword is named. Its energies against an independent numpy model of the same
   plates are checked by the ctest example_plate_energy_model_agrees.
------------------------------------------------------------------------- */

#include "peri_surface_correction.h"
#include "peri_testing.h"

#include "fmt/format.h"

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace PeriTesting;
using LAMMPS_NS::PeriVisco::DilatationShapeSystem;
using LAMMPS_NS::PeriVisco::dilatation_factor;

namespace {

const double LC = 1.0e-3;
const double HORIZON = 3.015e-3;
const double K_GLASS = 4.0e10, G_GLASS = 3.0e10;
const double K_PVB = 2.633e10, G_PVB = 5.302e8;

// the bonds of a particle on a simple cubic lattice of spacing 1 within horizon 3.015, kept
// where keep(offset) (a cut family: a surface particle's); weight omega V = 1 / r0 (beta
// aside: it only reweights the bonds)
struct Bond {
  double d[3], r0, weight;
};
template <class Keep> std::vector<Bond> family(Keep keep)
{
  std::vector<Bond> bonds;
  for (int a = -3; a <= 3; a++)
    for (int b = -3; b <= 3; b++)
      for (int c = -3; c <= 3; c++) {
        const double r2 = a * a + b * b + c * c;
        if (r2 == 0.0 || r2 > 3.015 * 3.015 || !keep(a, b, c)) continue;
        const double r0 = std::sqrt(r2);
        bonds.push_back({{(double) a, (double) b, (double) c}, r0, 1.0 / r0});
      }
  return bonds;
}

// the dilatation shape of those bonds (m their weighted volume); false where it has none
bool shape_of(const std::vector<Bond> &bonds, double *shape)
{
  DilatationShapeSystem system;
  double m = 0.0;
  for (const auto &b : bonds) {
    const double n[3] = {b.d[0] / b.r0, b.d[1] / b.r0, b.d[2] / b.r0};
    system.add_bond(b.weight, b.r0, n);
    m += b.weight * b.r0 * b.r0;
  }
  return system.solve(m, shape);
}

// theta = (3 / m) sum q w r0 e of a linear field eps on those bonds (e = r0 n.eps.n), with the
// factors of the shape solved from them (q = 1: LPS)
template <class Keep> double dilatation_of(Keep keep, const double eps[3][3], bool corrected)
{
  const auto bonds = family(keep);
  double m = 0.0;
  for (const auto &b : bonds) m += b.weight * b.r0 * b.r0;
  double shape[6];
  EXPECT_TRUE(shape_of(bonds, shape));
  double theta = 0.0;
  for (const auto &b : bonds) {
    double strain = 0.0;
    for (int i = 0; i < 3; i++)
      for (int j = 0; j < 3; j++) strain += b.d[i] * eps[i][j] * b.d[j];
    const double e = strain / b.r0;    // r0 n.eps.n
    const double q = corrected ? dilatation_factor(shape, b.d[0], b.d[1], b.d[2]) : 1.0;
    theta += q * b.weight * b.r0 * e;
  }
  return 3.0 / m * theta;
}

// a block of particles with a random displacement, of the styles' materials; 'moving': then
// random velocities for 40 steps, so that viscoelastic bonds have a history
std::string displaced_block(const std::string &pair_lines, bool moving = false)
{
  std::string deck = block_deck(6, 5, 3, LC, 2) +
      "region upper block INF INF INF INF 2 INF\n"
      "set region upper type 2\n"
      "set type 2 density 1000\n" +
      pair_lines +
      "run 0\n"
      "displace_atoms all random 2.0e-6 2.0e-6 2.0e-6 8123 units box\n"
      "thermo_style custom step pe\n";
  if (moving)
    deck += "timestep 1.0e-8\n"
            "fix 1 all nve\n"
            // (SI: the mass is the density, 1e26 K about 0.5 m/s)
            "velocity all create 2.0e26 4711 dist gaussian\n"
            "run 40\n"
            "unfix 1\n";
  return deck + "run 0\n";
}

// the two ends (2 lattice spacings each) of a 16 lc long block set moving apart at 'speed'
std::string ends_pulled_apart(double speed)
{
  return "region left block INF 2 INF INF INF INF\n"
         "region right block 14 INF INF INF INF INF\n"
         "group left region left\n"
         "group right region right\n" +
      fmt::format("velocity left set -{} 0 0 units box\n", speed) +
      fmt::format("velocity right set {} 0 0 units box\n", speed);
}

// the PVB's deviatoric Prony series with one term, in the split history, and with two terms of
// different times, in the general one (pair_coeff ... prony lambda tau ...)
const std::string ONE_TERM = "lambda 0.5 tau 2.0e-6";
const std::string GENERAL_SERIES = "prony 0.3 1.0e-6 prony 0.2 5.0e-6";

std::string glass_and_pvb(const std::string &style, const std::string &settings,
                          const std::string &prony = "")
{
  return fmt::format("pair_style {} {}\n", style, settings) +
      fmt::format("pair_coeff 1 1 bulk {} shear {} horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
      fmt::format("pair_coeff 2 2 bulk {} shear {} horizon {} {}\n", K_PVB, G_PVB, HORIZON,
                  prony) +
      "pair_coeff 1 2 bonded\n";
}

}    // namespace

/* ---- the dilatation shape alone ------------------------------------------------------------ */

// a whole family of the cubic lattice has isotropic second moments: the shape is LPS's, q = 1
TEST(DilatationShape, WholeFamilyKeepsLPS)
{
  const auto bonds = family([](int, int, int) { return true; });
  double shape[6];
  ASSERT_TRUE(shape_of(bonds, shape));
  for (const auto &b : bonds)
    EXPECT_NEAR(dilatation_factor(shape, b.d[0], b.d[1], b.d[2]), 1.0, 1.0e-12);
}

// on families cut by one face (z >= 0 kept), by two (an edge) and by a thin plate's two faces
// (|z| <= 1), the corrected dilatation of every linear field is its trace; LPS's is not
TEST(DilatationShape, LinearFieldsAreExactOnCutFamilies)
{
  std::mt19937 random(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  auto face = [](int, int, int c) { return c >= 0; };
  auto edge = [](int a, int, int c) { return c >= 0 && a >= 0; };
  auto plate = [](int, int, int c) { return c >= 0 && c <= 1; };
  for (int trial = 0; trial < 5; trial++) {
    double eps[3][3];
    for (int i = 0; i < 3; i++)
      for (int j = i; j < 3; j++) eps[i][j] = eps[j][i] = uniform(random);
    const double trace = eps[0][0] + eps[1][1] + eps[2][2];
    EXPECT_NEAR(dilatation_of(face, eps, true), trace, 1.0e-12);
    EXPECT_NEAR(dilatation_of(edge, eps, true), trace, 1.0e-12);
    EXPECT_NEAR(dilatation_of(plate, eps, true), trace, 1.0e-12);
  }
  // uniaxial strain in the plate's plane: LPS takes it for more than it is (the flat family)
  const double uniaxial[3][3] = {{1.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}};
  EXPECT_GT(dilatation_of(plate, uniaxial, false), 1.2);
  EXPECT_NEAR(dilatation_of(plate, uniaxial, true), 1.0, 1.0e-12);
}

// a family in one plane has no bond out of it: no shape, LPS's kept
TEST(DilatationShape, FlatFamilyFallsBackToLPS)
{
  double shape[6];
  EXPECT_FALSE(shape_of(family([](int, int, int c) { return c == 0; }), shape));
  EXPECT_DOUBLE_EQ(dilatation_factor(shape, 1.0, 2.0, 0.0), 1.0);
}

/* ---- in the pair styles ---------------------------------------------------------------------- */

// the force density of each particle is minus the gradient of the strain energy (a sum of
// densities over particles of one volume), by central differences of the energy: the cross
// sum's term is what makes it so on the cut families of a 3-layer block (without it the forces
// are off by percents), for peri/lps-tc and for peri/lps-visco's elastic PVB; with a history
// (moving) the gradient at that history, which run 0 holds, and the cross sum's back extension
// part (f sum w r0 eb) takes part
static double worst_gradient_error(const std::string &pair_lines, bool moving = false)
{
  Instance lmp;
  lmp.commands(displaced_block(pair_lines, moving));
  const auto f = lmp.gather("f", 3);
  const double h = 1.0e-9;
  double worst = 0.0, scale = 0.0;
  for (double v : f) scale = std::fmax(scale, std::fabs(v));
  // particles at a corner, an edge, a face, inside (ids of the 6 x 5 x 3 block)
  for (int id : {1, 3, 14, 45, 52, 90}) {
    for (int k = 0; k < 3; k++) {
      auto energy_at = [&](double shift) {
        lmp.command(fmt::format("group one id {}", id));
        lmp.command(fmt::format("displace_atoms one move {} {} {} units box", k == 0 ? shift : 0.0,
                                k == 1 ? shift : 0.0, k == 2 ? shift : 0.0));
        lmp.command("run 0");
        const double e = lmp.equal("pe");
        lmp.command(fmt::format("displace_atoms one move {} {} {} units box", k == 0 ? -shift : 0.0,
                                k == 1 ? -shift : 0.0, k == 2 ? -shift : 0.0));
        lmp.command("group one delete");
        return e;
      };
      const double gradient = (energy_at(h) - energy_at(-h)) / (2.0 * h);
      const double force = f[3 * (id - 1) + k];
      worst = std::fmax(worst, std::fabs(force + gradient) / scale);
    }
  }
  return worst;
}

TEST(SurfaceCorrection, ForcesAreMinusTheEnergyGradient)
{
  EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-tc", "surface pals-theta")), 1.0e-6);
  EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-visco", "surface pals-theta")), 1.0e-6);
  EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-visco", "surface pals-theta",
                                               "lambda 0.6 tau 1.0e-7"),
                                 true),
            1.0e-6);
  EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-visco",
                                               "kernel generic surface pals-theta",
                                               "lambda 0.6 tau 1.0e-7"),
                                 true),
            1.0e-6);
  // the general series (two terms of their own times), whose cross sum takes
  // sum_k (G_k / G) sum w r0 eb_k from both kernels' histories
  for (const std::string kernel : {"", "kernel generic "})
    EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-visco", kernel + "surface pals-theta",
                                                 GENERAL_SERIES),
                                   true),
              1.0e-6)
        << kernel;
  // the same measure of LPS itself, whose forces are its energy's gradient too
  EXPECT_LT(worst_gradient_error(glass_and_pvb("peri/lps-tc", "")), 1.0e-6);
}

// the sum of force density times volume vanishes with two materials of unequal volumes
TEST(SurfaceCorrection, ConservesLinearMomentumAcrossMaterials)
{
  Instance lmp;
  lmp.commands(block_deck(8, 6, 6, LC, 2) +
               "region upper block INF INF INF INF 3 INF\n"
               "set region upper type 2\n"
               "set type 2 volume 0.8e-9\n" +
               glass_and_pvb("peri/lps-tc", "surface pals-theta") +
               "run 0\n"
               "displace_atoms all random 2.0e-6 2.0e-6 2.0e-6 8123 units box\n"
               "run 0\n");
  EXPECT_LT(relative_net_force(lmp), 1.0e-12);
}

// a bar of glass and viscoelastic PVB, its ends pulled, with the pair style's settings
static std::string pulled_bar(const std::string &settings, const std::string &prony)
{
  return block_deck(16, 4, 4, LC, 2) +
      "region upper block INF INF INF INF 2 INF\n"
      "set region upper type 2\n" +
      glass_and_pvb("peri/lps-visco", settings, prony) +
      "timestep 1.0e-8\n"
      "fix 1 all nve\n"
      "compute p all pair peri/lps-visco\n"
      "thermo_style custom step ke pe c_p[4]\n"
      "run 2\n" +
      ends_pulled_apart(5.0) + "run 0\n";
}

// the pulled bar with one Prony term and with the general series, with either kernel: kinetic
// + strain + dissipated energy is conserved to velocity Verlet's accuracy, the dissipation
// substantial (the cross sum's back extensions to round-off: GeneralSeriesEqualsOneTerm)
TEST(SurfaceCorrection, ViscoelasticEnergyBalances)
{
  for (const std::string &prony : {ONE_TERM, GENERAL_SERIES})
    for (const std::string kernel : {"", "kernel generic "}) {
      SCOPED_TRACE(prony + " " + kernel);
      Instance lmp;
      lmp.commands(pulled_bar(kernel + "surface pals-theta", prony));
      const EnergyBalance balance = expect_energy_balance(lmp, 10, 50, 2.0e-3);
      EXPECT_GT(balance.dissipated, 0.02 * balance.initial);
    }
}

// Two Prony terms of one time and the fractions' sum are one term: the general series' cross
// sum (its history in both halves, advanced in the force pass) and the split history's (eb
// per bond advanced in the dilatation pass) give the same motion to round-off, with either
// kernel, where the correction's part of the force is substantial
TEST(SurfaceCorrection, GeneralSeriesEqualsOneTerm)
{
  for (const std::string kernel : {"", "kernel generic "}) {
    SCOPED_TRACE(kernel);
    auto positions = [&](const std::string &surface, const std::string &prony) {
      Instance lmp;
      lmp.commands(pulled_bar(kernel + surface, prony) + "run 300\n");
      return lmp.gather_by_position("x", 3);
    };
    const auto split = positions("surface pals-theta", "lambda 0.6 tau 2.0e-6");
    const auto general = positions("surface pals-theta", "prony 0.4 2.0e-6 prony 0.2 2.0e-6");
    EXPECT_LE(max_abs_diff(general, split), 1.0e-13 * LC);
    // the measure: how far the correction moves the particles over the same run
    const auto uncorrected = positions("", "lambda 0.6 tau 2.0e-6");
    EXPECT_GT(max_abs_diff(uncorrected, split), 1.0e-4 * LC);
  }
}

// a bar of glass and viscoelastic PVB (one Prony term or 'prony'), its ends pulled until the
// glass breaks, with the surface correction and the pair_style's further settings
std::string breaking_bar(const std::string &settings, const std::string &style = "peri/lps-visco",
                         const std::string &prony = ONE_TERM)
{
  return block_deck(16, 4, 4, LC, 2) +
      "region upper block INF INF INF INF 2 INF\n"
      "set region upper type 2\n" +
      glass_and_pvb(style, "surface pals-theta " + settings, prony) +
      "pair_coeff 1 1 bulk 4.0e10 shear 3.0e10 horizon 0.003015 s0t 2.0e-3\n"
      "timestep 2.0e-8\n"
      "fix 1 all nve\n";
}

// write_restart / read_restart and continue while the glass breaks: the factors travel with
// the atoms and the file; the same as the uninterrupted run, and as the run on one rank. Bit
// for bit ('exact') on one rank, and with every bond from both ends in the family's order
// (kernel generic) on any number; the pair kernel's sums to a partner follow the decomposition
static void expect_restart_continues(const std::string &kernel, bool exact,
                                     const std::string &prony = ONE_TERM)
{
  SCOPED_TRACE((kernel.empty() ? "pair kernel " : kernel + " ") + prony);
  const std::string deck = breaking_bar(kernel, "peri/lps-visco", prony) +
      "compute d all damage/atom\n"
      "thermo 0\n"
      "run 2\n" +
      ends_pulled_apart(30.0) +
      "run 150\n";
  const double tolerance = exact ? 0.0 : 1.0e-12 * LC;
  char file[64];
  snprintf(file, sizeof(file), "peri_surface_restart_%d.bin", world_size());
  std::vector<double> x_full, d_full;
  {
    Instance lmp;
    lmp.commands(deck);
    lmp.command(std::string("write_restart ") + file);
    lmp.command("run 150");
    x_full = lmp.gather_by_position("x", 3);
    d_full = lmp.gather_by_position("c_d", 1);
  }
  double total = 0.0;
  for (double v : d_full) total += v;
  EXPECT_GT(total, 1.0);
  {
    Instance again;
    again.commands(std::string("read_restart ") + file + "\n"
                   "fix 1 all nve\n"
                   "compute d all damage/atom\n"
                   "run 150\n");
    EXPECT_LE(max_abs_diff(again.gather_by_position("x", 3), x_full), tolerance);
    EXPECT_EQ(max_abs_diff(again.gather_by_position("c_d", 1), d_full), 0.0);
  }
  // and a pair style without the correction cannot read the file's bond family
  {
    Instance wrong;
    const std::string message = wrong.error_of(std::string("read_restart ") + file + "\n" +
                                               glass_and_pvb("peri/lps-visco", "", prony) +
                                               "fix 1 all nve\n"
                                               "run 1\n");
    EXPECT_NE(message.find("surface"), std::string::npos) << message;
  }
  if (world_size() > 1) {
    on_serial_instance([&](Instance &serial) {
      serial.commands(deck + "run 150\n");
      EXPECT_LE(max_abs_diff(serial.gather_by_position("x", 3), x_full), tolerance);
      EXPECT_EQ(max_abs_diff(serial.gather_by_position("c_d", 1), d_full), 0.0);
    });
  }
  if (world_rank() == 0) remove(file);
}

TEST(SurfaceCorrection, RestartContinuesAndRankCountIndependent)
{
  expect_restart_continues("kernel generic", true);
  expect_restart_continues("", world_size() == 1);
  // the general series' history in both halves of each bond, the correction's sums from it
  expect_restart_continues("kernel generic", true, GENERAL_SERIES);
  expect_restart_continues("", world_size() == 1, GENERAL_SERIES);
}

// The pair kernel (each bond once: the corrected theta's terms and the cross sum's sums to both
// ends, the correction's part of the force state once for both) computes what kernel generic
// computes (every bond from both ends), to round-off, while the glass breaks: the positions,
// the broken bonds, the dashpots' work, the strain energy per particle and in all (its
// deviatoric part from the dilatation pass's sums there), the pressure; with one volume (one
// weight per pair bond) and with smaller PVB particles (both ends' weights), and on 3 threads
// of the /omp style (the sums beyond a thread's share)
TEST(SurfaceCorrection, PairKernelEqualsGenericKernel)
{
  for (const std::string &prony : {ONE_TERM, GENERAL_SERIES}) {
    SCOPED_TRACE(prony);
    auto run = [&](const std::string &kernel, const std::string &volumes,
                   const std::string &style, const std::string &package) {
      Instance lmp;
      lmp.commands(package + breaking_bar(kernel, style, prony) + volumes +
                   kernel_run_outputs(style) + "run 2\n" + ends_pulled_apart(30.0) +
                   "run 200\n");
      return kernel_run(lmp);
    };
    expect_kernels_agree_for_volumes(run, LC);
  }
}

// the keyword's values named in the errors, and the correction fixed with the bond family
TEST(SurfaceCorrection, BadInputIsNamed)
{
  {
    Instance lmp;
    const std::string message =
        lmp.error_of(block_deck(4, 4, 4, LC) + "pair_style peri/lps-tc surface volume\n");
    EXPECT_NE(message.find("surface must be none or pals-theta, got 'volume'"), std::string::npos)
        << message;
  }
  {
    // pair_style naming the same style keeps the pair style and its family: not switchable
    Instance lmp;
    const std::string message = lmp.error_of(
        block_deck(4, 4, 4, LC) + "pair_style peri/lps-tc\n" +
        fmt::format("pair_coeff * * bulk {} shear {} horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
        "run 0\n"
        "pair_style peri/lps-tc surface pals-theta\n" +
        fmt::format("pair_coeff * * bulk {} shear {} horizon {}\n", K_GLASS, G_GLASS, HORIZON) +
        "run 0\n");
    EXPECT_NE(message.find("cannot change once the bond family is built"), std::string::npos)
        << message;
  }
}
