/* PERI-VISCO: fuzz target over the material-file parser (libFuzzer), and, without libFuzzer,
   a replay driver that feeds it every file named on its command line. The parser must
   return true or false with a message for any input: never crash, hang or read out of
   bounds (built with AddressSanitizer when clang is available). */

#include "peri_material.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace LAMMPS_NS::PeriVisco;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  std::vector<Material> materials;
  std::string message;
  if (read_material_file(text, "fuzz", materials, message)) {
    // what was accepted is a valid material: finalize again with a horizon
    for (auto &m : materials) {
      if (m.horizon == 0.0) m.horizon = 1.0e-3;
      if (!finalize_material(m, message)) __builtin_trap();
    }
  } else if (message.empty()) {
    __builtin_trap();    // a rejection must say why
  }
  // the keyword parser alone, on the words of the input
  std::istringstream in(text);
  std::vector<std::string> words;
  std::string w;
  while (in >> w && words.size() < 64) words.push_back(w);
  Material m;
  if (parse_material_keywords(words, m, message)) finalize_material(m, message);
  return 0;
}

#ifndef PERI_VISCO_LIBFUZZER
int main(int argc, char **argv)
{
  int n = 0;
  for (int i = 1; i < argc; i++) {
    std::ifstream in(argv[i], std::ios::binary);
    std::stringstream buffer;
    buffer << in.rdbuf();
    const std::string s = buffer.str();
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t *>(s.data()), s.size());
    n++;
  }
  printf("replayed %d inputs without a crash\n", n);
  return 0;
}
#endif
