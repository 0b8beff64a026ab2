// Which pen draws which layer, and the order the pens draw in.
#include <algorithm>
#include <cctype>

#include "core/error.h"
#include "toolpath/toolpath.h"

namespace penrelief::toolpath {
namespace {

// The pen a layer label names: "2 blue" (the layer number and the pen, as
// penrelief's SVGs label a pen's layer) or "blue"; -1 when none.
int PenOfLabel(const machine::MachineProfile& m, const std::string& label) {
  if (int p = machine::FindPen(m, label); p >= 0) return p;
  size_t i = 0;
  while (i < label.size() && std::isdigit(static_cast<unsigned char>(label[i]))) ++i;
  if (i == 0 || i + 1 >= label.size() || label[i] != ' ') return -1;
  return machine::FindPen(m, label.substr(i + 1));
}

}  // namespace

std::vector<int> PensForLayers(const Drawing& d, const machine::MachineProfile& m,
                               const std::map<std::string, std::string>& layerPens) {
  for (const auto& [layer, pen] : layerPens)
    if (machine::FindPen(m, pen) < 0)
      ThrowUsage("layer '" + layer + "' is drawn with pen '" + pen + "', but " + m.path +
                 (m.namedPens ? " has the pens " + machine::PenNames(m)
                              : " has one [pen] and no [[pens]]") +
                 "; map it to one of them, or give --machine a profile with that pen");
  std::vector<int> out;
  for (const std::string& layer : d.layers) {
    auto it = layerPens.find(layer);
    int pen = it != layerPens.end() ? machine::FindPen(m, it->second) : PenOfLabel(m, layer);
    out.push_back(std::max(pen, 0));
  }
  return out;
}

}  // namespace penrelief::toolpath
