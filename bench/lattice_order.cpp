/* ----------------------------------------------------------------------
   bench/lattice_order.cpp: the two bond passes of a quiet elastic step (no bond near a
   threshold, no history, no tallies: most steps of most particles) in two layouts, on one
   simple cubic lattice with the horizon 3 dx of every scene of the paper (122 partners):

   - the pair list, as pair peri/lps-visco keeps it (pair_peri_lps_visco_dilatation.cpp,
     quiet_pair_forces in pair_peri_lps_visco_forces.cpp): per particle i its partners j > i,
     each bond's r0, both ends' weights and the dilatation pass's e and 1 / r; the partners'
     positions gathered and their sums scattered by index, the square roots in a SIMD loop;
   - the lattice order: the sites in lexicographic order (x fastest), the positions, the
     coefficients, theta and the forces in one array each (padded), eight consecutive sites
     of a row at a time, one stencil offset (dx, dy, dz) after another. The partners of the
     eight are eight consecutive sites: plain vector loads and stores, no gather, no scatter.
     Nothing is kept per bond but one bit (intact); r, e and 1 / r are formed again in the
     force pass, the weight is the offset's.

   Why: the list's passes take 12-14 cycles per pair bond and pass on this project's machine,
   bound by the instructions per bond of the gathers and scatters (doc/performance-experiments.md:
   neither fewer bytes, nor the partners' cache, nor huge pages moved them), and AVX-512's
   own gathers and scatters are slower still there (the force loop 2.1x its time, tried). The
   lattice order takes them out. It changes the order of the sums (not bit for bit): the check
   below compares the two layouts' theta and forces to round-off.

     g++ -O3 -ffp-contract=off -o /tmp/lattice_order bench/lattice_order.cpp
     taskset -c 0 /tmp/lattice_order [nx ny nz] [rounds]

   Exits 1 where the layouts differ beyond 1e-12 of the largest value, 2 on a bad argument.
   The lattice form needs AVX-512F (it reports and exits 0 without it).
------------------------------------------------------------------------- */

#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#define RESTRICT __restrict__

static constexpr int HORIZON_SITES = 3;    // the horizon 3 dx (3.0001 dx in the scenes)
static constexpr int CHUNK = 64;           // the list's bonds per SIMD chunk, as the package's

/* ---------------------------------------------------------------------- */
// the pair list: the package's layout

struct PairList {
  std::vector<int> start, partner;
  std::vector<double> length0, weight, weight_partner, extension, inverse_length;
};

// the package's middle loop of the dilatation pass (lengths_and_terms): SIMD clones
__attribute__((target_clones("avx512f", "avx2", "default"))) static void
lengths_and_terms(int count, const double *RESTRICT squared, const double *RESTRICT length0,
                  double *RESTRICT extension, double *RESTRICT inverse_length,
                  double *RESTRICT term)
{
  for (int k = 0; k < count; k++) {
    const double r = std::sqrt(squared[k]);
    const double e = r - length0[k];
    extension[k] = e;
    inverse_length[k] = 1.0 / r;
    term[k] = length0[k] * e;
  }
}

static void list_dilatation(PairList &l, int n, const double *RESTRICT xp,
                            double *RESTRICT theta)
{
  const int *RESTRICT partner = l.partner.data();
  const double *RESTRICT length0 = l.length0.data();
  const double *RESTRICT weight = l.weight.data();
  const double *RESTRICT weight_partner = l.weight_partner.data();
  double squared[CHUNK], term[CHUNK];
  for (int i = 0; i < n; i++) {
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    double sum = 0.0;
    for (int first = l.start[i]; first < l.start[i + 1]; first += CHUNK) {
      const int count = std::min(CHUNK, l.start[i + 1] - first);
      for (int k = 0; k < count; k++) {
        const int j = partner[first + k];
        const double dx = xi - xp[3 * j], dy = yi - xp[3 * j + 1], dz = zi - xp[3 * j + 2];
        squared[k] = dx * dx + dy * dy + dz * dz;
      }
      lengths_and_terms(count, squared, length0 + first, l.extension.data() + first,
                        l.inverse_length.data() + first, term);
      for (int k = 0; k < count; k++) {
        sum += weight[first + k] * term[k];
        theta[partner[first + k]] += weight_partner[first + k] * term[k];
      }
    }
    theta[i] += sum;
  }
}

