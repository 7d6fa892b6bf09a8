/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   PeriVisco::LatticeBonds (peri_lattice_bonds.h): the sites, the bonds' bits, and the two bond
   passes in lattice order, as AVX-512 loops where the processor has it and as the same
   arithmetic lane by lane where it does not (the same bits: IEEE operations, no FMA, no sum
   reordered between the two).
------------------------------------------------------------------------- */

#include "peri_lattice_bonds.h"

#include "peri_lps_kernel.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define PERI_LATTICE_AVX512 1
#include <immintrin.h>
#endif

using namespace LAMMPS_NS;
using namespace PeriVisco;

static constexpr int LANES = 8;

/* ---------------------------------------------------------------------- */

std::string LatticeBonds::place_sites(int n, double **x0, double lc)
{
  nall = n;
  atom_site.assign(n, -1);
  site_coordinates.assign(3 * (size_t) n, 0);
  if (!(lc > 0.0)) return "the lattice spacing is not known (no lattice command)";
  double lo[3] = {0.0, 0.0, 0.0};
  for (int d = 0; d < 3; d++) {
    lo[d] = std::numeric_limits<double>::infinity();
    for (int a = 0; a < n; a++) lo[d] = std::min(lo[d], x0[a][d]);
  }
  std::int64_t extent[3] = {1, 1, 1};
  for (int a = 0; a < n; a++)
    for (int d = 0; d < 3; d++) {
      std::int64_t c;
      if (!on_lattice(x0[a][d], lo[d], lc, c))
        return "a particle's reference position is not a site of a simple cubic lattice of "
               "the lattice command's spacing";
      extent[d] = std::max(extent[d], c + 1);
      // (a box of more than 2^30 sites is refused below, before these are read)
      site_coordinates[3 * (size_t) a + d] = (int) std::min(c, (std::int64_t) (1 << 30));
    }
  const std::int64_t sites = extent[0] * extent[1] * extent[2];
  // a box mostly empty would cost more than the bonds it holds (and a huge one memory)
  if (sites > 16 * (std::int64_t) std::max(n, 1) + 4096 || sites > (1 << 30))
    return "the particles fill less than 1/16 of the box of lattice sites they take";
  // the lattice's axes in the order of the numbering: that of the fewest blocks of eight
  // sites with a particle (choose_axis_order), x y z unless another has 5 % fewer
  choose_axis_order(n, extent, axis_order);
  const int *axis = axis_order;
  box_nx = (int) extent[axis[0]];
  box_ny = (int) extent[axis[1]];
  box_nz = (int) extent[axis[2]];
  for (int a = 0; a < n; a++) {
    int *c = &site_coordinates[3 * (size_t) a];
    const int physical[3] = {c[0], c[1], c[2]};
    for (int d = 0; d < 3; d++) c[d] = physical[axis[d]];
  }
  nsites = (int) sites;
  site_atom.assign(nsites, -1);
  for (int a = 0; a < n; a++) {
    const int *c = &site_coordinates[3 * (size_t) a];
    const std::int64_t s = c[0] + (std::int64_t) box_nx * (c[1] + (std::int64_t) box_ny * c[2]);
    if (site_atom[s] >= 0) return "two particles have the same reference position";
    site_atom[s] = a;
    atom_site[a] = (int) s;
  }
  return "";
}

/* ----------------------------------------------------------------------
   the order of the lattice's axes in the site numbering (axis[0] fastest): the passes take
   eight consecutive sites at a time, so a block of eight that holds few particles (the ends of
   the rows of a round or slanted body) costs nearly as much as a full one. Each of the six
   orders is counted by its blocks with a particle: x y z is kept unless another has 5 % fewer,
   so that a scene whose order gains little keeps its sums' order (a box of particles has the
   same count in every order; the paper's plate, examples/lg-plate, with its supports, has 4.5 %
   fewer with y fastest at dx 1 mm, 0.4 % at 0.3 mm, 6 % and 0.8 % per rank on 2 ranks).
   LAMMPS's examples/peri cylinder, its axis along y: 555 blocks in x y z, 457 with y fastest,
   28,356 against 24,381 offsets of blocks with a bond (lanes 74 % against 86 % full); its 1000
   steps of bench/in.cylinder 1.14x faster (peri/lps-visco and peri/lps-tc, kernel lattice)
------------------------------------------------------------------------- */

void LatticeBonds::choose_axis_order(int n, const std::int64_t *extent, int *axis) const
{
  static const int orders[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1},
                                   {2, 1, 0}};
  const std::int64_t sites = extent[0] * extent[1] * extent[2];
  std::vector<unsigned char> taken((size_t) ((sites + LANES - 1) / LANES));
  std::int64_t best = -1;
  for (int o = 0; o < 6; o++) {
    const int *order = orders[o];
    std::fill(taken.begin(), taken.end(), 0);
    std::int64_t count = 0;
    for (int a = 0; a < n; a++) {
      const int *c = &site_coordinates[3 * (size_t) a];
      const std::int64_t s =
          c[order[0]] + extent[order[0]] * (c[order[1]] + extent[order[1]] * c[order[2]]);
      unsigned char &t = taken[(size_t) (s / LANES)];
      count += !t;
      t = 1;
    }
    if (o == 0 || 100 * count < 95 * best) {
      best = count;
      for (int d = 0; d < 3; d++) axis[d] = order[d];
    }
  }
}

