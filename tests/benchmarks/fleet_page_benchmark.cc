// What the fleet page costs the server (docs/operations.md "Fleet page"):
// one /fleet.json of 50 dockings (every truck's bounded copy under its own
// lock, the metrics sampled for the rates, the JSON written), and what each
// docking's trace costs its stream thread per command and per localization.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/model/builtin_models.h"
#include "server/dock_session_slot.h"
#include "server/fleet_page.h"
#include "server/fleet_snapshot.h"
#include "server/metrics_sink.h"
#include "server/prometheus_metrics.h"
#include "server/session_registry.h"
#include "server/session_trace.h"
#include "server/work_pool.h"

namespace palletdock::server {
namespace {

std::shared_ptr<const PalletModel> Euro() {
  static const auto model = std::make_shared<const PalletModel>(*BuiltinModel("euro"));
  return model;
}

// A S3000-like scan (541 beams over 270 deg) with returns at 3 m.
LocalizeRequest Request() {
  LocalizeRequest request;
  LaserScan scan;
  scan.angle_min = -2.356;
  scan.angle_increment = 4.712 / 540;
  scan.range_min = 0.1;
  scan.range_max = 30.0;
  scan.ranges.assign(541, 3.0);
  request.scans = {scan};
  request.prior = Pose2d{3.0, 0.4, 0.15};
  request.search = {0.25, 0.25};
  return request;
}

StatusOr<LocalizeResult> Result() {
  LocalizeResult result;
  result.accepted = true;
  LocalizedPallet pallet;
  pallet.pose = {3.0, 0.4, 0.15};
  pallet.covariance = Eigen::Matrix3d::Identity() * 1e-6;
  pallet.match_ratio = 0.97;
  result.pallets.push_back(pallet);
  return result;
}

DockingCommand Command(int i) {
  DockingCommand c;
  c.sequence = i;
  c.speed = 0.3;
  c.estimate.x = 0.006 * i;
  c.estimate.y = 0.001 * i;
  return c;
}

// A trace as a docking of about 30 s leaves it: a path, 1500 commands, a
// localization, a few state changes.
std::shared_ptr<SessionTrace> FullTrace(const std::string& truck) {
  auto trace = std::make_shared<SessionTrace>(truck, "euro", false, Euro());
  auto path = std::make_shared<DockingPath>();
  path->id = 1;
  path->path = Path(Posture{}, {CurvatureSegment{0.0, 0.0, 0.0, 0.0, 3.0}});
  trace->Record({DockingPathAnnouncement{path}});
  for (int i = 0; i < 1500; ++i) trace->Record({Command(i)});
  for (DockingState state : {DockingState::kFollowing, DockingState::kFinalApproach})
    trace->Record({DockingStateChange{state, DockEndCause::kNone, "", 0.0}});
  trace->Localized(false, Request(), Result());
  return trace;
}

void BM_FleetJson(benchmark::State& state) {
  const int trucks = static_cast<int>(state.range(0));
  PrometheusMetrics metrics("bench");
  SessionRegistry sessions(trucks, 1e6, 1e6, &metrics);
  WorkPool pool(2, 8, &metrics);
  for (int i = 0; i < trucks; ++i) {
    auto slot = std::make_shared<DockSessionSlot>();
    slot->truck_id = "truck-" + std::to_string(i);
    slot->trace = FullTrace(slot->truck_id);
    sessions.Register(slot, nullptr);  // no stream: listed as parked, as good for the page
  }
  FleetPage page(&sessions, &pool, metrics.registry(), "bench");
  size_t bytes = 0;
  for (auto _ : state) {
    const std::string json = FleetJson(page.Snapshot());
    bytes = json.size();
    benchmark::DoNotOptimize(json.data());
  }
  state.counters["json_bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_FleetJson)->Arg(1)->Arg(50)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

// The stream thread's cost per command (one per odometry update, 50 Hz).
void BM_TraceRecordCommand(benchmark::State& state) {
  SessionTrace trace("t", "euro", false, Euro());
  const std::vector<DockingEvent> out = {Command(1)};
  for (auto _ : state) trace.Record(out);
}
BENCHMARK(BM_TraceRecordCommand);

// ... per path announced (the first plan and each re-plan: the trace samples
// the core's path itself) ...
void BM_TraceRecordPath(benchmark::State& state) {
  SessionTrace trace("t", "euro", false, Euro());
  auto path = std::make_shared<DockingPath>();
  path->id = 1;
  path->path = Path(Posture{}, {CurvatureSegment::FromKnotCurvatures(0.0, 0.3, -0.2, 0.0, 3.0)});
  const std::vector<DockingEvent> out = {DockingPathAnnouncement{path}};
  for (auto _ : state) trace.Record(out);
}
BENCHMARK(BM_TraceRecordPath);

// ... and per localization (re-localizations every 0.1 to 0.5 s).
void BM_TraceLocalized(benchmark::State& state) {
  SessionTrace trace("t", "euro", false, Euro());
  const LocalizeRequest request = Request();
  const StatusOr<LocalizeResult> result = Result();
  for (auto _ : state) trace.Localized(false, request, result);
}
BENCHMARK(BM_TraceLocalized);

}  // namespace
}  // namespace palletdock::server
