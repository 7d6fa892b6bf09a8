/* ----------------------------------------------------------------------
   PERI-VISCO package for LAMMPS.

   The length classes of a bond list (peri_length_class.h).
------------------------------------------------------------------------- */

#include "peri_length_class.h"

#include <cstring>

using namespace LAMMPS_NS::PeriVisco;

namespace {

// the bit patterns of a bond's reference values: equal classes are equal bits, not equal values
// (0.0 and -0.0 stay apart, so that a table entry is the very double the bond had)
struct ReferenceBits {
  uint64_t word[3];
  bool operator==(const ReferenceBits &o) const
  {
    return word[0] == o.word[0] && word[1] == o.word[1] && word[2] == o.word[2];
  }
};

ReferenceBits bits_of(const BondReference &r)
{
  ReferenceBits k;
  std::memcpy(&k.word[0], &r.length0, 8);
  std::memcpy(&k.word[1], &r.weight, 8);
  std::memcpy(&k.word[2], &r.weight_partner, 8);
  return k;
}

// the classes of one block, found by open addressing (a block's table is small: the search
// for a bond's class costs a few nanoseconds, on the plate's 43 million bonds per rebuild)
class BlockClasses {
 public:
  BlockClasses() : slots(capacity, -1) {}
  // the class of r, -1 when the block has none
  int find(const ReferenceBits &k) const
  {
    for (size_t s = hash(k);; s = (s + 1) & (capacity - 1)) {
      const int c = slots[s];
      if (c < 0 || bits[c] == k) return c;
    }
  }
  int add(const ReferenceBits &k, const BondReference &r)
  {
    size_t s = hash(k);
    while (slots[s] >= 0) s = (s + 1) & (capacity - 1);
    slots[s] = (int) values.size();
    bits.push_back(k);
    values.push_back(r);
    return slots[s];
  }
  int size() const { return (int) values.size(); }
  const std::vector<BondReference> &classes() const { return values; }
  void reset(size_t slot_count)
  {
    capacity = slot_count;
    slots.assign(capacity, -1);
    bits.clear();
    values.clear();
  }

 private:
  size_t capacity = 4 * LengthClasses::BLOCK_ENTRIES;
  std::vector<int> slots;
  std::vector<ReferenceBits> bits;
  std::vector<BondReference> values;
  size_t hash(const ReferenceBits &k) const
  {
    uint64_t h = k.word[0] * 0x9e3779b97f4a7c15ULL;
    h ^= (k.word[1] + (h << 6) + (h >> 2)) * 0xc2b2ae3d27d4eb4fULL;
    h ^= (k.word[2] + (h << 6) + (h >> 2)) * 0x165667b19e3779f9ULL;
    return (size_t) (h >> 20) & (capacity - 1);
  }
};

}    // namespace

/* ----------------------------------------------------------------------
   blocks of consecutive particles, each as long as its bonds take at most BLOCK_ENTRIES
   classes: a particle whose bonds would take the block beyond it starts the next one
------------------------------------------------------------------------- */

bool LengthClasses::build(int nlocal, const int *start, const double *length0,
                          const double *weight, const double *weight_partner)
{
  bond_index.resize(nlocal > 0 ? (size_t) start[nlocal] : 0);
  block_first.assign(nlocal, 0);
  block_live.assign(nlocal, 0);
  entries.clear();
  block_count = 0;
  BlockClasses block;
  int block_start = 0;
  // the block's first 'live' classes as its table, their copies without weights (broken bonds)
  // and one without length (handed to the contact list), given to its particles
  auto close_block = [&](int first_particle, int end_particle, int live) {
    if (first_particle == end_particle) return;
    const int first = (int) entries.size();
    const std::vector<BondReference> &classes = block.classes();
    for (int c = 0; c < live; c++) entries.push_back(classes[c]);
    for (int c = 0; c < live; c++) entries.push_back({classes[c].length0, 0.0, 0.0});
    entries.push_back({0.0, 0.0, 0.0});
    for (int i = first_particle; i < end_particle; i++) {
      block_first[i] = first;
      block_live[i] = live;
    }
    block_count++;
  };
  // i's bonds' classes in the block, new ones added
  auto add_particle = [&](int i) {
    for (int b = start[i]; b < start[i + 1]; b++) {
      const BondReference r = {length0[b], weight[b], weight_partner[b]};
      const ReferenceBits k = bits_of(r);
      int c = block.find(k);
      if (c < 0) c = block.add(k, r);
      bond_index[b] = (uint16_t) c;
    }
  };
  // the addressing of a block that begins with particle i: at most half full (one particle
  // alone may go beyond BLOCK_ENTRIES, with a table as large as it needs)
  auto new_block = [&](int i) {
    size_t slots = 4 * BLOCK_ENTRIES;
    while (2 * (size_t) (start[i + 1] - start[i]) > slots) slots *= 2;
    block.reset(slots);
  };
  for (int i = 0; i < nlocal; i++) {
    if (start[i + 1] - start[i] > MAX_BONDS) return false;
    if (block.size() == 0) new_block(i);
    const int before = block.size();
    add_particle(i);
    if (block.size() > BLOCK_ENTRIES && before > 0) {
      // i's classes take the block beyond its size: the block ends before i, i begins the next
      close_block(block_start, i, before);
      block_start = i;
      new_block(i);
      add_particle(i);
    }
  }
  close_block(block_start, nlocal, block.size());
  return true;
}

void LengthClasses::clear()
{
  bond_index.clear();
  bond_index.shrink_to_fit();
  block_first.clear();
  block_live.clear();
  entries.clear();
  block_count = 0;
}

size_t LengthClasses::memory_usage() const
{
  return bond_index.capacity() * sizeof(uint16_t) +
      (block_first.capacity() + block_live.capacity()) * sizeof(int) +
      entries.capacity() * sizeof(BondReference);
}
