// The socket server over a real Unix socket in a temp directory.
#include <gtest/gtest.h>
#include <sys/inotify.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bytewrist/ipc/server.hpp"
#include "ipc/test_socket.hpp"

namespace bytewrist::ipc {
namespace {

using nlohmann::json;
using testing_support::eventually;
using testing_support::FakeDaemon;
using testing_support::RawClient;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_support::make_temp_dir();
    ASSERT_FALSE(dir_.empty());
    options_.path = dir_ + "/bytewrist.sock";
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void start() {
    auto started = Server::start(options_, daemon_);
    ASSERT_TRUE(started) << started.error().message();
    server_ = std::move(*started);
  }

  std::string dir_;
  ServerOptions options_;
  FakeDaemon daemon_;
  std::unique_ptr<Server> server_;
};

TEST_F(ServerTest, AnswersStatusWithTheDaemonsSnapshot) {
  start();
  RawClient client(options_.path);
  ASSERT_TRUE(client.connected());
  client.send("{\"cmd\":\"status\",\"id\":1}\n");
  const json reply = client.object();
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(reply["state"], "ready");
  EXPECT_EQ(reply["id"], 1);
  EXPECT_TRUE(reply.contains("motors"));
}

// Each thread's name, as top -H and a debugger show it.
std::vector<std::string> names_of_this_process_threads() {
  std::vector<std::string> names;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    std::getline(comm, name);
    names.push_back(name);
  }
  return names;
}

TEST_F(ServerTest, NamesItsThreadBwSocket) {
  start();
  ASSERT_TRUE(eventually([] {
    const auto names = names_of_this_process_threads();
    return std::find(names.begin(), names.end(), "bw-socket") != names.end();
  }));
}

TEST_F(ServerTest, HandsSetToTheDaemonAndRelaysItsClampingReply) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"set\",\"rpy\":[0.9,0.1,0]}\n");
  const json reply = client.object();
  EXPECT_EQ(reply["ok"], true);
  EXPECT_EQ(reply["clamped"], true);
  EXPECT_EQ(reply["rpy"], json({0.68, 0.1, 0.0}));
  ASSERT_EQ(daemon_.requests().size(), 1u);
  EXPECT_DOUBLE_EQ(daemon_.requests()[0].rpy[0], 0.9);
}

TEST_F(ServerTest, RelaysTheDaemonsRefusal) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"enable\"}\n");
  const json reply = client.object();
  EXPECT_EQ(reply["ok"], false);
  EXPECT_EQ(reply["error"], "enable refused: fault latched");
}

TEST_F(ServerTest, AnswersPipelinedRequestsInOrder) {
  start();
  RawClient client(options_.path);
  client.send(
      "{\"cmd\":\"status\",\"id\":1}\n{\"cmd\":\"disable\",\"id\":2}\n{\"cmd\":\"x\",\"id\":3}\n");
  EXPECT_EQ(client.object()["id"], 1);
  EXPECT_EQ(client.object()["id"], 2);
  EXPECT_EQ(client.object()["id"], 3);
}

TEST_F(ServerTest, ServesManyClientsAtOnce) {
  start();
  std::vector<std::unique_ptr<RawClient>> clients;
  for (int i = 0; i < 40; ++i) clients.push_back(std::make_unique<RawClient>(options_.path));
  for (int i = 0; i < 40; ++i) {
    clients[i]->send("{\"cmd\":\"status\",\"id\":" + std::to_string(i) + "}\n");
  }
  for (int i = 0; i < 40; ++i) {
    const json reply = clients[i]->object();
    EXPECT_EQ(reply["ok"], true) << i;
    EXPECT_EQ(reply["id"], i);
  }
  EXPECT_EQ(server_->client_count(), 40u);
}

TEST_F(ServerTest, AnswersMalformedJsonWithAnErrorAndKeepsServingTheClient) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\n");
  const json error = client.object();
  EXPECT_EQ(error["ok"], false);
  EXPECT_EQ(error["code"], "malformed_json");
  client.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(client.object()["ok"], true);
}

TEST_F(ServerTest, AnswersAnUnknownCommandWithAnErrorNamingIt) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"self_destruct\"}\n");
  const json error = client.object();
  EXPECT_EQ(error["ok"], false);
  EXPECT_EQ(error["code"], "unknown_command");
  EXPECT_EQ(error["error"], "unknown cmd \"self_destruct\"");
  EXPECT_TRUE(daemon_.requests().empty());
}

TEST_F(ServerTest, AnswersAnOversizedLineWithAnErrorAndClosesTheConnection) {
  start();
  RawClient client(options_.path);
  client.send(std::string(10000, 'x'));  // no newline within the limit
  const json error = client.object();
  EXPECT_EQ(error["ok"], false);
  EXPECT_EQ(error["code"], "too_long");
  EXPECT_TRUE(client.closed_by_server());
}

