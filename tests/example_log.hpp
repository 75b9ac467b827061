// tests/data/example_sine.csv, the golden files' input, parsed (the test fails if it cannot be).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "sensor_log.hpp"

#ifndef VSE_TEST_DATA_DIR
#error "VSE_TEST_DATA_DIR must point at tests/data"
#endif

namespace vse::test {

inline tools::SensorLog exampleLog() {
  std::string text, error;
  EXPECT_TRUE(tools::readText(std::string(VSE_TEST_DATA_DIR) + "/example_sine.csv", text, error))
      << error;
  tools::SensorLog log;
  tools::ParseError perr;
  EXPECT_TRUE(tools::parseSensorLog(text, log, perr)) << perr.message;
  return log;
}

}  // namespace vse::test
