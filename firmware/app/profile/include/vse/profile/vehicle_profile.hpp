// A vehicle profile: one text file that says, for one car, which signals of its own DBC feed the
// estimator, how each converts to SI and to ISO 8855 signs, how each message is protected and how
// often it comes, the vehicle's parameters, the sensor-offset learning and the filter's tunables.
// The firmware starts with one (vse-firmware --profile FILE); vse's own DBC is the default profile
// (firmware/profiles/vse.profile describes it). Format: docs/vehicle-profile.md.
//
// Start-up code: it reads files and allocates; what it builds (an InputProtocol over MessageDef
// tables, VehicleParams, OffsetConfig, tunables) is what the heap-free loop runs on.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "vse/app/input_decoder.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/app/profile_settings.hpp"
#include "vse/app/sensor_offsets.hpp"
#include "vse/can/signal.hpp"
#include "vse/estimator/tunable_options.hpp"
#include "vse/model/vehicle_params.hpp"
#include "vse/profile/dbc_file.hpp"

namespace vse::profile {

class VehicleProfile {
 public:
  VehicleProfile() = default;
  // The protocol points into this object: it stays where it was loaded.
  VehicleProfile(const VehicleProfile&) = delete;
  VehicleProfile& operator=(const VehicleProfile&) = delete;

  std::string path;      // the profile file
  std::string name;      // its `name = ...`
  std::string dbc_path;  // resolved against the profile's directory
  DbcFile dbc;
  model::VehicleParams vehicle;
  app::OffsetConfig offsets;
  // [filter]: the tunables this car's sensors and tires call for, applied over the default
  // tunables; the command line's options override them.
  estimator::TunableOptions tunables;
  app::InputProtocol protocol{};
  // The inputs' maximum rates (a quantity section's `max_rate`, in its unit per second), SI.
  app::InputPlausibility plausibility{};

  // What protocol.messages[i].message points at: the DBC's message with the profile's
  // protection and cycle time, and its signal table.
  can::MessageDef message_defs[app::kMaxInputMessages] = {};
  std::vector<can::SignalDef> signal_defs[app::kMaxInputMessages];

  app::ProfileSettings settings() const { return {plausibility, offsets, vehicle, tunables}; }
};

// Parses profile text; `path` names the file in messages and anchors the DBC's relative path.
// On failure returns false with "PATH:LINE: what" in `error` (LINE of the offending line, or of
// the section a missing key belongs to).
bool parseProfile(std::string_view text, const std::string& path, VehicleProfile& out,
                  std::string& error);

bool loadProfile(const std::string& path, VehicleProfile& out, std::string& error);

}  // namespace vse::profile
