// bytewristctl: the config verb(s).
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_config_verbs(CLI::App& /*app*/, CommonOptions& /*common*/, const VerbSink& /*run*/) {}

}  // namespace bytewrist::ctl
