// The C++ client against the real server with a fake daemon behind it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "bytewrist/ipc/client.hpp"
#include "bytewrist/ipc/server.hpp"
#include "ipc/test_socket.hpp"

namespace bytewrist::ipc {
namespace {

using ipc::testing_support::FakeDaemon;

class ClientTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ipc::testing_support::make_temp_dir();
    ASSERT_FALSE(dir_.empty());
    path_ = dir_ + "/bytewrist.sock";
  }
  void TearDown() override {
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  void start() {
    ipc::ServerOptions options;
    options.path = path_;
    auto started = ipc::Server::start(options, daemon_);
    ASSERT_TRUE(started) << started.error().message();
    server_ = std::move(*started);
  }
  Client connected() {
    auto client = Client::connect(path_);
    EXPECT_TRUE(client) << client.error().message;
    return std::move(*client);
  }

  std::string dir_;
  std::string path_;
  FakeDaemon daemon_;
  std::unique_ptr<ipc::Server> server_;
};

TEST_F(ClientTest, ReportsUnreachableWhenNoDaemonListens) {
  const auto client = Client::connect(path_);
  ASSERT_FALSE(client);
  EXPECT_EQ(client.error().kind, ClientError::Kind::unreachable);
  EXPECT_NE(client.error().message.find(path_), std::string::npos) << client.error().message;
}

TEST_F(ClientTest, ReturnsTheStatusObject) {
  start();
  Client client = connected();
  const auto status = client.status();
  ASSERT_TRUE(status) << status.error().message;
  EXPECT_EQ((*status)["state"], "ready");
}

TEST_F(ClientTest, ReturnsTheClampingReplyOfSet) {
  start();
  Client client = connected();
  const auto reply = client.set({0.0, -2.0, 0.0});
  ASSERT_TRUE(reply) << reply.error().message;
  EXPECT_EQ((*reply)["clamped"], true);
  EXPECT_EQ((*reply)["rpy"][1], -0.68);
}

TEST_F(ClientTest, TurnsARefusalIntoARefusedErrorWithTheDaemonsMessage) {
  start();
  Client client = connected();
  const auto reply = client.enable();
  ASSERT_FALSE(reply);
  EXPECT_EQ(reply.error().kind, ClientError::Kind::refused);
  EXPECT_EQ(reply.error().message, "enable refused: fault latched");
}

TEST_F(ClientTest, RefusesANonFiniteSetpointWithoutSendingIt) {
  start();
  Client client = connected();
  const auto reply = client.set({0.0, std::numeric_limits<double>::quiet_NaN(), 0.0});
  ASSERT_FALSE(reply);
  EXPECT_EQ(reply.error().kind, ClientError::Kind::refused);
  EXPECT_TRUE(daemon_.requests().empty());
}

TEST_F(ClientTest, SendsASetsTimeToLiveOnlyWhenGiven) {
  start();
  Client client = connected();
  ASSERT_TRUE(client.set({0.0, 0.1, 0.0}));
  ASSERT_TRUE(client.set({0.0, 0.2, 0.0}, 0.05));
  const auto requests = daemon_.requests();
  ASSERT_EQ(requests.size(), 2u);
  EXPECT_FALSE(requests[0].ttl);
  ASSERT_TRUE(requests[1].ttl);
  EXPECT_DOUBLE_EQ(*requests[1].ttl, 0.05);
}

TEST_F(ClientTest, RefusesATimeToLiveTheDaemonWouldRefuseWithoutSendingIt) {
  start();
  Client client = connected();
  for (double ttl : {0.0, -1.0, 10.5, std::numeric_limits<double>::infinity()}) {
    const auto reply = client.set({0.0, 0.1, 0.0}, ttl);
    ASSERT_FALSE(reply) << ttl;
    EXPECT_EQ(reply.error().kind, ClientError::Kind::refused);
    EXPECT_EQ(reply.error().message,
              "set: ttl must be a number of seconds, more than 0 and at most 10");
  }
  EXPECT_TRUE(daemon_.requests().empty());
}

TEST_F(ClientTest, ReadsASubscriptionWithNext) {
  start();
  Client client = connected();
  ASSERT_TRUE(client.subscribe(100));
  for (int i = 0; i < 3; ++i) {
    const auto status = client.next();
    ASSERT_TRUE(status) << status.error().message;
    EXPECT_EQ((*status)["state"], "ready");
  }
}

TEST_F(ClientTest, RefusesASubscriptionRateTheServerRejects) {
  start();
  Client client = connected();
  const auto subscribed = client.subscribe(5000);
  ASSERT_FALSE(subscribed);
  EXPECT_EQ(subscribed.error().kind, ClientError::Kind::refused);
  EXPECT_EQ(subscribed.error().message, "subscribe: hz must be a number in 1..1000");
}

TEST_F(ClientTest, ReportsUnreachableWhenTheDaemonStopsMidConnection) {
  start();
  Client client = connected();
  server_->stop();
  const auto status = client.status();
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().kind, ClientError::Kind::unreachable);
}

TEST_F(ClientTest, ReportsUnreachableWhenNoReplyComesInTime) {
  // A listener that accepts but never answers.
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  path_.copy(address.sun_path, sizeof(address.sun_path) - 1);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ASSERT_EQ(::listen(fd, 4), 0);
  auto client = Client::connect(path_, std::chrono::milliseconds(100));
  ASSERT_TRUE(client);
  const auto status = client->status();
  ::close(fd);
  ASSERT_FALSE(status);
  EXPECT_EQ(status.error().kind, ClientError::Kind::unreachable);
  EXPECT_EQ(status.error().message, "no reply from " + path_ + " in time");
}

