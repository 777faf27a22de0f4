#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bytewrist/robstride/params.hpp"
#include "bytewrist/robstride/protocol.hpp"
#include "robstride/frames.hpp"

namespace bytewrist::robstride {
namespace {

TEST(Params, FindsAParameterByIndexWithItsTypeAndAccess) {
  const auto p = find_param(0x7028);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->name, "canTimeout");
  EXPECT_EQ(p->type, ParamType::uint32);
  EXPECT_EQ(p->access, ParamAccess::read_write);
}

TEST(Params, FindsAParameterByName) {
  const auto p = find_param(std::string_view{"mechPos"});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->index, 0x7019);
  EXPECT_EQ(p->type, ParamType::float32);
  EXPECT_EQ(p->access, ParamAccess::read_only);
}

TEST(Params, NamedIndicesAreTheTableEntriesOfThatName) {
  EXPECT_EQ(find_param(std::string_view{"run_mode"})->index, param::run_mode);
  EXPECT_EQ(find_param(std::string_view{"canTimeout"})->index, param::canTimeout);
  EXPECT_EQ(find_param(std::string_view{"EPScan_time"})->index, param::EPScan_time);
  EXPECT_EQ(param::run_mode, 0x7005);
  EXPECT_EQ(param::canTimeout, 0x7028);
}

TEST(Params, ConvertsACanTimeoutToFiftyMicrosecondTicks) {
  EXPECT_EQ(can_timeout_ticks(1.0), 20000u);
  EXPECT_EQ(can_timeout_ticks(0.1), 2000u);
  EXPECT_EQ(can_timeout_ticks(1e-9), 1u);  // never 0, which would disable the watchdog
  EXPECT_NEAR(kMaxCanTimeoutSeconds, 214748.36475, 1e-6);
}

TEST(Params, GivesEachTypeOfTheSpecTable) {
  EXPECT_EQ(find_param(0x7005)->type, ParamType::uint8);    // run_mode
  EXPECT_EQ(find_param(0x7026)->type, ParamType::uint16);   // EPScan_time
  EXPECT_EQ(find_param(0x701D)->type, ParamType::int16);    // rotation
  EXPECT_EQ(find_param(0x701E)->type, ParamType::float32);  // loc_kp
}

TEST(Params, HoldsTheThirtyParametersOfTheSpecInIndexOrderWithUniqueNames) {
  const auto table = parameter_table();
  ASSERT_EQ(table.size(), 30u);
  for (std::size_t i = 1; i < table.size(); ++i) {
    EXPECT_LT(table[i - 1].index, table[i].index);
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(table[i].name, table[j].name);
  }
}

TEST(Params, ReportsAnUnknownIndexAndAnUnknownName) {
  EXPECT_EQ(find_param(0x7000).error().kind, ParamErrorKind::unknown_index);
  EXPECT_EQ(find_param(std::string_view{"loc_kq"}).error().kind, ParamErrorKind::unknown_name);
}

TEST(Params, EncodesValuesLittleEndianFromByteZero) {
  EXPECT_EQ(encode_param_value(ParamValue{30.0f}), (ParamBytes{0x00, 0x00, 0xF0, 0x41}));
  EXPECT_EQ(encode_param_value(ParamValue{std::uint32_t{20000}}),
            (ParamBytes{0x20, 0x4E, 0x00, 0x00}));
  EXPECT_EQ(encode_param_value(ParamValue{std::int16_t{-2}}), (ParamBytes{0xFE, 0xFF, 0, 0}));
  EXPECT_EQ(encode_param_value(ParamValue{std::uint8_t{5}}), (ParamBytes{5, 0, 0, 0}));
}

TEST(Params, DecodesEachTypeFromItsWireBytes) {
  EXPECT_EQ(std::get<float>(decode_param_value(ParamType::float32, {0, 0, 0xF0, 0x41})), 30.0f);
  EXPECT_EQ(std::get<std::int16_t>(decode_param_value(ParamType::int16, {0xFE, 0xFF, 0, 0})), -2);
  EXPECT_EQ(std::get<std::uint16_t>(decode_param_value(ParamType::uint16, {1, 2, 3, 4})), 0x0201);
  EXPECT_EQ(std::get<std::uint8_t>(decode_param_value(ParamType::uint8, {7, 9, 9, 9})), 7);
}

TEST(Params, EncodesAWriteOfCanTimeout) {
  const auto frame = encode_write_param(0xFD, 0x01, 0x7028, ParamValue{std::uint32_t{2000}});
  ASSERT_TRUE(frame.has_value());
  EXPECT_EQ(*frame, test::frame("1200FD01#28700000D0070000"));
}

TEST(Params, RefusesToWriteAValueOfTheWrongType) {
  const auto frame = encode_write_param(0xFD, 0x01, 0x7005, ParamValue{1.0f});
  ASSERT_FALSE(frame.has_value());
  EXPECT_EQ(frame.error().kind, EncodeErrorKind::invalid_parameter);
  EXPECT_EQ(check_param_write(*find_param(0x7005), ParamValue{1.0f}).error().kind,
            ParamErrorKind::type_mismatch);
}

TEST(Params, RefusesToWriteANaNIntoAFloatParameter) {
  const ParamValue nan{std::numeric_limits<float>::quiet_NaN()};
  EXPECT_FALSE(encode_write_param(0xFD, 0x01, 0x7016, nan).has_value());
  EXPECT_EQ(check_param_write(*find_param(0x7016), nan).error().kind, ParamErrorKind::not_finite);
}

TEST(Params, RefusesToWriteAReadOnlyParameter) {
  EXPECT_EQ(check_param_write(*find_param(0x701C), ParamValue{24.0f}).error().kind,
            ParamErrorKind::read_only);
}

TEST(Params, RefusesToWriteAnIndexOutsideTheTable) {
  EXPECT_FALSE(encode_write_param(0xFD, 0x01, 0x7FFF, ParamValue{1.0f}).has_value());
}

TEST(Params, DecodesAWriteOfAnUnknownIndexWithItsRawBytesButNoValue) {
  const auto decoded = decode(test::frame("1200FD01#FF7F000001020304"), test::rs03());
  ASSERT_TRUE(decoded.has_value());
  const auto& write = std::get<WriteParam>(*decoded);
  EXPECT_EQ(write.index, 0x7FFF);
  EXPECT_EQ(write.raw, (ParamBytes{1, 2, 3, 4}));
  EXPECT_FALSE(write.value.has_value());
}

}  // namespace
}  // namespace bytewrist::robstride
