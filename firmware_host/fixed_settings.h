// GRBL settings a pen plotter does not model: printed by $$ with GRBL's
// defaults, accepted by $N=value and otherwise ignored (the firmware's
// system commands and its settings report share this one table).
#pragma once

namespace penrelief::fw {

struct FixedSetting {
  int id;
  double value;
  bool integer;
};

inline constexpr FixedSetting kFixedSettings[] = {
    {0, 10, true},  {2, 0, true},      {3, 0, true},   {4, 0, true},    {5, 0, true},
    {6, 0, true},   {13, 0, true},     {21, 0, true},  {24, 25, false}, {26, 250, true},
    {27, 1, false}, {30, 1000, false}, {31, 0, false}, {32, 0, true},
};
inline constexpr int kFixedSettingCount = sizeof kFixedSettings / sizeof kFixedSettings[0];
// GRBL keeps setting numbers and integer settings in 8 bits; larger values are
// refused (error:3) before any conversion.
inline constexpr double kMaxIntegerSetting = 255;

}  // namespace penrelief::fw