// Trajectory requests against a line-level fake: the request as sent, whatever the server parses.
class ClientTrajectoryTest : public ClientTest {
 protected:
  // Answers a trajectory as the daemon does: its point count, t0 and the last point's time.
  static nlohmann::json answer(const std::string& line) {
    const auto request = nlohmann::json::parse(line, nullptr, false);
    if (!request.is_object() || !request.contains("points")) {
      return {{"ok", false}, {"error", "not a trajectory"}, {"code", "bad_field"}};
    }
    const double t0 = request.value("t0", 100.0);
    return {{"ok", true},
            {"points", request["points"].size()},
            {"t0", t0},
            {"t_end", t0 + request["points"].back()["t"].get<double>()},
            {"clamped", false}};
  }
  void start_line_server() {
    line_server_ = std::make_unique<testing_support::LineServer>(path_, answer);
    ASSERT_TRUE(line_server_->listening());
  }
  std::unique_ptr<testing_support::LineServer> line_server_;
};

TEST_F(ClientTrajectoryTest, SendsTheCommandT0AndPointsAsOneCompactLine) {
  start_line_server();
  Client client = connected();
  const auto reply = client.trajectory({{0.0, {0.1, -0.2, 0.3}}, {0.5, {0.25, 0.0, -1.5}}}, 1234.5);
  ASSERT_TRUE(reply) << reply.error().message;
  EXPECT_EQ((*reply)["points"], 2);
  EXPECT_EQ((*reply)["t_end"], 1235.0);
  const auto lines = line_server_->lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].find(' '), std::string::npos) << lines[0];
  EXPECT_EQ(nlohmann::json::parse(lines[0]), nlohmann::json::parse(R"({"cmd":"trajectory",
      "t0":1234.5,"points":[{"t":0.0,"rpy":[0.1,-0.2,0.3]},{"t":0.5,"rpy":[0.25,0.0,-1.5]}]})"));
}

TEST_F(ClientTrajectoryTest, LeavesT0OutWhenNoneIsGiven) {
  start_line_server();
  Client client = connected();
  ASSERT_TRUE(client.trajectory({{0.2, {0.0, 0.0, 0.0}}}));
  const auto request = nlohmann::json::parse(line_server_->lines().at(0));
  EXPECT_FALSE(request.contains("t0")) << request.dump();
  EXPECT_EQ(request["points"][0]["t"], 0.2);
}

TEST_F(ClientTrajectoryTest, Sends2000PointsAtFullPrecisionInOneLine) {
  start_line_server();
  Client client = connected();
  std::vector<TimedPose> points;
  for (std::size_t i = 0; i < kMaxPointsPerRequest; ++i) {
    const double t = static_cast<double>(i) / 3.0;
    points.push_back({t, {std::sin(t) / 7.0, -std::cos(t) / 7.0, t / 1e5}});
  }
  const auto reply = client.trajectory(points, monotonic_seconds());
  ASSERT_TRUE(reply) << reply.error().message;
  EXPECT_EQ((*reply)["points"], kMaxPointsPerRequest);
  const auto lines = line_server_->lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_GT(lines[0].size(), 4096u);  // beyond every other command's line limit
  const auto sent = nlohmann::json::parse(lines[0])["points"];
  ASSERT_EQ(sent.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_EQ(sent[i]["t"].get<double>(), points[i].t) << i;
    ASSERT_EQ(sent[i]["rpy"].get<std::vector<double>>(),
              std::vector<double>(points[i].rpy.begin(), points[i].rpy.end()))
        << i;
  }
}

TEST_F(ClientTrajectoryTest, TurnsABadFieldReplyIntoARefusal) {
  line_server_ = std::make_unique<testing_support::LineServer>(path_, [](const std::string&) {
    return nlohmann::json{{"ok", false}, {"error", "trajectory refused: not enabled"}};
  });
  ASSERT_TRUE(line_server_->listening());
  Client client = connected();
  const auto reply = client.trajectory({{0.0, {0.0, 0.0, 0.0}}});
  ASSERT_FALSE(reply);
  EXPECT_EQ(reply.error().kind, ClientError::Kind::refused);
  EXPECT_EQ(reply.error().message, "trajectory refused: not enabled");
}

TEST_F(ClientTrajectoryTest, RefusesPointsTheDaemonWouldRefuseWithoutSendingThem) {
  start_line_server();
  Client client = connected();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const struct {
    std::vector<TimedPose> points;
    std::optional<double> t0;
    std::string message;
  } cases[] = {
      {{}, std::nullopt, "trajectory: no points"},
      {std::vector<TimedPose>(kMaxPointsPerRequest + 1), std::nullopt,
       "trajectory: 2001 points, at most 2000 in one request"},
      {{{-0.1, {}}}, std::nullopt, "trajectory: point 0: t must be >= 0"},
      {{{0.0, {}}, {0.5, {}}, {0.5, {}}},
       std::nullopt,
       "trajectory: point 2: t must be after the previous point's"},
      {{{0.0, {}}, {0.4, {}}, {0.3, {}}},
       std::nullopt,
       "trajectory: point 2: t must be after the previous point's"},
      {{{0.0, {0.0, nan, 0.0}}}, std::nullopt, "trajectory: point 0: rpy must be finite"},
      {{{nan, {}}}, std::nullopt, "trajectory: point 0: t must be finite"},
      {{{0.0, {}}}, nan, "trajectory: t0 must be finite"},
  };
  for (const auto& c : cases) {
    const auto reply = client.trajectory(c.points, c.t0);
    ASSERT_FALSE(reply) << c.message;
    EXPECT_EQ(reply.error().kind, ClientError::Kind::refused);
    EXPECT_EQ(reply.error().message, c.message);
  }
  EXPECT_TRUE(line_server_->lines().empty());
}

}  // namespace
}  // namespace bytewrist::ipc
