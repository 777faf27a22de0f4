// bytewristctl: the bus verbs that bring motors up without the maker's tool
// (docs/commissioning.md):
//   positions [--id N]...          each motor's position, velocity, mode, faults, temperature,
//                                  read with a stop frame (nothing enabled); with --config the pose
//   version --id N                 the firmware version (sent only after a stop)
//   param get|set --id N NAME|0xINDEX [VALUE]   the parameter table (RAM; `save` stores)
//   save --id N                    stores the parameters, the zero and the ID in flash
//   zero --id N [--save]           sets the zero, reads it back, waits out the post-zero silence
//   set-id --id OLD --new-id NEW   only with exactly one motor at OLD and none at NEW
//   home-offsets --config FILE     the zero_offset lines that make the present pose home
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bringup_reads.hpp"
#include "bus_session.hpp"
#include "bytewrist/config/loader.hpp"
#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "bytewrist/rt/clock.hpp"
#include "default_paths.hpp"
#include "verbs.hpp"

namespace bytewrist::ctl {
namespace {

namespace rs = robstride;
using std::chrono::milliseconds;

std::string motor_name(int id) {
  return "motor " + std::to_string(id);
}

void print(const CommonOptions& common, const nlohmann::json& object, const std::string& text) {
  if (common.json) {
    std::cout << object.dump() << std::endl;
  } else {
    std::cout << text << std::endl;
  }
}

// ---- positions ----------------------------------------------------------------------------------

int run_positions(const BusOptions& options, const CommonOptions& common, std::vector<int> ids) {
  std::optional<config::Config> config;
  if (ids.empty() || !common.config_path.empty()) config = load_config_or_throw(common);
  if (ids.empty()) {
    for (const auto& motor : config->motors) ids.push_back(motor.id);
  }
  BusSession session(options, common, ids);
  int exit_code = 0;
  std::vector<rs::Feedback> answers;
  for (int id : ids) {
    auto status = session.talk().stopped_status(static_cast<rs::MotorId>(id));
    if (!status) {
      print(common, {{"id", id}, {"found", false}}, motor_name(id) + ": no answer");
      exit_code = kExitError;
      continue;
    }
    answers.push_back(*status);
    print(common, status_json(*status), motor_name(id) + ": " + status_text(*status));
  }
  if (config && answers.size() == config->motors.size() && !common.config_path.empty()) {
    const PoseReading pose = pose_of(*config, answers);
    print(common, pose.json, pose.text);
  }
  return exit_code;
}

// ---- version ------------------------------------------------------------------------------------

int run_version(const BusOptions& options, const CommonOptions& common, int id) {
  BusSession session(options, common, {id});
  const auto version = read_version(session.talk(), static_cast<rs::MotorId>(id));
  if (!version) {
    throw VerbError(kExitError, motor_name(id) +
                                    " gave no version answer (no motor at that ID, or a firmware "
                                    "without the version query)");
  }
  print(common, {{"id", id}, {"firmware", *version}}, motor_name(id) + ": firmware " + *version);
  return 0;
}

// ---- param get | set ----------------------------------------------------------------------------

int run_param_get(const BusOptions& options, const CommonOptions& common, int id,
                  const std::string& name) {
  const rs::ParamInfo info = param_named(name, false);
  BusSession session(options, common, {id});
  const auto reply = session.talk().read(static_cast<rs::MotorId>(id), info.index);
  if (!reply) throw VerbError(kExitError, motor_name(id) + " did not answer the parameter read");
  if (!reply->ok) {
    throw VerbError(kExitError, motor_name(id) + " has no parameter " + index_text(info.index));
  }
  const std::string value = param_value_text(info, reply->raw);
  print(common,
        {{"id", id},
         {"index", index_text(info.index)},
         {"param", std::string(info.name)},
         {"value", nlohmann::json::parse(value)}},
        motor_name(id) + ": " + std::string(info.name) + " (" + index_text(info.index) +
            ") = " + value);
  return 0;
}

int run_param_set(const BusOptions& options, const CommonOptions& common, int id,
                  const std::string& name, const std::string& value_text) {
  const rs::ParamInfo info = param_named(name, true);
  const rs::ParamValue value = parse_param_value(info, value_text);
  BusSession session(options, common, {id});
  const auto motor = static_cast<rs::MotorId>(id);
  auto frame = rs::encode_write_param(session.talk().host(), motor, info.index, value);
  if (!frame) throw VerbError(kExitError, name + ": " + std::string(frame.error().message()));
  if (!session.talk().ask<rs::Feedback>(*frame, motor)) {
    throw VerbError(kExitError, motor_name(id) + " did not answer the parameter write");
  }
  const auto reply = session.talk().read(motor, info.index);
  if (!reply || !reply->ok) {
    throw VerbError(kExitError, motor_name(id) + " did not answer the read-back of " + name);
  }
  const std::string held = param_value_text(info, reply->raw);
  const bool taken = reply->raw == rs::encode_param_value(value);
  print(common,
        {{"id", id},
         {"index", index_text(info.index)},
         {"param", std::string(info.name)},
         {"value", nlohmann::json::parse(held)},
         {"taken", taken}},
        motor_name(id) + ": " + std::string(info.name) + " (" + index_text(info.index) +
            ") = " + held +
            (taken ? " (in RAM; `save --id " + std::to_string(id) + "` stores it)"
                   : " (not the value written: the drive limits it, or refuses it while "
                     "enabled)"));
  return taken ? 0 : kExitError;
}

// ---- save ---------------------------------------------------------------------------------------

void save_or_throw(MotorTalk& talk, int id) {
  const auto motor = static_cast<rs::MotorId>(id);
  if (!talk.ask<rs::Feedback>(rs::encode_save(talk.host(), motor), motor)) {
    throw VerbError(kExitError, motor_name(id) + " did not answer the save");
  }
}

int run_save(const BusOptions& options, const CommonOptions& common, int id) {
  BusSession session(options, common, {id});
  save_or_throw(session.talk(), id);
  print(common, {{"id", id}, {"saved", true}},
        motor_name(id) + ": parameters, zero and ID saved to flash");
  return 0;
}

// ---- zero ---------------------------------------------------------------------------------------

// After a set-zero the drive goes silent for about 50 ms some 0.5-0.6 s later
// (docs/robstride-protocol.md): nothing that matters is sent before this.
constexpr milliseconds kAfterZero{800};
constexpr double kZeroTolerance = 0.01;  // rad: a zero taken reads back within this

int run_zero(const BusOptions& options, const CommonOptions& common, int id, bool yes, bool save,
             const std::string& model) {
  if (!yes) {
    if (!confirmed("Set the mechanical zero of motor " + std::to_string(id) +
                   " at its current position?")) {
      throw VerbError(kExitError, "not confirmed (without a terminal pass --yes); nothing sent");
    }
  }
  BusSession session(options, common, {id}, model);
  MotorTalk& talk = session.talk();
  const auto motor = static_cast<rs::MotorId>(id);
  const auto mode = talk.read(motor, rs::param::run_mode);
  const auto reply = talk.ask<rs::Feedback>(rs::encode_set_zero(talk.host(), motor), motor);
  const auto zeroed_at = rt::now();
  if (!reply) throw VerbError(kExitError, motor_name(id) + " did not answer the set-zero");
  std::this_thread::sleep_until(zeroed_at + kAfterZero);
  const auto position = talk.read(motor, rs::param::mechPos);
  if (!position || !position->ok || !position->value) {
    throw VerbError(kExitError, motor_name(id) + " did not answer the read-back of its position");
  }
  const double reads = std::get<float>(*position->value);
  const bool taken = std::abs(reads) <= kZeroTolerance;
  if (taken && save) save_or_throw(talk, id);
  std::string text = motor_name(id) + ": ";
  if (taken) {
    char line[160];
    std::snprintf(line, sizeof line, "zero set (reads %.4f rad); %s", reads,
                  save ? "saved to flash" : "not saved: lost at power-off unless you `save`");
    text += line;
  } else {
    const bool pp = mode && mode->ok && mode->value && std::get<std::uint8_t>(*mode->value) == 1;
    char line[240];
    std::snprintf(line, sizeof line, "zero NOT taken: reads %.4f rad after it%s", reads,
                  pp ? "; the drive is in position (PP) mode, which ignores a set-zero: "
                       "`param set --id N run_mode 0` first"
                     : "");
    text += line;
  }
  print(common,
        {{"id", id},
         {"zeroed", taken},
         {"saved", taken && save},
         {"mode", std::string(rs::mode_name(reply->mode))},
         {"position", reads},
         {"faults", fault_names(reply->faults)}},
        text);
  return taken ? 0 : kExitError;
}

// ---- set-id -------------------------------------------------------------------------------------

int run_set_id(const BusOptions& options, const CommonOptions& common, int old_id, int new_id) {
  if (old_id == new_id) throw VerbError(kExitError, "--new-id is the motor's ID already");
  BusSession session(options, common, {old_id, new_id});
  MotorTalk& talk = session.talk();
  const auto from = static_cast<rs::MotorId>(old_id);
  const auto to = static_cast<rs::MotorId>(new_id);
  const auto present = talk.identify(from);
  if (present.empty())
    throw VerbError(kExitError, "no motor answers at ID " + std::to_string(old_id));
  if (present.size() > 1) {
    throw VerbError(kExitError, std::to_string(present.size()) + " motors answer at ID " +
                                    std::to_string(old_id) +
                                    ": power or connect only the one to change, then run "
                                    "set-id again");
  }
  if (!talk.identify(to).empty()) {
    throw VerbError(kExitError, "a motor answers at ID " + std::to_string(new_id) +
                                    " already: choose a free ID");
  }
  const auto stopped = talk.stopped_status(from);
  if (!stopped || stopped->mode == rs::MotorMode::run) {
    throw VerbError(kExitError, motor_name(old_id) + " did not confirm it is stopped; not changed");
  }
  auto frame = rs::encode_set_can_id(talk.host(), from, to);
  if (!frame) throw VerbError(kExitError, std::string(frame.error().message()));
  send_or_throw(session.bus(), *frame);
  talk.receive_until(options.reply_ms, [](const rs::Message&) { return false; });
  const auto moved = talk.identify(to);
  if (moved.size() != 1 || moved.front().uid != present.front().uid) {
    throw VerbError(kExitError, "no answer at ID " + std::to_string(new_id) +
                                    " after the change: scan to see where the motor is");
  }
  print(common, {{"id", new_id}, {"old_id", old_id}, {"uid", hex(present.front().uid)}},
        "motor " + std::to_string(old_id) + " (uid " + hex(present.front().uid) +
            ") is now motor " + std::to_string(new_id) + "; `save --id " + std::to_string(new_id) +
            "` keeps it after a power cycle");
  return 0;
}

// ---- home-offsets -------------------------------------------------------------------------------

int run_home_offsets(const BusOptions& options, const CommonOptions& common) {
  const config::Config config = load_config_or_throw(common);
  std::vector<int> ids;
  for (const auto& motor : config.motors) ids.push_back(motor.id);
  BusOptions bus_options = options;
  if (bus_options.iface.empty()) bus_options.iface = config.can.interface;
  BusSession session(bus_options, common, ids);
  nlohmann::json offsets = nlohmann::json::array();
  std::string yaml = "# measured at the home pose: these lines replace `motors:` in " +
                     config_path(common) + "\nmotors:\n";
  for (const auto& motor : config.motors) {
    auto status = session.talk().stopped_status(static_cast<rs::MotorId>(motor.id));
    if (!status) throw VerbError(kExitError, motor_name(motor.id) + ": no answer");
    if (status->faults != 0) {
      throw VerbError(kExitError, motor_name(motor.id) + " reports faults " +
                                      fault_names(status->faults).dump() + ": clear them first");
    }
    char line[200];
    std::snprintf(line, sizeof line,
                  "  - {id: %d, model: %s, direction: %d, zero_offset: %.6f, kp: %g, kd: %g}\n",
                  motor.id, motor.model.c_str(), motor.direction, status->position, motor.kp,
                  motor.kd);
    yaml += line;
    offsets.push_back({{"id", motor.id}, {"zero_offset", status->position}});
  }
  if (common.json) {
    std::cout << nlohmann::json{{"motors", offsets}}.dump() << std::endl;
  } else {
    std::cout << yaml << std::flush;
  }
  return 0;
}

}  // namespace

void add_bringup_verbs(CLI::App& app, CommonOptions& common, const VerbSink& run) {
  const auto add_id = [](CLI::App* verb, int& id) {
    verb->add_option("--id", id, "motor CAN ID")->required()->check(CLI::Range(0, 127));
  };

  auto positions_options = std::make_shared<BusOptions>();
  auto ids = std::make_shared<std::vector<int>>();
  CLI::App* positions = app.add_subcommand(
      "positions", "each motor's position, mode, faults and temperature, nothing enabled");
  add_bus_options(positions, common, *positions_options);
  positions->add_option("--id", *ids, "motor CAN ID (repeatable; default: the config's motors)")
      ->check(CLI::Range(0, 127));
  positions->callback([&common, run, positions_options, ids] {
    run([&common, positions_options, ids] {
      return run_positions(*positions_options, common, *ids);
    });
  });

  auto version_options = std::make_shared<BusOptions>();
  auto version_id = std::make_shared<int>(-1);
  CLI::App* version = app.add_subcommand("version", "a motor's firmware version (stops it first)");
  add_bus_options(version, common, *version_options);
  add_id(version, *version_id);
  version->callback([&common, run, version_options, version_id] {
    run([&common, version_options, version_id] {
      return run_version(*version_options, common, *version_id);
    });
  });

  auto param_options = std::make_shared<BusOptions>();
  auto param_id = std::make_shared<int>(-1);
  auto param_name = std::make_shared<std::string>();
  auto param_value = std::make_shared<std::string>();
  CLI::App* param = app.add_subcommand("param", "read or write a motor's parameter");
  param->require_subcommand(1);
  CLI::App* get = param->add_subcommand("get", "read a parameter (NAME or 0xINDEX)");
  CLI::App* set = param->add_subcommand("set", "write a parameter to RAM (NAME or 0xINDEX)");
  for (CLI::App* verb : {get, set}) {
    add_bus_options(verb, common, *param_options);
    add_id(verb, *param_id);
    verb->add_option("param", *param_name, "name (e.g. canTimeout) or index (e.g. 0x7028)")
        ->required();
  }
  set->add_option("value", *param_value, "the value, in the parameter's type")->required();
  get->callback([&common, run, param_options, param_id, param_name] {
    run([&common, param_options, param_id, param_name] {
      return run_param_get(*param_options, common, *param_id, *param_name);
    });
  });
  set->callback([&common, run, param_options, param_id, param_name, param_value] {
    run([&common, param_options, param_id, param_name, param_value] {
      return run_param_set(*param_options, common, *param_id, *param_name, *param_value);
    });
  });

  auto save_options = std::make_shared<BusOptions>();
  auto save_id = std::make_shared<int>(-1);
  CLI::App* save = app.add_subcommand("save", "store a motor's parameters, zero and ID in flash");
  add_bus_options(save, common, *save_options);
  add_id(save, *save_id);
  save->callback([&common, run, save_options, save_id] {
    run([&common, save_options, save_id] { return run_save(*save_options, common, *save_id); });
  });

  auto zero_options = std::make_shared<BusOptions>();
  auto zero_id = std::make_shared<int>(-1);
  auto yes = std::make_shared<bool>(false);
  auto store = std::make_shared<bool>(false);
  auto model = std::make_shared<std::string>();
  CLI::App* zero = app.add_subcommand("zero", "set a motor's mechanical zero at its position");
  add_bus_options(zero, common, *zero_options);
  add_id(zero, *zero_id);
  zero->add_flag("--yes", *yes, "do not ask for confirmation");
  zero->add_flag("--save", *store, "store the zero in the motor's flash once it is verified");
  zero->add_option("--model", *model,
                   "model, for the scaling of the reply (default: the config's, else RS05)");
  zero->add_option("--timeout", zero_options->reply_ms, "milliseconds to wait for a reply")
      ->check(CLI::Range(1, 60000));
  zero->callback([&common, run, zero_options, zero_id, yes, store, model] {
    run([&common, zero_options, zero_id, yes, store, model] {
      return run_zero(*zero_options, common, *zero_id, *yes, *store, *model);
    });
  });

  auto set_id_options = std::make_shared<BusOptions>();
  auto old_id = std::make_shared<int>(-1);
  auto new_id = std::make_shared<int>(-1);
  CLI::App* set_id = app.add_subcommand(
      "set-id", "give a motor a new CAN ID (it must be stopped and alone at its ID)");
  add_bus_options(set_id, common, *set_id_options);
  add_id(set_id, *old_id);
  set_id->add_option("--new-id", *new_id, "the new CAN ID")->required()->check(CLI::Range(1, 127));
  set_id->callback([&common, run, set_id_options, old_id, new_id] {
    run([&common, set_id_options, old_id, new_id] {
      return run_set_id(*set_id_options, common, *old_id, *new_id);
    });
  });

  auto home_options = std::make_shared<BusOptions>();
  CLI::App* home = app.add_subcommand(
      "home-offsets", "with the wrist at home: the zero_offset lines for the config (YAML)");
  add_bus_options(home, common, *home_options, false);
  home->callback([&common, run, home_options] {
    run([&common, home_options] { return run_home_offsets(*home_options, common); });
  });
}

}  // namespace bytewrist::ctl
