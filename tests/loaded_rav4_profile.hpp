// The RAV4's profile as vse-firmware --profile loads it, read once per test program: the tests
// that run the car's log set their decoders and loops up from it.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "vse/profile/vehicle_profile.hpp"

namespace vse::test {

inline const profile::VehicleProfile& loadedRav4() {
  static profile::VehicleProfile profile;
  static const bool loaded = [] {
    std::string error;
    const bool ok = profile::loadProfile(
        std::string(VSE_SOURCE_DIR) + "/firmware/profiles/toyota-rav4/rav4.profile", profile,
        error);
    EXPECT_TRUE(ok) << error;
    return ok;
  }();
  EXPECT_TRUE(loaded);
  return profile;
}

}  // namespace vse::test
