#include "proto/convert/localize_call.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace palletdock {
namespace {

LocalizeCallLimits Limits() {
  LocalizeCallLimits limits;
  limits.max_message_bytes = 1 << 20;
  limits.max_monte_carlo_samples = 100;
  limits.scans.max_scans = 10;
  limits.scans.max_beams_per_scan = 2000;
  limits.model = {128, 64, 3.0, 8 << 20};
  limits.image = {8 << 20, 16 << 20};
  return limits;
}

// Three scans of a wall 3 m away, and a prior 3 m ahead.
v1::LocalizeCall GoodCall() {
  v1::LocalizeCall call;
  for (int k = 0; k < 3; ++k) {
    v1::LaserScan* scan = call.mutable_request()->add_scans();
    scan->set_angle_min(-1.5);
    scan->set_angle_increment(0.01);
    scan->set_range_min(0.05);
    scan->set_range_max(30.0);
    for (int i = 0; i < 301; ++i) scan->add_ranges(3.0);
  }
  v1::Pose2D* prior = call.mutable_request()->mutable_prior();
  prior->set_x(3.0);
  prior->set_y(0.0);
  prior->set_theta(0.0);
  return call;
}

std::string ErrorOf(const v1::LocalizeCall& call) {
  StatusOr<LocalizeJob> job = LocalizeJobFromCall(call, Limits(), {});
  return job.ok() ? "ok" : job.status().message();
}

TEST(LocalizeJobFromCallTest, AGoodCallIsTranslatedWithTheCallsOptions) {
  v1::LocalizeCall call = GoodCall();
  call.set_seed(42);
  call.set_monte_carlo_samples(20);
  StatusOr<LocalizeJob> job = LocalizeJobFromCall(call, Limits(), {});
  ASSERT_TRUE(job.ok()) << job.status().message();
  EXPECT_EQ(job->request->scans.size(), 3u);
  EXPECT_EQ(job->request->scans[2].ranges.size(), 301u);
  ASSERT_TRUE(job->request->prior.has_value());
  EXPECT_EQ(job->request->prior->x, 3.0);
  EXPECT_EQ(job->model_name, "euro");  // the default
  EXPECT_FALSE(job->client_model);
  EXPECT_TRUE(job->localizer.options_status().ok());
  EXPECT_EQ(job->localizer.options().seed, 42u);
  EXPECT_TRUE(job->localizer.options().uncertainty.monte_carlo);
  EXPECT_EQ(job->localizer.options().uncertainty.monte_carlo_samples, 20);
  EXPECT_EQ(job->image, nullptr);
  EXPECT_EQ(job->image_pixels, 0);
}

TEST(LocalizeJobFromCallTest, ErrorsNameTheFieldFromTheCallsRoot) {
  struct Case {
    const char* prefix;
    void (*mutate)(v1::LocalizeCall&);
  };
  const Case cases[] = {
      {"request.scans: 11 scans, more than the limit of 10",
       [](v1::LocalizeCall& c) {
         while (c.request().scans_size() < 11)
           *c.mutable_request()->add_scans() = c.request().scans(0);
       }},
      {"request.scans[0].ranges: 2001 beams, more than the limit of 2000",
       [](v1::LocalizeCall& c) {
         for (int i = 0; i < 1700; ++i) c.mutable_request()->mutable_scans(0)->add_ranges(3.0);
       }},
      {"request.scans[1].angle_min: missing",
       [](v1::LocalizeCall& c) { c.mutable_request()->mutable_scans(1)->clear_angle_min(); }},
      {"request.scans[1].angle_increment: must be positive",
       [](v1::LocalizeCall& c) {
         c.mutable_request()->mutable_scans(1)->set_angle_increment(-0.01);
       }},
      {"request.scans[2].ranges: 300 beams, but scans[0] has 301",
       [](v1::LocalizeCall& c) {
         c.mutable_request()->mutable_scans(2)->mutable_ranges()->RemoveLast();
       }},
      {"request.prior.x: must be finite",
       [](v1::LocalizeCall& c) { c.mutable_request()->mutable_prior()->set_x(NAN); }},
      {"request.search.radius: must be in (0, 20] m",
       [](v1::LocalizeCall& c) { c.mutable_request()->mutable_search()->set_radius(-1.0); }},
      {"request.model: 'eur0' is not a built-in model",
       [](v1::LocalizeCall& c) { c.mutable_request()->set_model("eur0"); }},
      {"range_sigma: must be positive", [](v1::LocalizeCall& c) { c.set_range_sigma(0.0); }},
      {"monte_carlo_samples: must be in [2, 100]",
       [](v1::LocalizeCall& c) { c.set_monte_carlo_samples(101); }},
      {"calibration: missing (needed with image)",
       [](v1::LocalizeCall& c) { c.mutable_image()->set_data("\x89PNG"); }},
  };
  for (const Case& c : cases) {
    v1::LocalizeCall call = GoodCall();
    c.mutate(call);
    const std::string error = ErrorOf(call);
    EXPECT_EQ(error.rfind(c.prefix, 0), 0u) << "'" << error << "' should start with " << c.prefix;
  }
}

// The message as the proto gives it is read whole before its values are
// judged in core's terms: a call with a scan that lacks a geometry field
// and an unknown model is answered about the scan.
TEST(LocalizeJobFromCallTest, TheMessagesShapeComesBeforeTheModel) {
  v1::LocalizeCall call = GoodCall();
  call.mutable_request()->mutable_scans(1)->clear_angle_min();
  call.mutable_request()->set_model("eur0");
  EXPECT_EQ(ErrorOf(call).rfind("request.scans[1].angle_min: missing", 0), 0u) << ErrorOf(call);
  // With the scan mended, the model is named.
  call = GoodCall();
  call.mutable_request()->set_model("eur0");
  call.mutable_request()->mutable_prior()->set_x(NAN);
  EXPECT_EQ(ErrorOf(call).rfind("request.model: ", 0), 0u) << ErrorOf(call);
}

}  // namespace
}  // namespace palletdock