// quiet_pair_forces without history, surface correction or tallies
static void list_forces(const PairList &l, int n, const double *RESTRICT xp,
                        const double *RESTRICT sum_term, const double *RESTRICT shear_term,
                        double *RESTRICT fp)
{
  const int *RESTRICT partner = l.partner.data();
  const double *RESTRICT length0 = l.length0.data();
  const double *RESTRICT extension = l.extension.data();
  const double *RESTRICT inverse_length = l.inverse_length.data();
  const double *RESTRICT weight = l.weight.data();
  const double *RESTRICT weight_partner = l.weight_partner.data();
  for (int i = 0; i < n; i++) {
    const double xi = xp[3 * i], yi = xp[3 * i + 1], zi = xp[3 * i + 2];
    const double a_i = sum_term[i], b_i = shear_term[i];
    double fx = fp[3 * i], fy = fp[3 * i + 1], fz = fp[3 * i + 2];
    for (int b = l.start[i]; b < l.start[i + 1]; b++) {
      const int j = partner[b];
      const double dx = xi - xp[3 * j], dy = yi - xp[3 * j + 1], dz = zi - xp[3 * j + 2];
      const double t = length0[b] * (a_i + sum_term[j]) + (b_i + shear_term[j]) * extension[b];
      const double s = -t * inverse_length[b];
      const double force_i = s * weight[b], force_j = s * weight_partner[b];
      fx += dx * force_i;
      fy += dy * force_i;
      fz += dz * force_i;
      fp[3 * j] -= dx * force_j;
      fp[3 * j + 1] -= dy * force_j;
      fp[3 * j + 2] -= dz * force_j;
    }
    fp[3 * i] = fx;
    fp[3 * i + 1] = fy;
    fp[3 * i + 2] = fz;
  }
}

/* ---------------------------------------------------------------------- */
// the lattice order

struct LatticeBonds {
  int offsets, blocks;
  std::vector<int> offset;                 // the stencil's half (q > p) in site numbers
  std::vector<double> length0, weight;     // per offset
  std::vector<unsigned char> intact;       // per block and offset: the lanes with a bond
};

// one array per quantity, 'pad' sites on both sides, so that a block's partners at any offset
// stay in the array (their lanes are masked where they are not bonds)
struct SiteArray {
  std::vector<double> v;
  int pad;
  SiteArray(int n, int pad) : v(n + 2 * pad + 8, 0.0), pad(pad) {}
  double *at() { return v.data() + pad; }
  void zero() { std::fill(v.begin(), v.end(), 0.0); }
};

__attribute__((target("avx512f"))) static void
lattice_dilatation(const LatticeBonds &s, const double *RESTRICT xs, const double *RESTRICT ys,
                   const double *RESTRICT zs, double *RESTRICT theta)
{
  const unsigned char *RESTRICT intact = s.intact.data();
  for (int block = 0; block < s.blocks; block++) {
    const int p = 8 * block;
    const __m512d xi = _mm512_loadu_pd(xs + p), yi = _mm512_loadu_pd(ys + p),
                  zi = _mm512_loadu_pd(zs + p);
    __m512d own = _mm512_setzero_pd();
    const unsigned char *lanes = intact + (size_t) block * s.offsets;
    for (int k = 0; k < s.offsets; k++) {
      const int q = p + s.offset[k];
      const __m512d dx = _mm512_sub_pd(xi, _mm512_loadu_pd(xs + q));
      const __m512d dy = _mm512_sub_pd(yi, _mm512_loadu_pd(ys + q));
      const __m512d dz = _mm512_sub_pd(zi, _mm512_loadu_pd(zs + q));
      const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz)));
      const __m512d r0 = _mm512_set1_pd(s.length0[k]);
      const __m512d term = _mm512_maskz_mul_pd(
          lanes[k], _mm512_set1_pd(s.weight[k]), _mm512_mul_pd(r0, _mm512_sub_pd(r, r0)));
      own = _mm512_add_pd(own, term);
      _mm512_storeu_pd(theta + q, _mm512_add_pd(_mm512_loadu_pd(theta + q), term));
    }
    _mm512_storeu_pd(theta + p, _mm512_add_pd(_mm512_loadu_pd(theta + p), own));
  }
}

