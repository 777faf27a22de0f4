// Where a client looks for a daemon: a wrist instance's socket, the default with its fallback to
// the one served wrist, and the paths named when none answers. Real socket files in a temp
// directory.
#include "bytewrist/ipc/socket_paths.hpp"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "ipc/test_socket.hpp"

namespace bytewrist::ipc {
namespace {

class SocketPaths : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing_support::make_temp_dir();
    ASSERT_FALSE(dir_.empty());
  }
  void TearDown() override {
    for (int fd : fds_) ::close(fd);
    std::filesystem::remove_all(dir_);
  }
  // A socket file bound (not listening: a stale one, as far as a client can tell) at dir/name.
  std::string socket_file(const std::string& name) {
    const std::string path = dir_ + "/" + name;
    const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    path.copy(address.sun_path, sizeof(address.sun_path) - 1);
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    fds_.push_back(fd);
    return path;
  }

  std::string dir_;
  std::vector<int> fds_;
};

TEST(WristSocket, IsTheServiceInstancesSocket) {
  EXPECT_EQ(wrist_socket("left"), "/run/bytewrist/left.sock");
}

TEST_F(SocketPaths, TriesTheOneServedWristAfterADefaultThatIsNoSocket) {
  const std::string left = socket_file("left.sock");
  EXPECT_EQ(default_socket_candidates(dir_ + "/bytewrist.sock", dir_),
            (std::vector<std::string>{dir_ + "/bytewrist.sock", left}));
}

TEST_F(SocketPaths, TriesOnlyTheDefaultWhenItIsASocket) {
  const std::string preferred = socket_file("bytewrist.sock");
  socket_file("left.sock");
  EXPECT_EQ(default_socket_candidates(preferred, dir_), std::vector<std::string>{preferred});
}

TEST_F(SocketPaths, DoesNotGuessAmongSeveralServedWrists) {
  socket_file("left.sock");
  socket_file("right.sock");
  EXPECT_EQ(default_socket_candidates(dir_ + "/bytewrist.sock", dir_),
            std::vector<std::string>{dir_ + "/bytewrist.sock"});
  EXPECT_EQ(served_sockets(dir_),
            (std::vector<std::string>{dir_ + "/left.sock", dir_ + "/right.sock"}));
}

TEST_F(SocketPaths, NamesEveryPathTriedWhenNoneAnswers) {
  const std::vector<std::string> tried{dir_ + "/bytewrist.sock", socket_file("left.sock")};
  const auto client = connect_first(tried);
  ASSERT_FALSE(client);
  EXPECT_EQ(client.error().kind, ClientError::Kind::unreachable);
  EXPECT_NE(client.error().message.find("no daemon at " + tried[0] + " or " + tried[1]),
            std::string::npos)
      << client.error().message;
}

TEST_F(SocketPaths, ConnectsToTheFirstThatAnswers) {
  ServerOptions options;
  options.path = dir_ + "/left.sock";
  testing_support::FakeDaemon daemon;
  auto server = Server::start(options, daemon);
  ASSERT_TRUE(server) << server.error().message();
  auto client = connect_first({dir_ + "/bytewrist.sock", options.path});
  ASSERT_TRUE(client) << client.error().message;
  EXPECT_EQ((*client).status().value()["state"], "ready");
}

}  // namespace
}  // namespace bytewrist::ipc
