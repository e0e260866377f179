#include "core/common/option_range.h"

#include <cmath>

#include "core/common/number_text.h"
#include "core/common/option_checks.h"

namespace palletdock {

bool OptionRange::Contains(double v) const {
  return std::isfinite(v) && (min_open ? v > min : v >= min) && (max_open ? v < max : v <= max);
}

std::string OptionRange::Text() const {
  const std::string in_unit = *unit == '\0' ? "" : std::string(" ") + unit;
  if (unbounded()) return "a finite number" + in_unit;
  if (max == kInfinity) return (min_open ? "> " : ">= ") + FormatNumber(min) + in_unit;
  return std::string("in ") + (min_open ? "(" : "[") + FormatNumber(min) + ", " +
         FormatNumber(max) + (max_open ? ")" : "]") + in_unit;
}

bool CheckOptionRange(const std::string& name, double value, const OptionRange& range,
                      std::string* error) {
  if (range.Contains(value)) return true;
  return OptionError(error, name + ": must be " + range.Text() + ", not " + FormatValue(value));
}

}  // namespace palletdock
