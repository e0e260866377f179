// A pallet model file (docs/formats.md) as a request's "model" path resolves:
// ResolveModel -> JSON -> v1::PalletModel -> adapter -> PalletModel::Create.
#include <cstddef>
#include <cstdint>

#include "proto/convert/model_adapter.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static fuzz::ScratchFile file("model.json");
  StatusOr<PalletModel> model = ResolveModel(file.Write(data, size));
  if (!model.ok()) {
    fuzz::ExpectRejection(model.status());
    return 0;
  }
  // The server sends and accepts models as model_definition: an accepted
  // model must convert back and be accepted again.
  StatusOr<PalletModel> again = ModelFromProto(ModelToProto(*model));
  fuzz::Require(again.ok(), "an accepted model converts back");
  fuzz::Require(again->name() == model->name() && again->blocks().size() == model->blocks().size(),
                "an accepted model keeps its name and blocks");
  return 0;
}
