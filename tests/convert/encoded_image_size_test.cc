// EncodedImageSize against images OpenCV encodes at known sizes, and against
// the header forms it must refuse without decoding.
#include "proto/convert/encoded_image_size.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace palletdock {
namespace {

std::string Encode(const std::string& extension, int width, int height, int type,
                   const std::vector<int>& params = {}) {
  const cv::Mat image(height, width, type, cv::Scalar::all(77));
  std::vector<uchar> bytes;
  EXPECT_TRUE(cv::imencode(extension, image, bytes, params));
  return std::string(bytes.begin(), bytes.end());
}

TEST(EncodedImageSize, ReadsPngAndJpegHeadersOfKnownSize) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {32, 24}, {641, 479}}) {
    for (const std::string& ext : {std::string(".png"), std::string(".jpg")}) {
      for (int type : {CV_8UC1, CV_8UC3}) {
        StatusOr<ImageSize> size = EncodedImageSize(Encode(ext, w, h, type));
        ASSERT_TRUE(size.ok()) << ext << " " << size.status().ToString();
        EXPECT_EQ(size->width, w) << ext;
        EXPECT_EQ(size->height, h) << ext;
      }
    }
  }
  // Progressive JPEG has its frame header as SOF2.
  StatusOr<ImageSize> progressive =
      EncodedImageSize(Encode(".jpg", 50, 30, CV_8UC3, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  ASSERT_TRUE(progressive.ok());
  EXPECT_EQ(progressive->width, 50);
  EXPECT_EQ(progressive->height, 30);
}

TEST(EncodedImageSize, RefusesOtherFormatsAndBrokenHeaders) {
  const std::string png = Encode(".png", 8, 8, CV_8UC1);
  const std::string jpeg = Encode(".jpg", 8, 8, CV_8UC1);
  for (const std::string& bad :
       {std::string(), Encode(".bmp", 8, 8, CV_8UC1), std::string("GIF89a"), png.substr(0, 20),
        jpeg.substr(0, 4), jpeg.substr(0, 2) + std::string("\xff\xda\x00\x02", 4)}) {
    StatusOr<ImageSize> size = EncodedImageSize(bad);
    EXPECT_FALSE(size.ok()) << bad.size() << " bytes";
    if (!size.ok()) {
      EXPECT_EQ(size.status().code(), StatusCode::kInvalidArgument);
    }
  }
  std::string zero_width = png;
  for (int i = 16; i < 20; ++i) zero_width[i] = 0;
  EXPECT_FALSE(EncodedImageSize(zero_width).ok());
}

}  // namespace
}  // namespace palletdock
