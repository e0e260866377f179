// A localize request file (docs/formats.md) as palletctl localize --local reads
// it: JSON -> v1::LocalizeRequest -> adapters -> core validation -> model.
#include <cstddef>
#include <cstdint>

#include "proto/convert/request_files.h"
#include "tests/fuzz/expect_rejection.h"
#include "tests/fuzz/scratch_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace palletdock;
  static fuzz::ScratchFile file("request.json");
  StatusOr<LocalizeFile> read = ReadLocalizeRequestFile(file.Write(data, size));
  if (!read.ok()) {
    fuzz::ExpectRejection(read.status());
    return 0;
  }
  fuzz::Require(!read->request->scans.empty() &&
                    static_cast<int>(read->request->scans.size()) <= kMaxScansPerRequest,
                "an accepted request has 1..kMaxScansPerRequest scans");
  // palletctl simulate-scan writes requests with LocalizeRequestToJson: what
  // it writes for an accepted request must read back as the same request.
  const std::string json = LocalizeRequestToJson(*read->request, read->model_name);
  StatusOr<LocalizeFile> again = ReadLocalizeRequestFile(
      file.Write(reinterpret_cast<const uint8_t*>(json.data()), json.size()));
  fuzz::Require(again.ok(), "a written request reads back");
  fuzz::Require(again->request->scans.size() == read->request->scans.size() &&
                    again->request->prior.has_value() == read->request->prior.has_value() &&
                    again->model_name == read->model_name,
                "a written request reads back unchanged");
  for (size_t i = 0; i < read->request->scans.size(); ++i)
    fuzz::Require(again->request->scans[i].ranges.size() == read->request->scans[i].ranges.size(),
                  "every beam survives the round trip");
  return 0;
}
