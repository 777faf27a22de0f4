// The view's one subscription to the daemon: a thread that subscribes at a bounded rate, keeps
// the newest status object and a short history of the plotted values, and reconnects when the
// daemon goes away. The page's requests read what it holds; none of them reaches the daemon.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

namespace bytewrist::view {

// The plotted values of one status object: time, rpy commanded/target/measured, and per motor the
// position command, position, velocity, torque and temperature (null where the status has none).
nlohmann::json plot_sample(const nlohmann::json& status);

class LiveFeed {
 public:
  // Subscribes to the daemon at `socket` at `hz`, keeping `seconds` of samples.
  LiveFeed(std::string socket, double hz, double seconds);
  ~LiveFeed();
  LiveFeed(const LiveFeed&) = delete;
  LiveFeed& operator=(const LiveFeed&) = delete;

  // {"seq": the newest sample's number, "samples": those after `since` (numbered from 1),
  //  "status": the newest status object or null, "link": {"connected", "error"}}.
  nlohmann::json since(std::uint64_t since) const;
  // The newest status object (null before the first).
  nlohmann::json newest() const;

 private:
  void run();
  void take(nlohmann::json status);
  void lost(const std::string& why);

  const std::string socket_;
  const double hz_;
  const std::size_t capacity_;
  std::atomic<bool> stop_{false};

  mutable std::mutex mutex_;
  std::deque<nlohmann::json> samples_;
  std::uint64_t seq_ = 0;  // the number of the newest sample
  nlohmann::json status_;
  bool connected_ = false;
  std::string error_;

  std::thread thread_;  // last: started once everything above is made
};

}  // namespace bytewrist::view