std::string LatticeBonds::begin_bonds(double reach)
{
  stencil = (int) std::floor(reach);
  if (stencil < 1) return "the horizon is less than one lattice spacing";
  const int side = 2 * stencil + 1;
  offset_index.assign((size_t) side * side * side, -1);
  // the half of the stencil towards higher site numbers, in their order in memory, then in
  // seven interleaved runs of it: two offsets next to each other in a row (overlapping
  // vectors) do not follow each other, as a store that a load overlaps only in part is not
  // forwarded to it (1.1x the force pass's time in bench/lattice_order.cpp)
  std::vector<int> di, dj, dk, site;
  for (int c = -stencil; c <= stencil; c++)
    for (int b = -stencil; b <= stencil; b++)
      for (int a = -stencil; a <= stencil; a++) {
        const int linear = a + box_nx * (b + box_ny * c);
        if (linear <= 0 || a * a + b * b + c * c > reach * reach * (1.0 + 1.0e-12)) continue;
        di.push_back(a);
        dj.push_back(b);
        dk.push_back(c);
        site.push_back(linear);
      }
  const int count = (int) site.size();
  std::vector<int> by_site(count);
  for (int k = 0; k < count; k++) by_site[k] = k;
  std::sort(by_site.begin(), by_site.end(), [&](int a, int b) { return site[a] < site[b]; });
  offset_site.clear();
  offset_di.clear();
  offset_dj.clear();
  offset_dk.clear();
  for (int run = 0; run < 7; run++)
    for (int m = run; m < count; m += 7) {
      const int k = by_site[m];
      offset_index[((size_t) (dk[k] + stencil) * side + (dj[k] + stencil)) * side +
                   (di[k] + stencil)] = (int) offset_site.size();
      offset_site.push_back(site[k]);
      offset_di.push_back(di[k]);
      offset_dj.push_back(dj[k]);
      offset_dk.push_back(dk[k]);
    }
  length0.assign(count, 0.0);
  omega_beta.assign(count, 0.0);

  blocks = (nsites + LANES - 1) / LANES;
  intact.assign((size_t) blocks * count, 0);
  history_block.assign(blocks, -1);
  history_block_list.clear();
  history_intact.clear();
  back_extension.clear();
  folded_extension.clear();
  int farthest = 0;
  for (int s : offset_site) farthest = std::max(farthest, s);
  // a block's partners at the farthest offset, eight sites on
  site_pad = blocks * LANES + farthest + LANES;
  for (auto *v : {&xs, &ys, &zs, &sum_term, &shear_term, &volume, &screen_t, &screen_c, &local,
                  &theta_site, &weight_e_e, &fx, &fy, &fz, &fold_site, &fold_product,
                  &back_energy_term, &back_term, &back_r0, &weight_d_d})
    v->assign(site_pad, 0.0);
  return "";
}

// the bond's offset from its end with the smaller site number p; -1 where it is not one of the
// stencil's
int LatticeBonds::vector_of(int i, int j, int &p) const
{
  const int a = atom_site[i] < atom_site[j] ? i : j, b = a == i ? j : i;
  p = atom_site[a];
  const int *ca = &site_coordinates[3 * (size_t) a], *cb = &site_coordinates[3 * (size_t) b];
  return offset_of(cb[0] - ca[0], cb[1] - ca[1], cb[2] - ca[2]);
}

int LatticeBonds::set_bond(int i, int j, bool bonded)
{
  if (intact.empty()) return -1;
  int p;
  const int k = vector_of(i, j, p);
  if (k < 0) return -1;
  const unsigned char bit = (unsigned char) (1u << (p % LANES));
  auto set = [&](unsigned char &lanes) {
    lanes = bonded ? (unsigned char) (lanes | bit) : (unsigned char) (lanes & ~bit);
  };
  set(intact[(size_t) (p / LANES) * offset_site.size() + k]);
  // (a bond is an elastic one or a history one: clearing takes both bits)
  const int h = history_block[p / LANES];
  if (!bonded && h >= 0) set(history_intact[(size_t) h * offset_site.size() + k]);
  return k;
}

// set_bond's bits, without a call and a branch on which end has the smaller site number per
// bond (half of a particle's partners have a smaller one, in no order a branch predictor
// finds): the vector from i, turned round where the partner's site is the smaller
void LatticeBonds::add_bonds(int i, const int *partner, int n, int *offset, long *place)
{
  const bool history = place != nullptr;
  if (intact.empty()) {
    for (int m = 0; m < n; m++) offset[m] = -1;
    if (history)
      for (int m = 0; m < n; m++) place[m] = -1;
    return;
  }
  const size_t count = offset_site.size();
  const int site_i = atom_site[i];
  const int *ci = &site_coordinates[3 * (size_t) i];
  for (int m = 0; m < n; m++) {
    const int j = partner[m], site_j = atom_site[j];
    const int *cj = &site_coordinates[3 * (size_t) j];
    const bool from_i = site_i < site_j;
    const int sign = from_i ? 1 : -1, p = from_i ? site_i : site_j;
    const int k = offset_of(sign * (cj[0] - ci[0]), sign * (cj[1] - ci[1]), sign * (cj[2] - ci[2]));
    offset[m] = k;
    if (history) place[m] = -1;
    if (k < 0) continue;
    const unsigned char bit = (unsigned char) (1u << (p % LANES));
    if (!history) {
      intact[(size_t) (p / LANES) * count + k] |= bit;
      continue;
    }
    // the block's first history bond gives it its rows of bits, eb and e - fold eb
    int &h = history_block[p / LANES];
    if (h < 0) {
      h = (int) history_block_list.size();
      history_block_list.push_back(p / LANES);
      history_intact.resize(history_intact.size() + count, 0);
      back_extension.resize(back_extension.size() + count * LANES, 0.0);
      folded_extension.resize(folded_extension.size() + count * LANES, 0.0);
    }
    history_intact[(size_t) h * count + k] |= bit;
    place[m] = (long) (((size_t) h * count + k) * LANES + p % LANES);
  }
}

void LatticeBonds::finish_bonds(int nlocal, const double *v, const double *st, const double *sc,
                                const double *fold, bool back)
{
  history_back = back;
  for (int a = 0; a < nall; a++) {
    const int s = atom_site[a];
    local[s] = a < nlocal ? 1.0 : 0.0;
    volume[s] = v[a];
    screen_t[s] = st[a];
    screen_c[s] = sc[a];
    fold_site[s] = fold ? fold[a] : 0.0;
    fold_product[s] = fold_site[s] * (1.0 - fold_site[s]);
  }
  const size_t count = offset_site.size();
  block_bonded.assign(blocks, 0);
  for (int b = 0; b < blocks; b++)
    for (size_t k = 0; k < count && !block_bonded[b]; k++)
      block_bonded[b] = intact[b * count + k] != 0;
  bonded_blocks = 0;
  for (int b = 0; b < blocks; b++) bonded_blocks += block_bonded[b];
}

