// The common options may stand before the verb as well as after it: `bytewristctl --socket P
// status` is `bytewristctl status --socket P`. Before the verb they are options of the app itself,
// bound to the same CommonOptions; a verb still takes only the options it declares, wherever they
// stand.
#pragma once

#include <CLI/CLI.hpp>
#include <vector>

#include "verbs.hpp"

namespace bytewrist::ctl {

class OptionsBeforeVerb {
 public:
  // Adds --json, --config and --socket to the app itself.
  OptionsBeforeVerb(CLI::App& app, CommonOptions& common);

  // After parsing: throws CLI::ExtrasError for an option given before a verb that does not take it.
  void check(const CLI::App& app) const;

 private:
  std::vector<const CLI::Option*> options_;
};

}  // namespace bytewrist::ctl
