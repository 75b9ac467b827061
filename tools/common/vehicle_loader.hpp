// Reads a vehicle file (model/vehicle_file.hpp format) and turns a parse error into a message
// that names the file and the line.
#pragma once

#include <string>

#include "vse/model/vehicle_params.hpp"

namespace vse::tools {

bool loadVehicleFile(const std::string& path, model::VehicleParams& params, std::string& error);

}  // namespace vse::tools
