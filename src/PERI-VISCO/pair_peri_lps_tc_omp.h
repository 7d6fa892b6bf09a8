/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(peri/lps-tc/omp,PairPeriLPSTCOMP);
// clang-format on
#else

#ifndef LMP_PAIR_PERI_LPS_TC_OMP_H
#define LMP_PAIR_PERI_LPS_TC_OMP_H

#include "pair_peri_lps_tc.h"

namespace LAMMPS_NS {

// peri/lps-tc with its bond loops (dilatation, bond forces, contact) on the OpenMP threads
// of 'package omp N' (or -sf omp -pk omp N): each thread takes consecutive particles with about
// the same number of bonds and keeps what it adds to particles beyond its share in an array of
// its own, added up after the loop. Steps that tally energy or virial run on one thread.
class PairPeriLPSTCOMP : public PairPeriLPSTC {
 public:
  PairPeriLPSTCOMP(class LAMMPS *lmp) : PairPeriLPSTC(lmp) { use_threads = true; }
};

}    // namespace LAMMPS_NS

#endif
#endif
