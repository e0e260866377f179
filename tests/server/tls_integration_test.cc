// palletdockd with TLS, mutual TLS and per-truck rate limits, started as a
// user starts it, with certificates made by the openssl command for the test.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "proto/convert/path_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "tests/server/server_process.h"

namespace palletdock {
namespace {

using testing::MetricsText;
using testing::MetricSum;
using testing::RunCommand;
using testing::ServerProcess;

// A throwaway PKI: the fleet CA with a server certificate for localhost and
// 127.0.0.1, truck certificates (CN truck:ID), a WMS certificate, and a
// second CA with a certificate for truck t1 that the server must not trust.
class Pki {
 public:
  Pki() {
    char dir[] = "/tmp/palletdock_pki_XXXXXX";
    dir_ = mkdtemp(dir);
    Run("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 "
        "-subj /CN=fleet-ca -keyout ca.key -out ca.pem");
    Run("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 "
        "-subj /CN=other-ca -keyout other-ca.key -out other-ca.pem");
    Run("printf 'subjectAltName=DNS:localhost,IP:127.0.0.1\\n' > server.ext");
    Sign("server", "/CN=localhost", "ca", "-extfile server.ext");
    Sign("t1", "/CN=truck:t1", "ca");
    Sign("t2", "/CN=truck:t2", "ca");
    Sign("wms", "/CN=wms-1", "ca");
    Sign("rogue-t1", "/CN=truck:t1", "other-ca");
  }
  ~Pki() {
    std::string ignored;
    RunCommand("rm -rf '" + dir_ + "'", &ignored);
  }

  std::string File(const std::string& name) const { return dir_ + "/" + name; }
  bool ok() const { return ok_; }
  const std::string& errors() const { return errors_; }

  // Server flags: TLS, and with `mutual` required client certificates.
  std::vector<std::string> ServerFlags(bool mutual) const {
    std::vector<std::string> flags = {"--tls-cert", File("server.pem"), "--tls-key",
                                      File("server.key")};
    if (mutual) flags.insert(flags.end(), {"--tls-client-ca", File("ca.pem")});
    return flags;
  }

  // Client TLS trusting `ca` ("ca" or "other-ca"), with the certificate
  // `cert` ("" for none).
  client::TlsOptions Client(const std::string& cert, const std::string& ca = "ca") const {
    client::TlsOptions tls;
    const grpc::Status read =
        client::ReadTlsFiles(File(ca + ".pem"), cert.empty() ? "" : File(cert + ".pem"),
                             cert.empty() ? "" : File(cert + ".key"), &tls);
    EXPECT_TRUE(read.ok()) << read.error_message();
    return tls;
  }

 private:
  void Run(const std::string& command) {
    std::string out;
    const int status = RunCommand("cd '" + dir_ + "' && " + command + " 2>&1", &out);
    if (status != 0) {
      ok_ = false;
      errors_ += command + ": " + out + "\n";
    }
  }
  void Sign(const std::string& name, const std::string& subject, const std::string& ca,
            const std::string& extra = "") {
    Run("openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj " + subject +
        " -keyout " + name + ".key -out " + name + ".csr");
    Run("openssl x509 -req -days 2 -in " + name + ".csr -CA " + ca + ".pem -CAkey " + ca +
        ".key -CAcreateserial -out " + name + ".pem " + extra);
  }

