// libFuzzer harness of the config loader (include/bytewrist/config/loader.hpp). Input: YAML text.
// Invariants: never a crash, UB or uncaught exception; a refused config names what is wrong; an
// accepted one passes the loader's own semantic validation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bytewrist/config/loader.hpp"
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto config = bytewrist::config::parse_config(text);
  if (!config) {
    FUZZ_CHECK(!config.error().what().empty());
    return 0;
  }
  FUZZ_CHECK(bytewrist::config::validate_config(*config).has_value());
  return 0;
}
