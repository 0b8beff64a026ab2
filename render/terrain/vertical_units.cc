#include "render/terrain/vertical_units.h"

#include <cctype>

namespace penrelief::terrain {

std::optional<double> MetresPerVerticalUnit(const std::string& unit) {
  std::string u;
  for (char c : unit)
    if (c != '.')
      u += c == '_' || c == '-' ? ' '
                                : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  while (!u.empty() && u.back() == ' ') u.pop_back();
  while (!u.empty() && u.front() == ' ') u.erase(u.begin());
  if (u.empty() || u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters")
    return 1.0;
  if (u == "ft" || u == "foot" || u == "feet" || u == "international foot" ||
      u == "international feet" || u == "intl ft")
    return 0.3048;
  if (u == "us survey foot" || u == "us survey feet" || u == "ftus" || u == "us ft" ||
      u == "foot us" || u == "feet us" || u == "survey foot" || u == "survey feet" ||
      u == "us foot" || u == "us feet" || u == "ft us" || u == "usfeet" || u == "usfoot")
    return 1200.0 / 3937.0;
  if (u == "cm" || u == "centimetre" || u == "centimeter" || u == "centimetres" ||
      u == "centimeters")
    return 0.01;
  if (u == "dm" || u == "decimetre" || u == "decimeter") return 0.1;
  if (u == "mm" || u == "millimetre" || u == "millimeter" || u == "millimetres" ||
      u == "millimeters")
    return 0.001;
  if (u == "km" || u == "kilometre" || u == "kilometer") return 1000.0;
  return std::nullopt;
}

}  // namespace penrelief::terrain
