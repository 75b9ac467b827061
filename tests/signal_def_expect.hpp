// Field-by-field comparison of two signal definitions, for the tests that hold one table to
// another (a DBC read at start-up against the build-time generator's, a compiled profile
// against the loaded one).
#pragma once

#include <gtest/gtest.h>

#include "vse/can/signal.hpp"

namespace vse::test {

inline void expectSameSignal(const can::SignalDef& a, const can::SignalDef& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.start_bit, b.start_bit) << a.name;
  EXPECT_EQ(a.length, b.length) << a.name;
  EXPECT_EQ(a.order, b.order) << a.name;
  EXPECT_EQ(a.is_signed, b.is_signed) << a.name;
  EXPECT_EQ(a.factor, b.factor) << a.name;
  EXPECT_EQ(a.offset, b.offset) << a.name;
  EXPECT_EQ(a.minimum, b.minimum) << a.name;
  EXPECT_EQ(a.maximum, b.maximum) << a.name;
  EXPECT_EQ(a.mux, b.mux) << a.name;
  EXPECT_EQ(a.has_invalid, b.has_invalid) << a.name;
  EXPECT_EQ(a.invalid_raw, b.invalid_raw) << a.name;
  EXPECT_EQ(a.unit, b.unit) << a.name;
}

}  // namespace vse::test
