/* -*- c++ -*- ----------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The length classes of a bond list: what a bond keeps of the reference configuration (its
   reference length r0 and the weights omega beta V of its two ends) as a 2-byte index into a
   small table shared by a block of consecutive particles, in place of 24 bytes per bond that
   each step's two passes would stream from memory.
------------------------------------------------------------------------- */

#ifndef LMP_PERI_LENGTH_CLASS_H
#define LMP_PERI_LENGTH_CLASS_H

#include <cstddef>
#include <cstdint>
#include <vector>

namespace LAMMPS_NS {
namespace PeriVisco {

// a bond's reference length and the weights of its ends (w_i = omega beta V_j, w_j = omega
// beta V_i), exactly as the bond list computed them
struct BondReference {
  double length0, weight, weight_partner;
};

// On a lattice a particle's bonds take a few dozen reference lengths, and their weights are
// functions of the length (and of the ends' types and volumes). The positions' round-off makes
// the lengths of one lattice class differ in their last bits (bench/length_classes.py: 371 bit
// patterns over 1,500 of the paper's plate's particles, up to 206 per block of 1,024
// consecutive particles), so one table for the whole list would round them. Instead each block
// of consecutive particles has its own table of the distinct (r0, w_i, w_j) of its bonds, at
// most BLOCK_ENTRIES of them (a particle whose bonds alone take more gets a block of its own),
// and a bond keeps its index into its block's table: the values, bit for bit, in 2 bytes.
// A block's table of n entries is followed by the same n with no weights (a broken bond:
// mark_broken) and by one with no length either (a broken bond handed to the contact list:
// mark_handed), so that a bond breaks by changing its index.
class LengthClasses {
 public:
  static constexpr int BLOCK_ENTRIES = 256;
  // a block's table and its two copies are indexed by 2 bytes: 2 n + 1 <= 65535
  static constexpr int MAX_BONDS = 32767;

  // the classes of the bonds start[i] .. start[i + 1] - 1 of the particles 0 .. nlocal - 1;
  // false (nothing usable) where a particle has more than MAX_BONDS bonds
  bool build(int nlocal, const int *start, const double *length0, const double *weight,
             const double *weight_partner);
  void clear();
  // particle i's table (its bonds' indices point into it)
  const BondReference *table(int i) const { return entries.data() + block_first[i]; }
  const uint16_t *index() const { return bond_index.data(); }
  const BondReference &of(int i, size_t b) const { return table(i)[bond_index[b]]; }
  // bond b of particle i broke (no weights), or was handed to the contact list (nor length)
  void mark_broken(int i, size_t b) { bond_index[b] = (uint16_t) (bond_index[b] + block_live[i]); }
  void mark_handed(int i, size_t b) { bond_index[b] = (uint16_t) (2 * block_live[i]); }
  size_t memory_usage() const;
  size_t blocks() const { return block_count; }
  size_t entries_total() const { return entries.size(); }

 private:
  std::vector<uint16_t> bond_index;
  // per particle: its block's first entry and the block's number of classes of intact bonds
  std::vector<int> block_first, block_live;
  std::vector<BondReference> entries;
  size_t block_count = 0;
};

}    // namespace PeriVisco
}    // namespace LAMMPS_NS

#endif
