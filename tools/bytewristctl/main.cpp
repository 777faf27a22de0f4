// bytewristctl: the command-line setpoint and maintenance tool.
#include <cstdio>
#include <exception>

#include "bytewrist/version.hpp"
#include "options_before_verb.hpp"
#include "verbs.hpp"

int main(int argc, char** argv) {
  using namespace bytewrist::ctl;
  CLI::App app{"bytewristctl: setpoints, kinematics and maintenance for a ByteWrist"};
  app.set_version_flag("--version", std::string("bytewristctl ") + bytewrist::version::kText);
  app.require_subcommand(1);
  // Negative numbers are positional values, not options (ik -0.2 0.5 -0.7).
  app.allow_extras(false);

  CommonOptions common;
  const OptionsBeforeVerb options_before_verb(app, common);
  VerbBody body;
  const VerbSink run = [&body](VerbBody b) { body = std::move(b); };
  add_kinematics_verbs(app, common, run);
  add_decode_verb(app, common, run);
  add_bus_verbs(app, common, run);
  add_bringup_verbs(app, common, run);
  add_doctor_verb(app, common, run);
  add_config_verbs(app, common, run);
  add_online_verbs(app, common, run);

  try {
    app.parse(argc, argv);
    options_before_verb.check(app);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return body ? body() : kExitError;
  } catch (const VerbError& e) {
    std::fprintf(stderr, "bytewristctl: %s\n", e.what());
    return e.exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bytewristctl: %s\n", e.what());
    return kExitError;
  }
}
