// bytewristctl: the kinematics verbs.
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_kinematics_verbs(CLI::App& /*app*/, CommonOptions& /*common*/, const VerbSink& /*run*/) {}

}  // namespace bytewrist::ctl
