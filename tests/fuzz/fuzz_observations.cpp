// libFuzzer target: the observation reader (analysis/observations.hpp) must refuse any malformed
// observation file with an ObservationError, never crash, hang or trip a sanitizer.
#include "analysis/observations.hpp"
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 20000) return 0;
  std::string text(reinterpret_cast<const char*>(data), size);
  gransol::analysis::ObservationLimits L;
  for (int d = 0; d < 3; ++d) { L.lo[d] = -0.001; L.hi[d] = 0.032; }
  L.t_end = 0.2;
  try {
    auto obs = gransol::analysis::parse_observations_csv(text, "fuzz.csv", L);
    (void)obs;
  } catch (const gransol::analysis::ObservationError&) {
    // refused: what a malformed file must do
  }
  return 0;
}
