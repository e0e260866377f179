#ifndef PALLETDOCK_CORE_COMMON_NUMBER_TEXT_H_
#define PALLETDOCK_CORE_COMMON_NUMBER_TEXT_H_

#include <string>

namespace palletdock {

// "0.3", "10", "16777216", "1e-06": the shortest form that reads back as
// `value` (help text, ranges).
std::string FormatNumber(double value);

// A value an error quotes: FormatNumber's form, and "NaN", "Infinity" or
// "-Infinity" as protobuf's JSON spells them ("must be >= 0 s, not
// Infinity").
std::string FormatValue(double value);

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_COMMON_NUMBER_TEXT_H_
