#include "bytewrist/robstride/position_field.hpp"

#include <cmath>

namespace bytewrist::robstride {

double position_field_period(const ModelRanges& ranges) noexcept {
  return 2.0 * ranges.position * 65536.0 / 65535.0;
}

double wrap_to_position_field(double mechanical, const ModelRanges& ranges) noexcept {
  const double low = -ranges.position;
  const double period = position_field_period(ranges);
  if (mechanical >= low && mechanical < low + period) return mechanical;  // exact inside the field
  double offset = std::fmod(mechanical - low, period);
  if (offset < 0) offset += period;
  // fmod of a value a hair below a whole number of periods can round up onto the period itself.
  if (offset >= period) offset = 0;
  return low + offset;
}

}  // namespace bytewrist::robstride