// the same local particles, other ghosts (PairPeriLPSVisco::renumber_ghost_partners): each ghost
// site's particle at its new index, or none where it is gone (its bits are clear: a bond to it
// would have been lost); a ghost new here takes no site (it has no bond with a local particle)
void LatticeBonds::renumber_ghosts(int nlocal, const std::vector<int> &renumbering, int n)
{
  std::vector<int> site(n, -1), coordinates(3 * (size_t) n, 0);
  auto move = [&](int from, int to) {
    site[to] = atom_site[from];
    for (int d = 0; d < 3; d++)
      coordinates[3 * (size_t) to + d] = site_coordinates[3 * (size_t) from + d];
  };
  for (int a = 0; a < nlocal; a++) move(a, a);
  for (int g = nlocal; g < nall; g++) {
    const int s = atom_site[g], a = renumbering[g - nlocal];
    if (s >= 0) site_atom[s] = a;
    if (a >= 0) move(g, a);
  }
  atom_site.swap(site);
  site_coordinates.swap(coordinates);
  nall = n;
}

void LatticeBonds::gather_positions(double **x)
{
  for (int a = 0; a < nall; a++) {
    const int s = atom_site[a];
    if (s < 0) continue;
    xs[s] = x[a][0];
    ys[s] = x[a][1];
    zs[s] = x[a][2];
  }
}

/* ----------------------------------------------------------------------
   the passes' loops. A lane is site p + l of block p and its partner q + l, q = p + offset;
   the arithmetic is the pair list's (lengths_and_terms, quiet_pair_forces), lane by lane:
     r = |x_p - x_q|, e = PeriVisco::bond_extension(r, r0), theta: w r0 e to both ends,
     t = r0 (A_p + A_q) + (b_p + b_q) e, s = -t / r (inverse_or_zero), f_p += s w_p (x_p - x_q),
     f_q -= s w_q (x_p - x_q), w_p = omega beta V_q, w_q = omega beta V_p.
   The screen is the dilatation pass's: e beyond the ends' smaller thresholds, or r < contact_max
   and r < 0.9 r0. ENERGY (dilatation): the sums w e^2 to both ends as well (the energy from the
   force states, LatticeBonds::forces). VIRIAL (forces): the bonds with one local end noted for
   their correction (GhostEnds)
------------------------------------------------------------------------- */

struct LatticeBonds::Arrays {
  const double *xs, *ys, *zs, *volume, *sum_term, *shear_term, *screen_t, *screen_c, *local;
  double *theta, *weight_e_e, *fx, *fy, *fz;
  const unsigned char *intact, *block_bonded;
  const int *offset_site;
  const double *length0, *omega_beta;
  int blocks, offsets;
  // the history bonds (LatticeBonds::add_bonds with history) and the relaxation step of the
  // dilatation pass
  const unsigned char *history_intact;
  const int *history_block_list;
  double *back_extension, *folded_extension;
  const double *fold_site;
  int history_blocks;
  double relaxed, beta;
  const double *fold_product, *back_term;
  double *back_r0, *weight_d_d;
};

namespace {
using Arrays = LatticeBonds::Arrays;

// the virial of the forces the pass leaves on the local sites, sum (x_p - c) (x) F_p, counts a
// bond with a ghost end whole at its local end, where ev_tally's share is half of del (x) F:
// PeriVisco::add_ghost_bond_virial's difference, (del / 2 - (x_i - c)) (x) F_i, is added bond by
// bond (the lanes of a process's boundary), each lane's into its own sums, lane_virial[6][LANES]
// in the bonds' order, so that the AVX-512 loop takes the eight lanes at once (the bonds with a
// ghost end took the block's force pass 1.07x its time on 2 ranks, one by one)
struct GhostEnds {
  const double *centre;
  double *lane_virial;
  // lane l's bond from site i to site j, whose forces are force_i and force_j (per volume)
  void add(const Arrays &a, int l, int i, int j, double dx, double dy, double dz,
           double force_i, double force_j) const
  {
    const bool local_i = a.local[i] != 0.0;
    const int end = local_i ? i : j;
    const double sign = local_i ? 1.0 : -1.0;
    const double arm[3] = {a.xs[end] - centre[0], a.ys[end] - centre[1], a.zs[end] - centre[2]};
    const double fpair = local_i ? force_i * a.volume[i] : force_j * a.volume[j];
    add_ghost_bond_virial(lane_virial + l, arm, sign * dx, sign * dy, sign * dz, fpair, LANES);
  }
};
}    // namespace

// which bonds a pass takes: the elastic ones, or the history bonds with their history folded
// into their extensions, or with their eb in the force state (LatticeBonds::finish_bonds)
enum { NO_HISTORY = 0, FOLDED_HISTORY, BACK_HISTORY };

// the blocks a pass takes: every block with a bond (the elastic bonds), or those with history
// bonds (HISTORY), and the block of the n-th of them with its rows of bits (and of history)
template <int HISTORY> static inline int pass_blocks(const Arrays &a)
{
  return HISTORY ? a.history_blocks : a.blocks;
}
template <int HISTORY>
static inline bool pass_block(const Arrays &a, int n, int &block, const unsigned char *&lanes)
{
  if (HISTORY) {
    block = a.history_block_list[n];
    lanes = a.history_intact + (size_t) n * a.offsets;
    return true;
  }
  block = n;
  lanes = a.intact + (size_t) n * a.offsets;
  return a.block_bonded[n] != 0;
}
// the history of the n-th history block's lanes at offset k: eb, then e - fold eb
static inline size_t history_row(const Arrays &a, int n, int k)
{
  return ((size_t) n * a.offsets + k) * LANES;
}

