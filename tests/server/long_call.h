#ifndef PALLETDOCK_TESTS_SERVER_LONG_CALL_H_
#define PALLETDOCK_TESTS_SERVER_LONG_CALL_H_

#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock::testing {

// A localization that runs for seconds: 5000 beams of structureless clutter
// searched over a 20 m window, where no candidate is ever accepted and every
// search round runs to its end (about 2 s in process on a quiet machine). The
// fault and hardening tests use it to have work in flight.
v1::LocalizeCall LongCall();

}  // namespace palletdock::testing

#endif  // PALLETDOCK_TESTS_SERVER_LONG_CALL_H_
