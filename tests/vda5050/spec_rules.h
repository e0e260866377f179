#ifndef PALLETDOCK_TESTS_VDA5050_SPEC_RULES_H_
#define PALLETDOCK_TESTS_VDA5050_SPEC_RULES_H_

#include <string>
#include <vector>

namespace palletdock::testing {

// The rules of the VDA 5050 2.0 specification and its JSON schemas for the
// messages a vehicle publishes, written out here from the specification
// (required fields, known field names, enumerations, types, ISO 8601
// timestamps, angles in [-pi, pi]), independently of the agent's own
// message definitions. Each returns the problems found ("" none), naming
// the field.
std::vector<std::string> StateProblems(const std::string& json);
std::vector<std::string> ConnectionProblems(const std::string& json);
std::vector<std::string> FactsheetProblems(const std::string& json);

// "2017-04-15T11:40:03.12Z" and the like: a UTC date-time of RFC 3339 / ISO 8601.
bool IsIso8601Utc(const std::string& text);

}  // namespace palletdock::testing

#endif  // PALLETDOCK_TESTS_VDA5050_SPEC_RULES_H_