/* ----------------------------------------------------------------------
   HISTORY: the bonds with the split history, whose arithmetic is the pair list's
   lengths_and_terms_history (pair_peri_lps_visco_dilatation.cpp) per bond:
     e_old = E + fold eb_old, eb = eb_old + relaxed (e_old - eb_old) + beta (e - e_old),
     E = e - fold eb   (RelaxationStep::advance, the fold of the lane's site)
   kept for the force pass. FOLDED_HISTORY: its force state is the elastic one of E,
   r0 (A_p + A_q) + (b_p + b_q) E, and with ENERGY its sums for the energy from the force states
   (PeriVisco::folded_bond_energy_from_force) are w (E^2 + f (1 - f) eb^2) in place of w e^2 and
   w r0 eb (LatticeBonds::forces). BACK_HISTORY (fold 0, E = e): the force state
   PeriVisco::bond_force_state(r0, e, eb, ...), the elastic one less (g_p + g_q) eb, and with
   ENERGY the sums of PeriVisco::DeviatoricEnergySum, w d^2 and w r0 d of d = e - eb, beside
   w e^2 (LatticeBonds::add_energy_sums). The screen takes e itself
------------------------------------------------------------------------- */

template <bool ENERGY, int HISTORY> static void dilatation_lanes(const Arrays &a)
{
  for (int n = 0; n < pass_blocks<HISTORY>(a); n++) {
    int block;
    const unsigned char *lanes;
    if (!pass_block<HISTORY>(a, n, block, lanes)) continue;
    const int p = LANES * block;
    double own[LANES] = {}, own_e_e[LANES] = {};
    double own_r0_eb[LANES] = {}, own_d_d[LANES] = {};
    for (int k = 0; k < a.offsets; k++) {
      if (!lanes[k]) continue;
      const int q = p + a.offset_site[k];
      const double r0 = a.length0[k], omega_beta = a.omega_beta[k];
      double *back = HISTORY ? a.back_extension + history_row(a, n, k) : nullptr;
      double *folded = HISTORY ? a.folded_extension + history_row(a, n, k) : nullptr;
      for (int l = 0; l < LANES; l++) {
        if (!(lanes[k] >> l & 1)) continue;
        const double dx = a.xs[p + l] - a.xs[q + l], dy = a.ys[p + l] - a.ys[q + l],
                     dz = a.zs[p + l] - a.zs[q + l];
        const double r = sqrt(dx * dx + dy * dy + dz * dz);
        const double e = bond_extension(r, r0);
        double e_state = e, eb = 0.0;
        if (HISTORY) {
          const double fold = a.fold_site[p + l], eb_old = back[l];
          const double e_old = folded[l] + fold * eb_old;
          eb = eb_old + a.relaxed * (e_old - eb_old) + a.beta * (e - e_old);
          e_state = e - fold * eb;
          back[l] = eb;
          folded[l] = e_state;
        }
        const double term = r0 * e;
        const double w_p = omega_beta * a.volume[q + l], w_q = omega_beta * a.volume[p + l];
        own[l] += w_p * term;
        a.theta[q + l] += w_q * term;
        if (ENERGY) {
          const double e_e = HISTORY == FOLDED_HISTORY
              ? e_state * e_state + a.fold_product[p + l] * (eb * eb)
              : e * e;
          own_e_e[l] += w_p * e_e;
          a.weight_e_e[q + l] += w_q * e_e;
          // w r0 eb (folded), or w r0 d and w d^2 (back)
          const double d = e - eb, r0_eb = r0 * (HISTORY == BACK_HISTORY ? d : eb);
          if (HISTORY) {
            own_r0_eb[l] += w_p * r0_eb;
            a.back_r0[q + l] += w_q * r0_eb;
          }
          if (HISTORY == BACK_HISTORY) {
            own_d_d[l] += w_p * (d * d);
            a.weight_d_d[q + l] += w_q * (d * d);
          }
        }
      }
    }
    for (int l = 0; l < LANES; l++) {
      a.theta[p + l] += own[l];
      if (ENERGY) a.weight_e_e[p + l] += own_e_e[l];
      if (ENERGY && HISTORY) a.back_r0[p + l] += own_r0_eb[l];
      if (ENERGY && HISTORY == BACK_HISTORY) a.weight_d_d[p + l] += own_d_d[l];
    }
  }
}

template <bool VIRIAL, int HISTORY>
static void force_lanes(const Arrays &a, double contact_max,
                        std::vector<LatticeBonds::Flagged> &flagged, const GhostEnds &ghosts)
{
  for (int n = 0; n < pass_blocks<HISTORY>(a); n++) {
    int block;
    const unsigned char *lanes;
    if (!pass_block<HISTORY>(a, n, block, lanes)) continue;
    const int p = LANES * block;
    double own[3][LANES] = {};
    for (int k = 0; k < a.offsets; k++) {
      if (!lanes[k]) continue;
      const int q = p + a.offset_site[k];
      const double r0 = a.length0[k], omega_beta = a.omega_beta[k];
      const double *folded = HISTORY ? a.folded_extension + history_row(a, n, k) : nullptr;
      const double *back = HISTORY ? a.back_extension + history_row(a, n, k) : nullptr;
      for (int l = 0; l < LANES; l++) {
        if (!(lanes[k] >> l & 1)) continue;
        const int i = p + l, j = q + l;
        const double dx = a.xs[i] - a.xs[j], dy = a.ys[i] - a.ys[j], dz = a.zs[i] - a.zs[j];
        const double r = sqrt(dx * dx + dy * dy + dz * dz);
        const double e = bond_extension(r, r0);
        double t = r0 * (a.sum_term[i] + a.sum_term[j]) +
            (a.shear_term[i] + a.shear_term[j]) * (HISTORY ? folded[l] : e);
        if (HISTORY == BACK_HISTORY) t = t - (a.back_term[i] + a.back_term[j]) * back[l];
        const double s = -t * inverse_or_zero(r);
        const double force_i = s * (omega_beta * a.volume[j]);
        const double force_j = s * (omega_beta * a.volume[i]);
        own[0][l] += dx * force_i;
        own[1][l] += dy * force_i;
        own[2][l] += dz * force_i;
        a.fx[j] -= dx * force_j;
        a.fy[j] -= dy * force_j;
        a.fz[j] -= dz * force_j;
        const double st = std::min(a.screen_t[i], a.screen_t[j]);
        const double sc = std::min(a.screen_c[i], a.screen_c[j]);
        if ((e > st * r0) | (e < -(sc * r0)) | ((r < contact_max) & (r < 0.9 * r0)))
          flagged.push_back({i, k});
        if (VIRIAL && a.local[i] != a.local[j])
          ghosts.add(a, l, i, j, dx, dy, dz, force_i, force_j);
      }
    }
    for (int l = 0; l < LANES; l++) {
      a.fx[p + l] += own[0][l];
      a.fy[p + l] += own[1][l];
      a.fz[p + l] += own[2][l];
    }
  }
}