  std::string dir_;
  bool ok_ = true;
  std::string errors_;
};

// Made once per test process, and destroyed at its exit so that its
// directory goes too (ctest runs every test in a process of its own, and a
// leaked heap object left one directory in /tmp per test).
const Pki& TestPki() {
  static const Pki pki;
  return pki;
}

// The server's address by the name in its certificate.
std::string Localhost(const ServerProcess& server) {
  const std::string& a = server.address();
  return "localhost" + a.substr(a.rfind(':'));
}

v1::PlanPathCall Plan() {
  v1::PlanPathCall call;
  *call.mutable_start() = PostureToProto({0, 0, 0, 0});
  *call.mutable_goal() = PostureToProto({3.0, 0.8, 0.4, 0.0});
  return call;
}

v1::DockStart Start(const std::string& truck) {
  v1::DockStart start;
  start.set_truck_id(truck);
  *start.mutable_pallet_prior() = PoseToProto({3.0, 0.4, 0.1});
  return start;
}

grpc::Status OpenDock(client::PalletdockClient& client, const std::string& truck,
                      std::unique_ptr<client::DockStream>* stream) {
  client::BackoffOptions once;
  once.max_attempts = 1;
  v1::DockResponse first;
  return client.OpenDock(Start(truck), once, stream, &first);
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(TestPki().ok()) << TestPki().errors(); }
  const Pki& pki() const { return TestPki(); }
};

TEST_F(TlsTest, TlsCallsWorkAndPlaintextOrUntrustingClientsFail) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start(pki().ServerFlags(false), &error)) << error;

  client::PalletdockClient tls_client(Localhost(server), pki().Client(""));
  v1::PlanPathReply reply;
  const grpc::Status ok = tls_client.PlanPath(Plan(), &reply, 10.0);
  ASSERT_TRUE(ok.ok()) << client::DescribeStatus(ok);
  EXPECT_TRUE(reply.feasible());
  // By IP, checking the certificate for the name it has.
  client::TlsOptions by_ip = pki().Client("");
  by_ip.server_name = "localhost";
  client::PalletdockClient ip_client(server.address(), by_ip);
  bool serving = false;
  EXPECT_TRUE(ip_client.CheckHealth(&serving, 10.0).ok());
  EXPECT_TRUE(serving);

  client::PalletdockClient plaintext(server.address());
  const grpc::Status refused = plaintext.PlanPath(Plan(), &reply, 5.0);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::UNAVAILABLE) << refused.error_message();

  // A client that trusts another CA does not accept the server.
  client::PalletdockClient untrusting(Localhost(server), pki().Client("", "other-ca"));
  const grpc::Status unverified = untrusting.PlanPath(Plan(), &reply, 5.0);
  EXPECT_EQ(unverified.error_code(), grpc::StatusCode::UNAVAILABLE) << unverified.error_message();
}

TEST_F(TlsTest, MutualTlsRefusesClientsWithoutATrustedCertificate) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start(pki().ServerFlags(true), &error)) << error;
  v1::PlanPathReply reply;

  client::PalletdockClient no_cert(Localhost(server), pki().Client(""));
  const grpc::Status without = no_cert.PlanPath(Plan(), &reply, 5.0);
  EXPECT_EQ(without.error_code(), grpc::StatusCode::UNAVAILABLE) << without.error_message();

  client::PalletdockClient rogue(Localhost(server), pki().Client("rogue-t1"));
  const grpc::Status untrusted = rogue.PlanPath(Plan(), &reply, 5.0);
  EXPECT_EQ(untrusted.error_code(), grpc::StatusCode::UNAVAILABLE) << untrusted.error_message();
  std::unique_ptr<client::DockStream> stream;
  EXPECT_EQ(OpenDock(rogue, "t1", &stream).error_code(), grpc::StatusCode::UNAVAILABLE);

  client::PalletdockClient truck(Localhost(server), pki().Client("t1"));
  const grpc::Status trusted = truck.PlanPath(Plan(), &reply, 10.0);
  EXPECT_TRUE(trusted.ok()) << client::DescribeStatus(trusted);
}

TEST_F(TlsTest, DockStreamsMustNameTheCertificatesTruck) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start(pki().ServerFlags(true), &error)) << error;

  client::PalletdockClient t1(Localhost(server), pki().Client("t1"));
  std::unique_ptr<client::DockStream> stream;
  const grpc::Status own = OpenDock(t1, "t1", &stream);
  ASSERT_TRUE(own.ok()) << client::DescribeStatus(own);
  stream->Cancel();
  stream->Finish();

  const grpc::Status other = OpenDock(t1, "t2", &stream);
  EXPECT_EQ(other.error_code(), grpc::StatusCode::PERMISSION_DENIED) << other.error_message();
  EXPECT_TRUE(Contains(other.error_message(), "'t2'")) << other.error_message();
  EXPECT_TRUE(Contains(other.error_message(), "'t1'")) << other.error_message();
  EXPECT_TRUE(Contains(other.error_message(), "start.truck_id")) << other.error_message();

  // A WMS certificate: unary calls yes, Dock streams for a truck no.
  client::PalletdockClient wms(Localhost(server), pki().Client("wms"));
  v1::PlanPathReply reply;
  const grpc::Status planned = wms.PlanPath(Plan(), &reply, 10.0);
  EXPECT_TRUE(planned.ok()) << client::DescribeStatus(planned);
  const grpc::Status docking = OpenDock(wms, "t1", &stream);
  EXPECT_EQ(docking.error_code(), grpc::StatusCode::PERMISSION_DENIED) << docking.error_message();
  EXPECT_TRUE(Contains(docking.error_message(), "wms-1")) << docking.error_message();
  EXPECT_TRUE(Contains(docking.error_message(), "names no truck")) << docking.error_message();
}

