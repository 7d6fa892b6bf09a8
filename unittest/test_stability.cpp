/* PERI-VISCO tests: stiff and extreme cases stay bounded and meet their analytic limits.
   Each test prints what it measured (doc/stability.md records them). */

#include "peri_testing.h"

#include "force.h"
#include "pair_peri_lps_visco.h"

#include <cmath>
#include <cstdio>

using namespace PeriTesting;

namespace {

const double LC = 1.0e-3, HORIZON = 3.015e-3;

void report(const std::string &what)
{
  if (world_rank() == 0) printf("[ stability] %s\n", what.c_str());
}

double stable_bound(Instance &lmp)
{
  auto *pair = dynamic_cast<LAMMPS_NS::PairPeriLPSVisco *>(lmp.lmp->force->pair);
  return std::fmin(pair->stable_timestep_silling(), pair->stable_timestep_wave());
}

// a bar whose ends move apart at 'speed', run at 'fraction' of the stable bound; returns the
// largest relative deviation of ke + pe (+ dissipated) from its start, or +inf if it blew up
double energy_drift(const std::string &pair_lines, double fraction, int steps, double speed,
                    int ntypes = 1, const std::string &types = "")
{
  Instance lmp;
  const bool visco = pair_lines.find("visco") != std::string::npos;
  lmp.commands(block_deck(16, 4, 4, LC, ntypes) + types + pair_lines +
               "timestep 1.0e-9\nfix 1 all nve\n"
               "compute p all pair " + std::string(visco ? "peri/lps-visco" : "peri/lps-tc") + "\n"
               "thermo_style custom step ke pe c_p[4]\nrun 0\n");
  const double dt = fraction * stable_bound(lmp);
  lmp.commands(fmt::format("timestep {:.17g}\n", dt) +
               "region left block INF 2 INF INF INF INF\nregion right block 14 INF INF INF INF INF\n"
               "group left region left\ngroup right region right\n" +
               fmt::format("velocity left set -{} 0 0 units box\nvelocity right set {} 0 0 units box\n",
                           speed, speed) +
               "run 0\n");
  const double e0 = lmp.equal("ke") + lmp.equal("pe");
  double worst = 0.0;
  for (int k = 0; k < 20; k++) {
    const std::string message = lmp.error_of(fmt::format("run {}\n", steps / 20));
    if (!message.empty()) return HUGE_VAL;
    const double e = lmp.equal("ke") + lmp.equal("pe") + lmp.equal("c_p[4]");
    if (!std::isfinite(e)) return HUGE_VAL;
    worst = std::fmax(worst, std::fabs(e - e0) / e0);
  }
  return worst;
}

}    // namespace

// PVB-like material close to incompressibility: stable at half the bound, energy conserved
TEST(Stability, NearlyIncompressible)
{
  for (double nu : {0.49, 0.499}) {
    const double drift = energy_drift(
        fmt::format("pair_style peri/lps-tc\npair_coeff * * youngs 15.8e6 poisson {} horizon {}\n",
                    nu, HORIZON), 0.5, 2000, 0.5);
    report(fmt::format("nu = {}: energy drift {:.3g} at 0.5 of the stable time step", nu, drift));
    EXPECT_LT(drift, 3.0e-2) << "nu " << nu;
  }
}

// glass bonded to a material 4700 and 1e5 times softer in one body
TEST(Stability, StiffnessRatio)
{
  for (double ratio : {4700.0, 1.0e5}) {
    const double drift = energy_drift(
        fmt::format("pair_style peri/lps-tc\npair_coeff 1 1 youngs 74e9 poisson 0.2 horizon {}\n"
                    "pair_coeff 2 2 youngs {} poisson 0.45 horizon {}\npair_coeff 1 2 bonded\n",
                    HORIZON, 74e9 / ratio, HORIZON), 0.5, 2000, 1.0, 2,
        "region soft block 8 INF INF INF INF INF\nset region soft type 2\nset type 2 density 1000\n");
    report(fmt::format("stiffness ratio {:g}: energy drift {:.3g} at 0.5 of the stable time step",
                       ratio, drift));
    EXPECT_LT(drift, 3.0e-2) << "ratio " << ratio;
  }
}

