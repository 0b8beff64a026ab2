// The hardware abstraction the firmware core runs on (after grblHAL's hal.h):
// the only way the core reaches the machine. A microcontroller port fills it
// with registers; simulator/ fills it with virtual hardware. Each entry says
// the context the core calls it from.
#pragma once

#include <cstddef>

namespace penrelief::fw {

struct Settings;

class Hal {
 public:
  static constexpr int kVersion = 1;  // the core refuses a HAL of another version

  virtual ~Hal() = default;
  virtual int Version() const { return kVersion; }

  // Main loop and step timer: seconds since power-up, monotonic.
  virtual double NowSeconds() = 0;
  // Step timer: the axes (machine mm) after an integration step and at every
  // block end; a real port turns the change into step pulses.
  virtual void AxesMoved(const double mm[3]) = 0;
  // Main loop, with motion stopped: the pen actuator (servo) goes down or up.
  // The core does not wait for its travel (GRBL does not): the job's own G4 does.
  virtual void SetPen(bool down, double spindleS) = 0;
  // Main loop: bytes to the host; must not block (the port buffers them).
  virtual void SerialWrite(const char* data, size_t n) = 0;
  // Main loop, at init: reads stored settings; false leaves the defaults.
  virtual bool LoadSettings(Settings* settings) = 0;
  // Main loop, after a $N=value: stores the settings (EEPROM on a real board).
  virtual void StoreSettings(const Settings& settings) = 0;
  // Host bytes enter through Firmware::OnRxByte, called from the receive
  // interrupt (or the simulator's wire), never from the main loop.
};

}  // namespace penrelief::fw
