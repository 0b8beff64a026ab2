// Machine settings: GRBL's $-settings that a pen plotter uses, plus the pen
// rule. Plain data; the firmware keeps one copy and stores it through the HAL.
#pragma once

#include <cstdint>

#include "firmware_host/status.h"

namespace penrelief::fw {

struct Settings {
  double stepsPerMm[3] = {80, 80, 400};         // $100-$102
  double maxRateMmMin[3] = {9000, 9000, 1000};  // $110-$112
  double accelMmS2[3] = {1000, 1000, 500};      // $120-$122 (GRBL stores mm/s^2)
  double maxTravelMm[3] = {210, 297, 10};       // $130-$132
  double junctionDeviationMm = 0.01;            // $11
  double arcToleranceMm = 0.002;                // $12
  int stepIdleDelayMs =
      25;                   // $1: GRBL holds everything this long after each full stop (255: never)
  int statusMask = 1;       // $10: 1 MPos, 2 adds Bf (buffer state)
  bool softLimits = false;  // $20
  bool homing = false;      // $22
  double homingSeekMmMin = 500;  // $25
  // -1: the axis works in [-$130, 0], GRBL's frame; +1: in [0, $130], GRBL's frame for an axis
  // homing to its low end ($23 bit set) with HOMING_FORCE_SET_ORIGIN.
  int axisSign[3] = {1, 1, 1};
  // Pen: a servo pen is down while the spindle is on (M3/M4) with S > servoThresholdS;
  // a Z pen is down while machine z <= zPenDownMm (M3/M5 then do nothing to it).
  bool zPen = false;
  double zPenDownMm = 0.0;
  double servoThresholdS = 0.0;
  int plannerBlocks = 16;  // ring size; as in GRBL one slot stays empty (Bf shows 15)
};

// A setting's value as GRBL checks it before storing it (settings.c
// settings_store_global_setting): finite, not negative, 8-bit settings within
// 255, a number GRBL has. kOk or the error:N GRBL answers; $20=1 without
// homing is the one check that needs the machine (the firmware makes it).
Status CheckSetting(int id, double value);
// $x=value as system_execute_line reads it (`line` cleaned, starting at '$'),
// then CheckSetting: kOk with *id and *value, or GRBL's error.
Status CheckSettingLine(const char* line, int length, int* id, double* value);

}  // namespace penrelief::fw
