/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS: the LAMMPS calls whose API changed between the releases this
   package supports (29 Sep 2021, 4 Feb 2025, 4 Jul 2026), each behind a LAMMPS_VERSION_NUMBER
   guard. LAMMPS's version.h holds only the version string; the build derives the number
   (YYYYMMDD) from it (cmake/LammpsVersion.cmake) and passes it as PERI_VISCO_LAMMPS_VERSION.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_VISCO_COMPAT_H
#define LMP_PERI_VISCO_COMPAT_H

#include "comm.h"
#include "compute.h"
#include "domain.h"
#include "error.h"
#include "lammps.h"
#include "modify.h"
#include "my_page.h"
#include "neigh_list.h"
#include "neigh_request.h"
#include "neighbor.h"
#include "utils.h"

#include <cstdio>
#include <string>

#ifndef LAMMPS_VERSION_NUMBER
#ifdef PERI_VISCO_LAMMPS_VERSION
#define LAMMPS_VERSION_NUMBER PERI_VISCO_LAMMPS_VERSION
#else
#error "PERI-VISCO: build with -DPERI_VISCO_LAMMPS_VERSION=YYYYMMDD of the LAMMPS tree"
#endif
#endif

// neighbor->add_request(), modify->get_fix_by_id() / get_fix_by_style(), comm->forward_comm(Pair*)
// and platform::path_join / file_is_readable replaced the older calls in the 2022 feature
// releases; the first stable release with all of them is 23 Jun 2022.
#if LAMMPS_VERSION_NUMBER >= 20220623
#define PERI_VISCO_NEW_API 1
#include "platform.h"
#else
#define PERI_VISCO_NEW_API 0
#endif

// Domain::minimum_image() takes the caller's FLERR first since LAMMPS PR 4610 (June 2025, the
// 12 Jun 2025 feature release; 4 Feb 2025 has the old form, 4 Jul 2026 the new one)
#if LAMMPS_VERSION_NUMBER >= 20250612
#define PERI_VISCO_MINIMUM_IMAGE_FLERR 1
#else
#define PERI_VISCO_MINIMUM_IMAGE_FLERR 0
#endif

// atom_style peri carries the smallest bond stretch of each particle (atom->smin, one more value
// in restart files) since LAMMPS PR 5011 (June 2026, its issue 984: the critical stretch of the
// stock styles evaluated per bond); 4 Jul 2026 has it, 4 Feb 2025 not
#if LAMMPS_VERSION_NUMBER >= 20260604
#define PERI_VISCO_ATOM_SMIN 1
#else
#define PERI_VISCO_ATOM_SMIN 0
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

  // the first fix whose style matches the regular expression (utils::strmatch), or nullptr
  inline Fix *find_fix_by_style(LAMMPS *lmp, const std::string &style)
  {
#if PERI_VISCO_NEW_API
    const auto fixes = lmp->modify->get_fix_by_style(style);
    return fixes.empty() ? nullptr : fixes.front();
#else
    int ifix = lmp->modify->find_fix_by_style(style.c_str());
    return (ifix < 0) ? nullptr : lmp->modify->fix[ifix];
#endif
  }

  // the first compute whose style matches the regular expression (utils::strmatch), or nullptr
  inline Compute *find_compute_by_style(LAMMPS *lmp, const std::string &style)
  {
#if PERI_VISCO_NEW_API
    const auto computes = lmp->modify->get_compute_by_style(style);
    return computes.empty() ? nullptr : computes.front();
#else
    for (int i = 0; i < lmp->modify->ncompute; i++)
      if (utils::strmatch(lmp->modify->compute[i]->style, style)) return lmp->modify->compute[i];
    return nullptr;
#endif
  }

  // compute dilatation/atom takes any peri pair style's dilatation through Pair::extract("theta")
  // in 4 Feb 2025 and 4 Jul 2026; 29 Sep 2021 casts to LAMMPS's own classes by name (the
  // releases between are taken with the 2022 API change, not checked one by one)
  constexpr bool compute_dilatation_reads_extract()
  {
    return PERI_VISCO_NEW_API;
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

  // Frees the pages of an occasional neighbor list once its pairs have been used. LAMMPS keeps
  // them for the list's next build, which the bond family and the adhesion springs do not ask
  // for (both are made once): on the paper's plate at dx 0.3 mm each list held about 0.5 GB on
  // one rank, three of them (doc/performance.md). The list is left empty, with pages as at its
  // creation (NeighList::setup_pages, the same in 29 Sep 2021 to 4 Jul 2026), ready for a build
  // in a later step's neighbor build. A list whose pages are another's (a copy), or whose pairs
  // another list takes (copy, half from full, skip), is kept as it is
  inline void release_list_pages(LAMMPS *lmp, NeighList *list)
  {
    if (list->copy || list->ipage == nullptr) return;
    const Neighbor *neighbor = lmp->neighbor;
    for (int k = 0; k < neighbor->nlist; k++) {
      const NeighList *other = neighbor->lists[k];
      if (other != list &&
          (other->listcopy == list || other->listfull == list || other->listskip == list))
        return;
    }
    delete[] list->ipage;
    list->ipage = nullptr;
    list->inum = list->gnum = 0;
    list->setup_pages(list->pgsize, list->oneatom);
  }

  // the ghosts' copies of a pair style's per-atom values (its pack/unpack_forward_comm)
  inline void forward_comm(LAMMPS *lmp, Pair *pair)
  {
#if PERI_VISCO_NEW_API
    lmp->comm->forward_comm(pair);
#else
    lmp->comm->forward_comm_pair(pair);
#endif
  }

  // the same for a fix's per-atom values
  inline void forward_comm(LAMMPS *lmp, Fix *fix)
  {
#if PERI_VISCO_NEW_API
    lmp->comm->forward_comm(fix);
#else
    lmp->comm->forward_comm_fix(fix);
#endif
  }

  // the closest periodic image of a separation; file and line name the caller in the error that
  // newer LAMMPS raises when the separation spans several box lengths
  inline void minimum_image(Domain *domain, const std::string &file, int line, double &dx,
                            double &dy, double &dz)
  {
#if PERI_VISCO_MINIMUM_IMAGE_FLERR
    domain->minimum_image(file, line, dx, dy, dz);
#else
    (void) file;
    (void) line;
    domain->minimum_image(dx, dy, dz);
#endif
  }

  inline std::string path_join(const std::string &a, const std::string &b)
  {
#if PERI_VISCO_NEW_API
    return platform::path_join(a, b);
#else
    return utils::path_join(a, b);
#endif
  }

  inline bool file_is_readable(const std::string &path)
  {
#if PERI_VISCO_NEW_API
    return platform::file_is_readable(path);
#else
    return utils::file_is_readable(path);
#endif
  }

  // error->one, with the message on screen and in the log before the run ends: Error::one of
  // 29 Sep 2021 writes it unflushed and throws, and its main() calls MPI_Abort, which drops
  // what stdio still buffers (all of it when the output goes to a file); newer ones flush first.
  // The error is raised by LAMMPS as always; this only flushes on its way out.
  // (not [[noreturn]]: the Error::one of 29 Sep 2021 with arguments is not declared so)
  template <typename... Args>
  void error_one(LAMMPS *lmp, const std::string &file, int line, const std::string &format,
                 Args &&...args)
  {
    try {
      lmp->error->one(file, line, format, args...);
    } catch (...) {
      if (lmp->screen) fflush(lmp->screen);
      if (lmp->logfile) fflush(lmp->logfile);
      throw;
    }
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
