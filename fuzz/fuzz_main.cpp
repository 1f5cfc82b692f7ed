// One libFuzzer executable per target of fuzz_targets.hpp: compiled once per target with
// MEMSNAV_FUZZ_TARGET set to the target's name (fuzz/CMakeLists.txt).
#include <cstdlib>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Profiles named by recordings and the spec check resolve in the source tree (no install layout here).
  ::setenv("MEMSNAV_PROFILE_DIR", MEMSNAV_SOURCE_DIR "/profiles", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)memsnav::fuzz::MEMSNAV_FUZZ_TARGET(
      std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
