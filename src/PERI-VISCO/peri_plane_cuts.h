/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The processors' cuts between the planes of particles (pair_style ... cuts planes).

   Why: LAMMPS cuts a brick decomposition at fixed fractions of the box, and a shrink-wrapped
   box spans its particles' extent: for particles on a lattice whose extent is an even number of
   spacings, the cut of two processors falls on a plane of particles (the paper's plate at
   dx = 0.3 mm: x = 49.95 mm). Round-off moves that plane's particles from one side to the other
   at every reneighbouring, so that the bond lists, which hold local indices, are rebuilt each
   time (about 1 s of the plate's 0.15 s steps, every 25-60 steps). A cut half a spacing from the
   planes, with its ghost cutoff's edges (cut -+ the ghost cutoff, where particles become or stop
   being another process's ghosts) away from them too, lets a particle change owner only when
   it has moved a good part of a spacing.

   What it does: at every reneighbouring (and at a run's setup) each interior cut of
   comm->xsplit, ysplit, zsplit moves to a point near where it is, chosen from the particles'
   current coordinates along its axis near the cut and near both its edges (marked to 1/256 of a
   spacing on all processes):
   - during a run, where some point within a spacing of the cut leaves every particle on its
     process, the cut goes to such a point (it stays if it is one): a particle that crosses the
     cut without passing a particle of the other side carries the cut with it, and no exchange
     changes the local indices (the crushed glass under the plate's impactor crosses the cut
     that way: the rebuilds of the coarse plate's run 101 -> 31);
   - among those points, or within half a spacing of the cut where particles change process
     anyway (one beyond the window on the other side, none of the points, or a run's setup,
     where the lists are built anyway), the one that keeps the largest distance to the particles
     at the cut and at both its edges; a point farther from the cut must be clearly better (by
     more than a mark's width), so the cut follows the planes and a particle-free stretch
     leaves it where it is.
   The layout becomes LAMMPS's non-uniform brick (as after `balance`); comm_style tiled and
   triclinic boxes are refused by the pair style.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_PLANE_CUTS_H
#define LMP_PERI_PLANE_CUTS_H

namespace LAMMPS_NS {
class LAMMPS;
namespace PeriVisco {

  // moves the cuts as above for particles 'spacing' apart
  void place_cuts_between_planes(LAMMPS *lmp, double spacing);

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
