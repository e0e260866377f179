#include "proto/convert/colour_model_adapter.h"

#include <google/protobuf/util/json_util.h>

#include "proto/convert/json_io.h"

namespace palletdock {
namespace {

constexpr char kSpace[] = "lab-chromaticity";

StatusOr<ColourComponent> ComponentFromProto(const v1::ColourComponent& proto,
                                             const std::string& field) {
  if (proto.mean_size() != 2)
    return Status::InvalidArgument(field + ".mean: expected 2 numbers, got " +
                                   std::to_string(proto.mean_size()));
  if (proto.covariance_size() != 4)
    return Status::InvalidArgument(field +
                                   ".covariance: expected 4 numbers (2 x 2, row-major), got " +
                                   std::to_string(proto.covariance_size()));
  ColourComponent c;
  c.name = proto.name();
  if (proto.has_weight()) c.weight = proto.weight();
  c.mean = Eigen::Vector2d(proto.mean(0), proto.mean(1));
  c.covariance << proto.covariance(0), proto.covariance(1), proto.covariance(2),
      proto.covariance(3);
  return c;
}

v1::ColourComponent ComponentToProto(const ColourComponent& c) {
  v1::ColourComponent proto;
  proto.set_name(c.name);
  proto.set_weight(c.weight);
  proto.add_mean(c.mean.x());
  proto.add_mean(c.mean.y());
  for (int i = 0; i < 4; ++i) proto.add_covariance(c.covariance(i / 2, i % 2));
  return proto;
}

}  // namespace

StatusOr<ColourModel> ColourModelFromProto(const v1::ColourModel& proto) {
  if (proto.has_space() && proto.space() != kSpace)
    return Status::InvalidArgument("space: '" + proto.space() + "' is not \"" + kSpace + "\"");
  ColourModel model;
  for (int i = 0; i < proto.pallet_size(); ++i) {
    StatusOr<ColourComponent> c =
        ComponentFromProto(proto.pallet(i), "pallet[" + std::to_string(i) + "]");
    if (!c.ok()) return c.status();
    model.pallet.push_back(std::move(c).value());
  }
  for (int i = 0; i < proto.background_size(); ++i) {
    StatusOr<ColourComponent> c =
        ComponentFromProto(proto.background(i), "background[" + std::to_string(i) + "]");
    if (!c.ok()) return c.status();
    model.background.push_back(std::move(c).value());
  }
  if (proto.has_gate()) model.gate = proto.gate();
  if (proto.has_min_log_ratio()) model.min_log_ratio = proto.min_log_ratio();
  if (proto.has_min_lightness()) model.min_lightness = proto.min_lightness();
  if (proto.has_chroma_noise()) model.chroma_noise = proto.chroma_noise();
  if (proto.has_white_balance()) model.white_balance = proto.white_balance();
  PALLETDOCK_RETURN_IF_ERROR(model.Validate());
  return model;
}

v1::ColourModel ColourModelToProto(const ColourModel& model, const std::string& note) {
  v1::ColourModel proto;
  proto.set_space(kSpace);
  for (const ColourComponent& c : model.pallet) *proto.add_pallet() = ComponentToProto(c);
  for (const ColourComponent& c : model.background) *proto.add_background() = ComponentToProto(c);
  proto.set_gate(model.gate);
  proto.set_min_log_ratio(model.min_log_ratio);
  proto.set_min_lightness(model.min_lightness);
  proto.set_chroma_noise(model.chroma_noise);
  proto.set_white_balance(model.white_balance);
  proto.set_note(note);
  return proto;
}

StatusOr<ColourModel> ReadColourModelFile(const std::string& path) {
  v1::ColourModel proto;
  PALLETDOCK_RETURN_IF_ERROR(ReadJsonFile(path, &proto));
  StatusOr<ColourModel> model = ColourModelFromProto(proto);
  if (!model.ok()) return model.status().WithContext(path);
  return model;
}

std::string ColourModelToJson(const ColourModel& model, const std::string& note) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string json;
  (void)google::protobuf::util::MessageToJsonString(ColourModelToProto(model, note), &json,
                                                    options);
  return json;
}

}  // namespace palletdock
