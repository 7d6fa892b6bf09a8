/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The pairs of particles closer than a given reach, found in bins of the particles' own
   bounding box: the short-range contact's pairs (the contact distance plus a skin of one
   lattice spacing). LAMMPS's half list would bin for the largest cutoff of the pair style, the
   horizon plus the neighbor skin, and go through several times as many pairs. Here the bins are
   as wide as the reach, each pair is looked at from one end (a half stencil), and each stencil
   row is one contiguous run of particles sorted by bin, whose distances a SIMD loop computes.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_PAIR_SEARCH_H
#define LMP_PERI_PAIR_SEARCH_H

#include <algorithm>
#include <cmath>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  // A pair of a local particle and a ghost is seen by both processes that own one of the two,
  // each with the ghost shifted by the same periodic image the other way: the process whose
  // ghost lies above its local particle in (z, y, x) order keeps it, so that with Newton's
  // third law on exactly one of the two does (LAMMPS's rule for half lists with newton on).
  inline bool ghost_above(const double *x_ghost, const double *x_local)
  {
    if (x_ghost[2] != x_local[2]) return x_ghost[2] > x_local[2];
    if (x_ghost[1] != x_local[1]) return x_ghost[1] > x_local[1];
    return x_ghost[0] > x_local[0];
  }

  class BinnedPairSearch {
   public:
    // bins per reach on a side: 2 or 3 look at fewer pairs in more, shorter runs, and were no
    // faster (measured on the cylinder's lattice)
    static constexpr int BINS_PER_REACH = 1;
    // Sorts particles 0 .. n - 1 (positions x[3k], x[3k + 1], x[3k + 2]) into bins of at least
    // reach / BINS_PER_REACH on a side. Returns the first particle with a position that is not
    // finite, or -1 (then all are binned).
    int bin(const double *x, int n, double reach)
    {
      reach_sq = reach * reach;
      double lo[3], hi[3];
      for (int d = 0; d < 3; d++) lo[d] = hi[d] = n > 0 ? x[d] : 0.0;
      for (int k = 0; k < n; k++)
        for (int d = 0; d < 3; d++) {
          const double v = x[3 * k + d];
          if (!std::isfinite(v)) return k;
          lo[d] = std::min(lo[d], v);
          hi[d] = std::max(hi[d], v);
        }
      // bins of reach / BINS_PER_REACH, coarsened where particles flying apart would make them
      // outnumber the particles (an empty bin still costs a look)
      double size = reach / BINS_PER_REACH;
      const double most = 2.0 * n + 64.0;
      for (;;) {
        double count = 1.0;
        for (int d = 0; d < 3; d++) count *= std::floor((hi[d] - lo[d]) / size) + 1.0;
        if (count <= most) break;
        size *= 2.0;
      }
      for (int d = 0; d < 3; d++) {
        origin[d] = lo[d];
        nbins[d] = (int) std::floor((hi[d] - lo[d]) / size) + 1;
        inverse_size[d] = 1.0 / size;
      }
      span = (int) std::ceil(reach / size);
      const int total = nbins[0] * nbins[1] * nbins[2];

      // counting sort by bin, the particles of a bin in index order
      particle_bin.resize(n);
      bin_start.assign(total + 1, 0);
      for (int k = 0; k < n; k++) {
        int b[3];
        for (int d = 0; d < 3; d++)
          b[d] = std::min((int) ((x[3 * k + d] - origin[d]) * inverse_size[d]), nbins[d] - 1);
        particle_bin[k] = (b[2] * nbins[1] + b[1]) * nbins[0] + b[0];
        bin_start[particle_bin[k] + 1]++;
      }
      for (int b = 0; b < total; b++) bin_start[b + 1] += bin_start[b];
      order.resize(n);
      for (int d = 0; d < 3; d++) sorted_x[d].resize(n);
      std::vector<int> fill(bin_start.begin(), bin_start.end() - 1);
      for (int k = 0; k < n; k++) {
        const int s = fill[particle_bin[k]]++;
        order[s] = k;
        for (int d = 0; d < 3; d++) sorted_x[d][s] = x[3 * k + d];
      }
      hits.resize(n);
      run_distance_sq.resize(n + 8);
      positions_looked_at = 0.0;
      return -1;
    }

    // visit(a, b) for every pair of binned particles closer than the reach, each pair once
    // (a before b in the bins' order). A particle's partners are looked for in its own bin
    // after it and in the half of the neighbouring bins that come after its bin: the next
    // 'span' bins in x (with the rest of its own bin, one run of sorted particles), then whole
    // rows of 2 span + 1 bins in x, each one run.
    template <typename Visit> inline __attribute__((always_inline)) void for_each_pair(Visit visit)
    {
      const int *start = bin_start.data();
      const int k = span;
      std::vector<int> rows;
      for (int bz = 0; bz < nbins[2]; bz++)
        for (int by = 0; by < nbins[1]; by++) {
          // the rows after this one: (by + 1 .. by + k, bz), then (by - k .. by + k, bz + 1 ..
          // bz + k)
          rows.clear();
          for (int dz = 0; dz <= k && bz + dz < nbins[2]; dz++)
            for (int dy = (dz == 0) ? 1 : -k; dy <= k; dy++)
              if (by + dy >= 0 && by + dy < nbins[1])
                rows.push_back(((bz + dz) * nbins[1] + by + dy) * nbins[0]);
          const int row = (bz * nbins[1] + by) * nbins[0];
          for (int bx = 0; bx < nbins[0]; bx++) {
            const int x_first = std::max(bx - k, 0), x_last = std::min(bx + k, nbins[0] - 1);
            const int own_end = start[row + x_last + 1];
            for (int s = start[row + bx]; s < start[row + bx + 1]; s++) {
              run(s, s + 1, own_end, visit);
              for (const int r : rows) run(s, start[r + x_first], start[r + x_last + 1], visit);
            }
          }
        }
    }

    // visit(k) for every binned particle k whose binned position lies within 'radius' of point
    // p (any point, inside the binned box or not), in the bins' order; the positions looked at
    // count to looked_at()
    template <typename Visit>
    inline __attribute__((always_inline)) void for_each_near(const double *p, double radius,
                                                             Visit visit)
    {
      int lo[3], hi[3];
      for (int d = 0; d < 3; d++) {
        // the bins the cube p +- radius overlaps (every binned particle lies within the bins'
        // extent: nbins[d] bins of 1 / inverse_size[d] cover the box)
        const double first = std::floor((p[d] - radius - origin[d]) * inverse_size[d]);
        const double last = std::floor((p[d] + radius - origin[d]) * inverse_size[d]);
        if (last < 0.0 || first > nbins[d] - 1) return;
        lo[d] = (int) std::max(first, 0.0);
        hi[d] = (int) std::min(last, (double) (nbins[d] - 1));
      }
      const double radius_sq = radius * radius;
      const double *sx = sorted_x[0].data(), *sy = sorted_x[1].data(), *sz = sorted_x[2].data();
      const int *start = bin_start.data();
      for (int bz = lo[2]; bz <= hi[2]; bz++)
        for (int by = lo[1]; by <= hi[1]; by++) {
          const int row = (bz * nbins[1] + by) * nbins[0];
          const int first = start[row + lo[0]], last = start[row + hi[0] + 1];
          positions_looked_at += last - first;
          for (int s = first; s < last; s++) {
            const double dx = sx[s] - p[0], dy = sy[s] - p[1], dz = sz[s] - p[2];
            if (dx * dx + dy * dy + dz * dz <= radius_sq) visit(order[s]);
          }
        }
    }

    // the distances computed since bin(): the work of the searches
    double looked_at() const { return positions_looked_at; }

    size_t memory_usage() const
    {
      return (particle_bin.capacity() + bin_start.capacity() + order.capacity() +
              hits.capacity()) * sizeof(int) + run_distance_sq.capacity() * sizeof(double) +
          3 * sorted_x[0].capacity() * sizeof(double);
    }

   private:
    double reach_sq = 0.0, origin[3] = {0.0, 0.0, 0.0}, inverse_size[3] = {1.0, 1.0, 1.0};
    int nbins[3] = {1, 1, 1}, span = 1;
    double positions_looked_at = 0.0;
    std::vector<int> particle_bin, bin_start, order, hits;
    std::vector<double> run_distance_sq;
    std::vector<double> sorted_x[3];

    // the sorted particles first .. last - 1 closer than the reach to sorted particle s
    template <typename Visit>
    inline __attribute__((always_inline)) void run(int s, int first, int last, Visit &visit)
    {
      const int found = within(s, first, last);
      for (int h = 0; h < found; h++) visit(order[s], order[hits[h]]);
    }

    // them into hits, their number, in order: the squared distances in a SIMD loop, then the
    // comparisons of each 8 as the bits of a mask (one SIMD compare) and a step per hit (most
    // of a run lies beyond the reach: a pick per particle looked at cost more)
    inline __attribute__((always_inline)) int within(int s, int first, int last)
    {
      const double *sx = sorted_x[0].data(), *sy = sorted_x[1].data(), *sz = sorted_x[2].data();
      const double xs = sx[s], ys = sy[s], zs = sz[s], limit = reach_sq;
      double *distance_sq = run_distance_sq.data();
      const int n = last - first;
      positions_looked_at += n;
      sx += first, sy += first, sz += first;
      for (int t = 0; t < n; t++) {
        const double dx = sx[t] - xs, dy = sy[t] - ys, dz = sz[t] - zs;
        distance_sq[t] = dx * dx + dy * dy + dz * dz;
      }
      // the last 8's rest beyond the reach (run_distance_sq has 8 more)
      for (int t = n; t < ((n + 7) & ~7); t++) distance_sq[t] = limit;
      int *hit = hits.data();
      int found = 0;
      for (int t0 = 0; t0 < n; t0 += 8) {
        unsigned bits = 0;
        for (int u = 0; u < 8; u++) bits |= (distance_sq[t0 + u] < limit ? 1u : 0u) << u;
        while (bits) {
          hit[found++] = first + t0 + __builtin_ctz(bits);
          bits &= bits - 1;
        }
      }
      return found;
    }
  };

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
