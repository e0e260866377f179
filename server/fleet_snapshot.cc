#include "server/fleet_snapshot.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "server/fleet_outcome.h"

namespace palletdock::server {
namespace {

// A small JSON writer: fixed precision keeps the document small (positions
// to the millimetre) and never prints NaN (JSON has none: null instead).
class Json {
 public:
  void Key(const char* key) {
    Comma();
    Quoted(key);
    out_ += ':';
    fresh_ = true;
  }
  void Open(char c) {
    Comma();
    out_ += c;
    fresh_ = true;
  }
  void Close(char c) {
    out_ += c;
    fresh_ = false;
  }
  void Number(double v, int decimals) {
    Comma();
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    char text[64];  // to_chars: a few times faster than printf, and locale-free
    std::to_chars_result end =
        std::to_chars(text, text + sizeof(text), v, std::chars_format::fixed, decimals);
    // A value too long for fixed notation in the buffer (|v| > ~1e55) is
    // written in the shortest form that reads back exactly (1e+62), which
    // always fits: never the buffer's unwritten bytes.
    if (end.ec != std::errc()) end = std::to_chars(text, text + sizeof(text), v);
    if (end.ec != std::errc()) {
      out_ += "null";
      return;
    }
    out_.append(text, end.ptr);
  }
  void Int(long long v) {
    Comma();
    out_ += std::to_string(v);
  }
  void Bool(bool v) {
    Comma();
    out_ += v ? "true" : "false";
  }
  void Null() {
    Comma();
    out_ += "null";
  }
  void String(const std::string& s) {
    Comma();
    Quoted(s);
  }
  std::string& text() { return out_; }

 private:
  void Quoted(const std::string& s) {
    out_ += '"';
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') {
        out_ += '\\';
        out_ += static_cast<char>(c);
      } else if (c < 0x20) {
        char esc[8];
        std::snprintf(esc, sizeof(esc), "\\u%04x", c);
        out_ += esc;
      } else {
        out_ += static_cast<char>(c);
      }
    }
    out_ += '"';
  }
  void Comma() {
    if (!fresh_ && !out_.empty()) out_ += ',';
    fresh_ = false;
  }
  std::string out_;
  bool fresh_ = true;
};

void Point(Json& j, const Eigen::Vector2d& p, int decimals = 3) {
  j.Open('[');
  j.Number(p.x(), decimals);
  j.Number(p.y(), decimals);
  j.Close(']');
}

// Long lists to the centimetre: a drawing a few hundred pixels across shows
// no finer, and the document stays small (docs/api.md).
void Points(Json& j, const char* key, const std::vector<Eigen::Vector2d>& points) {
  j.Key(key);
  j.Open('[');
  for (const Eigen::Vector2d& p : points) Point(j, p, 2);
  j.Close(']');
}

void Pose(Json& j, const char* key, const std::optional<Pose2d>& pose) {
  j.Key(key);
  if (!pose) {
    j.Null();
    return;
  }
  j.Open('{');
  j.Key("x");
  j.Number(pose->x, 3);
  j.Key("y");
  j.Number(pose->y, 3);
  j.Key("theta");
  j.Number(pose->theta, 4);
  j.Close('}');
}

void Outline(Json& j, const char* key, const std::vector<BlockOutline>& outline) {
  j.Key(key);
  j.Open('[');
  for (const BlockOutline& block : outline) {
    j.Open('[');
    for (const Eigen::Vector2d& c : block) Point(j, c);
    j.Close(']');
  }
  j.Close(']');
}

void Localization(Json& j, const LocalizationView& l) {
  j.Open('{');
  j.Key("time");
  j.Number(l.time, 3);
  j.Key("initial");
  j.Bool(l.initial);
  j.Key("accepted");
  j.Bool(l.accepted);
  j.Key("verdict");
  j.String(l.verdict);
  j.Key("entry_face");
  j.String(l.entry_face);
  j.Key("obstruction");
  if (l.obstruction) {
    j.Open('{');
    j.Key("distance");
    j.Number(l.obstruction->distance, 3);
    j.Key("width");
    j.Number(l.obstruction->width, 3);
    j.Key("lateral");
    j.Number(l.obstruction->lateral, 3);
    j.Close('}');
  } else {
    j.Null();
  }
  j.Key("reason");
  j.String(l.reason);
  j.Key("match_ratio");
  j.Number(l.match_ratio, 3);
  j.Key("vision");
  j.String(l.vision);
  j.Key("vision_fallback_reason");
  j.String(l.vision_fallback_reason);
  j.Key("localize_seconds");
  j.Number(l.seconds, 4);
  j.Key("points_in_region");
  j.Int(l.points_in_region);
  Points(j, "points", l.points);
  Pose(j, "pose", l.pose);
  Outline(j, "outline", l.outline);
  j.Key("ellipse");
  j.Open('{');
  j.Key("major");
  j.Number(l.ellipse.major, 4);
  j.Key("minor");
  j.Number(l.ellipse.minor, 4);
  j.Key("angle");
  j.Number(l.ellipse.angle, 4);
  j.Close('}');
  Pose(j, "prior", l.prior);
  j.Key("window");
  j.Open('{');
  j.Key("radius");
  j.Number(l.window.radius, 3);
  j.Key("angle");
  j.Number(l.window.angle, 4);
  j.Close('}');
  j.Close('}');
}

