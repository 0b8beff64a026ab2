#include "simulator/machine_config.h"

namespace penrelief::sim {

SimConfig ConfigFromMachine(const MachineProfile& m) {
  SimConfig c;
  c.stepsPerMm[0] = c.stepsPerMm[1] = m.stepsPerMm;
  c.stepsPerMm[2] = m.zStepsPerMm;
  c.maxRateMmMin[0] = c.maxRateMmMin[1] = m.travelFeedMmMin;
  c.maxRateMmMin[2] = m.zMaxRateMmMin;
  c.accelMmS2[0] = c.accelMmS2[1] = m.accelMmS2;
  c.accelMmS2[2] = m.zAccelMmS2;
  c.maxTravelMm[0] = m.areaWidthMm;
  c.maxTravelMm[1] = m.areaHeightMm;
  c.maxTravelMm[2] = m.zTravelMm;
  c.axisSign[0] = m.xSign;
  c.axisSign[1] = m.ySign;
  c.axisSign[2] = (m.zUpMm < 0 || m.zDownMm < 0) ? -1 : 1;
  c.junctionDeviationMm = m.junctionDeviationMm;
  c.homing = m.homing;
  c.softLimits = m.homing;  // GRBL takes $20=1 only with $22=1
  c.zPen = m.penKind == PenKind::ZAxis;
  c.zPenDownMm = ZPenDownThresholdMm(m);
  c.servoThresholdS = ServoThresholdS(m);
  c.penWidthMm = m.penWidthMm;
  c.baud = m.baud;
  c.rxBufferBytes = m.rxBufferBytes;
  c.canvasWidthMm = m.areaWidthMm;
  c.canvasHeightMm = m.areaHeightMm;
  c.originTop = m.origin == Corner::TopLeft || m.origin == Corner::TopRight;
  c.originRight = m.origin == Corner::BottomRight || m.origin == Corner::TopRight;
  return c;
}

}  // namespace penrelief::sim
