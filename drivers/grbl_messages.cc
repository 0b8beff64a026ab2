#include "drivers/grbl_messages.h"

namespace penrelief::drivers {

std::string GrblErrorMeaning(int code) {
  switch (code) {
    case 1:
      return "G-code words consist of a letter and a value; letter was not found";
    case 2:
      return "numeric value format is not valid or missing an expected value";
    case 3:
      return "Grbl '$' system command was not recognized or supported";
    case 4:
      return "negative value received for an expected positive value";
    case 5:
      return "homing cycle is not enabled via settings";
    case 6:
      return "minimum step pulse time must be greater than 3 usec";
    case 7:
      return "EEPROM read failed; reset and restored to default values";
    case 8:
      return "Grbl '$' command cannot be used unless Grbl is IDLE";
    case 9:
      return "G-code locked out during alarm or jog state";
    case 10:
      return "soft limits cannot be enabled without homing also enabled";
    case 11:
      return "max characters per line exceeded; line was not processed and executed";
    case 12:
      return "Grbl '$' setting value exceeds the maximum step rate supported";
    case 13:
      return "safety door detected as opened and door state initiated";
    case 14:
      return "build info or startup line exceeded EEPROM line length limit";
    case 15:
      return "jog target exceeds machine travel; command ignored";
    case 16:
      return "jog command with no '=' or contains prohibited g-code";
    case 17:
      return "laser mode requires PWM output";
    case 20:
      return "unsupported or invalid g-code command found in block";
    case 21:
      return "more than one g-code command from same modal group found in block";
    case 22:
      return "feed rate has not yet been set or is undefined";
    case 23:
      return "g-code command in block requires an integer value";
    case 24:
      return "two g-code commands that both require the use of the XYZ axis words were "
             "detected in the block";
    case 25:
      return "a g-code word was repeated in the block";
    case 26:
      return "a g-code command implicitly or explicitly requires XYZ axis words in the "
             "block, but none were detected";
    case 27:
      return "N line number value is not within the valid range of 1 - 9,999,999";
    case 28:
      return "a g-code command was sent, but is missing some required P or L value words";
    case 29:
      return "Grbl supports six work coordinate systems G54-G59; G59.1, G59.2 and G59.3 "
             "are not supported";
    case 30:
      return "the G53 g-code command requires either a G0 seek or G1 feed motion mode to "
             "be active";
    case 31:
      return "there are unused axis words in the block and G80 motion mode cancel is active";
    case 32:
      return "a G2 or G3 arc was commanded but there are no XYZ axis words in the selected "
             "plane to trace the arc";
    case 33:
      return "the motion command has an invalid target";
    case 34:
      return "a G2 or G3 arc, traced with the radius definition, had a mathematical error "
             "when computing the arc geometry";
    case 35:
      return "a G2 or G3 arc, traced with the offset definition, is missing the IJK offset "
             "word in the selected plane";
    case 36:
      return "there are unused, leftover g-code words that aren't used by any command in "
             "the block";
    case 37:
      return "the G43.1 dynamic tool length offset command cannot apply an offset to an "
             "axis other than its configured axis";
    case 38:
      return "tool number greater than max supported value";
    default:
      return "unknown error code";
  }
}

std::string GrblAlarmMeaning(int code) {
  switch (code) {
    case 1:
      return "hard limit triggered; machine position is likely lost, re-homing is "
             "highly recommended";
    case 2:
      return "g-code motion target exceeds machine travel; machine position safely "
             "retained, alarm may be unlocked";
    case 3:
      return "reset while in motion; Grbl cannot guarantee position, re-homing is "
             "highly recommended";
    case 4:
      return "probe fail: the probe is not in the expected initial state";
    case 5:
      return "probe fail: the probe did not contact the workpiece within the programmed "
             "travel";
    case 6:
      return "homing fail: reset during active homing cycle";
    case 7:
      return "homing fail: safety door was opened during active homing cycle";
    case 8:
      return "homing fail: cycle failed to clear limit switch when pulling off";
    case 9:
      return "homing fail: could not find limit switch within search distance";
    default:
      return "unknown alarm code";
  }
}

}  // namespace penrelief::drivers
