// The args, ports and probes of deploy/k8s are ones the real binaries accept: each overlay
// is rendered (kubectl kustomize, through tests/deploy/k8s/run), the coordinator's
// container args are run as a real mural-coordinator (loopback and port 0 for its
// addresses, temporary files for its database, tokens and certificates), its health port
// is probed with a real gRPC health check, and the workers' container args are run as real
// mural-workers against it, each stopped by its PID with SIGTERM. Skips, saying why, where
// kubectl, node or the npm packages are missing.
#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_replace.h"
#include "base/cpu_quota.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/grpcpp.h"
#include "gtest/gtest.h"
#include "tests/common/files.h"
#include "tests/common/mural_process.h"

namespace mural {
namespace {

using google::protobuf::ListValue;
using google::protobuf::Struct;
using google::protobuf::Value;
using testing::MuralProcess;
using testing::WriteFile;

constexpr char kSkipped[] = "mural-test-skipped: ";

// The field `name` of `s`, or a null Value.
const Value& Field(const Struct& s, const std::string& name) {
  static const Value* null = new Value();
  const auto it = s.fields().find(name);
  return it == s.fields().end() ? *null : it->second;
}
// s.a.b.c for a path "a.b.c"; a null Value when any step is missing.
const Value& At(const Struct& s, const std::string& path) {
  const Struct* at = &s;
  std::string rest = path;
  for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1)) {
    at = &Field(*at, rest.substr(0, dot)).struct_value();
  }
  return Field(*at, rest);
}
std::vector<std::string> Strings(const Value& v) {
  std::vector<std::string> out;
  for (const Value& e : v.list_value().values()) out.push_back(e.string_value());
  return out;
}

// The rendered overlay: its objects, or why there are none (`skipped` says it skipped).
struct Rendered {
  std::vector<Struct> objects;
  std::string skipped;
  const Struct* Find(const std::string& kind, const std::string& name) const {
    for (const Struct& o : objects) {
      if (At(o, "kind").string_value() == kind && At(o, "metadata.name").string_value() == name) {
        return &o;
      }
    }
    return nullptr;
  }
};

Rendered Render(const std::string& overlay) {
  MuralProcess p("tests/deploy/k8s/run", {"json", overlay});
  std::string out;
  for (std::string line; !(line = p.Line()).empty();) out += line;
  const int code = p.Wait();
  Rendered r;
  if (absl::StartsWith(out, kSkipped)) {
    r.skipped = out.substr(sizeof kSkipped - 1);
    return r;
  }
  EXPECT_EQ(code, 0) << "rendering or validating " << overlay << " failed (stderr above)";
  ListValue list;
  const auto s = google::protobuf::util::JsonStringToMessage(out, &list);
  EXPECT_TRUE(s.ok()) << s.ToString();
  for (const Value& v : list.values()) r.objects.push_back(v.struct_value());
  return r;
}

// The container `name` of a workload's pod template.
Struct Container(const Struct& workload, const std::string& name) {
  for (const Value& c : At(workload, "spec.template.spec.containers").list_value().values()) {
    if (Field(c.struct_value(), "name").string_value() == name) return c.struct_value();
  }
  ADD_FAILURE() << "no container " << name;
  return Struct();
}

// containerPort by port name.
std::map<std::string, int> Ports(const Struct& container) {
  std::map<std::string, int> ports;
  for (const Value& p : Field(container, "ports").list_value().values()) {
    ports[Field(p.struct_value(), "name").string_value()] =
        static_cast<int>(Field(p.struct_value(), "containerPort").number_value());
  }
  return ports;
}

// The value of --flag=VALUE in `args` ("" when absent).
std::string FlagValue(const std::vector<std::string>& args, const std::string& flag) {
  for (const std::string& a : args) {
    if (absl::StartsWith(a, flag + "=")) return a.substr(flag.size() + 1);
  }
  return "";
}

// Every file a path flag names is inside one of the container's volume mounts.
void ExpectMounted(const Struct& container, const std::vector<std::string>& args,
                   const std::vector<std::string>& path_flags) {
  for (const std::string& flag : path_flags) {
    const std::string path = FlagValue(args, flag);
    if (path.empty()) continue;
    bool mounted = false;
    for (const Value& m : Field(container, "volumeMounts").list_value().values()) {
      mounted |= absl::StartsWith(path, Field(m.struct_value(), "mountPath").string_value() + "/");
    }
    EXPECT_TRUE(mounted) << flag << "=" << path << " is on no volume mount";
  }
}

// `args` with each --flag=VALUE whose flag is in `replace` given the new value; $(VAR)
// references expanded as the kubelet would, from `env`.
std::vector<std::string> Substitute(std::vector<std::string> args,
                                    const std::map<std::string, std::string>& replace,
                                    const std::map<std::string, std::string>& env = {}) {
  for (std::string& a : args) {
    const std::string flag = a.substr(0, a.find('='));
    if (const auto it = replace.find(flag); it != replace.end()) a = flag + "=" + it->second;
    for (const auto& [name, value] : env) a = absl::StrReplaceAll(a, {{"$(" + name + ")", value}});
  }
  return args;
}

