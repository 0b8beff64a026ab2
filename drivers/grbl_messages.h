// GRBL 1.1's meanings of its error:N and ALARM:N codes (grbl/doc/csv).
#pragma once

#include <string>

namespace penrelief::drivers {

// The message GRBL 1.1 documents for error:N, or "unknown error code" when none.
std::string GrblErrorMeaning(int code);
// The message GRBL 1.1 documents for ALARM:N, or "unknown alarm code".
std::string GrblAlarmMeaning(int code);

}  // namespace penrelief::drivers