#if defined(PERI_LATTICE_AVX512)

#define AVX512 __attribute__((target("avx512f")))

AVX512 static inline __m512d negate(__m512d v)
{
  return _mm512_castsi512_pd(
      _mm512_xor_si512(_mm512_castpd_si512(v), _mm512_set1_epi64((long long) 1 << 63)));
}

// r and e = bond_extension(r, r0) of the eight lanes
AVX512 static inline void lengths(const Arrays &a, int p, int q, __m512d r0, __m512d &dx,
                                  __m512d &dy, __m512d &dz, __m512d &r, __m512d &e)
{
  dx = _mm512_sub_pd(_mm512_loadu_pd(a.xs + p), _mm512_loadu_pd(a.xs + q));
  dy = _mm512_sub_pd(_mm512_loadu_pd(a.ys + p), _mm512_loadu_pd(a.ys + q));
  dz = _mm512_sub_pd(_mm512_loadu_pd(a.zs + p), _mm512_loadu_pd(a.zs + q));
  r = _mm512_sqrt_pd(_mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                   _mm512_mul_pd(dz, dz)));
  const __m512d extension = _mm512_sub_pd(r, r0);
  const __mmask8 tiny =
      _mm512_cmp_pd_mask(_mm512_abs_pd(extension), _mm512_set1_pd(2.2204e-16), _CMP_LT_OQ);
  e = _mm512_mask_mov_pd(extension, tiny, _mm512_setzero_pd());
}

// a vector's value at both ends of its masked lanes: own (p's, summed over the offsets) and
// the partners' (q's, in memory)
AVX512 static inline void add_to_ends(__m512d &own, double *at_q, __mmask8 m, __m512d own_term,
                                      __m512d partner_term)
{
  own = _mm512_mask_add_pd(own, m, own, own_term);
  const __m512d now = _mm512_loadu_pd(at_q);
  _mm512_storeu_pd(at_q, _mm512_mask_add_pd(now, m, now, partner_term));
}

// a vector's value added to the masked lanes of eight sites in memory
AVX512 static inline void add_to_sites(double *at, __mmask8 m, __m512d term)
{
  const __m512d now = _mm512_loadu_pd(at);
  _mm512_storeu_pd(at, _mm512_mask_add_pd(now, m, now, term));
}

template <bool ENERGY, int HISTORY> AVX512 static void dilatation_avx512(const Arrays &a)
{
  const __m512d relaxed = _mm512_set1_pd(a.relaxed), beta = _mm512_set1_pd(a.beta);
  for (int n = 0; n < pass_blocks<HISTORY>(a); n++) {
    int block;
    const unsigned char *lanes;
    if (!pass_block<HISTORY>(a, n, block, lanes)) continue;
    const int p = LANES * block;
    const __m512d volume_p = _mm512_loadu_pd(a.volume + p);
    const __m512d fold = HISTORY ? _mm512_loadu_pd(a.fold_site + p) : _mm512_setzero_pd();
    __m512d own = _mm512_setzero_pd(), own_e_e = _mm512_setzero_pd();
    __m512d own_r0_eb = own, own_d_d = own;
    const __m512d fold_product = HISTORY == FOLDED_HISTORY && ENERGY
        ? _mm512_loadu_pd(a.fold_product + p)
        : _mm512_setzero_pd();
    for (int k = 0; k < a.offsets; k++) {
      const __mmask8 m = lanes[k];
      if (!m) continue;
      const int q = p + a.offset_site[k];
      const __m512d r0 = _mm512_set1_pd(a.length0[k]);
      const __m512d omega_beta = _mm512_set1_pd(a.omega_beta[k]);
      __m512d dx, dy, dz, r, e;
      lengths(a, p, q, r0, dx, dy, dz, r, e);
      __m512d e_state = e, eb = _mm512_setzero_pd();
      if (HISTORY) {
        double *back = a.back_extension + history_row(a, n, k);
        double *folded = a.folded_extension + history_row(a, n, k);
        const __m512d eb_old = _mm512_loadu_pd(back);
        const __m512d e_old = _mm512_add_pd(_mm512_loadu_pd(folded), _mm512_mul_pd(fold, eb_old));
        eb = _mm512_add_pd(
            _mm512_add_pd(eb_old, _mm512_mul_pd(relaxed, _mm512_sub_pd(e_old, eb_old))),
            _mm512_mul_pd(beta, _mm512_sub_pd(e, e_old)));
        e_state = _mm512_sub_pd(e, _mm512_mul_pd(fold, eb));
        _mm512_mask_storeu_pd(back, m, eb);
        _mm512_mask_storeu_pd(folded, m, e_state);
      }
      const __m512d term = _mm512_mul_pd(r0, e);
      const __m512d w_p = _mm512_mul_pd(omega_beta, _mm512_loadu_pd(a.volume + q));
      const __m512d w_q = _mm512_mul_pd(omega_beta, volume_p);
      add_to_ends(own, a.theta + q, m, _mm512_mul_pd(w_p, term), _mm512_mul_pd(w_q, term));
      if (ENERGY) {
        const __m512d e_e = HISTORY == FOLDED_HISTORY
            ? _mm512_add_pd(_mm512_mul_pd(e_state, e_state),
                            _mm512_mul_pd(fold_product, _mm512_mul_pd(eb, eb)))
            : _mm512_mul_pd(e, e);
        add_to_ends(own_e_e, a.weight_e_e + q, m, _mm512_mul_pd(w_p, e_e),
                    _mm512_mul_pd(w_q, e_e));
        const __m512d d = _mm512_sub_pd(e, eb);
        if (HISTORY) {
          const __m512d r0_eb = _mm512_mul_pd(r0, HISTORY == BACK_HISTORY ? d : eb);
          add_to_ends(own_r0_eb, a.back_r0 + q, m, _mm512_mul_pd(w_p, r0_eb),
                      _mm512_mul_pd(w_q, r0_eb));
        }
        if (HISTORY == BACK_HISTORY) {
          const __m512d d_d = _mm512_mul_pd(d, d);
          add_to_ends(own_d_d, a.weight_d_d + q, m, _mm512_mul_pd(w_p, d_d),
                      _mm512_mul_pd(w_q, d_d));
        }
      }
    }
    _mm512_storeu_pd(a.theta + p, _mm512_add_pd(_mm512_loadu_pd(a.theta + p), own));
    if (ENERGY) add_to_sites(a.weight_e_e + p, 0xff, own_e_e);
    if (ENERGY && HISTORY) add_to_sites(a.back_r0 + p, 0xff, own_r0_eb);
    if (ENERGY && HISTORY == BACK_HISTORY) add_to_sites(a.weight_d_d + p, 0xff, own_d_d);
  }
}

