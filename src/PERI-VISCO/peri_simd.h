/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   What the bond loops of the dilatation and force passes share: how their SIMD loops are
   compiled, and the thread number of the /omp styles. Internal to pair peri/lps-visco.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_SIMD_H
#define LMP_PERI_SIMD_H

#if defined(_OPENMP)
#include <omp.h>
#endif

// The SIMD loops of the two passes are compiled three times where the compiler can pick at run
// time (GCC on x86-64 Linux, an ifunc): for AVX-512 (eight bonds at a time), AVX2 (four,
// gathers) and the baseline (SSE2, two). No FMA in any (-ffp-contract=off: GCC would contract
// with AVX-512F), so all give the same bits: IEEE add, multiply, divide and square root are
// exact roundings, and the loops reorder no sums (but for the partial sums of the dashpots'
// work, a tally that moves nothing, whose last digits depend on the ISA).
#if defined(__GNUC__) && !defined(__clang__) && !defined(__INTEL_COMPILER) && \
    defined(__x86_64__) && defined(__linux__)
#define PERI_VISCO_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define PERI_VISCO_SIMD_CLONES
#endif
// a loop body compiled into each of those clones, for its ISA
#if defined(__GNUC__)
#define PERI_VISCO_INLINE_BODY inline __attribute__((always_inline))
#else
#define PERI_VISCO_INLINE_BODY inline
#endif

namespace LAMMPS_NS {
namespace PeriVisco {

  // the calling thread's number in a parallel region of the /omp styles, 0 without OpenMP
  inline int thread_number()
  {
#if defined(_OPENMP)
    return omp_get_thread_num();
#else
    return 0;
#endif
  }

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
