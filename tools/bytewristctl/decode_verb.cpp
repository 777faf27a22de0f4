// bytewristctl: the decode verb(s).
#include "verbs.hpp"

namespace bytewrist::ctl {

void add_decode_verb(CLI::App& /*app*/, CommonOptions& /*common*/, const VerbSink& /*run*/) {}

}  // namespace bytewrist::ctl
