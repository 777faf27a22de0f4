#include "live_feed.hpp"

#include <chrono>
#include <cmath>

#include "bytewrist/ipc/client.hpp"

namespace bytewrist::view {
namespace {

using json = nlohmann::json;

// How long the feed waits before it tries a daemon that went away again.
constexpr auto kRetry = std::chrono::milliseconds(500);

json value_at(const json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? json(nullptr) : *it;
}

}  // namespace

json plot_sample(const json& status) {
  json motors = json::array();
  const json all = value_at(status, "motors");
  for (std::size_t i = 0; i < 3; ++i) {
    const json m = all.is_array() && i < all.size() ? all[i] : json::object();
    motors.push_back({{"cmd", value_at(m, "cmd_position")},
                      {"pos", value_at(m, "position")},
                      {"vel", value_at(m, "velocity")},
                      {"tau", value_at(m, "torque")},
                      {"temp", value_at(m, "temperature")}});
  }
  return {{"t", value_at(status, "t")},
          {"cmd", value_at(status, "rpy_cmd")},
          {"target", value_at(status, "rpy_target")},
          {"meas", value_at(status, "rpy_meas")},
          {"motors", std::move(motors)}};
}

LiveFeed::LiveFeed(std::string socket, double hz, double seconds)
    : socket_(std::move(socket)),
      hz_(hz),
      capacity_(static_cast<std::size_t>(std::ceil(hz * seconds))),
      thread_([this] { run(); }) {}

LiveFeed::~LiveFeed() {
  stop_ = true;
  thread_.join();
}

json LiveFeed::since(std::uint64_t since) const {
  std::lock_guard lock(mutex_);
  json samples = json::array();
  const std::uint64_t first = seq_ + 1 - samples_.size();  // the number of samples_.front()
  for (std::uint64_t n = std::max(since + 1, first); n <= seq_; ++n) {
    samples.push_back(samples_[n - first]);
  }
  return {{"seq", seq_},
          {"samples", std::move(samples)},
          {"status", status_},
          {"link", {{"connected", connected_}, {"socket", socket_}, {"error", error_}}}};
}

json LiveFeed::newest() const {
  std::lock_guard lock(mutex_);
  return status_;
}

void LiveFeed::take(json status) {
  json sample = plot_sample(status);
  std::lock_guard lock(mutex_);
  connected_ = true;
  error_.clear();
  samples_.push_back(std::move(sample));
  while (samples_.size() > capacity_) samples_.pop_front();
  ++seq_;
  status_ = std::move(status);
}

void LiveFeed::lost(const std::string& why) {
  std::lock_guard lock(mutex_);
  connected_ = false;
  error_ = why;
}

void LiveFeed::run() {
  // The client's timeout bounds how long a stop waits for a quiet daemon.
  constexpr auto kTimeout = std::chrono::milliseconds(1000);
  while (!stop_) {
    auto client = ipc::Client::connect(socket_, kTimeout);
    if (client) {
      if (auto subscribed = client->subscribe(hz_); !subscribed) {
        lost("the daemon at " + socket_ +
             " refused the subscription: " + subscribed.error().message);
      } else {
        while (!stop_) {
          auto status = client->next();
          if (!status) {
            lost("lost the daemon at " + socket_ + ": " + status.error().message);
            break;
          }
          take(std::move(*status));
        }
      }
    } else {
      lost(client.error().message);  // names the socket and why
    }
    for (auto waited = std::chrono::milliseconds(0); waited < kRetry && !stop_;
         waited += std::chrono::milliseconds(50)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

}  // namespace bytewrist::view
