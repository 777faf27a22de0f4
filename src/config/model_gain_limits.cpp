#include "config/model_gain_limits.hpp"

namespace bytewrist::config_detail {

const ModelGainLimits* find_model(const std::string& name) {
  static const ModelGainLimits kModels[] = {
      {"RS00", 12.57, 500.0, 5.0},    {"RS01", 12.57, 500.0, 5.0},    {"RS02", 12.57, 500.0, 5.0},
      {"RS03", 12.57, 5000.0, 100.0}, {"RS04", 12.57, 5000.0, 100.0}, {"RS05", 12.57, 500.0, 5.0},
      {"RS06", 12.57, 5000.0, 100.0}, {"EL05", 12.57, 500.0, 5.0},
  };
  for (const ModelGainLimits& model : kModels) {
    if (name == model.name) return &model;
  }
  return nullptr;
}

}  // namespace bytewrist::config_detail
