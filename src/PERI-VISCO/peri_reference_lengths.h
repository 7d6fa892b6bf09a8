/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The reference bond lengths r0 of a bond family as two-byte codes into a table of the
   distinct values that this process holds.

   Why: on a lattice a particle's bonds take a few dozen reference lengths, and the round-off of
   the positions makes a few thousand distinct bit patterns of them over a whole plate
   (bench/length_classes.py; 14,837 in the paper's plate at dx 0.3 mm, 85.9 M bonds). The family
   keeps maxpartner entries per particle, so a double per entry was 0.86 GB of that plate on one
   process, a code 0.22 GB. The table holds the values themselves, bit for bit: what is read back
   is what was stored. A family of more distinct lengths than a code can tell (an irregular
   mesh) is kept as doubles (FixPeriNeighVisco::store_lengths_as_doubles).
------------------------------------------------------------------------- */

#ifndef LMP_PERI_REFERENCE_LENGTHS_H
#define LMP_PERI_REFERENCE_LENGTHS_H

#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

  class ReferenceLengthTable {
   public:
    using Code = std::uint16_t;
    static constexpr std::size_t CAPACITY = 65536;

    // the code of r0 (its bit pattern), added to the table if new; false when the table is
    // full and r0 is not in it
    bool find_or_add(double r0, Code &code)
    {
      std::uint64_t bits;
      std::memcpy(&bits, &r0, sizeof bits);
      const auto found = codes.find(bits);
      if (found != codes.end()) {
        code = found->second;
        return true;
      }
      if (values.size() >= CAPACITY) return false;
      code = (Code) values.size();
      codes.emplace(bits, code);
      values.push_back(r0);
      return true;
    }

    // the length of a code this table gave (0 for one it did not: an entry not yet written)
    double value(Code code) const { return code < values.size() ? values[code] : 0.0; }

    std::size_t size() const { return values.size(); }
    void clear()
    {
      values.clear();
      values.shrink_to_fit();
      codes = std::unordered_map<std::uint64_t, Code>();
    }
    double memory_usage() const
    {
      // the map's nodes: key, code, next pointer and the hash kept with them, and its buckets
      return (double) values.capacity() * sizeof(double) +
          (double) codes.size() * (sizeof(std::uint64_t) + 3 * sizeof(void *)) +
          (double) codes.bucket_count() * sizeof(void *);
    }

   private:
    std::vector<double> values;
    std::unordered_map<std::uint64_t, Code> codes;
  };

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
