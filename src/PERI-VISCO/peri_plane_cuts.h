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
   comm->xsplit, ysplit, zsplit moves to the point within half a spacing of where it is that
   keeps the largest distance to the particles' current coordinates along that axis, at the
   cut and at both its edges (the particles' coordinates near them marked to 1/256 of a spacing
   on all processes). Where none is clearly better (by more than a mark's width) the cut stays:
   it follows the particles' planes as they move, and a particle-free stretch leaves it where
   it is. The layout becomes LAMMPS's non-uniform brick (as after `balance`); comm_style tiled
   and triclinic boxes are refused by the pair style.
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
