// Per-model ranges: the manuals' values (docs/robstride-protocol.md §5), not the official Python
// SDK's table, which is proven wrong on hardware for RS03 and was corrected for RS05. The
// over-temperature thresholds are the CN manuals' defaults (§7): 145 °C for RS00, RS03, RS04 and
// RS06, 135 °C for RS02, RS05 and EL05, 103 °C for RS01.
#include <array>

#include "bytewrist/robstride/models.hpp"

namespace bytewrist::robstride {

namespace {

// Position full scale is ±12.57 rad on current firmware for every model (±12.5 before, §5).
constexpr double kPosition = 12.57;

constexpr std::array<ModelRanges, 8> kModels{{
    {"EL05", kPosition, 50, 6, 500, 5, 135},
    {"RS00", kPosition, 33, 14, 500, 5, 145},
    {"RS01", kPosition, 44, 17, 500, 5, 103},
    {"RS02", kPosition, 44, 17, 500, 5, 135},
    {"RS03", kPosition, 20, 60, 5000, 100, 145},
    {"RS04", kPosition, 15, 120, 5000, 100, 145},
    {"RS05", kPosition, 50, 5.5, 500, 5, 135},
    {"RS06", kPosition, 50, 36, 5000, 100, 145},
}};

}  // namespace

std::span<const ModelRanges> all_models() {
  return kModels;
}

Expected<ModelRanges, UnknownModel> find_model(std::string_view name) {
  for (const ModelRanges& model : kModels) {
    if (model.name == name) return model;
  }
  return unexpected(UnknownModel{});
}

}  // namespace bytewrist::robstride
