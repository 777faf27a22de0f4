// bytewristctl: the online verbs.
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_online_verbs(CLI::App& /*app*/, CommonOptions& /*common*/, const VerbSink& /*run*/) {}

}  // namespace bytewrist::ctl
