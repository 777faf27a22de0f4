#include "bytewrist/robstride/scaling.hpp"

#include <cmath>

namespace bytewrist::robstride {

namespace {
double full_code(int bits) {
  return static_cast<double>((1u << bits) - 1u);
}
}  // namespace

Expected<Quantised, NonFiniteValue> float_to_uint(double x, double min, double max, int bits) {
  if (!std::isfinite(x)) return unexpected(NonFiniteValue{});
  Quantised q;
  if (x > max) {
    x = max;
    q.clamped = true;
  } else if (x < min) {
    x = min;
    q.clamped = true;
  }
  // Truncation as in the manual. The tiny bias (1e-7 of a code step) undoes floating-point
  // rounding for a value that lies exactly on a code boundary, so float_to_uint(uint_to_float(u))
  // gives u back instead of u - 1; the bound keeps x = max inside the field.
  const double scaled = (x - min) * full_code(bits) / (max - min) + 1e-7;
  q.code = static_cast<std::uint16_t>(std::fmin(std::fmax(scaled, 0.0), full_code(bits)));
  return q;
}

double uint_to_float(std::uint16_t u, double min, double max, int bits) {
  // The bound keeps rounding noise at the top code from landing a hair outside [min, max].
  const double x = static_cast<double>(u) * (max - min) / full_code(bits) + min;
  return std::fmin(std::fmax(x, min), max);
}

}  // namespace bytewrist::robstride