TEST_F(TlsTest, PalletctlAndTheHealthProbeSpeakMutualTls) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start(pki().ServerFlags(true), &error)) << error;
  const std::string target = " --server " + Localhost(server);
  const std::string t1 = " --tls-ca " + pki().File("ca.pem") + " --tls-cert " +
                         pki().File("t1.pem") + " --tls-key " + pki().File("t1.key");
  const std::string palletctl = PALLETCTL_PATH;
  const std::string probe = HEALTH_PROBE_PATH;
  std::string out;

  EXPECT_EQ(RunCommand(palletctl + " plan" + target + t1 + " --pallet 3,0,0 2>&1", &out), 0) << out;
  EXPECT_TRUE(Contains(out, "goal")) << out;
  EXPECT_EQ(RunCommand(palletctl + " plan" + target + " --pallet 3,0,0 2>&1", &out), 1) << out;
  EXPECT_TRUE(Contains(out, "UNAVAILABLE")) << out;
  EXPECT_EQ(RunCommand(palletctl + " plan" + target + " --tls-cert " + pki().File("t1.pem") +
                           " --pallet 3,0,0 2>&1",
                       &out),
            2)
      << out;
  EXPECT_TRUE(Contains(out, "--tls-cert needs --tls-key")) << out;
  EXPECT_EQ(RunCommand(palletctl + " plan" + target + " --tls-ca " + pki().File("missing.pem") +
                           " --pallet 3,0,0 2>&1",
                       &out),
            2)
      << out;
  EXPECT_TRUE(Contains(out, "missing.pem")) << out;
  EXPECT_EQ(RunCommand(palletctl + " dock" + target + t1 + " --simulate --truck t2 2>&1", &out), 1)
      << out;
  EXPECT_TRUE(Contains(out, "PERMISSION_DENIED")) << out;
  EXPECT_EQ(RunCommand(palletctl + " plan --help", &out), 0);
  EXPECT_TRUE(Contains(out, "--tls-ca FILE")) << out;

  EXPECT_EQ(RunCommand(probe + t1 + " " + Localhost(server) + " 5 2>&1", &out), 0) << out;
  EXPECT_EQ(
      RunCommand(probe + " --tls-ca " + pki().File("ca.pem") + " " + Localhost(server) + " 2 2>&1",
                 &out),
      1)
      << out;
  EXPECT_EQ(RunCommand(probe + " --tls-cert " + pki().File("t1.pem") + " 2>&1", &out), 2) << out;
}

TEST(PlaintextTest, NonLoopbackPlaintextNeedsTheExplicitFlag) {
  {
    ServerProcess server;
    std::string error;
    EXPECT_FALSE(server.Start({"--listen", "0.0.0.0:0"}, &error));
    EXPECT_TRUE(Contains(error, "not a loopback address")) << error;
    EXPECT_TRUE(Contains(error, "--allow-insecure-plaintext")) << error;
  }
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(server.Start({"--listen", "0.0.0.0:0", "--allow-insecure-plaintext"}, &error))
      << error;
  const std::string& a = server.address();
  client::PalletdockClient client("127.0.0.1" + a.substr(a.rfind(':')));
  bool serving = false;
  const grpc::Status health = client.CheckHealth(&serving, 10.0);
  EXPECT_TRUE(health.ok()) << client::DescribeStatus(health);
  EXPECT_TRUE(serving);
}

TEST_F(TlsTest, NonLoopbackWithTlsStartsWithoutTheFlag) {
  ServerProcess server;
  std::string error;
  std::vector<std::string> flags = pki().ServerFlags(false);
  flags.insert(flags.end(), {"--listen", "0.0.0.0:0"});
  ASSERT_TRUE(server.Start(flags, &error)) << error;
  const std::string& a = server.address();
  client::PalletdockClient client("localhost" + a.substr(a.rfind(':')), pki().Client(""));
  bool serving = false;
  EXPECT_TRUE(client.CheckHealth(&serving, 10.0).ok());
  EXPECT_TRUE(serving);
}

