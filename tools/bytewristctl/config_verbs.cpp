// bytewristctl: the config verb. `check-config FILE` runs exactly the daemon's start-up check.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "bytewrist/config/loader.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_config_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  auto* check =
      app.add_subcommand("check-config", "validate a configuration file (exit 78 if bad)");
  auto file = std::make_shared<std::string>();
  check->add_option("FILE", *file, "the YAML configuration to check")->required();
  check->add_flag("--json", common.json, "print one JSON object instead of text");
  check->callback([&common, run, file] {
    run([&common, file] {
      const auto config = config::load_config_file(*file);
      if (common.json) {
        nlohmann::json out{{"file", *file}, {"ok", config.has_value()}};
        if (!config) {
          out["key"] = config.error().key;
          out["error"] = config.error().message;
        }
        std::printf("%s\n", out.dump().c_str());
      }
      if (!config) throw VerbError(kExitConfig, *file + ": " + config.error().what());
      if (!common.json) std::printf("%s: ok\n", file->c_str());
      return 0;
    });
  });
}

}  // namespace bytewrist::ctl
