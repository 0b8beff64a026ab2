// Status and alarm codes of the wire protocol. The numbers are GRBL 1.1's
// (grbl/report.h), so a sender's error table applies unchanged.
#pragma once

#include <cstdint>

namespace penrelief::fw {

enum class Status : uint8_t {
  kOk = 0,
  kExpectedCommandLetter = 1,
  kBadNumberFormat = 2,
  kInvalidStatement = 3,
  kNegativeValue = 4,
  kSettingDisabled = 5,
  kSettingStepPulseMin = 6,
  kSettingReadFail = 7,
  kIdleError = 8,
  kSystemGcLock = 9,
  kSoftLimitError = 10,
  kOverflow = 11,  // line longer than kLineBufferSize
  kMaxStepRateExceeded = 12,
  kCheckDoor = 13,
  kLineLengthExceeded = 14,
  kTravelExceeded = 15,
  kInvalidJogCommand = 16,
  kSettingDisabledLaser = 17,
  kGcodeUnsupportedCommand = 20,
  kGcodeModalGroupViolation = 21,
  kGcodeUndefinedFeedRate = 22,
  kGcodeCommandValueNotInteger = 23,
  kGcodeAxisCommandConflict = 24,
  kGcodeWordRepeated = 25,
  kGcodeNoAxisWords = 26,
  kGcodeInvalidLineNumber = 27,
  kGcodeValueWordMissing = 28,
  kGcodeUnsupportedCoordSys = 29,
  kGcodeG53InvalidMotionMode = 30,
  kGcodeAxisWordsExist = 31,
  kGcodeNoAxisWordsInPlane = 32,
  kGcodeInvalidTarget = 33,
  kGcodeArcRadiusError = 34,
  kGcodeNoOffsetsInPlane = 35,
  kGcodeUnusedWords = 36,
  kGcodeG43DynamicAxisError = 37,
  kGcodeMaxValueExceeded = 38,
};

enum class Alarm : uint8_t {
  kNone = 0,
  kHardLimit = 1,
  kSoftLimit = 2,
  kAbortCycle = 3,
  kHomingFailReset = 6,
  kHomingFailApproach = 9,
};

}  // namespace penrelief::fw