TEST_F(TlsTest, BadTlsFilesAreNamedAtStart) {
  struct Case {
    std::vector<std::string> flags;
    const char* expected;
  };
  const std::string missing = pki().File("missing.pem");
  const std::vector<Case> cases = {
      {{"--tls-cert", missing, "--tls-key", pki().File("server.key")}, "tls.cert_file"},
      {{"--tls-cert", pki().File("server.pem"), "--tls-key", pki().File("server.ext")},
       "tls.key_file"},
      {{"--tls-cert", pki().File("server.pem")}, "tls.key_file"},
      {{"--tls-client-ca", pki().File("ca.pem")}, "tls.client_ca_file"},
      {{"--tls-cert", pki().File("server.pem"), "--tls-key", pki().File("server.key"),
        "--tls-client-ca", missing},
       "tls.client_ca_file"},
      // A key that is not the certificate's.
      {{"--tls-cert", pki().File("server.pem"), "--tls-key", pki().File("t1.key")}, "tls."},
  };
  for (const Case& c : cases) {
    ServerProcess server;
    std::string error;
    EXPECT_FALSE(server.Start(c.flags, &error)) << c.expected;
    EXPECT_TRUE(Contains(error, c.expected)) << error;
  }
}

// Counts the calls of `call` up to the first refusal (at most `most`).
struct Burst {
  int admitted = 0;
  grpc::Status refusal;
  double seconds = 0.0;
};

template <typename Call>
Burst CallUntilRefused(Call call, int most) {
  Burst b;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < most; ++i) {
    const grpc::Status s = call();
    if (!s.ok()) {
      b.refusal = s;
      break;
    }
    ++b.admitted;
  }
  b.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return b;
}

TEST_F(TlsTest, TruckUnaryCallsAreRateLimitedPerTruckAndRecover) {
  ServerProcess server;
  std::string error;
  std::vector<std::string> flags = pki().ServerFlags(true);
  flags.insert(flags.end(), {"--rate-limit-requests", "1", "--rate-limit-requests-burst", "3"});
  ASSERT_TRUE(server.Start(flags, &error)) << error;
  client::PalletdockClient t1(Localhost(server), pki().Client("t1"));
  client::PalletdockClient t2(Localhost(server), pki().Client("t2"));
  client::PalletdockClient wms(Localhost(server), pki().Client("wms"));
  v1::PlanPathReply reply;
  // Connect first so that the handshake is not part of the burst's time.
  ASSERT_TRUE(t1.WaitForConnected(10.0));

  const Burst b = CallUntilRefused([&] { return t1.PlanPath(Plan(), &reply, 10.0); }, 50);
  ASSERT_FALSE(b.refusal.ok()) << "50 calls in " << b.seconds << " s, none refused";
  // The burst, plus what refilled while the calls ran (1 per second).
  EXPECT_GE(b.admitted, 3);
  EXPECT_LE(b.admitted, 3 + static_cast<int>(b.seconds) + 1);
  EXPECT_EQ(b.refusal.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(Contains(b.refusal.error_message(), "'t1'")) << b.refusal.error_message();
  EXPECT_TRUE(Contains(b.refusal.error_message(), "rate_limits.requests (1/s, burst 3)"))
      << b.refusal.error_message();
  // Another truck has its own bucket, and a WMS has none.
  EXPECT_TRUE(t2.PlanPath(Plan(), &reply, 10.0).ok());
  for (int i = 0; i < 6; ++i) EXPECT_TRUE(wms.PlanPath(Plan(), &reply, 10.0).ok());
  // Dock stream opens take from the same bucket.
  std::unique_ptr<client::DockStream> stream;
  const grpc::Status open = OpenDock(t1, "t1", &stream);
  if (!open.ok()) {
    EXPECT_EQ(open.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << open.error_message();
  } else {
    stream->Cancel();
  }

  // A token is back after a second.
  std::this_thread::sleep_for(std::chrono::milliseconds(2100));
  const grpc::Status again = t1.PlanPath(Plan(), &reply, 10.0);
  EXPECT_TRUE(again.ok()) << client::DescribeStatus(again);

  const std::string metrics = MetricsText(server.metrics_port());
  EXPECT_GE(MetricSum(metrics, "palletdock_rate_limited_total",
                      {"rpc=\"PlanPath\"", "limit=\"requests\""}),
            1.0);
  EXPECT_EQ(MetricSum(metrics, "palletdock_requests_total",
                      {"rpc=\"PlanPath\"", "code=\"RESOURCE_EXHAUSTED\""}),
            MetricSum(metrics, "palletdock_rate_limited_total", {"rpc=\"PlanPath\""}));
}

TEST(ConnectionOptionsTest, ConnectionsOlderThanTheMaxAgeAreClosedAndClientsReconnect) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(
      server.Start({"--max-connection-age", "1", "--max-connection-age-grace", "1"}, &error))
      << error;
  // A bare channel, to watch its connection state.
  auto channel = grpc::CreateChannel(server.address(), grpc::InsecureChannelCredentials());
  ASSERT_TRUE(
      channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(10)));
  // The server's GOAWAY after 1 s (+ jitter) and 1 s of grace takes the
  // channel out of READY; gRPC allows up to 10 % jitter on the age.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (channel->GetState(false) == GRPC_CHANNEL_READY &&
         std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_NE(channel->GetState(false), GRPC_CHANNEL_READY) << "still connected after 10 s";
  std::fprintf(
      stderr, "connection left READY after %.1f s\n",
      10.0 - std::chrono::duration<double>(give_up - std::chrono::steady_clock::now()).count());
  // The client library's calls go on over a new connection.
  client::PalletdockClient client(server.address());
  v1::PlanPathReply reply;
  for (int i = 0; i < 3; ++i) {
    const grpc::Status s = client.PlanPath(Plan(), &reply, 10.0);
    EXPECT_TRUE(s.ok()) << client::DescribeStatus(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  }
}

TEST(ConnectionOptionsTest, BadSecurityAndConnectionValuesAreNamed) {
  const std::string palletdockd = PALLETDOCKD_PATH;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--rate-limit-requests -1", "rate_limits.requests_per_second"},
      {"--rate-limit-stream-messages 5 --rate-limit-stream-burst 0.5",
       "rate_limits.stream_messages_burst"},
      {"--rate-limit-requests x", "--rate-limit-requests"},
      {"--max-connection-age -3", "connections.max_connection_age"},
      {"--keepalive-time 0", "connections.keepalive_time"},
      {"--tls-key /nonexistent.key", "tls.cert_file"},
  };
  for (const auto& [flags, expected] : cases) {
    std::string out;
    EXPECT_EQ(
        RunCommand(palletdockd + " --listen 127.0.0.1:0 --metrics '' " + flags + " 2>&1", &out), 2)
        << flags << ": " << out;
    EXPECT_TRUE(Contains(out, expected)) << flags << ": " << out;
  }
}