// A unary call of `method` with `request` (serialized) on a plaintext channel to `address`.
grpc::Status Call(const std::string& address, const std::string& method, const std::string& request,
                  std::string* response) {
  grpc::GenericStub stub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1), out;
  std::unique_ptr<grpc::GenericClientAsyncResponseReader> call =
      stub.PrepareUnaryCall(&ctx, method, in, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&out, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  cq.Shutdown();
  while (cq.Next(&tag, &ok)) {
  }
  std::vector<grpc::Slice> slices;
  response->clear();
  if (status.ok() && out.Dump(&slices).ok()) {
    for (const grpc::Slice& s : slices) response->append(s.begin(), s.end());
  }
  return status;
}

// A test CA, a server certificate for 127.0.0.1 and a client certificate, made with the
// openssl command as DIR/{ca,server,client}.{pem,key}.
bool MakeCertificates(const std::string& dir) {
  WriteFile(dir + "/server.ext", "subjectAltName=IP:127.0.0.1\n");
  WriteFile(dir + "/client.ext", "extendedKeyUsage=clientAuth\n");
  const std::string key = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  const std::string d = "'" + dir + "'";
  std::vector<std::string> commands = {"openssl req -x509 " + key + " -keyout " + d +
                                       "/ca.key -out " + d + "/ca.pem -days 2 -subj '/CN=k8s CA'"};
  for (const std::string who : {"server", "client"}) {
    commands.push_back("openssl req " + key + " -keyout " + d + "/" + who + ".key -out " + d + "/" +
                       who + ".csr -subj '/CN=" + who + "'");
    commands.push_back("openssl x509 -req -in " + d + "/" + who + ".csr -CA " + d +
                       "/ca.pem -CAkey " + d + "/ca.key -CAcreateserial -days 2 -extfile " + d +
                       "/" + who + ".ext -out " + d + "/" + who + ".pem");
  }
  for (const std::string& c : commands) {
    if (std::system((c + " >/dev/null 2>&1").c_str()) != 0) return false;
  }
  return true;
}

// The port of "HOST:PORT".
int PortOf(const std::string& address) { return std::stoi(address.substr(address.rfind(':') + 1)); }

// What the workers' container args are checked against: the running coordinator.
struct Coordinator {
  std::unique_ptr<MuralProcess> process;
  std::string address, health;
};