// below, at and above the stable bound: bounded up to it (asserted), reported above it; three
// times the bound blows up and the run stops with the non-finite error (asserted). This bar is
// mostly surface: its particles' small weighted volumes make the bound (which follows them)
// conservative by a factor 2-3 here, where the bulk micromodulus alone was not conservative for
// a 3-layer plate
TEST(Stability, TimeStepAroundTheBound)
{
  const std::string glass = fmt::format(
      "pair_style peri/lps-tc\npair_coeff * * youngs 74e9 poisson 0.2 horizon {}\n", HORIZON);
  for (double fraction : {0.5, 0.9, 1.0, 1.1, 2.0, 3.0}) {
    const double drift = energy_drift(glass, fraction, 4000, 2.0);
    report(fmt::format("dt = {} of the stable bound: energy drift {}", fraction,
                       std::isfinite(drift) ? fmt::format("{:.3g}", drift) : "unbounded (blew up)"));
    // velocity Verlet's energy error is bounded and ~ (omega dt)^2 while stable
    if (fraction <= 0.9) EXPECT_LT(drift, 0.1) << fraction;
    if (fraction <= 1.1) EXPECT_LT(drift, 0.1) << fraction;
    if (fraction == 3.0) EXPECT_FALSE(std::isfinite(drift)) << "3x the bound should blow up";
  }
}

// a material with nu < 1/4 (K = G, nu = 1/8, Mitchell's constants): the LPS bonds' deviatoric
// stiffness 15 G (1/m_i + 1/m_j) exceeds the bond-based 9 K (1/m_i + 1/m_j), and the bound
// takes it (with the bulk 18 K / (pi delta^4) alone, the creep plate of examples/creep-plate
// blew up at 0.8 of the bound); stable at 0.9, unstable at 3 times it
TEST(Stability, LowPoissonRatioBound)
{
  const std::string solid = fmt::format(
      "pair_style peri/lps-tc\npair_coeff * * bulk 14.9e9 shear 14.9e9 horizon {}\n", HORIZON);
  for (double fraction : {0.9, 3.0}) {
    const double drift = energy_drift(solid, fraction, 4000, 2.0);
    report(fmt::format("K = G, dt = {} of the stable bound: energy drift {}", fraction,
                       std::isfinite(drift) ? fmt::format("{:.3g}", drift) : "unbounded (blew up)"));
    if (fraction < 1.0) EXPECT_LT(drift, 0.1) << fraction;
    else EXPECT_FALSE(std::isfinite(drift)) << fraction;
  }
}

// lambda = 1 relaxes the whole shear modulus: the held uniaxial-strain stress tends to K e
TEST(Stability, LambdaOneLeavesTheBulkModulus)
{
  const double k = 2.633e10, g = 5.302e8;
  Instance lmp;
  lmp.commands(block_deck(8, 8, 8, LC, 1, "p p p") + "neighbor 1.0e-4 bin\n" +
               fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk {} shear {} horizon {} "
                           "lambda 1.0 tau 1.0e-7\n", k, g, HORIZON) +
               "timestep 1.0e-6\ncompute s all pressure NULL virial\n"
               "thermo_style custom step c_s[1] c_s[2]\nrun 0\n"
               "change_box all x scale 1.0001 remap\nrun 100\n");
  const double sxx = -lmp.equal("c_s[1]"), syy = -lmp.equal("c_s[2]");
  report(fmt::format("lambda = 1: long-term sigma_xx / (K e) = {:.4f}, sigma_yy / sigma_xx = {:.4f}",
                     sxx / (k * 1e-4), syy / sxx));
  EXPECT_NEAR(sxx / (k * 1e-4), 1.0, 0.05);
  EXPECT_NEAR(syy / sxx, 1.0, 0.02);    // no shear stiffness left: hydrostatic
}

