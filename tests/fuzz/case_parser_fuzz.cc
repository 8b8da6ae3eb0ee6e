// libFuzzer target: the case parser on arbitrary bytes. A bad case must end in a CaseError (file, line,
// key); any other exception, a crash, a hang or a sanitizer report is a finding. Built by
// scripts/fuzz.sh (clang, -DROCKCREEP_FUZZ=ON); the shipped cases and materials are its seed corpus.
#include <cstddef>
#include <cstdint>
#include <string>

#include "coupling/case.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  const std::string text(reinterpret_cast<const char *>(data), size);
  try {
    (void)rockcreep::coupling::parse_case(text, "fuzz.yaml");
  } catch (const rockcreep::coupling::CaseError &) {
    // the expected outcome for bad input
  }
  return 0;
}
