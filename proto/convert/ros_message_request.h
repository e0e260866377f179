#ifndef PALLETDOCK_PROTO_CONVERT_ROS_MESSAGE_REQUEST_H_
#define PALLETDOCK_PROTO_CONVERT_ROS_MESSAGE_REQUEST_H_

#include <optional>
#include <string>
#include <string_view>

namespace palletdock {

// A request file that is a ROS message rather than a request, as people
// save one: a bare sensor_msgs/LaserScan (rosbridge's or ROS's Python tools'
// JSON of it), the same in a rosbridge envelope {"op": "publish", "msg":
// {...}}, or a request whose scans are such envelopes.
struct RosRequestText {
  std::string json;  // the request: {"scans": [the scan]} for a bare scan
  std::string note;  // what was done, for a warning
  std::string kind;  // what the file is, for errors ("a ROS LaserScan message")
};

// The request JSON of `text` when it is one of those shapes, else nullopt
// (then the text's own error stands). Only the shape is looked at; the
// fields are checked when the request is read.
std::optional<RosRequestText> RequestFromRosMessage(std::string_view text);

// A hint for text that is not JSON but looks like YAML (ros2 topic echo's
// output), else "".
std::string YamlHint(std::string_view text);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_ROS_MESSAGE_REQUEST_H_
