#include "proto/convert/image_decoding.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "proto/convert/encoded_image_size.h"

namespace palletdock {
StatusOr<int64_t> ImagePixels(const v1::Image& image, const ImageLimits& limits) {
  const std::string& data = image.data();
  if (data.empty()) return Status::InvalidArgument("image.data: empty");
  if (data.size() > static_cast<size_t>(limits.max_bytes))
    return Status::InvalidArgument("image.data: " + std::to_string(data.size()) +
                                   " bytes, more than the limit of " +
                                   std::to_string(limits.max_bytes));
  const std::string& encoding = image.encoding();
  if (encoding.empty()) {
    StatusOr<ImageSize> size = EncodedImageSize(data);
    if (!size.ok()) return size.status().WithPrefix("image.data: ");
    // Divided, not multiplied: two 32-bit PNG dimensions overflow a product.
    if (size->width > limits.max_pixels / size->height)
      return Status::InvalidArgument(
          "image.data: " + std::to_string(size->width) + " x " + std::to_string(size->height) +
          " pixels, more than the limit of " + std::to_string(limits.max_pixels));
    return static_cast<int64_t>(size->width) * size->height;
  }
  const int channels = encoding == "mono8" ? 1 : (encoding == "bgr8" || encoding == "rgb8") ? 3 : 0;
  if (channels == 0)
    return Status::InvalidArgument("image.encoding: '" + encoding +
                                   "' is not \"\", bgr8, rgb8 or mono8");
  if (image.width() <= 0 || image.height() <= 0)
    return Status::InvalidArgument("image.width: raw pixels need a positive width and height");
  if (static_cast<long long>(image.width()) * image.height() > limits.max_pixels)
    return Status::InvalidArgument("image.width: more pixels than the limit of " +
                                   std::to_string(limits.max_pixels));
  if (data.size() != static_cast<size_t>(image.width()) * image.height() * channels)
    return Status::InvalidArgument("image.data: " + std::to_string(data.size()) +
                                   " bytes, expected width x height x " + std::to_string(channels));
  return static_cast<int64_t>(image.width()) * image.height();
}

StatusOr<cv::Mat> DecodeImage(const v1::Image& image, const ImageLimits& limits) {
  // Every field and limit is checked before anything is allocated.
  PALLETDOCK_RETURN_IF_ERROR(ImagePixels(image, limits).status());
  const std::string& data = image.data();
  const std::string& encoding = image.encoding();
  cv::Mat bgr;
  if (encoding.empty()) {
    const cv::Mat bytes(1, static_cast<int>(data.size()), CV_8UC1, const_cast<char*>(data.data()));
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
    if (bgr.empty()) return Status::InvalidArgument("image.data: not a PNG or JPEG image");
  } else {
    const int channels = encoding == "mono8" ? 1 : 3;
    const cv::Mat raw(image.height(), image.width(), channels == 1 ? CV_8UC1 : CV_8UC3,
                      const_cast<char*>(data.data()));
    if (encoding == "mono8") cv::cvtColor(raw, bgr, cv::COLOR_GRAY2BGR);
    if (encoding == "rgb8") cv::cvtColor(raw, bgr, cv::COLOR_RGB2BGR);
    if (encoding == "bgr8") bgr = raw.clone();
  }
  if (static_cast<long long>(bgr.cols) * bgr.rows > limits.max_pixels)
    return Status::InvalidArgument("image.data: more pixels than the limit of " +
                                   std::to_string(limits.max_pixels));
  return bgr;
}

}  // namespace palletdock
