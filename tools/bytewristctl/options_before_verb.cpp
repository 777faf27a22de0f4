#include "options_before_verb.hpp"

#include <string>

namespace bytewrist::ctl {

OptionsBeforeVerb::OptionsBeforeVerb(CLI::App& app, CommonOptions& common) {
  options_.push_back(app.add_flag("--json", common.json, "one JSON object per line on stdout"));
  options_.push_back(app.add_option("--config", common.config_path,
                                    "configuration file (default: /etc/bytewrist/example.yaml)"));
  options_.push_back(
      app.add_option("--socket", common.socket, "the daemon's socket (online verbs)"));
  options_.push_back(app.add_option("--wrist", common.wrist,
                                    "the wrist whose daemon to talk to: bytewrist@NAME's socket"));
}

void OptionsBeforeVerb::check(const CLI::App& app) const {
  for (const CLI::App* verb : app.get_subcommands()) {
    for (const CLI::Option* option : options_) {
      if (option->count() > 0 && verb->get_option_no_throw(option->get_name()) == nullptr) {
        throw CLI::ExtrasError(verb->get_name() + " does not take " + option->get_name(),
                               CLI::ExitCodes::ExtrasError);
      }
    }
  }
}

}  // namespace bytewrist::ctl
