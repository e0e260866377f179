#include "proto/convert/encoded_image_size.h"

#include <cstddef>

namespace palletdock {
namespace {

uint32_t BigEndian(std::string_view data, size_t at, int bytes) {
  uint32_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | static_cast<unsigned char>(data[at + i]);
  return value;
}

bool StartsWith(std::string_view data, std::string_view prefix) {
  return data.substr(0, prefix.size()) == prefix;
}

StatusOr<ImageSize> PngSize(std::string_view data) {
  // Signature (8), then the IHDR chunk: length (4), "IHDR", width (4), height (4).
  if (data.size() < 24 || data.substr(12, 4) != "IHDR")
    return Status::InvalidArgument("PNG header truncated or without IHDR");
  const ImageSize size{BigEndian(data, 16, 4), BigEndian(data, 20, 4)};
  if (size.width == 0 || size.height == 0)
    return Status::InvalidArgument("PNG header gives a zero width or height");
  return size;
}

// Start-of-frame markers of every JPEG coding process (C4 is DHT, C8 JPG,
// CC DAC: not frames).
bool IsStartOfFrame(unsigned char marker) {
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

StatusOr<ImageSize> JpegSize(std::string_view data) {
  size_t at = 2;  // after SOI
  while (at + 4 <= data.size()) {
    if (static_cast<unsigned char>(data[at]) != 0xFF)
      return Status::InvalidArgument("JPEG marker expected before the frame header");
    const unsigned char marker = static_cast<unsigned char>(data[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length field
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA)
      return Status::InvalidArgument("JPEG without a frame header before its scan");
    const size_t length = BigEndian(data, at + 2, 2);
    if (length < 2) return Status::InvalidArgument("JPEG segment with a length below 2");
    if (IsStartOfFrame(marker)) {
      // Length (2), precision (1), height (2), width (2).
      if (at + 9 > data.size() || length < 7)
        return Status::InvalidArgument("JPEG frame header truncated");
      const ImageSize size{BigEndian(data, at + 7, 2), BigEndian(data, at + 5, 2)};
      if (size.width == 0 || size.height == 0)
        return Status::InvalidArgument("JPEG frame header gives a zero width or height");
      return size;
    }
    at += 2 + length;
  }
  return Status::InvalidArgument("JPEG header truncated before its frame header");
}

}  // namespace

StatusOr<ImageSize> EncodedImageSize(std::string_view data) {
  if (StartsWith(data, "\x89PNG\r\n\x1a\n")) return PngSize(data);
  if (StartsWith(data, "\xFF\xD8\xFF")) return JpegSize(data);
  return Status::InvalidArgument("not a PNG or JPEG image");
}

}  // namespace palletdock
