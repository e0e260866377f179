#include "server/session_drop.h"

namespace palletdock::server {

const char* SessionDropText(SessionDrop drop) {
  switch (drop) {
    case SessionDrop::kReplaced:
      return "the truck started a new docking";
    case SessionDrop::kNotResumed:
      return "not resumed within the grace period";
    case SessionDrop::kNone:
    case SessionDrop::kClosed:
      break;
  }
  return "";
}

}  // namespace palletdock::server
