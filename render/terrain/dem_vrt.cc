// A VRT mosaic whose tiles are not all there: GDAL fails every read that
// touches a missing one, so the mosaic is reopened from its own XML without
// those sources (their area becomes nodata) and each missing file is named.
#include <cmath>
#include <limits>

#include <cpl_conv.h>
#include <cpl_minixml.h>
#include <cpl_vsi.h>

#include "core/error.h"
#include "render/terrain/dem_impl.h"

namespace penrelief::terrain {
namespace {

struct XmlTree {
  CPLXMLNode* root;
  ~XmlTree() { CPLDestroyXMLNode(root); }
};

// A nodata value for a band that declares none, so the missing tiles read as voids.
std::string NoDataFor(const char* dataType) {
  switch (GDALGetDataTypeByName(dataType ? dataType : "")) {
    case GDT_Byte:
      return "0";
    case GDT_UInt16:
      return "65535";
    case GDT_Int16:
      return "-32768";
    case GDT_UInt32:
      return "4294967295";
    case GDT_Int32:
      return "-2147483648";
    default:
      return "nan";
  }
}

// Walks `parent`'s children: a source whose file is missing is removed (its
// resolved path appended to `missing`), the others are given absolute paths,
// so the XML can be opened from memory. Counts the sources seen.
void DropMissingSources(CPLXMLNode* parent, const std::string& dir,
                        std::vector<std::string>& missing, int& sources) {
  CPLXMLNode* child = parent->psChild;
  while (child) {
    CPLXMLNode* next = child->psNext;
    if (child->eType != CXT_Element) {
      child = next;
      continue;
    }
    CPLXMLNode* file = CPLGetXMLNode(child, "SourceFilename");
    const char* name = file ? CPLGetXMLValue(file, nullptr, nullptr) : nullptr;
    if (!name || name[0] == '<') {
      DropMissingSources(child, dir, missing, sources);
      child = next;
      continue;
    }
    ++sources;
    const bool relative = CPLTestBool(CPLGetXMLValue(file, "relativeToVRT", "0"));
    const std::string resolved = relative ? CPLFormFilename(dir.c_str(), name, nullptr) : name;
    VSIStatBufL st;
    if (VSIStatL(resolved.c_str(), &st) != 0) {
      missing.push_back(resolved);
      CPLRemoveXMLChild(parent, child);
      CPLDestroyXMLNode(child);
    } else {
      CPLSetXMLValue(child, "SourceFilename", resolved.c_str());
      CPLSetXMLValue(child, "SourceFilename.#relativeToVRT", "0");
    }
    child = next;
  }
}

// Gives every band without a nodata value one.
void DeclareNoData(CPLXMLNode* root) {
  for (CPLXMLNode* band = root->psChild; band; band = band->psNext) {
    if (band->eType != CXT_Element || !EQUAL(band->pszValue, "VRTRasterBand")) continue;
    if (!CPLGetXMLNode(band, "NoDataValue"))
      CPLSetXMLValue(band, "NoDataValue", NoDataFor(CPLGetXMLValue(band, "dataType", "")).c_str());
  }
}

}  // namespace

GDALDataset* MendVrt(GDALDataset* ds, const std::string& path, std::vector<std::string>& warnings,
                     std::vector<std::string>& missing) {
  char** md = ds->GetMetadata("xml:VRT");
  if (!md || !md[0]) return ds;
  XmlTree xml{CPLParseXMLString(md[0])};
  CPLXMLNode* root = xml.root ? CPLGetXMLNode(xml.root, "=VRTDataset") : nullptr;
  if (!root) return ds;
  int sources = 0;
  DropMissingSources(root, CPLGetPath(path.c_str()), missing, sources);
  if (missing.empty()) return ds;
  if (static_cast<int>(missing.size()) == sources)
    ThrowData(path + ": none of its " + std::to_string(sources) + " tiles is there (" +
              missing.front() + (sources > 1 ? ", ..." : "") + ")");
  DeclareNoData(root);
  char* text = CPLSerializeXMLTree(root);
  std::string mended = text ? text : "";
  CPLFree(text);
  GdalErrorScope errors;
  GDALDataset* fixed = GDALDataset::FromHandle(
      GDALOpenEx(mended.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!fixed)
    ThrowData(path + ": cannot reopen the mosaic without its missing tiles (" + errors.Message() +
              ")");
  GDALClose(GDALDataset::ToHandle(ds));
  std::string names;
  for (size_t k = 0; k < missing.size() && k < 3; ++k) names += (k ? ", " : "") + missing[k];
  if (missing.size() > 3) names += ", ...";
  warnings.push_back(path + ": " + std::to_string(missing.size()) + " of its " +
                     std::to_string(sources) + (missing.size() == 1 ? " tiles is" : " tiles are") +
                     " missing (" + names + "); drawn without " +
                     (missing.size() == 1 ? "it" : "them"));
  return fixed;
}

}  // namespace penrelief::terrain