template <bool VIRIAL, int HISTORY>
AVX512 static void forces_avx512(const Arrays &a, double contact_max,
                                 std::vector<LatticeBonds::Flagged> &flagged,
                                 const GhostEnds &ghosts)
{
  const __m512d one = _mm512_set1_pd(1.0), zero = _mm512_setzero_pd();
  const __m512d contact = _mm512_set1_pd(contact_max), pressed = _mm512_set1_pd(0.9);
  for (int n = 0; n < pass_blocks<HISTORY>(a); n++) {
    int block;
    const unsigned char *lanes;
    if (!pass_block<HISTORY>(a, n, block, lanes)) continue;
    const int p = LANES * block;
    const __m512d a_p = _mm512_loadu_pd(a.sum_term + p), b_p = _mm512_loadu_pd(a.shear_term + p);
    const __m512d g_p = HISTORY == BACK_HISTORY ? _mm512_loadu_pd(a.back_term + p) : zero;
    const __m512d volume_p = _mm512_loadu_pd(a.volume + p);
    const __m512d screen_t_p = _mm512_loadu_pd(a.screen_t + p);
    const __m512d screen_c_p = _mm512_loadu_pd(a.screen_c + p);
    const __mmask8 local_p =
        VIRIAL ? _mm512_cmp_pd_mask(_mm512_loadu_pd(a.local + p), zero, _CMP_NEQ_OQ) : 0;
    __m512d own_x = zero, own_y = zero, own_z = zero;
    for (int k = 0; k < a.offsets; k++) {
      const __mmask8 m = lanes[k];
      if (!m) continue;
      const int q = p + a.offset_site[k];
      const __m512d r0 = _mm512_set1_pd(a.length0[k]);
      const __m512d omega_beta = _mm512_set1_pd(a.omega_beta[k]);
      __m512d dx, dy, dz, r, e;
      lengths(a, p, q, r0, dx, dy, dz, r, e);
      const __m512d e_state =
          HISTORY ? _mm512_loadu_pd(a.folded_extension + history_row(a, n, k)) : e;
      __m512d t = _mm512_add_pd(
          _mm512_mul_pd(r0, _mm512_add_pd(a_p, _mm512_loadu_pd(a.sum_term + q))),
          _mm512_mul_pd(_mm512_add_pd(b_p, _mm512_loadu_pd(a.shear_term + q)), e_state));
      if (HISTORY == BACK_HISTORY)
        t = _mm512_sub_pd(
            t, _mm512_mul_pd(_mm512_add_pd(g_p, _mm512_loadu_pd(a.back_term + q)),
                             _mm512_loadu_pd(a.back_extension + history_row(a, n, k))));
      const __mmask8 positive = _mm512_cmp_pd_mask(r, zero, _CMP_GT_OQ);
      const __m512d inverse = _mm512_maskz_div_pd(positive, one, r);
      const __m512d s = _mm512_mul_pd(negate(t), inverse);
      const __m512d force_p =
          _mm512_mul_pd(s, _mm512_mul_pd(omega_beta, _mm512_loadu_pd(a.volume + q)));
      const __m512d force_q = _mm512_mul_pd(s, _mm512_mul_pd(omega_beta, volume_p));
      own_x = _mm512_mask_add_pd(own_x, m, own_x, _mm512_mul_pd(dx, force_p));
      own_y = _mm512_mask_add_pd(own_y, m, own_y, _mm512_mul_pd(dy, force_p));
      own_z = _mm512_mask_add_pd(own_z, m, own_z, _mm512_mul_pd(dz, force_p));
      const __m512d fx_q = _mm512_loadu_pd(a.fx + q), fy_q = _mm512_loadu_pd(a.fy + q),
                    fz_q = _mm512_loadu_pd(a.fz + q);
      _mm512_storeu_pd(a.fx + q, _mm512_mask_sub_pd(fx_q, m, fx_q, _mm512_mul_pd(dx, force_q)));
      _mm512_storeu_pd(a.fy + q, _mm512_mask_sub_pd(fy_q, m, fy_q, _mm512_mul_pd(dy, force_q)));
      _mm512_storeu_pd(a.fz + q, _mm512_mask_sub_pd(fz_q, m, fz_q, _mm512_mul_pd(dz, force_q)));
      // the screen (rare: the tests after the pass)
      const __m512d st = _mm512_min_pd(screen_t_p, _mm512_loadu_pd(a.screen_t + q));
      const __m512d sc = _mm512_min_pd(screen_c_p, _mm512_loadu_pd(a.screen_c + q));
      const __mmask8 near =
          _mm512_cmp_pd_mask(e, _mm512_mul_pd(st, r0), _CMP_GT_OQ) |
          _mm512_cmp_pd_mask(e, negate(_mm512_mul_pd(sc, r0)), _CMP_LT_OQ) |
          (_mm512_cmp_pd_mask(r, contact, _CMP_LT_OQ) &
           _mm512_cmp_pd_mask(r, _mm512_mul_pd(pressed, r0), _CMP_LT_OQ));
      const unsigned flag = (unsigned) (near & m);
      if (flag)
        for (int l = 0; l < LANES; l++)
          if (flag >> l & 1) flagged.push_back({p + l, k});
      if (VIRIAL) {
        // the lanes with one local end (rare: the process's boundary), each into its own sums
        const __mmask8 local_q =
            _mm512_cmp_pd_mask(_mm512_loadu_pd(a.local + q), zero, _CMP_NEQ_OQ);
        const __mmask8 mixed = m & (local_p ^ local_q);
        if (mixed) {
          // GhostEnds::add, lane by lane the same operations: the local end's arm, the bond
          // from it and its force per unit of del
          const __mmask8 from_p = mixed & local_p;
          const __m512d half = _mm512_set1_pd(0.5);
          const __m512d fpair =
              _mm512_mask_blend_pd(from_p, _mm512_mul_pd(force_q, _mm512_loadu_pd(a.volume + q)),
                                   _mm512_mul_pd(force_p, volume_p));
          __m512d del[3], arm[3], f[3];
          const __m512d d[3] = {dx, dy, dz};
          const double *pos[3] = {a.xs, a.ys, a.zs};
          for (int c = 0; c < 3; c++) {
            del[c] = _mm512_mask_blend_pd(from_p, negate(d[c]), d[c]);
            const __m512d at = _mm512_mask_blend_pd(from_p, _mm512_loadu_pd(pos[c] + q),
                                                    _mm512_loadu_pd(pos[c] + p));
            arm[c] = _mm512_sub_pd(_mm512_mul_pd(half, del[c]),
                                   _mm512_sub_pd(at, _mm512_set1_pd(ghosts.centre[c])));
            f[c] = _mm512_mul_pd(del[c], fpair);
          }
          const __m512d terms[6] = {_mm512_mul_pd(arm[0], f[0]), _mm512_mul_pd(arm[1], f[1]),
                                    _mm512_mul_pd(arm[2], f[2]), _mm512_mul_pd(arm[0], f[1]),
                                    _mm512_mul_pd(arm[0], f[2]), _mm512_mul_pd(arm[1], f[2])};
          for (int c = 0; c < 6; c++) add_to_sites(ghosts.lane_virial + c * LANES, mixed, terms[c]);
        }
      }
    }
    _mm512_storeu_pd(a.fx + p, _mm512_add_pd(_mm512_loadu_pd(a.fx + p), own_x));
    _mm512_storeu_pd(a.fy + p, _mm512_add_pd(_mm512_loadu_pd(a.fy + p), own_y));
    _mm512_storeu_pd(a.fz + p, _mm512_add_pd(_mm512_loadu_pd(a.fz + p), own_z));
  }
}
#endif