TEST(StreamRateLimitTest, FloodingDockStreamEndsWithResourceExhaustedAndTheTruckMayComeBack) {
  ServerProcess server;
  std::string error;
  ASSERT_TRUE(
      server.Start({"--rate-limit-stream-messages", "2", "--rate-limit-stream-burst", "5"}, &error))
      << error;
  client::PalletdockClient client(server.address());
  std::unique_ptr<client::DockStream> stream;
  ASSERT_TRUE(OpenDock(client, "flood", &stream).ok());
  v1::DockRequest odometry;
  *odometry.mutable_odometry()->mutable_posture() = PostureToProto({0, 0, 0, 0});
  int sent = 0;
  for (int i = 0; i < 40; ++i) {
    odometry.mutable_odometry()->set_stamp(0.02 * i);
    odometry.mutable_odometry()->set_sequence(i);
    if (!stream->Send(odometry)) break;
    ++sent;
  }
  stream->CloseSend();
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED)
      << client::DescribeStatus(status) << " after " << sent << " messages";
  EXPECT_TRUE(Contains(status.error_message(), "'flood'")) << status.error_message();
  EXPECT_TRUE(Contains(status.error_message(), "rate_limits.stream_messages (2/s, burst 5)"))
      << status.error_message();

  // After the bucket refilled a little, a new stream's messages are answered.
  std::this_thread::sleep_for(std::chrono::milliseconds(1600));
  ASSERT_TRUE(OpenDock(client, "flood", &stream).ok());
  odometry.mutable_odometry()->set_stamp(0.0);
  odometry.mutable_odometry()->set_sequence(7);
  ASSERT_TRUE(stream->Send(odometry));
  v1::DockResponse response;
  bool commanded = false;
  while (!commanded && stream->Read(&response))
    commanded = response.has_command() && response.command().sequence() == 7;
  EXPECT_TRUE(commanded) << client::DescribeStatus(stream->Finish());
  stream->Cancel();

  const std::string metrics = MetricsText(server.metrics_port());
  EXPECT_EQ(MetricSum(metrics, "palletdock_rate_limited_total",
                      {"rpc=\"Dock\"", "limit=\"stream_messages\""}),
            1.0);
}

}  // namespace
}  // namespace palletdock
