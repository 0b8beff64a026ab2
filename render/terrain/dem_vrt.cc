// VRT mosaics. One whose tiles are not all there: GDAL fails every read that
// touches a missing one, so the mosaic is reopened from its own XML without
// those sources (their area becomes nodata) and each missing file is named.
// One that only places whole tiles is read from its tiles directly (Mosaic).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include <cpl_conv.h>
#include <cpl_minixml.h>
#include <cpl_vsi.h>

#include "core/error.h"
#include "core/parallel.h"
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

// Where a source's file is: its name, or with relativeToVRT its name against
// the VRT's folder (an absolute name stays as it is, as GDAL reads it).
std::string SourcePath(const CPLXMLNode* file, const char* name, const std::string& dir) {
  const bool relative = CPLTestBool(CPLGetXMLValue(file, "relativeToVRT", "0"));
  return relative ? CPLProjectRelativeFilename(dir.c_str(), name) : name;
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
    const std::string resolved = SourcePath(file, name, dir);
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

namespace {

// Largest mosaic read tile by tile: each tile stays open once read, beside
// GDAL's own pool of up to 100 files, well within the usual 1024 descriptors.
constexpr size_t kMaxMosaicTiles = 256;

// An attribute or value that is a whole number, else nullopt.
std::optional<int> WholeNumber(const CPLXMLNode* node, const char* key) {
  const char* text = CPLGetXMLValue(node, key, nullptr);
  if (!text || !*text) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*end != '\0' || v != std::floor(v) || std::abs(v) > 1e9) return std::nullopt;
  return static_cast<int>(v);
}

// The one raster band of the mosaic's XML that GDAL reads as band 1.
const CPLXMLNode* FirstBand(const CPLXMLNode* root) {
  for (const CPLXMLNode* n = root->psChild; n; n = n->psNext)
    if (n->eType == CXT_Element && EQUAL(n->pszValue, "VRTRasterBand")) return n;
  return nullptr;
}

// Children of a source that change no value: where the file is, and GDAL's notes on it.
bool PlainSourceChild(const CPLXMLNode* n) {
  for (const char* ok :
       {"SourceFilename", "SourceBand", "SourceProperties", "SrcRect", "DstRect", "NODATA"})
    if (EQUAL(n->pszValue, ok)) return true;
  return false;
}

// Children of a band beside its sources that Mosaic::ReadRows need not know:
// the band's nodata, scale and offset are applied by the reader's caller.
bool PlainBandChild(const CPLXMLNode* n) {
  for (const char* ok : {"NoDataValue", "ColorInterp", "Description", "UnitType", "Offset", "Scale",
                         "Metadata", "CategoryNames", "Histograms"})
    if (EQUAL(n->pszValue, ok)) return true;
  return false;
}

}  // namespace

