#ifndef PALLETDOCK_CORE_COMMON_OPTION_RANGE_H_
#define PALLETDOCK_CORE_COMMON_OPTION_RANGE_H_

#include <limits>
#include <string>

namespace palletdock {

// The values a numeric option may take: from `min` to `max`, either end
// open, in `unit`. Declared once, next to the option
// (`static constexpr OptionRange kLookaheadRange = OptionRange::Above(0,
// "m")`): the option struct's IsValid checks it and writes its message from
// it, and palletdockd's settings table (server/server_settings.cc) checks
// the config key and the flag against the same object and prints it in
// --help and docs/operations.md. Non-finite values are never in range (a
// NaN or an infinity in a config is a mistake, not a setting).
struct OptionRange {
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  double min = -kInfinity;
  double max = kInfinity;
  bool min_open = true;
  bool max_open = true;
  // "m", "s", "1/m", "bytes"; "" for a count or a share.
  const char* unit = "";

  // [min, max], [min, inf), (min, inf), (min, max], [min, max).
  static constexpr OptionRange In(double min, double max, const char* unit = "") {
    return {min, max, false, false, unit};
  }
  static constexpr OptionRange AtLeast(double min, const char* unit = "") {
    return {min, kInfinity, false, true, unit};
  }
  static constexpr OptionRange Above(double min, const char* unit = "") {
    return {min, kInfinity, true, true, unit};
  }
  static constexpr OptionRange AboveUpTo(double min, double max, const char* unit = "") {
    return {min, max, true, false, unit};
  }
  static constexpr OptionRange FromBelow(double min, double max, const char* unit = "") {
    return {min, max, false, true, unit};
  }
  // Any finite number; for an unsigned 64-bit option (a seed), any value.
  static constexpr OptionRange Any(const char* unit = "") {
    return {-kInfinity, kInfinity, true, true, unit};
  }

  // The same range with its unit spelt otherwise, where a message already
  // published says "seconds" for "s".
  constexpr OptionRange WithUnit(const char* spelt) const {
    return {min, max, min_open, max_open, spelt};
  }

  constexpr bool bounded() const { return min > -kInfinity && max < kInfinity; }
  constexpr bool unbounded() const { return min == -kInfinity && max == kInfinity; }

  bool Contains(double v) const;

  // "in [0, 256]", "in (0, 1] s", ">= 0 s", "> 0 m", "a finite number m".
  std::string Text() const;
};

// For IsValid(std::string* error) of option structs: whether `value` is in
// `range`; otherwise false and "name: must be in (0, 1], not 1.5" in *error.
bool CheckOptionRange(const std::string& name, double value, const OptionRange& range,
                      std::string* error);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_COMMON_OPTION_RANGE_H_
