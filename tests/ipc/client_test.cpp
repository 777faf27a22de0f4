// The C++ client against the real server with a fake daemon behind it.
#include <gtest/gtest.h>

#include <filesystem>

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

}  // namespace
}  // namespace bytewrist::ipc