void Event(Json& j, const FleetEvent& e) {
  j.Open('{');
  j.Key("time");
  j.Number(e.time, 3);
  j.Key("truck_id");
  j.String(e.truck_id);
  j.Key("kind");
  j.String(e.kind);
  j.Key("state");
  j.String(e.state);
  j.Key("detail");
  j.String(e.detail);
  j.Close('}');
}

void Truck(Json& j, const TruckView& t) {
  j.Open('{');
  j.Key("truck_id");
  j.String(t.truck_id);
  j.Key("state");
  j.String(t.state);
  j.Key("outcome");
  j.String(FleetOutcome(t));
  j.Key("cause");
  j.String(t.cause);
  j.Key("reason");
  j.String(t.reason);
  j.Key("parked");
  j.Bool(t.parked);
  j.Key("ended");
  j.Bool(t.ended);
  j.Key("model");
  j.String(t.model);
  j.Key("camera");
  j.Bool(t.camera);
  j.Key("started");
  j.Number(t.started, 3);
  j.Key("updated");
  j.Number(t.updated, 3);
  Pose(j, "estimate", t.estimate);
  j.Key("speed");
  j.Number(t.speed, 3);
  j.Key("remaining");
  j.Number(t.remaining, 3);
  j.Key("lateral_error");
  j.Number(t.lateral_error, 4);
  Points(j, "path", t.path);
  Points(j, "trajectory", t.trajectory);
  Pose(j, "pallet", t.pallet);
  Outline(j, "pallet_outline", t.pallet_outline);
  j.Key("localizations");
  j.Int(t.localizations);
  j.Key("localizations_accepted");
  j.Int(t.localizations_accepted);
  j.Key("last_localization");
  if (t.last_localization)
    Localization(j, *t.last_localization);
  else
    j.Null();
  j.Close('}');
}

}  // namespace

std::string FleetJson(const FleetSnapshot& snapshot, size_t max_events) {
  std::vector<const FleetEvent*> events;
  for (const TruckView& t : snapshot.trucks)
    for (const FleetEvent& e : t.events) events.push_back(&e);
  std::stable_sort(events.begin(), events.end(),
                   [](const FleetEvent* a, const FleetEvent* b) { return a->time > b->time; });
  if (events.size() > max_events) events.resize(max_events);

  Json j;
  j.Open('{');
  j.Key("now");
  j.Number(snapshot.now, 3);
  j.Key("version");
  j.String(snapshot.version);
  j.Key("work");
  j.Open('{');
  j.Key("queued");
  j.Number(snapshot.work.queued, 0);
  j.Key("busy");
  j.Number(snapshot.work.busy, 0);
  j.Key("workers");
  j.Int(snapshot.work.workers);
  j.Key("capacity");
  j.Int(snapshot.work.capacity);
  j.Close('}');
  j.Key("rates");
  j.Open('{');
  j.Key("window_seconds");
  j.Number(snapshot.rates.window, 1);
  j.Key("requests_per_second");
  j.Open('{');
  for (const auto& [rpc, rate] : snapshot.rates.requests) {
    j.Key(rpc.c_str());
    j.Number(rate, 2);
  }
  j.Close('}');
  j.Key("stream_messages_per_second");
  j.Number(snapshot.rates.stream_messages, 1);
  j.Key("rejected_per_second");
  j.Number(snapshot.rates.rejected, 2);
  j.Close('}');
  // The page's summary: the live dockings as listed, the ended ones since start.
  int localizing = 0, docking = 0, parked = 0;
  for (const TruckView& t : snapshot.trucks) {
    const std::string outcome = FleetOutcome(t);
    localizing += outcome == "localizing";
    docking += outcome == "docking";
    parked += outcome == "parked";
  }
  j.Key("dockings");
  j.Open('{');
  j.Key("localizing");
  j.Int(localizing);
  j.Key("docking");
  j.Int(docking);
  j.Key("parked");
  j.Int(parked);
  j.Key("docked");
  j.Number(snapshot.dockings.docked, 0);
  j.Key("aborted");
  j.Number(snapshot.dockings.aborted, 0);
  j.Close('}');
  j.Key("trucks");
  j.Open('[');
  for (const TruckView& t : snapshot.trucks) Truck(j, t);
  j.Close(']');
  j.Key("events");
  j.Open('[');
  for (const FleetEvent* e : events) Event(j, *e);
  j.Close(']');
  j.Close('}');
  return std::move(j.text());
}

}  // namespace palletdock::server
