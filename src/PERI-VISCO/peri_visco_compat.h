/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS: the few LAMMPS calls whose API changed after 29 Sep 2021.
   PERI_VISCO_LAMMPS_VERSION (YYYYMMDD) is set by the build from the tree's version.h.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_VISCO_COMPAT_H
#define LMP_PERI_VISCO_COMPAT_H

#include "lammps.h"
#include "modify.h"
#include "neigh_request.h"
#include "neighbor.h"

#ifndef PERI_VISCO_LAMMPS_VERSION
#define PERI_VISCO_LAMMPS_VERSION 20210929
#endif

// neighbor->add_request() and modify->get_fix_by_id() replaced the older calls in the
// 2022 feature releases; the first stable release with both is 23 Jun 2022.
#if PERI_VISCO_LAMMPS_VERSION >= 20220623
#define PERI_VISCO_NEW_API 1
#else
#define PERI_VISCO_NEW_API 0
#endif

namespace LAMMPS_NS {
namespace PeriVisco {

  inline Fix *find_fix(LAMMPS *lmp, const char *id)
  {
#if PERI_VISCO_NEW_API
    return lmp->modify->get_fix_by_id(id);
#else
    int ifix = lmp->modify->find_fix(id);
    return (ifix < 0) ? nullptr : lmp->modify->fix[ifix];
#endif
  }

  // an occasional full neighbor list for a fix (built on demand with neighbor->build_one)
  template <class Requestor>
  inline void request_occasional_full_list(LAMMPS *lmp, Requestor *who, int instance)
  {
#if PERI_VISCO_NEW_API
    (void) instance;
    lmp->neighbor->add_request(who, NeighConst::REQ_FULL | NeighConst::REQ_OCCASIONAL);
#else
    int irequest = lmp->neighbor->request(who, instance);
    lmp->neighbor->requests[irequest]->pair = 0;
    lmp->neighbor->requests[irequest]->fix = 1;
    lmp->neighbor->requests[irequest]->half = 0;
    lmp->neighbor->requests[irequest]->full = 1;
    lmp->neighbor->requests[irequest]->occasional = 1;
#endif
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
