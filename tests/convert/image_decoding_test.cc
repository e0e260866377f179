// DecodeImage against images of known pixels: encoded PNG, the raw
// encodings' channel orders, and the limits and malformed forms it refuses.
#include "proto/convert/image_decoding.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

namespace palletdock {
namespace {

ImageLimits Limits() {
  ImageLimits limits;
  limits.max_bytes = 1 << 20;
  limits.max_pixels = 1 << 16;
  return limits;
}

v1::Image Raw(const std::string& encoding, int width, int height, const std::string& data) {
  v1::Image image;
  image.set_encoding(encoding);
  image.set_width(width);
  image.set_height(height);
  image.set_data(data);
  return image;
}

TEST(DecodeImageTest, RawEncodingsBecomeBgrWithTheirChannelOrder) {
  // One pixel, red = 200, green = 100, blue = 50.
  StatusOr<cv::Mat> rgb = DecodeImage(Raw("rgb8", 1, 1, std::string{'\xC8', 'd', '2'}), Limits());
  ASSERT_TRUE(rgb.ok()) << rgb.status().ToString();
  EXPECT_EQ(rgb->at<cv::Vec3b>(0, 0), cv::Vec3b(50, 100, 200));
  StatusOr<cv::Mat> bgr = DecodeImage(Raw("bgr8", 1, 1, std::string{'2', 'd', '\xC8'}), Limits());
  ASSERT_TRUE(bgr.ok()) << bgr.status().ToString();
  EXPECT_EQ(bgr->at<cv::Vec3b>(0, 0), cv::Vec3b(50, 100, 200));
  StatusOr<cv::Mat> mono = DecodeImage(Raw("mono8", 2, 1, std::string{'\x07', '\x09'}), Limits());
  ASSERT_TRUE(mono.ok()) << mono.status().ToString();
  EXPECT_EQ(mono->type(), CV_8UC3);
  EXPECT_EQ(mono->at<cv::Vec3b>(0, 1), cv::Vec3b(9, 9, 9));
}

TEST(DecodeImageTest, AnEncodedPngKeepsItsSizeAndPixels) {
  cv::Mat image(24, 32, CV_8UC3, cv::Scalar(10, 20, 30));
  std::vector<uchar> bytes;
  ASSERT_TRUE(cv::imencode(".png", image, bytes));
  v1::Image message;
  message.set_data(std::string(bytes.begin(), bytes.end()));
  StatusOr<cv::Mat> decoded = DecodeImage(message, Limits());
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->cols, 32);
  EXPECT_EQ(decoded->rows, 24);
  EXPECT_EQ(decoded->at<cv::Vec3b>(5, 7), cv::Vec3b(10, 20, 30));

  ImageLimits few_pixels = Limits();
  few_pixels.max_pixels = 32 * 24 - 1;
  StatusOr<cv::Mat> refused = DecodeImage(message, few_pixels);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().message(), "image.data: 32 x 24 pixels, more than the limit of 767");
}

TEST(DecodeImageTest, BadInputIsRefusedNamingTheField) {
  EXPECT_EQ(DecodeImage(v1::Image(), Limits()).status().message(), "image.data: empty");
  EXPECT_EQ(DecodeImage(Raw("rgb8", 2, 2, "abc"), Limits()).status().message(),
            "image.data: 3 bytes, expected width x height x 3");
  EXPECT_EQ(DecodeImage(Raw("yuv422", 1, 1, "ab"), Limits())
                .status()
                .message()
                .rfind("image.encoding: 'yuv422'", 0),
            0u);
  EXPECT_EQ(
      DecodeImage(Raw("mono8", 0, 1, "a"), Limits()).status().message().rfind("image.width:", 0),
      0u);
  v1::Image garbage;
  garbage.set_data("not an image at all");
  EXPECT_EQ(DecodeImage(garbage, Limits()).status().message().rfind("image.data: ", 0), 0u);
  ImageLimits few_bytes = Limits();
  few_bytes.max_bytes = 2;
  EXPECT_EQ(DecodeImage(Raw("mono8", 3, 1, "abc"), few_bytes).status().message(),
            "image.data: 3 bytes, more than the limit of 2");
}

}  // namespace
}  // namespace palletdock
