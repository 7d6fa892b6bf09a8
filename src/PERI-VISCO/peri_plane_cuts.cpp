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

    // marks per spacing, and the cut's candidate points within half a spacing
    constexpr int MARKS = 256, CANDIDATES = 32;
    // three windows per cut, each +- one spacing: the cut and its edges cut -+ reach, where a
    // particle becomes a ghost of the process on the other side (Comm::get_comm_cutoff without
    // bonds)
    const double reach = std::max(neighbor->cutneighmax, comm->cutghostuser);
    const int nlocal = lmp->atom->nlocal;
    double **x = lmp->atom->x;
    double *split[3] = {comm->xsplit, comm->ysplit, comm->zsplit};
    bool moved = false;
    for (int d = 0; d < 3; d++) {
      const int cuts = comm->procgrid[d] - 1;
      if (cuts < 1) continue;
      const double lo = domain->boxlo[d], length = domain->prd[d];
      std::vector<int> marked((size_t) cuts * 3 * 2 * MARKS, 0);
      for (int i = 0; i < nlocal; i++)
        for (int k = 0; k < cuts; k++) {
          const double cut = lo + split[d][k + 1] * length;
          for (int w = 0; w < 3; w++) {
            const double from_centre = x[i][d] - (cut + (w - 1) * reach);
            if (std::fabs(from_centre) >= spacing) continue;
            const int mark = std::min(2 * MARKS - 1,
                                      (int) ((from_centre + spacing) / spacing * MARKS));
            marked[((size_t) k * 3 + w) * 2 * MARKS + mark] = 1;
          }
        }
      MPI_Allreduce(MPI_IN_PLACE, marked.data(), (int) marked.size(), MPI_INT, MPI_MAX,
                    lmp->world);
      // a candidate's distance to the nearest marked particle over the three windows (at most
      // half a spacing: the windows reach one spacing beyond it)
      const double mark_width = spacing / MARKS;
      auto clearance = [&](int k, double offset) {
        double nearest = 0.5 * spacing;
        for (int w = 0; w < 3; w++) {
          const int *m = &marked[((size_t) k * 3 + w) * 2 * MARKS];
          for (int b = 0; b < 2 * MARKS; b++)
            if (m[b])
              nearest = std::min(nearest, std::fabs((b + 0.5) * mark_width - spacing - offset));
        }
        return nearest;
      };
      for (int k = 0; k < cuts; k++) {
        // the candidates nearest the cut first: a farther one must be clearly better
        double best_offset = 0.0, best = clearance(k, 0.0);
        for (int c = 1; c <= CANDIDATES / 2; c++)
          for (int sign = -1; sign <= 1; sign += 2) {
            const double offset = sign * c * spacing / CANDIDATES;
            const double here = clearance(k, offset);
            if (here > best + mark_width) {
              best = here;
              best_offset = offset;
            }
          }
        const double fraction = split[d][k + 1] + best_offset / length;
        // the cuts keep their order
        if (best_offset == 0.0 || !(fraction > split[d][k] && fraction < split[d][k + 2])) continue;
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