__attribute__((target("avx512f"))) static void
lattice_forces(const LatticeBonds &s, const double *RESTRICT xs, const double *RESTRICT ys,
               const double *RESTRICT zs, const double *RESTRICT sum_term,
               const double *RESTRICT shear_term, double *RESTRICT fx, double *RESTRICT fy,
               double *RESTRICT fz)
{
  const unsigned char *RESTRICT intact = s.intact.data();
  for (int block = 0; block < s.blocks; block++) {
    const int p = 8 * block;
    const __m512d xi = _mm512_loadu_pd(xs + p), yi = _mm512_loadu_pd(ys + p),
                  zi = _mm512_loadu_pd(zs + p);
    const __m512d a_i = _mm512_loadu_pd(sum_term + p), b_i = _mm512_loadu_pd(shear_term + p);
    __m512d own_x = _mm512_setzero_pd(), own_y = own_x, own_z = own_x;
    const unsigned char *lanes = intact + (size_t) block * s.offsets;
    for (int k = 0; k < s.offsets; k++) {
      const int q = p + s.offset[k];
      const __m512d dx = _mm512_sub_pd(xi, _mm512_loadu_pd(xs + q));
      const __m512d dy = _mm512_sub_pd(yi, _mm512_loadu_pd(ys + q));
      const __m512d dz = _mm512_sub_pd(zi, _mm512_loadu_pd(zs + q));
      const __m512d r = _mm512_sqrt_pd(_mm512_add_pd(
          _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz)));
      const __m512d r0 = _mm512_set1_pd(s.length0[k]);
      const __m512d t = _mm512_add_pd(
          _mm512_mul_pd(r0, _mm512_add_pd(a_i, _mm512_loadu_pd(sum_term + q))),
          _mm512_mul_pd(_mm512_add_pd(b_i, _mm512_loadu_pd(shear_term + q)),
                        _mm512_sub_pd(r, r0)));
      // -t w / r, zero where there is no bond (the weight: one value per offset)
      const __m512d force = _mm512_maskz_div_pd(
          lanes[k], _mm512_mul_pd(t, _mm512_set1_pd(-s.weight[k])), r);
      own_x = _mm512_add_pd(own_x, _mm512_mul_pd(dx, force));
      own_y = _mm512_add_pd(own_y, _mm512_mul_pd(dy, force));
      own_z = _mm512_add_pd(own_z, _mm512_mul_pd(dz, force));
      _mm512_storeu_pd(fx + q, _mm512_sub_pd(_mm512_loadu_pd(fx + q), _mm512_mul_pd(dx, force)));
      _mm512_storeu_pd(fy + q, _mm512_sub_pd(_mm512_loadu_pd(fy + q), _mm512_mul_pd(dy, force)));
      _mm512_storeu_pd(fz + q, _mm512_sub_pd(_mm512_loadu_pd(fz + q), _mm512_mul_pd(dz, force)));
    }
    _mm512_storeu_pd(fx + p, _mm512_add_pd(_mm512_loadu_pd(fx + p), own_x));
    _mm512_storeu_pd(fy + p, _mm512_add_pd(_mm512_loadu_pd(fy + p), own_y));
    _mm512_storeu_pd(fz + p, _mm512_add_pd(_mm512_loadu_pd(fz + p), own_z));
  }
}

/* ---------------------------------------------------------------------- */

template <class F> static double seconds(F f)
{
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

static double median(std::vector<double> v)
{
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int main(int argc, char **argv)
{
  if (argc != 1 && argc != 4 && argc != 5) {
    fprintf(stderr, "usage: lattice_order [nx ny nz] [rounds]\n");
    return 2;
  }
  const int nx = argc > 1 ? atoi(argv[1]) : 64, ny = argc > 1 ? atoi(argv[2]) : 64,
            nz = argc > 1 ? atoi(argv[3]) : 64, rounds = argc > 4 ? atoi(argv[4]) : 3;
  if (nx < 8 || ny < 1 || nz < 1 || rounds < 1) {
    fprintf(stderr, "lattice_order: nx >= 8, ny, nz, rounds >= 1 (got %d %d %d %d)\n", nx, ny,
            nz, rounds);
    return 2;
  }
  const int n = nx * ny * nz, H = HORIZON_SITES;
  const double dx = 0.3e-3;

  // the sites strained by 1e-4 in x and displaced by up to 1e-4 dx at random; the particles'
  // coefficients A = 3 p / m - b theta / 3 and b = 15 G / m of glass's order, varied by 1 %
  std::mt19937 random(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> x(3 * (size_t) n), sum_term(n), shear_term(n);
  for (int p = 0; p < n; p++) {
    const int i = p % nx, j = (p / nx) % ny, k = p / (nx * ny);
    x[3 * p] = i * dx * (1.0 + 1e-4) + 1e-4 * dx * unit(random);
    x[3 * p + 1] = j * dx + 1e-4 * dx * unit(random);
    x[3 * p + 2] = k * dx + 1e-4 * dx * unit(random);
    sum_term[p] = 1e15 * (1.0 + 0.01 * unit(random));
    shear_term[p] = 3e18 * (1.0 + 0.01 * unit(random));
  }

  // the stencil's half (site number q > p), in the order the lattice passes take it: seven
  // interleaved runs, so that offsets next to each other in a row (overlapping vectors) are
  // not taken one after the other (their stores would not forward to the next loads: 1.1x)
  std::vector<int> di, dj, dk;
  for (int c = -H; c <= H; c++)
    for (int b = -H; b <= H; b++)
      for (int a = -H; a <= H; a++)
        if (a * a + b * b + c * c <= H * H && a + nx * (b + ny * c) > 0) {
          di.push_back(a);
          dj.push_back(b);
          dk.push_back(c);
        }
  const int offsets = (int) di.size();
  std::vector<int> order;
  for (int run = 0; run < 7; run++)
    for (int k = run; k < offsets; k += 7) order.push_back(k);
  auto length0_of = [&](int k) {
    return dx * std::sqrt((double) (di[k] * di[k] + dj[k] * dj[k] + dk[k] * dk[k]));
  };
  // omega beta V_j of the scenes' equal volumes, omega = 1 / r0 (the package's influence
  // function is the user's; the passes do not depend on its form)
  auto weight_of = [&](int k) { return dx * dx * dx / length0_of(k); };
  auto partner_of = [&](int p, int k) {
    const int i = p % nx + di[k], j = (p / nx) % ny + dj[k], l = p / (nx * ny) + dk[k];
    return (i < 0 || j < 0 || l < 0 || i >= nx || j >= ny || l >= nz) ? -1
                                                                       : i + nx * (j + ny * l);
  };

  // the pair list in the family's order (lexicographic offsets)
  PairList list;
  list.start.push_back(0);
  for (int p = 0; p < n; p++) {
    for (int k = 0; k < offsets; k++) {
      const int q = partner_of(p, k);
      if (q < 0) continue;
      list.partner.push_back(q);
      list.length0.push_back(length0_of(k));
      list.weight.push_back(weight_of(k));
      list.weight_partner.push_back(weight_of(k));
    }
    list.start.push_back((int) list.partner.size());
  }
  const size_t bonds = list.partner.size();
  list.extension.assign(bonds, 0.0);
  list.inverse_length.assign(bonds, 0.0);

  // the lattice form
  LatticeBonds lattice;
  lattice.offsets = offsets;
  lattice.blocks = (n + 7) / 8;
  for (int k : order) {
    lattice.offset.push_back(di[k] + nx * (dj[k] + ny * dk[k]));
    lattice.length0.push_back(length0_of(k));
    lattice.weight.push_back(weight_of(k));
  }
  lattice.intact.assign((size_t) lattice.blocks * offsets, 0);
  for (int p = 0; p < n; p++)
    for (int m = 0; m < offsets; m++)
      if (partner_of(p, order[m]) >= 0)
        lattice.intact[(size_t) (p / 8) * offsets + m] |= (unsigned char) (1u << (p % 8));
  const int pad = nx * ny * H + nx * H + H + 8;
  SiteArray xs(n, pad), ys(n, pad), zs(n, pad), as(n, pad), bs(n, pad), theta_lattice(n, pad),
      fx(n, pad), fy(n, pad), fz(n, pad);
  for (int p = 0; p < n; p++) {
    xs.at()[p] = x[3 * p];
    ys.at()[p] = x[3 * p + 1];
    zs.at()[p] = x[3 * p + 2];
    as.at()[p] = sum_term[p];
    bs.at()[p] = shear_term[p];
  }
  const size_t slots = (size_t) lattice.blocks * 8 * offsets;
  printf("%d x %d x %d sites, %zu pair bonds, %d offsets: %.1f %% of the lattice form's "
         "slots are bonds\n",
         nx, ny, nz, bonds, offsets, 100.0 * bonds / slots);

  const bool avx512 = __builtin_cpu_supports("avx512f");
  std::vector<double> theta_list(n, 0.0), f_list(3 * (size_t) n, 0.0);
  auto run_list = [&] {
    std::fill(theta_list.begin(), theta_list.end(), 0.0);
    std::fill(f_list.begin(), f_list.end(), 0.0);
    const double d = seconds([&] { list_dilatation(list, n, x.data(), theta_list.data()); });
    const double f = seconds(
        [&] { list_forces(list, n, x.data(), sum_term.data(), shear_term.data(), f_list.data()); });
    return std::make_pair(d, f);
  };
  auto run_lattice = [&] {
    theta_lattice.zero();
    fx.zero();
    fy.zero();
    fz.zero();
    const double d = seconds(
        [&] { lattice_dilatation(lattice, xs.at(), ys.at(), zs.at(), theta_lattice.at()); });
    const double f = seconds([&] {
      lattice_forces(lattice, xs.at(), ys.at(), zs.at(), as.at(), bs.at(), fx.at(), fy.at(),
                     fz.at());
    });
    return std::make_pair(d, f);
  };

  run_list();
  if (!avx512) {
    printf("no AVX-512F on this machine: the lattice form is not run\n");
    return 0;
  }
  run_lattice();
  double theta_max = 0.0, theta_diff = 0.0, f_max = 0.0, f_diff = 0.0;
  for (int p = 0; p < n; p++) {
    theta_max = std::max(theta_max, std::fabs(theta_list[p]));
    theta_diff = std::max(theta_diff, std::fabs(theta_list[p] - theta_lattice.at()[p]));
    const double f[3] = {fx.at()[p], fy.at()[p], fz.at()[p]};
    for (int c = 0; c < 3; c++) {
      f_max = std::max(f_max, std::fabs(f_list[3 * p + c]));
      f_diff = std::max(f_diff, std::fabs(f_list[3 * p + c] - f[c]));
    }
  }
  printf("the layouts' largest difference: theta %.2e, forces %.2e of the largest value\n",
         theta_diff / theta_max, f_diff / f_max);

  std::vector<double> ld, lf, sd, sf;
  for (int round = 0; round < rounds; round++) {
    const auto l = run_list();
    const auto s = run_lattice();
    ld.push_back(l.first);
    lf.push_back(l.second);
    sd.push_back(s.first);
    sf.push_back(s.second);
  }
  const double ns = 1e9 / (double) bonds;
  printf("ns per pair bond (median of %d rounds) | dilatation pass | force pass | both\n", rounds);
  printf("pair list     | %.2f | %.2f | %.2f\n", median(ld) * ns, median(lf) * ns,
         (median(ld) + median(lf)) * ns);
  printf("lattice order | %.2f | %.2f | %.2f\n", median(sd) * ns, median(sf) * ns,
         (median(sd) + median(sf)) * ns);
  printf("list / lattice | %.2fx | %.2fx | %.2fx\n", median(ld) / median(sd),
         median(lf) / median(sf), (median(ld) + median(lf)) / (median(sd) + median(sf)));
  const bool same = theta_diff <= 1e-12 * theta_max && f_diff <= 1e-12 * f_max;
  if (!same) printf("the layouts differ beyond round-off\n");
  return same ? 0 : 1;
}
