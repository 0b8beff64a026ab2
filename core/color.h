// Pen colours as CSS writes them (CSS Color Module Level 4): the 148 named
// colours, #rgb, #rrggbb and rgb(r, g, b) with numbers 0-255 or percentages.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace penrelief {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

// The colour a CSS colour string names (case-insensitive, blanks around it
// ignored); nothing when it does not parse.
std::optional<Rgb> ParseCssColor(std::string_view text);

// "#rrggbb", lower case.
std::string HexColor(Rgb c);

// Relative luminance (WCAG, sRGB decoded to linear light): 0 black, 1 white.
double Luminance(Rgb c);

}  // namespace penrelief
