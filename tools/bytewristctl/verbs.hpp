// The verb groups of bytewristctl. Each group lives in its own file and adds its subcommands to the
// app; main.cpp only wires them together and turns errors into exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>

namespace bytewrist::ctl {

// Exit codes users and scripts rely on (README, "Command line").
inline constexpr int kExitError = 1;        // bad input, unreachable pose, failed solve
inline constexpr int kExitUnreachable = 3;  // the daemon cannot be reached
inline constexpr int kExitRefused = 4;      // the daemon refused the request
inline constexpr int kExitConfig = 78;      // EX_CONFIG: the configuration is invalid

// Thrown by a verb to end the program with a message on stderr and a given exit code.
struct VerbError : std::runtime_error {
  VerbError(int code, const std::string& message) : std::runtime_error(message), exit_code(code) {}
  int exit_code;
};

// Options several verbs share; each verb declares the ones it takes (they may also stand before the
// verb: options_before_verb.hpp). Empty paths were not given (default_paths.hpp).
struct CommonOptions {
  bool json = false;
  std::string config_path;
  std::string socket;
  std::string wrist;  // --wrist NAME: the socket of the service instance bytewrist@NAME
};

// A verb's body runs after parsing; it returns the exit code.
using VerbBody = std::function<int()>;
using VerbSink = std::function<void(VerbBody)>;

void add_kinematics_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run);
void add_decode_verb(CLI::App& app, CommonOptions& common, const VerbSink& run);
void add_bus_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run);
void add_doctor_verb(CLI::App& app, CommonOptions& common, const VerbSink& run);
// The commission sweep on `iface` without asking (the doctor's --move); its exit code.
int run_commission_check(const std::string& iface, const CommonOptions& common);
void add_bringup_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run);
void add_config_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run);
void add_online_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run);

}  // namespace bytewrist::ctl