std::unique_ptr<Mosaic> Mosaic::Of(GDALDataset* ds, const std::string& path) {
  char** md = ds->GetMetadata("xml:VRT");
  if (!md || !md[0]) return nullptr;
  XmlTree xml{CPLParseXMLString(md[0])};
  const CPLXMLNode* root = xml.root ? CPLGetXMLNode(xml.root, "=VRTDataset") : nullptr;
  if (!root || CPLGetXMLValue(root, "subClass", nullptr)) return nullptr;
  const CPLXMLNode* band = FirstBand(root);
  if (!band || CPLGetXMLValue(band, "subClass", nullptr) || ds->GetRasterCount() < 1)
    return nullptr;
  auto mosaic = std::make_unique<Mosaic>();
  mosaic->vrtBand_ = ds->GetRasterBand(1);
  mosaic->type_ = mosaic->vrtBand_->GetRasterDataType();
  int hasNoData = 0;
  const double noData = mosaic->vrtBand_->GetNoDataValue(&hasNoData);
  mosaic->fill_ = hasNoData ? noData : 0.0;
  const std::string dir = CPLGetPath(path.c_str());
  const int width = ds->GetRasterXSize(), height = ds->GetRasterYSize();
  for (const CPLXMLNode* n = band->psChild; n; n = n->psNext) {
    if (n->eType != CXT_Element || PlainBandChild(n)) continue;
    const bool complex = EQUAL(n->pszValue, "ComplexSource");
    if (!complex && !EQUAL(n->pszValue, "SimpleSource")) return nullptr;
    for (const CPLXMLNode* c = n->psChild; c; c = c->psNext)
      if (c->eType == CXT_Element && !PlainSourceChild(c)) return nullptr;
    const CPLXMLNode* file = CPLGetXMLNode(n, "SourceFilename");
    const char* name = file ? CPLGetXMLValue(file, nullptr, nullptr) : nullptr;
    const std::optional<int> sband = WholeNumber(n, "SourceBand");
    const CPLXMLNode* src = CPLGetXMLNode(n, "SrcRect");
    const CPLXMLNode* dst = CPLGetXMLNode(n, "DstRect");
    if (!name || !*name || name[0] == '<' || !sband || !src || !dst) return nullptr;
    Tile t;
    t.path = SourcePath(file, name, dir);
    t.band = *sband;
    // A complex source's pixels at its NODATA show what lies under them: the mosaic's nodata.
    if (const char* nd = complex ? CPLGetXMLValue(n, "NODATA", nullptr) : nullptr)
      t.noData = CPLAtof(nd);
    const std::optional<int> sx = WholeNumber(src, "xOff"), sy = WholeNumber(src, "yOff"),
                             sw = WholeNumber(src, "xSize"), sh = WholeNumber(src, "ySize"),
                             dx = WholeNumber(dst, "xOff"), dy = WholeNumber(dst, "yOff"),
                             dw = WholeNumber(dst, "xSize"), dh = WholeNumber(dst, "ySize");
    if (!sx || !sy || !sw || !sh || !dx || !dy || !dw || !dh) return nullptr;
    if (*sw != *dw || *sh != *dh || *dw < 1 || *dh < 1 || *sx < 0 || *sy < 0 || *dx < 0 ||
        *dy < 0 || *dx + *dw > width || *dy + *dh > height)
      return nullptr;
    t.dstX = *dx, t.dstY = *dy, t.w = *dw, t.h = *dh, t.srcX = *sx, t.srcY = *sy;
    mosaic->tiles_.push_back(std::move(t));
    if (mosaic->tiles_.size() > kMaxMosaicTiles) return nullptr;
  }
  std::vector<Tile>& tiles = mosaic->tiles_;
  if (tiles.empty()) return nullptr;
  std::sort(tiles.begin(), tiles.end(), [](const Tile& a, const Tile& b) {
    return a.dstY != b.dstY ? a.dstY < b.dstY : a.dstX < b.dstX;
  });
  // Overlapping tiles: which one shows depends on their order and nodata, so GDAL decides.
  for (size_t i = 0; i < tiles.size(); ++i)
    for (size_t j = i + 1; j < tiles.size() && tiles[j].dstY < tiles[i].dstY + tiles[i].h; ++j)
      if (tiles[j].dstX < tiles[i].dstX + tiles[i].w && tiles[i].dstX < tiles[j].dstX + tiles[j].w)
        return nullptr;
  return mosaic;
}

Mosaic::~Mosaic() {
  GdalErrorScope quiet;
  for (Tile& t : tiles_)
    if (t.ds) GDALClose(GDALDataset::ToHandle(t.ds));
}

