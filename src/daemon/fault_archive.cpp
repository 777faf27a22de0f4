#include "bytewrist/daemon/fault_archive.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <ctime>
#include <filesystem>

namespace bytewrist::daemon {

namespace {

namespace fs = std::filesystem;

// "20261224T051203.120Z": sorts as the times do.
constexpr char kStampPattern[] = "ddddddddTdddddd.dddZ";
constexpr std::size_t kStampLength = 20;

}  // namespace

FaultArchive::FaultArchive(const std::string& configured, const char* state_directory,
                           std::size_t keep)
    : keep_(std::max<std::size_t>(keep, 1)) {
  fs::path base(configured);
  if (base.is_relative() && state_directory != nullptr && *state_directory != '\0') {
    base = fs::path(state_directory) / base;
  }
  base_ = base.string();
  directory_ = base.has_parent_path() ? base.parent_path().string() : ".";
  stem_ = base.stem().string();
  extension_ = base.extension().string();
}

std::string FaultArchive::name_at(std::chrono::system_clock::time_point when) const {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(when.time_since_epoch());
  const std::time_t seconds = static_cast<std::time_t>(ms.count() / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char stamp[32];
  const std::size_t n = std::strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%S", &utc);
  std::snprintf(stamp + n, sizeof stamp - n, ".%03dZ", static_cast<int>(ms.count() % 1000));
  return stem_ + "-" + stamp + extension_;
}

std::string FaultArchive::next_path(std::chrono::system_clock::time_point when) const {
  for (;;) {
    const fs::path path = fs::path(directory_) / name_at(when);
    std::error_code ignored;
    if (!fs::exists(fs::symlink_status(path, ignored))) return path.string();
    when += std::chrono::milliseconds(1);
  }
}

bool FaultArchive::is_dump_name(const std::string& name) const {
  const std::size_t prefix = stem_.size() + 1;
  if (name.size() != prefix + kStampLength + extension_.size()) return false;
  if (name.compare(0, stem_.size(), stem_) != 0 || name[stem_.size()] != '-') return false;
  if (name.compare(prefix + kStampLength, extension_.size(), extension_) != 0) return false;
  for (std::size_t i = 0; i < kStampLength; ++i) {
    const char c = name[prefix + i];
    const char want = kStampPattern[i];
    if (want == 'd' ? !std::isdigit(static_cast<unsigned char>(c)) : c != want) return false;
  }
  return true;
}

std::vector<std::string> FaultArchive::dumps() const {
  std::vector<std::string> found;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory_, error)) {
    const std::string name = entry.path().filename().string();
    if (is_dump_name(name) && entry.is_regular_file(error)) found.push_back(entry.path().string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

std::vector<std::string> FaultArchive::prune() const {
  std::vector<std::string> all = dumps();
  std::vector<std::string> removed;
  if (all.size() <= keep_) return removed;
  for (std::size_t i = 0; i + keep_ < all.size(); ++i) {
    std::error_code error;
    if (fs::remove(all[i], error)) removed.push_back(all[i]);
  }
  return removed;
}

}  // namespace bytewrist::daemon
