// bytewristctl: the bus verbs.
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_bus_verbs(CLI::App& /*app*/, CommonOptions& /*common*/, const VerbSink& /*run*/) {}

}  // namespace bytewrist::ctl