void Mosaic::Open(Tile& t) {
  t.opened = true;
  GdalErrorScope quiet;  // a tile that does not open is the VRT's to read, or to fail on
  // Tiles are read a full row at a time: GDAL's direct reads of an
  // uncompressed GeoTIFF skip its block cache (N57E011's 16 tiles: 167 -> 124
  // ms of reads). A compressed tile reads as before; a user's own setting stands.
  CPLConfigOptionSetter directIo("GTIFF_DIRECT_IO", "YES", true);
  t.ds = GDALDataset::FromHandle(
      GDALOpenEx(t.path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  GDALRasterBand* b = t.ds && t.band >= 1 && t.band <= t.ds->GetRasterCount()
                          ? t.ds->GetRasterBand(t.band)
                          : nullptr;
  // GDAL compares a source's NODATA in a float working type, with a
  // tolerance: only for these types is an exact comparison the same.
  const bool exactNoData =
      !t.noData || type_ == GDT_Byte || type_ == GDT_Int16 || type_ == GDT_UInt16;
  t.direct = b && b->GetRasterDataType() == type_ && exactNoData && t.srcX + t.w <= b->GetXSize() &&
             t.srcY + t.h <= b->GetYSize();
  if (!t.direct && t.ds) {
    GDALClose(GDALDataset::ToHandle(t.ds));
    t.ds = nullptr;
  }
}

bool Mosaic::ReadTile(Tile& t, const std::vector<int>& ys, int x0, int step, int n, double* out,
                      std::vector<unsigned char>& buf, size_t& cells, std::string& why) {
  // Output columns [ca, cb) fall on this tile.
  const int ca = std::max(0, (t.dstX - x0 + step - 1) / step);
  const int cb = std::min(n, (t.dstX + t.w - x0 + step - 1) / step);
  if (ca >= cb) return true;
  const int first = x0 + step * ca;  // on the mosaic
  const int count = step * (cb - 1 - ca) + 1;
  const int size = GDALGetDataTypeSizeBytes(type_);
  buf.resize(static_cast<size_t>(count) * size);
  GdalErrorScope errors;
  // Any other tile is read through the VRT, which converts it to its own type.
  GDALRasterBand* band = t.direct ? t.ds->GetRasterBand(t.band) : vrtBand_;
  const int dx = t.direct ? t.srcX - t.dstX : 0, dy = t.direct ? t.srcY - t.dstY : 0;
  for (size_t r = 0; r < ys.size(); ++r) {
    const int y = ys[r];
    if (y < t.dstY || y >= t.dstY + t.h) continue;
    const CPLErr err =
        band->RasterIO(GF_Read, first + dx, y + dy, count, 1, buf.data(), count, 1, type_, 0, 0);
    if (err != CE_None || !errors.Message().empty()) {
      why = t.path + ": " + (errors.Message().empty() ? "cannot be read" : errors.Message());
      return false;
    }
    double* row = out + r * n;
    GDALCopyWords64(buf.data(), type_, step * size, row + ca, GDT_Float64, sizeof(double), cb - ca);
    if (t.noData && t.direct)
      for (int c = ca; c < cb; ++c)
        if (row[c] == *t.noData || (std::isnan(*t.noData) && std::isnan(row[c]))) row[c] = fill_;
    cells += static_cast<size_t>(count);
  }
  return true;
}

bool Mosaic::ReadRows(const std::vector<int>& ys, int x0, int step, int n, double* out,
                      size_t& cells, std::string& why) {
  std::fill(out, out + ys.size() * n, fill_);
  if (ys.empty()) return true;
  const auto [yLo, yHi] = std::minmax_element(ys.begin(), ys.end());
  const int x1 = x0 + step * (n - 1) + 1;  // one past the last pixel wanted
  std::vector<Tile*> hits;
  bool serial = false;
  for (Tile& t : tiles_) {
    if (t.dstY > *yHi) break;
    if (*yLo >= t.dstY + t.h || t.dstX >= x1 || t.dstX + t.w <= x0) continue;
    if (!t.opened) Open(t);
    hits.push_back(&t);
    serial = serial || !t.direct;  // the VRT's own band is for one thread at a time
  }
  const int threads = serial ? 1 : std::min<int>(StageThreads(), static_cast<int>(hits.size()));
  std::vector<size_t> read(std::max(threads, 1), 0);
  std::vector<std::string> failed(read.size());
  ForEachChunk(hits.size(), threads, [&](size_t k, size_t begin, size_t end) {
    std::vector<unsigned char> buf;
    for (size_t h = begin; h < end && failed[k].empty(); ++h)
      ReadTile(*hits[h], ys, x0, step, n, out, buf, read[k], failed[k]);
  });
  for (size_t k = 0; k < read.size(); ++k) {
    cells += read[k];
    if (!failed[k].empty() && why.empty()) why = failed[k];
  }
  return why.empty();
}

}  // namespace penrelief::terrain
