// The pieces behind issue 15's fixes, in-process: message capping, address
// checks, the HTTP listener's routing, the image budget and who may end a
// parked session.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <string>

#include "core/model/builtin_models.h"
#include "proto/convert/call_model.h"
#include "server/http_endpoint.h"
#include "server/image_memory_budget.h"
#include "server/localize_handler.h"
#include "server/log.h"
#include "server/metrics_sink.h"
#include "server/request_limits.h"
#include "server/server_options.h"
#include "server/session_registry.h"

namespace palletdock::server {
namespace {

TEST(CappedTextTest, ReplacesControlCharactersAndCutsLongText) {
  EXPECT_EQ(CappedText(std::string("a\0b\x1b"
                                   "c\x7f",
                                   6),
                       100),
            "a?b?c?");
  EXPECT_EQ(CappedText("tab\tand\nnewline", 100), "tab\tand\nnewline");
  EXPECT_EQ(CappedText(std::string(1000, 'x'), 10), "xxxxxxxxxx...[990 bytes cut]");
  // Never inside a UTF-8 character: "é" is two bytes.
  EXPECT_EQ(CappedText("ab\xc3\xa9", 3), "ab...[2 bytes cut]");
}

// Which calls go to the expensive lane (expensive_lane.work_units, 200000
// beam evaluations by default): the count follows from the request alone.
TEST(LocalizeWorkUnitsTest, CountsBeamsMonteCarloSamplesAndAnUncachedFieldBuild) {
  LaserScan scan;
  scan.angle_min = -1.65;
  scan.angle_increment = 0.00436;
  scan.range_max = 30.0;
  scan.ranges.assign(761, 2.0);
  LocalizeRequest request;
  request.scans.assign(5, scan);
  StatusOr<ValidatedLocalizeRequest> five = ValidatedLocalizeRequest::Check(request);
  ASSERT_TRUE(five.ok()) << five.status().message();
  LocalizeJob job(*five);
  job.model = std::make_shared<const PalletModel>(*BuiltinModel("euro"));
  const double euro_field = LocalizeWorkUnits(job) - 5 * 761;  // not built in this process
  EXPECT_GT(euro_field, 0.0);
  EXPECT_LT(LocalizeWorkUnits(job), 20000.0);  // a typical call: cheap
  LocalizerOptions monte_carlo;
  monte_carlo.uncertainty.monte_carlo = true;
  monte_carlo.uncertainty.monte_carlo_samples = 1000;
  job.localizer = Localizer(monte_carlo);
  EXPECT_DOUBLE_EQ(LocalizeWorkUnits(job), 5 * 761 * 1001 + euro_field);

  // A client model of 64 small blocks over 2.9 x 2.9 m: its first field
  // alone is expensive (~130k cells x 256 faces).
  v1::PalletModel blocks;
  blocks.set_name("many-blocks");
  blocks.set_symmetric_half_turn(false);
  for (int i = 0; i < 64; ++i) {
    v1::PalletBlock* b = blocks.add_blocks();
    b->set_x(0.05 + (i / 8) * 0.4);
    b->set_y(-1.4 + (i % 8) * 0.4);
    b->set_depth(0.1);
    b->set_width(0.1);
  }
  StatusOr<std::shared_ptr<const PalletModel>> model =
      ClientModel(blocks, ClientModelLimitsOf(RequestLimits()), "model_definition");
  ASSERT_TRUE(model.ok()) << model.status().message();
  request.scans.assign(1, scan);
  StatusOr<ValidatedLocalizeRequest> one = ValidatedLocalizeRequest::Check(request);
  ASSERT_TRUE(one.ok()) << one.status().message();
  LocalizeJob client(*one);
  client.model = *model;
  EXPECT_GT(LocalizeWorkUnits(client), ExpensiveLaneOptions().work_units);
}

TEST(ListenAddressTest, NeedsAHostAndAPortInRange) {
  std::string error;
  for (const char* good :
       {"127.0.0.1:0", "0.0.0.0:50051", "[::1]:9464", "localhost:1", "unix:/tmp/palletdock.sock"})
    EXPECT_TRUE(CheckListenAddress(good, "listen (--listen)", true, &error)) << good << error;
  EXPECT_FALSE(CheckListenAddress("127.0.0.1", "listen (--listen)", true, &error));
  EXPECT_EQ(error,
            "listen (--listen): '127.0.0.1' has no port; give HOST:PORT (port 0 picks a free one)");
  for (const char* bad : {":50051", "127.0.0.1:", "127.0.0.1:65536", "127.0.0.1:x", "::1:5",
                          "[::1]", "[::1:5", "unix:", "a b:1"})
    EXPECT_FALSE(CheckListenAddress(bad, "listen (--listen)", true, &error)) << bad;
  EXPECT_FALSE(CheckListenAddress("unix:/tmp/x", "metrics (--metrics)", false, &error));
  ServerOptions options;
  options.metrics = "127.0.0.1";
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error.rfind("metrics (--metrics)", 0), 0u) << error;
}

TEST(HttpEndpointTest, UnknownPathsAre404AndOtherMethods405) {
  auto endpoint = HttpEndpoint::Start("127.0.0.1:0", 1);
  ASSERT_TRUE(endpoint.ok()) << endpoint.status().message();
  EXPECT_GT((*endpoint)->port(), 0);
  (*endpoint)->AddPage("/page", [](const HttpRequest& request) {
    return HttpResponse{200, "text/plain", "query " + request.query};
  });
  EXPECT_EQ((*endpoint)->Answer({"GET", "/", ""}).status, 404);
  EXPECT_EQ((*endpoint)->Answer({"GET", "/favicon.ico", ""}).status, 404);
  EXPECT_EQ((*endpoint)->Answer({"POST", "/page", ""}).status, 405);
  const HttpResponse page = (*endpoint)->Answer({"GET", "/page", "a=1"});
  EXPECT_EQ(page.status, 200);
  EXPECT_EQ(page.body, "query a=1");
  // The same port again: a clear error, not an exception.
  auto second = HttpEndpoint::Start("127.0.0.1:" + std::to_string((*endpoint)->port()), 1);
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().message().rfind("metrics (--metrics): cannot listen on 127.0.0.1:", 0),
            0u)
      << second.status().message();
}

