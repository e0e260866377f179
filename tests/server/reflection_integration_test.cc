// palletdockd's server reflection, asked as grpcurl and grpc_cli ask it.
#include <google/protobuf/descriptor.pb.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <set>
#include <string>

#include "proto/reflection_client.grpc.pb.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

namespace reflection = grpc::reflection::v1alpha;

class ReflectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string error;
    ASSERT_TRUE(server_.Start({}, &error)) << error;
    stub_ = reflection::ServerReflection::NewStub(
        grpc::CreateChannel(server_.address(), grpc::InsecureChannelCredentials()));
  }
  void TearDown() override { EXPECT_EQ(server_.Stop(SIGTERM, 15.0), 0); }

  // One request on a reflection stream, and its answer.
  reflection::ServerReflectionResponse Ask(const reflection::ServerReflectionRequest& request) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    auto stream = stub_->ServerReflectionInfo(&context);
    reflection::ServerReflectionResponse response;
    EXPECT_TRUE(stream->Write(request));
    EXPECT_TRUE(stream->Read(&response));
    stream->WritesDone();
    EXPECT_TRUE(stream->Finish().ok());
    return response;
  }

  testing::ServerProcess server_;
  std::unique_ptr<reflection::ServerReflection::Stub> stub_;
};

TEST_F(ReflectionTest, ListsThePalletdockAndHealthServices) {
  reflection::ServerReflectionRequest request;
  request.set_list_services("");
  const reflection::ServerReflectionResponse response = Ask(request);
  ASSERT_TRUE(response.has_list_services_response()) << response.DebugString();
  std::set<std::string> names;
  for (const auto& service : response.list_services_response().service())
    names.insert(service.name());
  EXPECT_TRUE(names.count("palletdock.v1.Palletdock"));
  EXPECT_TRUE(names.count("grpc.health.v1.Health"));
  EXPECT_TRUE(names.count("grpc.reflection.v1alpha.ServerReflection"));
}

TEST_F(ReflectionTest, DescribesThePalletdockServiceAndItsDockStream) {
  reflection::ServerReflectionRequest request;
  request.set_file_containing_symbol("palletdock.v1.Palletdock");
  const reflection::ServerReflectionResponse response = Ask(request);
  ASSERT_TRUE(response.has_file_descriptor_response()) << response.DebugString();
  bool found = false;
  for (const std::string& bytes : response.file_descriptor_response().file_descriptor_proto()) {
    google::protobuf::FileDescriptorProto file;
    ASSERT_TRUE(file.ParseFromString(bytes));
    for (const auto& service : file.service()) {
      if (file.package() + "." + service.name() != "palletdock.v1.Palletdock") continue;
      found = true;
      std::set<std::string> methods;
      for (const auto& method : service.method()) {
        methods.insert(method.name());
        if (method.name() == "Dock") {
          EXPECT_TRUE(method.client_streaming());
          EXPECT_TRUE(method.server_streaming());
          EXPECT_EQ(method.input_type(), ".palletdock.v1.DockRequest");
        }
      }
      EXPECT_EQ(methods, (std::set<std::string>{"Localize", "PlanPath", "Dock"}));
    }
  }
  EXPECT_TRUE(found);

  request.set_file_containing_symbol("palletdock.v1.NoSuchThing");
  const reflection::ServerReflectionResponse unknown = Ask(request);
  ASSERT_TRUE(unknown.has_error_response());
  EXPECT_EQ(unknown.error_response().error_code(), static_cast<int>(grpc::StatusCode::NOT_FOUND));
}

}  // namespace
}  // namespace palletdock