TEST_F(ServerTest, TakesATrajectoryLongerThanAnyOtherRequestButNotWithoutBound) {
  start();
  RawClient client(options_.path);
  const std::string head = R"({"cmd":"trajectory","points":[)";
  std::string points;
  for (int i = 0; points.size() < 100000; ++i) {
    points += (i ? "," : "") + std::string(R"({"t":)") + std::to_string(i) + R"(,"rpy":[0,0,0]})";
  }
  client.send(head + points + "]}\n");
  const json reply = client.object();
  EXPECT_NE(reply.value("code", ""), "too_long") << reply.dump();
  EXPECT_FALSE(client.closed_by_server());
  RawClient greedy(options_.path);
  greedy.send(head + std::string(kMaxTrajectoryLine + 1, ' '));
  EXPECT_EQ(greedy.object()["code"], "too_long");
  EXPECT_TRUE(greedy.closed_by_server());
}

TEST_F(ServerTest, HoldsALineThatMerelyNamesTrajectoryToTheShortLimit) {
  start();
  RawClient client(options_.path);
  client.send(R"({"cmd":"status","note":"trajectory","pad":")" +
              std::string(2 * kMaxRequestLine, 'x'));
  const json error = client.object();  // no newline yet: the limit alone answers
  EXPECT_EQ(error["code"], "too_long") << error.dump();
  EXPECT_TRUE(client.closed_by_server());
}

TEST_F(ServerTest, KeepsServingOthersAfterDroppingAnOversizedClient) {
  start();
  RawClient bad(options_.path);
  RawClient good(options_.path);
  bad.send(std::string(10000, '{') + "\n");
  EXPECT_TRUE(bad.closed_by_server());
  good.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(good.object()["ok"], true);
}

TEST_F(ServerTest, AnswersAClientThatHasFinishedSending) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"status\"}\n");
  client.shutdown_write();
  EXPECT_EQ(client.object()["ok"], true);
  EXPECT_TRUE(client.closed_by_server());
}

TEST_F(ServerTest, TellsTheClientBeyondMaxClientsAndClosesIt) {
  options_.max_clients = 2;
  start();
  RawClient first(options_.path);
  RawClient second(options_.path);
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 2; }));
  RawClient third(options_.path);
  const json error = third.object();
  EXPECT_EQ(error["ok"], false);
  EXPECT_EQ(error["code"], "too_many_clients");
  EXPECT_TRUE(third.closed_by_server());
  first.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(first.object()["ok"], true);
}

// A subscriber that stops reading stays subscribed; what waits for it is what its socket already
// holds, then the newest status: no backlog of old ones kept for it, none written into its full
// socket. It sleeps for 2000 periods (its socket fills in a few hundred); longer only adds to them.
TEST_F(ServerTest, OwesASubscriberThatStopsReadingTheNewestStatusNotABacklog) {
  options_.max_output = 64 * 1024;
  start();
  RawClient sleeper(options_.path);
  sleeper.send("{\"cmd\":\"subscribe\",\"hz\":1000}\n");
  ASSERT_EQ(sleeper.object()["subscribed"], true);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  RawClient other(options_.path);
  other.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(other.object()["ok"], true);
  EXPECT_EQ(server_->client_count(), 2u);  // the sleeper is still served
  const double resumed = to_seconds(MonotonicClock::now());
  const std::size_t held = sleeper.lines_waiting();
  std::size_t older = 0;
  for (;;) {
    const json status = sleeper.object();
    ASSERT_TRUE(status.contains("t")) << "after " << older << " of " << held << " waiting lines";
    if (status["t"].get<double>() >= resumed) break;
    // What its socket held, and the rest of the line the full socket cut.
    ASSERT_LE(++older, held + 1) << "a backlog beyond what its socket held";
  }
}

TEST_F(ServerTest, AcknowledgesASubscriptionThenStreamsStatusObjects) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"subscribe\",\"hz\":100,\"id\":\"s\"}\n");
  const json ack = client.object();
  EXPECT_EQ(ack["ok"], true);
  EXPECT_EQ(ack["subscribed"], true);
  EXPECT_EQ(ack["id"], "s");
  std::uint64_t previous = 0;
  for (int i = 0; i < 5; ++i) {
    const json status = client.object();
    ASSERT_EQ(status["state"], "ready");
    const auto cycles = status["loop"]["cycles"].get<std::uint64_t>();
    EXPECT_GT(cycles, previous);  // a fresh snapshot each period
    previous = cycles;
  }
}

TEST_F(ServerTest, NeverStreamsFasterThanTheSubscribedRate) {
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"subscribe\",\"hz\":50}\n");
  ASSERT_EQ(client.object()["subscribed"], true);
  const double first = client.object()["t"].get<double>();
  double last = first;
  for (int i = 0; i < 10; ++i) last = client.object()["t"].get<double>();
  // 10 periods of 20 ms: a loaded machine can only make it longer, never shorter.
  EXPECT_GE(last - first, 10 * 0.020 * 0.95);
}

