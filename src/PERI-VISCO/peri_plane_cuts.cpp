/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS: the processors' cuts between the planes of particles
   (peri_plane_cuts.h says why).
------------------------------------------------------------------------- */

#include "peri_plane_cuts.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "lammps.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  void place_cuts_between_planes(LAMMPS *lmp, double spacing)
  {
    Domain *domain = lmp->domain;
    Comm *comm = lmp->comm;
    Neighbor *neighbor = lmp->neighbor;
    // the particles in the box and the box shrink-wrapped to them, as the exchange will see
    // them (fix balance does the same before it cuts)
    domain->pbc();
    domain->reset_box();

    // marks per spacing; the cut's candidate points, CANDIDATES per spacing within one spacing
    // of it; each window +- WINDOW spacings, so that a candidate's clearance (at most half a
    // spacing) sees all the particles within it
    constexpr int MARKS = 256, CANDIDATES = 32, WINDOW = 2, BINS = 2 * WINDOW * MARKS;
    // per cut: the counts of particles per mark at the cut and at its edges cut -+ reach, where
    // a particle becomes a ghost of the process on the other side (Comm::get_comm_cutoff without
    // bonds), then at the cut those of the processes below it and above it apart
    constexpr int HISTOGRAMS = 5;
    // at a run's setup the bond lists are built anyway: particles may change process there
    const bool setup = lmp->update->setupflag;
    const double reach = std::max(neighbor->cutneighmax, comm->cutghostuser);
    const int nlocal = lmp->atom->nlocal;
    double **x = lmp->atom->x;
    double *split[3] = {comm->xsplit, comm->ysplit, comm->zsplit};
    bool moved = false;
    for (int d = 0; d < 3; d++) {
      const int cuts = comm->procgrid[d] - 1;
      if (cuts < 1) continue;
      const double lo = domain->boxlo[d], length = domain->prd[d];
      // the histograms of each cut, then per cut the particles beyond its window on the other
      // side, which change process wherever it goes
      std::vector<int> count((size_t) cuts * (HISTOGRAMS * BINS + 1), 0);
      auto histogram = [&](int k, int h) {
        return &count[((size_t) k * HISTOGRAMS + h) * BINS];
      };
      int *beyond = &count[(size_t) cuts * HISTOGRAMS * BINS];
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < cuts; k++) {
          const double cut = lo + split[d][k + 1] * length;
          const bool below_cut = comm->myloc[d] <= k;
          for (int w = 0; w < 3; w++) {
            const double from_centre = x[i][d] - (cut + (w - 1) * reach);
            if (std::fabs(from_centre) >= WINDOW * spacing) {
              if (w == 1 && (from_centre > 0.0) == below_cut) beyond[k]++;
              continue;
            }
            const int mark = std::min(BINS - 1, (int) ((from_centre / spacing + WINDOW) * MARKS));
            histogram(k, w)[mark]++;
            if (w == 1) histogram(k, below_cut ? 3 : 4)[mark]++;
          }
        }
      MPI_Allreduce(MPI_IN_PLACE, count.data(), (int) count.size(), MPI_INT, MPI_SUM,
                    lmp->world);
      const double mark_width = spacing / MARKS;
      for (int k = 0; k < cuts; k++) {
        // a candidate 'offset' from the cut, on a mark's edge: its distance to the nearest
        // particle over the three windows (at most half a spacing)
        auto clearance = [&](int edge) {
          double nearest = 0.5 * spacing;
          for (int w = 0; w < 3; w++) {
            const int *h = histogram(k, w);
            for (int b = 0; b < BINS; b++)
              if (h[b]) nearest = std::min(nearest, std::fabs(b + 0.5 - edge) * mark_width);
          }
          return nearest;
        };
        // the particles that would change process: those of the processes below the cut at or
        // above the candidate, those above it below the candidate (the marks of the window)
        std::vector<long> below_at_or_above(BINS + 1, 0), above_below(BINS + 1, 0);
        const int *below = histogram(k, 3), *above = histogram(k, 4);
        for (int b = BINS - 1; b >= 0; b--)
          below_at_or_above[b] = below_at_or_above[b + 1] + below[b];
        for (int b = 0; b < BINS; b++) above_below[b + 1] = above_below[b] + above[b];
        // where some particle changes process wherever the cut goes (and at a run's setup) the
        // lists are built again anyway: the clearance alone decides
        const int centre = WINDOW * MARKS, step = MARKS / CANDIDATES;
        bool forced = true;
        for (int c = -CANDIDATES; c <= CANDIDATES && forced; c++)
          forced = below_at_or_above[centre + c * step] + above_below[centre + c * step] > 0;
        forced = forced || setup || beyond[k] > 0;
        auto moving = [&](int edge) {
          return forced ? 0 : below_at_or_above[edge] + above_below[edge];
        };
        // the candidates: the cut's own mark edge first, then outwards; fewest particles moving
        // first, then a clearance clearly better (by more than a mark's width) than the
        // nearest candidate's with as few
        int best_edge = centre;
        long best_moving = moving(centre);
        double best = clearance(centre);
        // (where particles change process anyway, within half a spacing: the cut stays near
        // the middle of its planes, and does not move a plane of particles to the other side)
        const int reach_candidates = forced ? CANDIDATES / 2 : CANDIDATES;
        for (int c = 1; c <= reach_candidates; c++)
          for (int sign = -1; sign <= 1; sign += 2) {
            const int edge = centre + sign * c * step;
            const long here_moving = moving(edge);
            if (here_moving > best_moving) continue;
            const double here = clearance(edge);
            if (here_moving < best_moving || here > best + mark_width) {
              best_edge = edge;
              best_moving = here_moving;
              best = here;
            }
          }
        const double offset = (best_edge - centre) * mark_width;
        const double fraction = split[d][k + 1] + offset / length;
        // the cuts keep their order
        if (offset == 0.0 || !(fraction > split[d][k] && fraction < split[d][k + 2])) continue;
        split[d][k + 1] = fraction;
        moved = true;
      }
    }
    if (!moved) return;
    // the new sub-domains, their ghost exchange and bins (Verlet does the last two again where
    // the box changes; with fixed boundaries it would not)
    comm->layout = Comm::LAYOUT_NONUNIFORM;
    domain->set_local_box();
    comm->setup();
    if (neighbor->style) neighbor->setup_bins();
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS
