// libFuzzer target: the case reader must refuse any malformed case with an exception, never
// crash, hang or trip a sanitizer. Built by scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include "app/case.hpp"
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 20000) return 0;
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    gransol::app::Case c = gransol::app::load_case_text(text, "fuzz.toml");
    (void)gransol::app::estimate_particles(c);
  } catch (const std::exception&) {
    // refused: what a malformed case must do
  }
  return 0;
}
