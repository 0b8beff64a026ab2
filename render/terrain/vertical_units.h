// Vertical units by name, apart from the GDAL reader so the scene loader (and
// its fuzz target) can check dem.vertical_unit without GDAL.
#pragma once

#include <optional>
#include <string>

namespace penrelief::terrain {

// Metres per vertical unit for a unit name ("m", "ft", "US survey foot", ...); nullopt when
// unknown.
std::optional<double> MetresPerVerticalUnit(const std::string& unit);

}  // namespace penrelief::terrain