/* ----------------------------------------------------------------------
   a pass's loops: the AVX-512 ones where 'vector', else lane by lane; the elastic bonds, then
   the history bonds of 'mode' (none, folded, with eb in the force state)
------------------------------------------------------------------------- */

template <bool ENERGY, int HISTORY> static void dilatation_pass(const Arrays &a, bool vector)
{
#if defined(PERI_LATTICE_AVX512)
  if (vector) {
    dilatation_avx512<ENERGY, HISTORY>(a);
    return;
  }
#endif
  (void) vector;
  dilatation_lanes<ENERGY, HISTORY>(a);
}

template <bool ENERGY> static void dilatation_passes(const Arrays &a, bool vector, int mode)
{
  dilatation_pass<ENERGY, NO_HISTORY>(a, vector);
  if (mode == BACK_HISTORY) dilatation_pass<ENERGY, BACK_HISTORY>(a, vector);
  else if (mode == FOLDED_HISTORY) dilatation_pass<ENERGY, FOLDED_HISTORY>(a, vector);
}

template <bool VIRIAL, int HISTORY>
static void force_pass(const Arrays &a, bool vector, double contact_max,
                       std::vector<LatticeBonds::Flagged> &flagged, const GhostEnds &ghosts)
{
#if defined(PERI_LATTICE_AVX512)
  if (vector) {
    forces_avx512<VIRIAL, HISTORY>(a, contact_max, flagged, ghosts);
    return;
  }
#endif
  (void) vector;
  force_lanes<VIRIAL, HISTORY>(a, contact_max, flagged, ghosts);
}

template <bool VIRIAL>
static void force_passes(const Arrays &a, bool vector, int mode, double contact_max,
                         std::vector<LatticeBonds::Flagged> &flagged, const GhostEnds &ghosts)
{
  force_pass<VIRIAL, NO_HISTORY>(a, vector, contact_max, flagged, ghosts);
  if (mode == BACK_HISTORY)
    force_pass<VIRIAL, BACK_HISTORY>(a, vector, contact_max, flagged, ghosts);
  else if (mode == FOLDED_HISTORY)
    force_pass<VIRIAL, FOLDED_HISTORY>(a, vector, contact_max, flagged, ghosts);
}

bool LatticeBonds::lanes_only = false;

bool LatticeBonds::vector_kernels() const
{
#if defined(PERI_LATTICE_AVX512)
  return !lanes_only && __builtin_cpu_supports("avx512f");
#else
  return false;
#endif
}

/* ---------------------------------------------------------------------- */

LatticeBonds::Arrays LatticeBonds::arrays()
{
  return {xs.data(),         ys.data(),         zs.data(),           volume.data(),
          sum_term.data(),   shear_term.data(), screen_t.data(),     screen_c.data(),
          local.data(),      theta_site.data(), weight_e_e.data(),   fx.data(),
          fy.data(),         fz.data(),         intact.data(),       block_bonded.data(),
          offset_site.data(), length0.data(),   omega_beta.data(),   blocks,
          (int) offset_site.size(), history_intact.data(), history_block_list.data(),
          back_extension.data(), folded_extension.data(), fold_site.data(),
          (int) history_block_list.size(), 0.0, 0.0, fold_product.data(), back_term.data(),
          back_r0.data(), weight_d_d.data()};
}