TEST(ImageMemoryBudgetTest, ReservationsStayWithinTheCapacityUntilReleased) {
  ImageMemoryBudget budget(100);
  auto a = budget.TryReserve(60);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(budget.TryReserve(50), nullptr);
  auto b = budget.TryReserve(40);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(budget.used(), 100);
  a.reset();
  EXPECT_EQ(budget.used(), 40);
  EXPECT_NE(budget.TryReserve(60), nullptr);  // released again at once
  EXPECT_EQ(budget.used(), 40);
}

class NullMetrics : public MetricsSink {
 public:
  void Increment(const std::string&, const MetricLabels&, double) override {}
  void AddToGauge(const std::string&, const MetricLabels&, double) override {}
  void Observe(const std::string&, const MetricLabels&, double) override {}
};

std::shared_ptr<DockSessionSlot> Slot(const std::string& truck, const std::string& token) {
  auto slot = std::make_shared<DockSessionSlot>();
  slot->truck_id = truck;
  slot->token = token;
  return slot;
}

TEST(SessionRegistryTest, OnlyTheTruckItselfReplacesAParkedSession) {
  NullMetrics metrics;
  SessionRegistry registry(10, 60.0, 60.0, &metrics);
  grpc::ServerContext first, second;
  auto parked = Slot("t1", "secret");
  ASSERT_EQ(registry.Register(parked, &first), SessionRegistry::Outcome::kRegistered);
  registry.Detach(*parked, /*park=*/true);
  EXPECT_EQ(registry.Register(Slot("t1", "x"), &second), SessionRegistry::Outcome::kParked);
  EXPECT_EQ(registry.Register(Slot("t1", "x"), &second, "wrong"),
            SessionRegistry::Outcome::kParked);
  EXPECT_FALSE(parked->ended->load());  // still there for its resume
  EXPECT_EQ(registry.Register(Slot("t1", "x"), &second, "secret"),
            SessionRegistry::Outcome::kRegistered);
  EXPECT_TRUE(parked->ended->load());
  // A verified certificate is proof enough.
  auto other = Slot("t2", "s2");
  grpc::ServerContext third, fourth;
  ASSERT_EQ(registry.Register(other, &third), SessionRegistry::Outcome::kRegistered);
  registry.Detach(*other, true);
  EXPECT_EQ(registry.Register(Slot("t2", "y"), &fourth, "", /*truck_verified=*/true),
            SessionRegistry::Outcome::kRegistered);
}

}  // namespace
}  // namespace palletdock::server
