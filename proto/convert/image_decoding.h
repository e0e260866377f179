#ifndef PALLETDOCK_PROTO_CONVERT_IMAGE_DECODING_H_
#define PALLETDOCK_PROTO_CONVERT_IMAGE_DECODING_H_

#include <cstdint>
#include <opencv2/core.hpp>

#include "core/common/status.h"
#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock {

// How large an image a call may send (the server's limits.max_image_bytes and
// limits.max_image_pixels).
struct ImageLimits {
  int64_t max_bytes = 0;   // encoded (or raw) bytes of Image.data
  int64_t max_pixels = 0;  // width x height
};

// The image of a call as 8-bit BGR, within the limits; errors name the
// field from the image ("image.data: ...", "image.encoding: ..."). An
// encoded image's size is read from its header before it is decoded.
StatusOr<cv::Mat> DecodeImage(const v1::Image& image, const ImageLimits& limits);

// Every check DecodeImage makes before it decodes (sizes, encoding, the
// header of a PNG or JPEG), and the pixels the image will have; cheap.
StatusOr<int64_t> ImagePixels(const v1::Image& image, const ImageLimits& limits);

}  // namespace palletdock

#endif  // PALLETDOCK_PROTO_CONVERT_IMAGE_DECODING_H_