TEST_F(ServerTest, StopsStreamingWhenTheSubscriberCloses) {
  start();
  {
    RawClient client(options_.path);
    client.send("{\"cmd\":\"subscribe\",\"hz\":200}\n");
    ASSERT_EQ(client.object()["subscribed"], true);
  }
  EXPECT_TRUE(eventually([&] { return server_->client_count() == 0; }));
}

TEST_F(ServerTest, SetsTheSocketFileMode) {
  options_.mode = 0600;
  start();
  struct stat info {};
  ASSERT_EQ(::stat(options_.path.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
}

// The socket file appears at its path whole: made in a private directory, its mode and group set
// there, then renamed into place. Never created at the path and changed there afterwards, where a
// writer of the directory could swap it for a symlink between the two.
TEST_F(ServerTest, PutsTheSocketFileInPlaceWithItsModeAlreadySet) {
  options_.mode = 0600;
  const int watch = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  ASSERT_GE(watch, 0);
  ASSERT_GE(::inotify_add_watch(watch, dir_.c_str(), IN_CREATE | IN_ATTRIB | IN_MOVED_TO), 0);
  start();
  std::vector<std::uint32_t> at_path;
  alignas(inotify_event) char buffer[8192];
  for (ssize_t got; (got = ::read(watch, buffer, sizeof buffer)) > 0;) {
    for (char* p = buffer; p < buffer + got;) {
      const auto* event = reinterpret_cast<const inotify_event*>(p);
      if (event->len > 0 && std::string(event->name) == "bytewrist.sock") {
        at_path.push_back(event->mask & (IN_CREATE | IN_ATTRIB | IN_MOVED_TO));
      }
      p += sizeof(inotify_event) + event->len;
    }
  }
  ::close(watch);
  EXPECT_EQ(at_path, std::vector<std::uint32_t>{IN_MOVED_TO});
  struct stat info {};
  ASSERT_EQ(::lstat(options_.path.c_str(), &info), 0);
  EXPECT_TRUE(S_ISSOCK(info.st_mode));
  EXPECT_EQ(info.st_mode & 0777, 0600u);
  std::vector<std::string> left;
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    left.push_back(entry.path().filename());
  }
  EXPECT_EQ(left, std::vector<std::string>{"bytewrist.sock"});  // no private directory left
}

TEST_F(ServerTest, RefusesAnUnknownGroup) {
  options_.group = "no-such-group-bytewrist";
  const auto started = Server::start(options_, daemon_);
  ASSERT_FALSE(started);
  EXPECT_EQ(started.error().code, ServerErrc::kUnknownGroup);
  EXPECT_EQ(started.error().message(), "unknown group \"no-such-group-bytewrist\"");
  EXPECT_FALSE(std::filesystem::exists(options_.path));
}

TEST_F(ServerTest, ReplacesAStaleSocketFileLeftByADeadServer) {
  {
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    options_.path.copy(address.sun_path, sizeof(address.sun_path) - 1);
    ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    ::close(fd);  // the file stays, nobody listens
  }
  start();
  RawClient client(options_.path);
  client.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(client.object()["ok"], true);
}

TEST_F(ServerTest, RefusesToStartWhereAnotherServerIsListening) {
  start();
  FakeDaemon other;
  const auto second = Server::start(options_, other);
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, ServerErrc::kAlreadyServed);
  EXPECT_EQ(second.error().message(), "another daemon is listening on " + options_.path);
  RawClient client(options_.path);
  client.send("{\"cmd\":\"status\"}\n");
  EXPECT_EQ(client.object()["ok"], true);  // the first one still serves
}

TEST_F(ServerTest, RefusesToReplaceAFileThatIsNotASocket) {
  std::ofstream(options_.path) << "precious";
  const auto started = Server::start(options_, daemon_);
  ASSERT_FALSE(started);
  EXPECT_EQ(started.error().code, ServerErrc::kNotASocket);
  EXPECT_EQ(started.error().message(),
            options_.path + " exists and is not a socket; not removing it");
}

TEST_F(ServerTest, StopClosesClientsAndRemovesTheSocketFile) {
  start();
  RawClient client(options_.path);
  ASSERT_TRUE(eventually([&] { return server_->client_count() == 1; }));
  server_->stop();
  EXPECT_TRUE(client.closed_by_server());
  EXPECT_FALSE(std::filesystem::exists(options_.path));
  server_->stop();  // idempotent
}

TEST_F(ServerTest, StopsFromAnotherThread) {
  start();
  std::thread stopper([this] { server_->stop(); });
  stopper.join();
  EXPECT_FALSE(std::filesystem::exists(options_.path));
}

}  // namespace
}  // namespace bytewrist::ipc
