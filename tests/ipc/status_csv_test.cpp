// CSV rows of status objects for record and circle --record.
#include <gtest/gtest.h>

#include <algorithm>

#include "bytewrist/ipc/status_csv.hpp"

namespace bytewrist::ipc {
namespace {

TEST(StatusCsv, NamesItsColumnsAsTheFlightRecorderDoes) {
  EXPECT_EQ(status_csv_header(),
            "t_s,state,rpy_cmd_roll,rpy_cmd_pitch,rpy_cmd_yaw,rpy_meas_roll,rpy_meas_pitch,"
            "rpy_meas_yaw,rpy_target_roll,rpy_target_pitch,rpy_target_yaw,theta_meas1,theta_meas2,"
            "theta_meas3,cycles,setpoint_stale,trajectory_lagging");
}

TEST(StatusCsv, WritesOneCellPerHeaderColumn) {
  const std::string row = status_csv_row(nlohmann::json::object(), 0.0);
  const auto commas = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(commas(row), commas(status_csv_header()));
}

TEST(StatusCsv, WritesTheValuesWithTimeRelativeToTheStart) {
  const nlohmann::json status = {{"t", 12.5},
                                 {"state", "enabled"},
                                 {"rpy_cmd", {0.68, 0.0, 0.0}},
                                 {"rpy_meas", {0.5, -0.25, 0.0}},
                                 {"rpy_target", {0.0, 0.0, 0.0}},
                                 {"theta_meas", {0.0, 0.0, 0.0}},
                                 {"loop", {{"cycles", 42}}},
                                 {"setpoint_stale", false}};
  const std::string row = status_csv_row(status, 10.0);
  EXPECT_EQ(row.rfind("2.5,enabled,0.68,0,0,0.5,-0.25,0,", 0), 0u) << row;
  EXPECT_NE(row.find(",42,0"), std::string::npos) << row;
}

TEST(StatusCsv, EndsWithTheTrajectoryLaggingFlagAfterTheEarlierColumns) {
  EXPECT_TRUE(status_csv_header().ends_with(",cycles,setpoint_stale,trajectory_lagging"))
      << status_csv_header();
}

TEST(StatusCsv, WritesTheTrajectoryLaggingFlagAndLeavesItEmptyWithoutATrajectory) {
  const auto status = [](const nlohmann::json& trajectory) {
    return nlohmann::json{{"t", 1.0},
                          {"state", "enabled"},
                          {"loop", {{"cycles", 7}}},
                          {"setpoint_stale", false},
                          {"trajectory", trajectory}};
  };
  const auto last_cells = [](const std::string& row) { return row.substr(row.rfind(",7,") + 1); };
  EXPECT_EQ(last_cells(status_csv_row(status({{"lagging", true}, {"points", 3}}), 0.0)), "7,0,1");
  EXPECT_EQ(last_cells(status_csv_row(status({{"lagging", false}, {"points", 3}}), 0.0)), "7,0,0");
  EXPECT_EQ(last_cells(status_csv_row(status(nullptr), 0.0)), "7,0,");
}

TEST(StatusCsv, LeavesNullValuesEmptyInsteadOfWritingNan) {
  const nlohmann::json status = {{"t", 1.0}, {"state", "ready"}, {"rpy_meas", {nullptr, 0, 0}}};
  const std::string row = status_csv_row(status, 0.0);
  EXPECT_EQ(row.find("nan"), std::string::npos);
  EXPECT_EQ(row.rfind("1,ready,,,,,0,0,", 0), 0u) << row;
}

}  // namespace
}  // namespace bytewrist::ipc
