#include "machine/estimate.h"

#include "core/error.h"

namespace penrelief::machine {

fw::Settings FirmwareSettings(const MachineProfile& m) {
  fw::Settings s;
  s.stepsPerMm[0] = s.stepsPerMm[1] = m.stepsPerMm;
  s.stepsPerMm[2] = m.zStepsPerMm;
  s.maxRateMmMin[0] = s.maxRateMmMin[1] = m.travelFeedMmMin;
  s.maxRateMmMin[2] = m.zMaxRateMmMin;
  s.accelMmS2[0] = s.accelMmS2[1] = m.accelMmS2;
  s.accelMmS2[2] = m.zAccelMmS2;
  s.maxTravelMm[0] = m.areaWidthMm;
  s.maxTravelMm[1] = m.areaHeightMm;
  s.maxTravelMm[2] = m.zTravelMm;
  s.axisSign[0] = m.xSign;
  s.axisSign[1] = m.ySign;
  s.axisSign[2] = (m.zUpMm < 0 || m.zDownMm < 0) ? -1 : 1;
  s.junctionDeviationMm = m.junctionDeviationMm;
  s.plannerBlocks = m.plannerBlocks + 1;  // the ring, one slot of which stays free
  s.homing = m.homing;
  s.softLimits = m.homing;  // GRBL takes $20=1 only with $22=1
  s.zPen = m.penKind == PenKind::ZAxis;
  s.zPenDownMm = ZPenDownThresholdMm(m);
  s.servoThresholdS = ServoThresholdS(m);
  return s;
}

fw::EstimateResult EstimateJob(const std::string& gcode, const MachineProfile& m, double* lineDone,
                               size_t lineCapacity) {
  return fw::EstimateProgram(FirmwareSettings(m), gcode.data(), gcode.size(), lineDone,
                             lineCapacity, m.penChangeSeconds);
}

double EstimatePlotSeconds(const std::string& gcode, const MachineProfile& m, double* lineDone,
                           size_t lineCapacity) {
  fw::EstimateResult r = EstimateJob(gcode, m, lineDone, lineCapacity);
  if (r.stalled)
    ThrowData("the firmware model stalled at line " + std::to_string(r.errorLine) +
              " of the generated G-code");
  if (r.errorCode != 0)
    ThrowData("the firmware model refused line " + std::to_string(r.errorLine) +
              " of the generated G-code (error:" + std::to_string(r.errorCode) + ")");
  return r.seconds;
}

}  // namespace penrelief::machine
