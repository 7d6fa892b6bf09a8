/* PERI-VISCO tests: the binned search of the short-range contact's pairs (peri_pair_search.h)
   against all pairs, and the rule that gives a pair with a ghost to one of its two processes. */

#include "peri_pair_search.h"

#include "gtest/gtest.h"

#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <utility>
#include <vector>

using LAMMPS_NS::PeriVisco::BinnedPairSearch;
using LAMMPS_NS::PeriVisco::ghost_above;

namespace {

// every pair closer than reach, by brute force
std::set<std::pair<int, int>> all_pairs(const std::vector<double> &x, double reach)
{
  std::set<std::pair<int, int>> pairs;
  const int n = (int) x.size() / 3;
  for (int a = 0; a < n; a++)
    for (int b = a + 1; b < n; b++) {
      double rsq = 0.0;
      for (int d = 0; d < 3; d++) {
        const double delta = x[3 * a + d] - x[3 * b + d];
        rsq += delta * delta;
      }
      if (rsq < reach * reach) pairs.emplace(a, b);
    }
  return pairs;
}

// the search's pairs, failing on a pair found twice or a particle paired with itself
std::set<std::pair<int, int>> searched_pairs(const std::vector<double> &x, double reach)
{
  BinnedPairSearch search;
  EXPECT_EQ(search.bin(x.data(), (int) x.size() / 3, reach), -1);
  std::set<std::pair<int, int>> pairs;
  search.for_each_pair([&](int a, int b) {
    EXPECT_NE(a, b);
    EXPECT_TRUE(pairs.emplace(std::min(a, b), std::max(a, b)).second) << a << " " << b;
  });
  return pairs;
}

}    // namespace

// A lattice with a crack-like gap, jittered, and particles on the bins' edges: the same pairs as
// the brute-force search, each once
TEST(BinnedPairSearch, FindsEveryPairOnce)
{
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::vector<double> x;
  for (int i = 0; i < 14; i++)
    for (int j = 0; j < 9; j++)
      for (int k = 0; k < 6; k++) {
        if (i == 7) continue;
        x.insert(x.end(), {i + jitter(gen), j + jitter(gen), k + jitter(gen)});
      }
  // exactly one reach apart along x (not a pair) and just under it (a pair)
  x.insert(x.end(), {20.0, 0.0, 0.0, 22.35, 0.0, 0.0, 20.0, 3.0, 0.0, 22.349999, 3.0, 0.0});
  for (const double reach : {0.9, 2.35, 3.35}) {
    const auto expected = all_pairs(x, reach);
    EXPECT_EQ(searched_pairs(x, reach), expected) << "reach " << reach;
    EXPECT_GT(expected.size(), reach > 2.0 ? x.size() : 0u) << "reach " << reach;
  }
}

// The binned particles near a point, inside the binned box, on its edges and outside it: the
// same as by brute force (within the radius, its bound included), each once; with bins
// coarsened by a far particle too
TEST(BinnedPairSearch, FindsTheParticlesNearAPoint)
{
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), anywhere(-3.0, 12.0);
  for (const bool far : {false, true}) {
    std::vector<double> x;
    for (int i = 0; i < 10; i++)
      for (int j = 0; j < 7; j++)
        for (int k = 0; k < 5; k++) x.insert(x.end(), {i + jitter(gen), j + jitter(gen), k + 0.0});
    if (far) x.insert(x.end(), {1.0e4, 0.0, 0.0});
    const int n = (int) x.size() / 3;
    BinnedPairSearch search;
    ASSERT_EQ(search.bin(x.data(), n, 2.35), -1);
    std::vector<std::vector<double>> points = {{x[0], x[1], x[2]}, {x[3 * 37], x[3 * 37 + 1], 4.0},
                                               {-1.5, 3.0, 2.0}, {10.8, 7.2, 5.6},
                                               {-20.0, 0.0, 0.0}};
    for (int p = 0; p < 200; p++) points.push_back({anywhere(gen), anywhere(gen), anywhere(gen)});
    for (const double radius : {0.5, 1.0, 1.8}) {
      long found_any = 0;
      for (const auto &p : points) {
        std::set<int> expected, found;
        for (int k = 0; k < n; k++) {
          double rsq = 0.0;
          for (int d = 0; d < 3; d++) rsq += (x[3 * k + d] - p[d]) * (x[3 * k + d] - p[d]);
          if (rsq <= radius * radius) expected.insert(k);
        }
        const double before = search.looked_at();
        search.for_each_near(p.data(), radius,
                             [&](int k) { EXPECT_TRUE(found.insert(k).second) << k; });
        EXPECT_EQ(found, expected) << "radius " << radius << " at " << p[0] << " " << p[1] << " "
                                   << p[2];
        EXPECT_GE(search.looked_at() - before, (double) found.size());
        found_any += (long) found.size();
      }
      EXPECT_GE(found_any, 10) << "radius " << radius;
    }
  }
}

// A particle flying far away coarsens the bins instead of making billions of them: the pairs
// stay the same
TEST(BinnedPairSearch, FarParticleCoarsensTheBins)
{
  std::vector<double> x;
  for (int i = 0; i < 10; i++)
    for (int j = 0; j < 10; j++) x.insert(x.end(), {0.001 * i, 0.001 * j, 0.0});
  x.insert(x.end(), {1.0e3, -2.0e3, 5.0e2});
  x.insert(x.end(), {1.0e3 + 0.0005, -2.0e3, 5.0e2});
  const auto expected = all_pairs(x, 0.00235);
  EXPECT_EQ(searched_pairs(x, 0.00235), expected);
  EXPECT_EQ(expected.count({100, 101}), 1u);
}

TEST(BinnedPairSearch, NamesANonFinitePosition)
{
  std::vector<double> x = {0.0, 0.0, 0.0, 1.0, std::numeric_limits<double>::quiet_NaN(), 0.0,
                           2.0, 0.0, std::numeric_limits<double>::infinity()};
  BinnedPairSearch search;
  EXPECT_EQ(search.bin(x.data(), 3, 1.5), 1);
  EXPECT_EQ(search.bin(x.data(), 1, 1.5), -1);
}

// The two processes that see a pair of a local particle and a ghost see it shifted by the same
// periodic image the other way: exactly one of them takes it, ties in z and y included
// (positions on a grid of quarters, so that the shifts are exact)
TEST(BinnedPairSearch, GhostPairGoesToOneProcess)
{
  std::mt19937 gen(11);
  std::uniform_int_distribution<int> u(-3, 3);
  const double images[4][3] = {
      {4.0, 0.0, 0.0}, {0.0, -4.0, 0.0}, {0.0, 0.0, 4.0}, {-4.0, 4.0, 0.0}};
  int taken_here = 0;
  for (int trial = 0; trial < 1000; trial++) {
    const double *image = images[trial % 4];
    double a[3], b[3], b_ghost_at_a[3], a_ghost_at_b[3];
    for (int d = 0; d < 3; d++) {
      a[d] = 0.25 * u(gen);
      b[d] = 0.25 * u(gen);
      b_ghost_at_a[d] = b[d] + image[d];
      a_ghost_at_b[d] = a[d] - image[d];
    }
    bool same = true;
    for (int d = 0; d < 3; d++) same = same && b_ghost_at_a[d] == a[d];
    if (same) continue;
    EXPECT_NE(ghost_above(b_ghost_at_a, a), ghost_above(a_ghost_at_b, b)) << "trial " << trial;
    taken_here += ghost_above(b_ghost_at_a, a);
  }
  EXPECT_GT(taken_here, 100);
  EXPECT_LT(taken_here, 900);
}
