// bytewristd: the control daemon of one ByteWrist. `bytewristd --config FILE [--socket PATH]`;
// runs in the foreground until SIGTERM/SIGINT, logs to stderr (journal-friendly under systemd).
#include <CLI/CLI.hpp>

#include "bytewrist/daemon/daemon.hpp"
#include "bytewrist/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"bytewristd: the real-time controller daemon of a ByteWrist"};
  app.set_version_flag("--version", std::string("bytewristd ") + bytewrist::version::kText);
  bytewrist::daemon::DaemonOptions options;
  app.add_option("--config", options.config_path, "the wrist's YAML configuration")->required();
  std::string socket;
  app.add_option("--socket", socket, "the Unix socket path (overrides ipc.socket)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : bytewrist::daemon::kExitUsage;
  }
  if (!socket.empty()) options.socket_path = socket;
  return bytewrist::daemon::run_daemon(options);
}
