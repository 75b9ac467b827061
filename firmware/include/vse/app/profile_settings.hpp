// What a vehicle profile sets besides its frame layout (the InputProtocol): the inputs' rate
// limits, the offset learning, the vehicle and the filter's tunables. They are referred to where
// they live: in a VehicleProfile loaded from a file (vse-firmware --profile), or in the constexpr
// tables vse-profile2cpp compiled from one (a bare-metal image). applyProfile puts them where
// the loop and the filter take them, the same way for both.
#pragma once

#include "vse/app/firmware_loop.hpp"
#include "vse/app/input_decoder.hpp"
#include "vse/app/sensor_offsets.hpp"
#include "vse/estimator/config.hpp"
#include "vse/estimator/tunable_options.hpp"
#include "vse/model/vehicle_params.hpp"

namespace vse::app {

struct ProfileSettings {
  const InputPlausibility& plausibility;
  const OffsetConfig& offsets;
  const model::VehicleParams& vehicle;
  const estimator::TunableOptions& tunables;  // over the filter's tunables
};

// What the profile sets of the loop's configuration, and of the filter's.
inline void applyProfile(const ProfileSettings& p, LoopConfig& loop) {
  loop.plausibility = p.plausibility;
  loop.offsets = p.offsets;
}
inline void applyProfile(const ProfileSettings& p, estimator::FilterConfig& filter) {
  filter.vehicle = p.vehicle;
  p.tunables.applyTo(filter);
}

}  // namespace vse::app
