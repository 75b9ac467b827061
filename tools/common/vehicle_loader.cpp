#include "vehicle_loader.hpp"

#include "sensor_log.hpp"
#include "vse/model/vehicle_file.hpp"

namespace vse::tools {

bool loadVehicleFile(const std::string& path, model::VehicleParams& params, std::string& error) {
  std::string text;
  if (!readText(path, text, error)) return false;
  const model::VehicleFileResult r = model::parseVehicleFile(text, params);
  if (r.ok()) return true;
  error = path + (r.line > 0 ? ":" + std::to_string(r.line) : std::string()) + ": " +
          model::describe(r.error) + (r.key.empty() ? "" : " '" + std::string(r.key) + "'");
  return false;
}

}  // namespace vse::tools
