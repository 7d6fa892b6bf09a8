/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   An array of per-step values of a bond list (a bond's deformed length, extension, 1 / r),
   which the pass that reads them writes first on every step: a std::vector whose resize leaves
   new elements unwritten instead of filling them with zeros.

   Why: with kernel lattice the lattice takes the pair list's elastic bonds on nearly every
   step (the paper's plate: on all of them), and the list's per-step arrays of those bonds are
   written only on a step that takes the pair list. Their pages are not touched until then, so
   they take no memory: about 0.3 GB per process of the plate's two (which took 4.28 GB in all
   before, 3.64 after, with a wider skin too: doc/performance-experiments.md). A vector's
   zero-fill at each rebuild touched them all. Values a list keeps from step to step (the split
   history's e - f eb in the pair list's extension) are written at the list's build
   (load_bond_history), as they were.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_STEP_VALUES_H
#define LMP_PERI_STEP_VALUES_H

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  // std::allocator whose value-initialization (resize, the one-argument constructor) is
  // default-initialization: nothing written for a double
  template <class T> struct UnfilledAllocator : std::allocator<T> {
    template <class U> struct rebind {
      using other = UnfilledAllocator<U>;
    };
    UnfilledAllocator() noexcept = default;
    template <class U> UnfilledAllocator(const UnfilledAllocator<U> &) noexcept {}
    template <class U> void construct(U *p) noexcept { ::new ((void *) p) U; }
    template <class U, class... Args> void construct(U *p, Args &&...args)
    {
      ::new ((void *) p) U(std::forward<Args>(args)...);
    }
  };

  using StepValues = std::vector<double, UnfilledAllocator<double>>;

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