void LatticeBonds::dilatation(int nlocal, double **x, double *theta, bool energy_sums,
                              bool history, const RelaxationStep *step)
{
  gather_positions(x);
  std::fill(theta_site.begin(), theta_site.end(), 0.0);
  if (energy_sums) std::fill(weight_e_e.begin(), weight_e_e.end(), 0.0);
  energy_summed = energy_sums;
  Arrays a = arrays();
  if (step) {
    a.relaxed = step->relaxed;
    a.beta = step->beta;
  }
  history_summed = history && energy_sums;
  if (history_summed) {
    std::fill(back_r0.begin(), back_r0.end(), 0.0);
    if (history_back) std::fill(weight_d_d.begin(), weight_d_d.end(), 0.0);
  }
  // the elastic bonds, then the history bonds (folded, or with eb in the force state)
  const int mode = !history ? NO_HISTORY : history_back ? BACK_HISTORY : FOLDED_HISTORY;
  if (energy_sums) dilatation_passes<true>(a, vector_kernels(), mode);
  else dilatation_passes<false>(a, vector_kernels(), mode);
  if (theta)
    for (int i = 0; i < nlocal; i++) theta[i] += theta_site[atom_site[i]];
}

void LatticeBonds::add_energy_sums(int nlocal, double *rows, int stride, int r0_e, int e_e,
                                   int d_d, int r0_d) const
{
  const bool history = history_summed && history_back && d_d >= 0 && r0_d >= 0;
  for (int i = 0; i < nlocal; i++) {
    double *row = rows + (size_t) stride * i;
    const int s = atom_site[i];
    row[r0_e] += theta_site[s];
    row[e_e] += weight_e_e[s];
    if (history) {
      row[d_d] += weight_d_d[s];
      row[r0_d] += back_r0[s];
    }
  }
}

void LatticeBonds::forces(int nlocal, const EndCoefficients &c, double contact_max, double **f,
                          std::vector<Flagged> &flagged, double *tally, bool history)
{
  // (the energy of a step that folds no history comes from the sums, add_energy_sums)
  const bool history_energy = history && !history_back && tally && history_summed;
  const bool back = history && history_back;
  for (int i = 0; i < nall; i++) {
    const int s = atom_site[i];
    if (s < 0) continue;
    const double *row = c.coef + (size_t) c.stride * i;
    sum_term[s] = row[c.sum];
    shear_term[s] = row[c.shear];
    if (back) back_term[s] = row[c.back];
    if (history_energy) back_energy_term[s] = row[c.back_energy];
  }
  std::fill(fx.begin(), fx.end(), 0.0);
  std::fill(fy.begin(), fy.end(), 0.0);
  std::fill(fz.begin(), fz.end(), 0.0);
  // the arms of the virial from the centre of the local particles (add_force_virial)
  double centre[3] = {0.0, 0.0, 0.0};
  double virial[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  if (tally) {
    for (int i = 0; i < nlocal; i++) {
      const int s = atom_site[i];
      centre[0] += xs[s];
      centre[1] += ys[s];
      centre[2] += zs[s];
    }
    for (double &c : centre) c /= std::max(nlocal, 1);
  }
  alignas(64) double lane_virial[6 * LANES] = {};
  const GhostEnds ghosts = {centre, lane_virial};
  const Arrays a = arrays();
  // the elastic bonds, then the history bonds (folded, or with eb in the force state)
  const int mode = !history ? NO_HISTORY : back ? BACK_HISTORY : FOLDED_HISTORY;
  if (tally) force_passes<true>(a, vector_kernels(), mode, contact_max, flagged, ghosts);
  else force_passes<false>(a, vector_kernels(), mode, contact_max, flagged, ghosts);
  for (int i = 0; i < nlocal; i++) {
    const int s = atom_site[i];
    f[i][0] += fx[s];
    f[i][1] += fy[s];
    f[i][2] += fz[s];
  }
  if (!tally) return;
  for (int k = 0; k < 6; k++)
    for (int l = 0; l < LANES; l++) virial[k] += lane_virial[k * LANES + l];
  // the local sites' sum of w e t over their halves, A sum w r0 e + b sum w e^2 (the force
  // state's half t_p = r0 A_p + b_p e, PeriVisco::bond_energy_from_force), and the virial of
  // the forces left on them
  // (the sums in locals, the same operations in the same order: a sum through tally[0] waited
  // on its store at each particle, and the arrays' pointers were read again after it)
  const int *site_of = atom_site.data();
  const double *a_term = sum_term.data(), *b_term = shear_term.data();
  const double *c_term = back_energy_term.data();
  const double *th = theta_site.data(), *ee = weight_e_e.data(), *eb = back_r0.data();
  const double *fold = fold_site.data(), *v = volume.data();
  const double *px = xs.data(), *py = ys.data(), *pz = zs.data();
  const double *gx = fx.data(), *gy = fy.data(), *gz = fz.data();
  double energy = tally[0];
  for (int i = 0; i < nlocal; i++) {
    const int s = site_of[i];
    if (energy_summed) energy += a_term[s] * th[s] + b_term[s] * ee[s];
    // a history bond's half, PeriVisco::folded_bond_energy_from_force's
    //   w (E t_p + eb (f (1 - f) b_p eb + r0 C_p)),  t_p = r0 A_p + b_p E,  E = e - f eb:
    // A sum w r0 E + b sum w (E^2 + f (1 - f) eb^2) + C sum w r0 eb, where sum w r0 E is
    // theta's sum w r0 e less f sum w r0 eb (to round-off), and sum w E^2 + ... is weight_e_e's
    if (history_energy) energy += (c_term[s] - a_term[s] * fold[s]) * eb[s];
    const double arm[3] = {px[s] - centre[0], py[s] - centre[1], pz[s] - centre[2]};
    const double force[3] = {gx[s] * v[s], gy[s] * v[s], gz[s] * v[s]};
    add_force_virial(virial, arm, force);
  }
  tally[0] = energy;
  for (int k = 0; k < 6; k++) tally[1 + k] += virial[k];
}

double LatticeBonds::memory_usage() const
{
  double bytes = (double) (atom_site.capacity() + site_atom.capacity()) * sizeof(int);
  bytes += (double) site_coordinates.capacity() * sizeof(int);
  bytes += (double) intact.capacity() + block_bonded.capacity();
  bytes += 20.0 * xs.capacity() * sizeof(double);
  bytes += (double) (history_block.capacity() + history_block_list.capacity()) * sizeof(int);
  bytes += (double) history_intact.capacity();
  bytes += (double) (back_extension.capacity() + folded_extension.capacity()) * sizeof(double);
  return bytes;
}