// ten Prony terms spread over 1e-7 ... 1e3 s with dt = 1e-8: bounded, and the held-strain stress
// follows the series term by term
TEST(Stability, TenPronyTerms)
{
  std::string prony;
  std::vector<double> taus;
  for (int k = 0; k < 10; k++) {
    taus.push_back(1.0e-7 * pow(10.0, 10.0 * k / 9.0));
    prony += fmt::format(" prony 0.09 {:.17g}", taus.back());
  }
  auto stress_at = [&](int steps, double dt) {
    Instance lmp;
    lmp.commands(block_deck(8, 8, 8, LC, 1, "p p p") + "neighbor 1.0e-4 bin\n" +
                 fmt::format("pair_style peri/lps-visco\npair_coeff * * bulk 2.633e10 shear 5.302e8 "
                             "horizon {}{}\n", HORIZON, prony) +
                 fmt::format("timestep {}\n", dt) +
                 "compute s all pressure NULL virial\nthermo_style custom step c_s[1]\nrun 0\n"
                 "change_box all x scale 1.0001 remap\n" + fmt::format("run {}\n", steps));
    return -lmp.equal("c_s[1]");
  };
  const double s0 = stress_at(0, 1.0e-8), s_inf = stress_at(100, 1.0e5);    // t = 1e7 s
  for (int steps : {10, 100, 1000}) {
    const double t = steps * 1.0e-8;
    double shape = 0.0;
    for (double tau : taus) shape += 0.09 * exp(-t / tau);
    shape /= 0.9;
    const double measured = (stress_at(steps, 1.0e-8) - s_inf) / (s0 - s_inf);
    report(fmt::format("10 Prony terms, t = {:g} s: relaxation {:.12f}, series {:.12f}", t,
                       measured, shape));
    EXPECT_NEAR(measured, shape, 1e-9);
  }
}

// impactor speeds 1 and 100 m/s on a free glass block: momentum exchanged exactly, all finite
TEST(Stability, ImpactorSpeeds)
{
  for (double v0 : {1.0, 100.0}) {
    Instance lmp;
    lmp.commands(block_deck(10, 10, 4, LC) +
                 fmt::format("pair_style peri/lps-tc\npair_coeff * * youngs 74e9 poisson 0.2 "
                             "horizon {} s0t 1e-4 s0c 1e-3\n", HORIZON) +
                 "timestep 2.0e-8\nfix 1 all nve\n" +
                 fmt::format("fix ball all peri/impactor sphere 0.003 mass 1.0e-3 position 0.005 "
                             "0.005 {:.17g} velocity 0 0 -{}\n", 4 * LC + 0.003, v0) +
                 "compute p all pair peri/lps-tc\n"
                 "thermo_style custom step f_ball[10] c_p[1] c_p[2]\nrun 1000\n");
    auto v = lmp.gather("v", 3), rho = lmp.gather("rmass", 1), vol = lmp.gather("vfrac", 1);
    double pz = 0.0;
    for (size_t i = 0; i < vol.size(); i++) pz += rho[i] * vol[i] * v[3 * i + 2];
    const double vz = lmp.equal("f_ball[10]");
    report(fmt::format("impactor at {} m/s: after 20 us v = {:.4g} m/s, bonds broken {} / {}, "
                       "momentum error {:.2g}", v0, vz, lmp.equal("c_p[1]"), lmp.equal("c_p[2]"),
                       std::fabs(pz + 1.0e-3 * vz + 1.0e-3 * v0) / (1.0e-3 * v0)));
    EXPECT_TRUE(std::isfinite(vz));
    EXPECT_NEAR(pz + 1.0e-3 * vz, -1.0e-3 * v0, 1e-9 * 1.0e-3 * v0);
  }
}

// a specimen that loses every bond keeps running: particles without bonds feel only contact
TEST(Stability, FullyFragmented)
{
  Instance lmp;
  lmp.commands(block_deck(6, 6, 6, LC) +
               fmt::format("pair_style peri/lps-tc\npair_coeff * * youngs 74e9 poisson 0.2 horizon {} "
                           "s0t 1e-9 s0c 1e-9\n", HORIZON) +
               "timestep 2.0e-8\nfix 1 all nve\ncompute d all damage/atom\n"
               "compute dmin all reduce min c_d\ncompute p all pair peri/lps-tc\n"
               "thermo_style custom step ke c_dmin c_p[1] c_p[2]\n"
               "run 0\ndisplace_atoms all random 1.0e-6 1.0e-6 1.0e-6 8811 units box\n"
               "run 200\n");
  report(fmt::format("fully fragmented: smallest damage {}, bonds broken {} + {}, ke {:.4g}",
                     lmp.equal("c_dmin"), lmp.equal("c_p[1]"), lmp.equal("c_p[2]"), lmp.equal("ke")));
  EXPECT_DOUBLE_EQ(lmp.equal("c_dmin"), 1.0);
  EXPECT_TRUE(std::isfinite(lmp.equal("ke")));
  EXPECT_LT(relative_net_force(lmp), 1e-10);
}