class K8sArgsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "/k8s_args.XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    WriteFile(dir_ + "/user.token", "user-token-for-k8s-tests-0123456789\n");
    WriteFile(dir_ + "/worker.token", "worker-token-for-k8s-tests-0123456789\n");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The StatefulSet's coordinator container: ports and probes agree with its args, its
  // files are on its mounts; then it runs on loopback with those args. `tls`: the main port
  // serves TLS (a plaintext health check there fails).
  Coordinator StartCoordinator(const Rendered& r, bool tls) {
    const Struct* sts = r.Find("StatefulSet", "mural-coordinator");
    if (sts == nullptr) {
      ADD_FAILURE() << "no StatefulSet mural-coordinator";
      return {};
    }
    const Struct c = Container(*sts, "coordinator");
    const std::vector<std::string> args = Strings(Field(c, "args"));
    std::map<std::string, int> ports = Ports(c);
    EXPECT_EQ(ports["grpc"], PortOf(FlagValue(args, "--listen")));
    EXPECT_EQ(ports["health"], PortOf(FlagValue(args, "--health-listen")));
    for (const std::string probe : {"startupProbe", "readinessProbe", "livenessProbe"}) {
      EXPECT_EQ(At(c, probe + ".grpc.port").number_value(), ports["health"]) << probe;
    }
    ExpectMounted(c, args,
                  {"--db", "--user-token-file", "--worker-token-file", "--tls-cert", "--tls-key",
                   "--client-ca"});
    Coordinator out;
    out.process = std::make_unique<MuralProcess>(
        COORDINATOR_BIN, Substitute(args, {{"--listen", "127.0.0.1:0"},
                                           {"--health-listen", "127.0.0.1:0"},
                                           {"--db", dir_ + "/mural.db"},
                                           {"--user-token-file", dir_ + "/user.token"},
                                           {"--worker-token-file", dir_ + "/worker.token"},
                                           {"--tls-cert", dir_ + "/server.pem"},
                                           {"--tls-key", dir_ + "/server.key"},
                                           {"--client-ca", dir_ + "/ca.pem"}}));
    std::smatch m;
    const std::string listening = out.process->Line(), health = out.process->Line();
    if (!std::regex_search(listening, m, std::regex(R"(listening on (127\.0\.0\.1:\d+))"))) {
      ADD_FAILURE() << "coordinator: " << listening;
      return out;
    }
    out.address = m[1];
    if (!std::regex_search(health, m, std::regex(R"(health on (127\.0\.0\.1:\d+))"))) {
      ADD_FAILURE() << "coordinator: " << health;
      return out;
    }
    out.health = m[1];
    std::string response;
    const grpc::Status main_port = Call(out.address, "/grpc.health.v1.Health/Check", "", &response);
    EXPECT_EQ(main_port.ok(), !tls) << main_port.error_message();
    return out;
  }

  // The health port answers a plaintext grpc.health.v1 check with SERVING, and serves
  // nothing else.
  void ExpectHealthPortServing(const std::string& health) {
    std::string response;
    const grpc::Status s = Call(health, "/grpc.health.v1.Health/Check", "", &response);
    ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
    EXPECT_EQ(response, std::string("\x08\x01", 2));  // HealthCheckResponse{status: SERVING}
    EXPECT_EQ(Call(health, "/mural.v1.UserService/ListJobs", "", &response).error_code(),
              grpc::StatusCode::UNIMPLEMENTED);
    EXPECT_EQ(Call(health, "/mural.v1.WorkerService/RegisterWorker", "", &response).error_code(),
              grpc::StatusCode::UNIMPLEMENTED);
  }

  // The worker container of `kind` `name`: dials the coordinator's Service, its files are
  // on its mounts; it runs with those args against `coordinator`, registers with the
  // threads --threads auto finds here, and drains and exits 0 on SIGTERM.
  void RunWorker(const Rendered& r, const std::string& kind, const std::string& name,
                 const std::string& coordinator) {
    const Struct* workload = r.Find(kind, name);
    const Struct* service = r.Find("Service", "mural-coordinator");
    ASSERT_NE(workload, nullptr) << kind << " " << name;
    ASSERT_NE(service, nullptr);
    const Struct c = Container(*workload, "worker");
    const std::vector<std::string> args = Strings(Field(c, "args"));
    const Struct& port = At(*service, "spec.ports").list_value().values(0).struct_value();
    EXPECT_EQ(Field(port, "targetPort").string_value(), "grpc");
    EXPECT_EQ(
        FlagValue(args, "--coordinator"),
        "mural-coordinator:" + std::to_string(static_cast<int>(At(port, "port").number_value())));
    EXPECT_EQ(FlagValue(args, "--threads"), "auto");
    ExpectMounted(c, args, {"--token-file", "--tls-ca", "--tls-cert", "--tls-key"});
    std::map<std::string, std::string> env;  // the Job's completion index, as for pod 0
    for (const Value& e : Field(c, "env").list_value().values())
      env[Field(e.struct_value(), "name").string_value()] = "0";
    MuralProcess worker(WORKER_BIN, Substitute(args,
                                               {{"--coordinator", coordinator},
                                                {"--token-file", dir_ + "/worker.token"},
                                                {"--tls-ca", dir_ + "/ca.pem"},
                                                {"--tls-cert", dir_ + "/client.pem"},
                                                {"--tls-key", dir_ + "/client.key"}},
                                               env));
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const absl::StatusOr<int> threads = CgroupCores("/sys/fs/cgroup", cores);
    ASSERT_TRUE(threads.ok()) << threads.status();
    EXPECT_EQ(worker.Line(), "mural-worker: registered with " + coordinator + ", " +
                                 std::to_string(*threads) + " threads\n");
    worker.Signal(SIGTERM);
    EXPECT_EQ(worker.WaitFor(std::chrono::seconds(30)), 0);
  }

  void StopCoordinator(Coordinator& c) {
    c.process->Signal(SIGTERM);
    EXPECT_EQ(c.process->WaitFor(std::chrono::seconds(30)), 0);
  }

  std::string dir_;
};

TEST_F(K8sArgsTest, DevOverlayRunsAsRendered) {
  const Rendered r = Render("deploy/k8s/overlays/dev");
  if (!r.skipped.empty()) GTEST_SKIP() << r.skipped;
  Coordinator c = StartCoordinator(r, /*tls=*/false);
  ASSERT_FALSE(c.health.empty());
  ExpectHealthPortServing(c.health);
  RunWorker(r, "Deployment", "mural-worker", c.address);
  StopCoordinator(c);
}

TEST_F(K8sArgsTest, ProdOverlayRunsAsRenderedWithTlsAndClientCertificates) {
  const Rendered r = Render("deploy/k8s/overlays/prod");
  if (!r.skipped.empty()) GTEST_SKIP() << r.skipped;
  ASSERT_TRUE(MakeCertificates(dir_));
  Coordinator c = StartCoordinator(r, /*tls=*/true);
  ASSERT_FALSE(c.health.empty());
  ExpectHealthPortServing(c.health);
  RunWorker(r, "Deployment", "mural-worker", c.address);
  StopCoordinator(c);
}

TEST_F(K8sArgsTest, OneShotJobWorkersRunAsRendered) {
  const Rendered r = Render("deploy/k8s/overlays/dev-oneshot");
  if (!r.skipped.empty()) GTEST_SKIP() << r.skipped;
  EXPECT_EQ(r.Find("Deployment", "mural-worker"), nullptr);
  Coordinator c = StartCoordinator(r, /*tls=*/false);
  ASSERT_FALSE(c.health.empty());
  RunWorker(r, "Job", "mural-worker-oneshot", c.address);
  StopCoordinator(c);
}

}  // namespace
}  // namespace mural
