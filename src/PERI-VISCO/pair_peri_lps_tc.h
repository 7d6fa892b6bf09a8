/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.
------------------------------------------------------------------------- */

#ifdef PAIR_CLASS
// clang-format off
PairStyle(peri/lps-tc,PairPeriLPSTC);
// clang-format on
#else

#ifndef LMP_PAIR_PERI_LPS_TC_H
#define LMP_PAIR_PERI_LPS_TC_H

#include "pair_peri_lps_visco.h"

namespace LAMMPS_NS {

// Elastic-brittle ordinary state-based material with separate tensile and compressive
// critical stretch (the paper's glass): peri/lps-visco restricted to materials without Prony
// terms, so that a glass-only scene carries no viscoelastic history at all.
class PairPeriLPSTC : public PairPeriLPSVisco {
 public:
  PairPeriLPSTC(class LAMMPS *lmp) : PairPeriLPSVisco(lmp) { viscoelastic_allowed = false; }
};

}    // namespace LAMMPS_NS

#endif
#endif
