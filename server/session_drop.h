#ifndef PALLETDOCK_SERVER_SESSION_DROP_H_
#define PALLETDOCK_SERVER_SESSION_DROP_H_

namespace palletdock::server {

// Why the server dropped a Dock session that did not end by itself: a code
// the fleet page's outcome switches on, with its words for logs and events.
enum class SessionDrop {
  kNone,        // it ended by itself (docked, aborted, cancelled) or is still live
  kReplaced,    // its truck started a new docking
  kNotResumed,  // its stream broke and no resume came within the grace period
  kClosed,      // its stream ended and the session went with it
};

// "the truck started a new docking", "not resumed within the grace period";
// "" for kNone and kClosed, which need no words.
const char* SessionDropText(SessionDrop drop);

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_SESSION_DROP_H_
