#ifndef PALLETDOCK_PROTO_CONVERT_ENCODED_IMAGE_SIZE_H_
#define PALLETDOCK_PROTO_CONVERT_ENCODED_IMAGE_SIZE_H_

#include <cstdint>
#include <string_view>

#include "core/common/status.h"

namespace palletdock {

struct ImageSize {
  int64_t width = 0;
  int64_t height = 0;
};

// The width and height a PNG (IHDR) or JPEG (SOFn) header states, read
// without decoding: OpenCV allocates the whole decoded image before it reads
// the pixel data, so a request of a hundred bytes whose header claims
// 30000 x 30000 pixels would cost gigabytes before any size limit could be
// checked on the result. Anything else, a truncated header or a zero size is
// InvalidArgument ("not a PNG or JPEG image", "PNG header truncated", ...);
// messages do not name the field, callers prefix it.
StatusOr<ImageSize> EncodedImageSize(std::string_view data);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_ENCODED_IMAGE_SIZE_H_
