#ifndef PALLETDOCK_SERVER_PARSING_DOCK_STREAM_H_
#define PALLETDOCK_SERVER_PARSING_DOCK_STREAM_H_

#include <grpcpp/grpcpp.h>
#include <grpcpp/support/sync_stream.h>

#include <cstdint>

#include "palletdock/v1/palletdock_service.pb.h"

namespace palletdock::server {

// A Dock stream received as bytes and parsed here, so that a message that
// is not a DockRequest is told apart from the truck closing its side: gRPC's
// own parse in a synchronous stream's Read() returns false for both, and the
// docking then ended as "stream ended by the truck", neither counted as
// malformed nor logged as such. The service registers Dock raw
// (PalletdockService) and hands the handler this stream.
class ParsingDockStream final
    : public grpc::ServerReaderWriterInterface<v1::DockResponse, v1::DockRequest> {
 public:
  using Raw = grpc::ServerReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>;
  // `raw` must outlive this.
  explicit ParsingDockStream(Raw* raw) : raw_(raw) {}

  void SendInitialMetadata() override { raw_->SendInitialMetadata(); }
  bool NextMessageSize(uint32_t* size) override { return raw_->NextMessageSize(size); }

  // False at the end of the stream, and for a message that does not parse
  // (then malformed() is true and the stream should end INVALID_ARGUMENT).
  bool Read(v1::DockRequest* message) override {
    grpc::ByteBuffer bytes;
    if (!raw_->Read(&bytes)) return false;
    if (grpc::SerializationTraits<v1::DockRequest>::Deserialize(&bytes, message).ok()) return true;
    malformed_ = true;
    return false;
  }

  using grpc::internal::WriterInterface<v1::DockResponse>::Write;
  bool Write(const v1::DockResponse& message, grpc::WriteOptions options) override {
    grpc::ByteBuffer bytes;
    bool own = false;
    if (!grpc::SerializationTraits<v1::DockResponse>::Serialize(message, &bytes, &own).ok())
      return false;
    return raw_->Write(bytes, options);
  }

  // Whether a message did not parse (the last Read returned false for it).
  bool malformed() const { return malformed_; }

 private:
  Raw* raw_;
  bool malformed_ = false;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_PARSING_DOCK_STREAM_H_
