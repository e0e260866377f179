#ifndef PALLETDOCK_CLIENT_VDA5050_VDA5050_VALIDATION_H_
#define PALLETDOCK_CLIENT_VDA5050_VDA5050_VALIDATION_H_

#include <set>
#include <string>
#include <vector>

#include "vda5050_messages.pb.h"

namespace palletdock::vda5050 {

// An error entry of the state, ready to publish: WARNING level unless said.
Error MakeError(const std::string& type, const std::string& description,
                const std::vector<std::pair<std::string, std::string>>& references,
                const std::string& level = "WARNING");

// JSON text into a message; false and `error` ("validationError" material:
// the parser's words, naming the field) when it is not JSON or not the
// message's shape. Unknown fields are accepted (later minor versions add some).
bool ParseOrder(const std::string& json, Order* order, std::string* error);
bool ParseInstantActions(const std::string& json, InstantActions* actions, std::string* error);

// Who the agent is: messages for another vehicle are refused.
struct Identity {
  std::string manufacturer;
  std::string serial_number;
};

// The action types the agent carries out on nodes (`node_actions`) and as
// instant actions (`instant_actions`).
struct Capabilities {
  std::set<std::string> node_actions;
  std::set<std::string> instant_actions;
};

// An order's problems, as the specification sorts them (6.6.4): a message
// that breaks the schema's rules (a required field missing, an enum value
// unknown, sequence ids or edges that do not chain, another vehicle's serial
// number) is a "validationError"; one with actions the vehicle cannot
// perform or values it cannot use is an "orderError" with the offending
// fields as references. Empty: the order is well-formed.
std::vector<Error> ValidateOrder(const Order& order, const Identity& identity,
                                 const Capabilities& capabilities);

// An instantActions message's header problems (validationError); each
// action is judged on its own by ValidateInstantAction.
std::vector<Error> ValidateInstantActionsHeader(const InstantActions& message,
                                                const Identity& identity);
// "" when the action is well-formed and supported, else why not (and the
// error for the state in `error`).
std::string ValidateInstantAction(const Action& action, const Capabilities& capabilities,
                                  Error* error);

// The number parameter `key` of `action`: false when absent; `error` set
// when present but not a number.
bool NumberParameter(const Action& action, const std::string& key, double* value,
                     std::string* error);
// The string parameter `key`; "" when absent.
std::string StringParameter(const Action& action, const std::string& key);

// ISO 8601 UTC with milliseconds, as the specification's examples:
// "2017-04-15T11:40:03.123Z".
std::string Iso8601Now();

}  // namespace palletdock::vda5050

#endif  // PALLETDOCK_CLIENT_VDA5050_VDA5050_VALIDATION_H_
