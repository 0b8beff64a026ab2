#include "render/terrain/dem.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <gdalwarper.h>
#include <ogr_spatialref.h>

#include "core/error.h"

namespace penrelief::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Rasters larger than this get approximate (overview or sampled) min/max statistics.
constexpr double kExactStatsPixels = 16e6;
constexpr int kFootprintSamplesPerSide = 64;
// Largest error of the approximate reprojection, in source pixels (gdalwarp's
// default is 0.125): a thousandth of a cell moves a bilinear height by at most
// a thousandth of the step between neighbouring cells, far under SRTM's 1 m.
constexpr double kApproxErrorPx = 1e-3;

// Collects GDAL's messages instead of letting it print, for the duration of a scope.
class GdalErrorScope {
 public:
  GdalErrorScope() {
    CPLPushErrorHandlerEx(&GdalErrorScope::Handler, this);
    CPLErrorReset();
  }
  ~GdalErrorScope() { CPLPopErrorHandler(); }
  GdalErrorScope(const GdalErrorScope&) = delete;
  GdalErrorScope& operator=(const GdalErrorScope&) = delete;

  // The first error GDAL reported, as "GDAL: message", or empty.
  std::string Message() const { return first_.empty() ? std::string() : "GDAL: " + first_; }
  // Forgets what was reported so far.
  void Reset() {
    first_.clear();
    CPLErrorReset();
  }

 private:
  static void CPL_STDCALL Handler(CPLErr level, CPLErrorNum, const char* msg) {
    auto* self = static_cast<GdalErrorScope*>(CPLGetErrorHandlerUserData());
    if (self && level >= CE_Failure && self->first_.empty() && msg) self->first_ = msg;
  }
  std::string first_;
};

// Registers GDAL's drivers once. GDAL's own messages are silenced for the
// whole process first: errors reach the user as one line through
// GdalErrorScope, never as GDAL's extra lines (for example from a broken
// driver plugin at registration).
void EnsureGdalRegistered() {
  static const bool registered = [] {
    CPLSetErrorHandler(CPLQuietErrorHandler);
    GDALAllRegister();
    return true;
  }();
  (void)registered;
}

// The CRS as messages name it: its name and authority code, or, for one
// without a name (GDAL says "unnamed" or "unknown"), its PROJ string.
std::string CrsName(const OGRSpatialReference& srs) {
  const char* name = srs.GetName();
  std::string s = name ? name : "";
  if (s.empty() || s == "unnamed" || s == "unknown") {
    char* proj = nullptr;
    std::string definition;
    if (srs.exportToProj4(&proj) == OGRERR_NONE && proj) definition = proj;
    CPLFree(proj);
    while (!definition.empty() && definition.back() == ' ') definition.pop_back();
    s = "a CRS with no name" + (definition.empty() ? "" : " (" + definition + ")");
  }
  const char* code = srs.GetAuthorityCode(nullptr);
  const char* auth = srs.GetAuthorityName(nullptr);
  if (code && auth) s += std::string(" (") + auth + ":" + code + ")";
  return s;
}

glm::dvec2 ApplyGeoTransform(const double* gt, double px, double py) {
  return {gt[0] + px * gt[1] + py * gt[2], gt[3] + px * gt[4] + py * gt[5]};
}

// The value of the first metadata item (band, then dataset) that states the
// vertical unit, as "KEY=value"; empty when none does.
std::pair<std::string, std::string> UnitFromMetadata(GDALRasterBand* band, GDALDataset* ds) {
  static const char* const kKeys[] = {
      "UNITS",  "UNIT",    "VERTICAL_UNITS",  "VERTICAL_UNIT", "VERT_UNITS",
      "ZUNITS", "Z_UNITS", "ELEVATION_UNITS", "ELEVATION_UNIT"};
  for (GDALMajorObject* obj :
       {static_cast<GDALMajorObject*>(band), static_cast<GDALMajorObject*>(ds)}) {
    char** md = obj->GetMetadata();
    for (int i = 0; md && md[i]; ++i) {
      std::string item = md[i];
      size_t eq = item.find('=');
      if (eq == std::string::npos) continue;
      std::string key = item.substr(0, eq);
      for (char& c : key) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      for (const char* k : kKeys)
        if (key == k) return {item.substr(0, eq), item.substr(eq + 1)};
    }
  }
  return {};
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// What one pass over every cell finds (see Dem::Open).
struct CellScan {
  double zMin = std::numeric_limits<double>::infinity();  // metres, spikes excluded
  double zMax = -std::numeric_limits<double>::infinity();
  double allMin = std::numeric_limits<double>::infinity();  // metres, spikes included
  double allMax = -std::numeric_limits<double>::infinity();
  size_t valid = 0;
  size_t spikes = 0;
  std::vector<std::pair<glm::ivec2, double>> firstSpikes;  // (column, row), metres
  bool sampled = false;                                    // a decimated sample, not every cell
  int width = 0, height = 0;                               // scanned cells (the sample's size)
  // Per column and row: whether every cell holds the same valid value, and that value.
  std::vector<uint8_t> colConst, rowConst;
  std::vector<double> colValue, rowValue;
};

}  // namespace

glm::dvec2 LonLatToCrs(const DemInfo& info, glm::dvec2 lonLat) {
  if (info.crsWkt.empty())
    ThrowData(info.path +
              ": view.lon and view.lat need a DEM with a CRS; this one has only a local metric "
              "frame (set dem.crs)");
  OGRSpatialReference wgs84, target;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  target.importFromWkt(info.crsWkt.c_str());
  target.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(
      OGRCreateCoordinateTransformation(&wgs84, &target));
  double x = lonLat.x, y = lonLat.y;
  if (!ct || !ct->Transform(1, &x, &y))
    ThrowData(info.path + ": cannot place longitude " + Num(lonLat.x) + ", latitude " +
              Num(lonLat.y) + " in " + info.crsName);
  return {x, y};
}

int UtmZone(double lonDeg, double latDeg) {
  int zone = static_cast<int>(std::floor((lonDeg + 180.0) / 6.0)) + 1;
  zone = std::clamp(zone, 1, 60);
  if (latDeg >= 56.0 && latDeg < 64.0 && lonDeg >= 3.0 && lonDeg < 12.0) zone = 32;
  if (latDeg >= 72.0 && latDeg < 84.0) {
    if (lonDeg >= 0.0 && lonDeg < 9.0)
      zone = 31;
    else if (lonDeg >= 9.0 && lonDeg < 21.0)
      zone = 33;
    else if (lonDeg >= 21.0 && lonDeg < 33.0)
      zone = 35;
    else if (lonDeg >= 33.0 && lonDeg < 42.0)
      zone = 37;
  }
  return zone;
}

struct Dem::Impl {
  GDALDataset* ds = nullptr;
  GDALRasterBand* band = nullptr;        // the source band, or memCopy's when spikes are dropped
  std::unique_ptr<GDALDataset> memCopy;  // the raster with dropped spikes as NaN voids
  DemInfo info;
  double gt[6] = {0, 1, 0, 0, 0, 1};  // source pixel -> source coordinates
  bool hasSourceSrs = false;
  OGRSpatialReference sourceSrs;
  OGRSpatialReference targetSrs;  // meaningful when hasSourceSrs
  std::optional<double> noData;
  double scale = 1.0, offset = 0.0;

  ~Impl() {
    if (!ds) return;
    GdalErrorScope quiet;
    memCopy.reset();
    GDALClose(ds);
  }
  GDALDataset* source() const { return memCopy ? memCopy.get() : ds; }

  void SetVerticalUnit(const DemSource& src, const OGRSpatialReference* srs);
  void CheckRawSize() const;
  CellScan ScanCells(GdalErrorScope& errors) const;
  void DropSpikes(const CellScan& scan, GdalErrorScope& errors);
  void WarnOfBorderStrips(const CellScan& scan);

  // Converts raw band values to metres in place (NaN stays NaN).
  double ToMetres(double raw) const { return (raw * scale + offset) * info.metresPerUnit; }
  bool IsVoid(double raw) const {
    return std::isnan(raw) ||
           (noData && (raw == *noData || (std::isnan(*noData) && std::isnan(raw))));
  }
};

// The vertical unit, from the first place that states it: dem.vertical_unit,
// the band's unit, a UNITS-style metadata item, a vertical (or compound) CRS;
// failing those a horizontal CRS in other units than metres is assumed, with
// a warning; else metres.
void Dem::Impl::SetVerticalUnit(const DemSource& src, const OGRSpatialReference* srs) {
  const std::string& path = info.path;
  std::string bandUnit = band->GetUnitType() ? band->GetUnitType() : "";
  auto [mdKey, mdValue] = UnitFromMetadata(band, ds);
  std::optional<double> mpu;
  if (src.verticalUnit) {
    info.verticalUnit = *src.verticalUnit;
    info.verticalUnitSource = "dem.vertical_unit";
    mpu = MetresPerVerticalUnit(*src.verticalUnit);
    if (!mpu)
      ThrowUsage(path + ": dem.vertical_unit = \"" + *src.verticalUnit +
                 "\" is not a unit penrelief knows (m, ft, US survey foot, cm, dm, mm, km)");
  } else if (!bandUnit.empty()) {
    info.verticalUnit = bandUnit;
    info.verticalUnitSource = "band unit";
    mpu = MetresPerVerticalUnit(bandUnit);
    if (!mpu)
      ThrowData(path + ": unknown vertical unit '" + bandUnit +
                "' (the band's unit); set dem.vertical_unit");
  } else if (!mdKey.empty()) {
    info.verticalUnit = mdValue;
    info.verticalUnitSource = "metadata " + mdKey;
    mpu = MetresPerVerticalUnit(mdValue);
    if (!mpu)
      ThrowData(path + ": unknown vertical unit '" + mdValue + "' (metadata " + mdKey +
                "); set dem.vertical_unit");
  } else if (srs && (srs->IsVertical() || srs->IsCompound())) {
    const char* name = nullptr;
    double f = srs->GetTargetLinearUnits("VERT_CS", &name);
    info.verticalUnit = name ? name : "metre";
    info.verticalUnitSource = "vertical CRS";
    mpu = f > 0 ? f : 1.0;
  } else if (srs && srs->IsProjected() && std::abs(srs->GetLinearUnits(nullptr) - 1.0) > 1e-9) {
    const char* name = nullptr;
    double f = srs->GetLinearUnits(&name);
    info.verticalUnit = name ? name : "?";
    info.verticalUnitSource = "horizontal CRS (assumed)";
    mpu = f;
    info.warnings.push_back(path + ": no vertical unit is stated; assuming the horizontal CRS's " +
                            info.verticalUnit + " (" + Num(f) +
                            " m); set dem.vertical_unit if the elevations are in metres");
  } else {
    info.verticalUnit = "m";
    info.verticalUnitSource = "default (none stated)";
    mpu = 1.0;
  }
  info.metresPerUnit = *mpu;
}

// Raw formats (ENVI, EHdr .bil/.bip/.bsq/.flt, GenBin, ...) are checked
// against their headers: GDAL reads the bytes a short file lacks as zeros.
void Dem::Impl::CheckRawSize() const {
  GDALDataset::RawBinaryLayout layout;
  if (!ds->GetRawBinaryLayout(layout)) return;
  // GDAL 3.6's EHdr leaves the name empty: its raw file is the one opened.
  std::string raw = layout.osRawFilename.empty() ? info.path : layout.osRawFilename;
  int size = GDALGetDataTypeSizeBytes(layout.eDataType);
  if (size <= 0) return;
  auto span = [](GIntBig count, GIntBig step) {
    return count > 1 ? static_cast<unsigned long long>((count - 1) * std::llabs(step)) : 0ull;
  };
  unsigned long long expected = layout.nImageOffset + span(info.height, layout.nLineOffset) +
                                span(info.width, layout.nPixelOffset) +
                                span(ds->GetRasterCount(), layout.nBandOffset) +
                                static_cast<unsigned long long>(size);
  VSIStatBufL st;
  if (VSIStatL(raw.c_str(), &st) != 0) return;
  unsigned long long actual = static_cast<unsigned long long>(st.st_size);
  if (actual < expected)
    ThrowData(raw + ": is truncated: its header (" + info.driver + ", " +
              std::to_string(info.width) + " x " + std::to_string(info.height) + ") needs " +
              std::to_string(expected) + " bytes, the file has " + std::to_string(actual));
}

CellScan Dem::Impl::ScanCells(GdalErrorScope& errors) const {
  CellScan scan;
  const int W = info.width, H = info.height;
  scan.sampled = static_cast<double>(W) * H > kExactStatsPixels;
  double f = scan.sampled ? std::sqrt(static_cast<double>(W) * H / kExactStatsPixels) : 1.0;
  const int w = scan.sampled ? std::max(1, static_cast<int>(W / f)) : W;
  const int h = scan.sampled ? std::max(1, static_cast<int>(H / f)) : H;
  scan.width = w;
  scan.height = h;
  auto fail = [&](const std::string& why) {
    ThrowData(info.path + ": cannot read elevations: the file is truncated or damaged" +
              (why.empty() ? "" : " (" + why + ")"));
  };
  // Rows in chunks of about 64k cells, one small buffer reused: fresh pages
  // cost more than the extra reads.
  const int chunkRows = std::max(1, 65'536 / w);
  std::vector<double> buf(static_cast<size_t>(w) * std::min(h, chunkRows));
  auto readRows = [&](int r0, int rows) {
    errors.Reset();
    // Source rows for a sample: nearest-neighbour decimation by GDAL.
    int y0 = scan.sampled ? static_cast<int>(static_cast<double>(r0) * H / h) : r0;
    int y1 = scan.sampled ? static_cast<int>(static_cast<double>(r0 + rows) * H / h) : r0 + rows;
    y1 = std::clamp(y1, y0 + 1, H);
    CPLErr err = band->RasterIO(GF_Read, 0, y0, W, y1 - y0, buf.data(), w, rows, GDT_Float64, 0, 0);
    if (err != CE_None || !errors.Message().empty()) fail(errors.Message());
  };
  // Pass 1: quartiles from a sample of at most about a quarter of a million
  // cells (N57E011's 1.4M cells give the same quartiles, in a quarter of the memory).
  std::vector<double> sample;
  const int stride = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(w) * h / 2.5e5)));
  sample.reserve(static_cast<size_t>((w + stride - 1) / stride) * ((h + stride - 1) / stride));
  for (int r0 = 0; r0 < h; r0 += chunkRows) {
    int rows = std::min(chunkRows, h - r0);
    readRows(r0, rows);
    for (int r = 0; r < rows; ++r) {
      if ((r0 + r) % stride) continue;
      for (int c = 0; c < w; c += stride) {
        double raw = buf[static_cast<size_t>(r) * w + c];
        if (!IsVoid(raw)) sample.push_back(ToMetres(raw));
      }
    }
  }
  if (sample.empty()) {
    // A sparse raster: fall back to every cell for the quartiles.
    for (int r0 = 0; r0 < h; r0 += chunkRows) {
      int rows = std::min(chunkRows, h - r0);
      readRows(r0, rows);
      for (size_t k = 0; k < static_cast<size_t>(rows) * w; ++k)
        if (!IsVoid(buf[k])) sample.push_back(ToMetres(buf[k]));
    }
    if (sample.empty()) return scan;
  }
  auto quantile = [&](double q) {
    size_t k = static_cast<size_t>(q * static_cast<double>(sample.size() - 1));
    std::nth_element(sample.begin(), sample.begin() + static_cast<long>(k), sample.end());
    return sample[k];
  };
  const double p01 = quantile(0.01), q1 = quantile(0.25), q3 = quantile(0.75), p99 = quantile(0.99);
  // The spread: the interquartile range, or a quarter of the 1-99% range where
  // most cells are equal (sea), and at least a metre.
  const double spread = std::max({q3 - q1, (p99 - p01) / 4.0, 1.0});
  const double lo = q1 - kSpikeIqrFactor * spread, hi = q3 + kSpikeIqrFactor * spread;
  sample = {};

  // Pass 2: every (sampled) cell.
  scan.colConst.assign(w, 1);
  scan.colValue.assign(w, kNaN);
  scan.rowConst.assign(h, 1);
  scan.rowValue.assign(h, kNaN);
  for (int r0 = 0; r0 < h; r0 += chunkRows) {
    int rows = std::min(chunkRows, h - r0);
    readRows(r0, rows);
    for (int r = 0; r < rows; ++r) {
      const int row = r0 + r;
      for (int c = 0; c < w; ++c) {
        double raw = buf[static_cast<size_t>(r) * w + c];
        if (IsVoid(raw)) {
          scan.colConst[c] = 0;
          scan.rowConst[row] = 0;
          continue;
        }
        double z = ToMetres(raw);
        ++scan.valid;
        scan.allMin = std::min(scan.allMin, z);
        scan.allMax = std::max(scan.allMax, z);
        if (z < lo || z > hi) {
          if (scan.firstSpikes.size() < 3) {
            int col = scan.sampled ? static_cast<int>(static_cast<double>(c) * W / w) : c;
            int srow = scan.sampled ? static_cast<int>(static_cast<double>(row) * H / h) : row;
            scan.firstSpikes.push_back({{col, srow}, z});
          }
          ++scan.spikes;
        } else {
          scan.zMin = std::min(scan.zMin, z);
          scan.zMax = std::max(scan.zMax, z);
        }
        if (std::isnan(scan.colValue[c])) scan.colValue[c] = raw;
        if (scan.colValue[c] != raw) scan.colConst[c] = 0;
        if (std::isnan(scan.rowValue[row])) scan.rowValue[row] = raw;
        if (scan.rowValue[row] != raw) scan.rowConst[row] = 0;
      }
    }
  }
  if (scan.spikes == scan.valid) {  // nothing is plausible: report nothing as a spike
    scan.spikes = 0;
    scan.firstSpikes.clear();
    scan.zMin = scan.allMin;
    scan.zMax = scan.allMax;
  }
  return scan;
}

// Replaces the band by an in-memory copy in which the spikes are NaN voids.
void Dem::Impl::DropSpikes(const CellScan& scan, GdalErrorScope& errors) {
  const int W = info.width, H = info.height;
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  memCopy.reset(mem->Create("", W, H, 1, GDT_Float64, nullptr));
  if (!memCopy) ThrowData(info.path + ": out of memory for dem.drop_spikes");
  memCopy->SetGeoTransform(gt);
  GDALRasterBand* out = memCopy->GetRasterBand(1);
  out->SetNoDataValue(kNaN);
  std::vector<double> row(W);
  for (int r = 0; r < H; ++r) {
    errors.Reset();
    if (band->RasterIO(GF_Read, 0, r, W, 1, row.data(), W, 1, GDT_Float64, 0, 0) != CE_None)
      ThrowData(info.path + ": cannot read elevations: the file is truncated or damaged (" +
                errors.Message() + ")");
    for (double& raw : row) {
      if (IsVoid(raw)) {
        raw = kNaN;
        continue;
      }
      double z = ToMetres(raw);
      if (z < scan.zMin || z > scan.zMax) raw = kNaN;
    }
    if (out->RasterIO(GF_Write, 0, r, W, 1, row.data(), W, 1, GDT_Float64, 0, 0) != CE_None)
      ThrowData(info.path + ": cannot copy elevations for dem.drop_spikes");
  }
  band = out;
  noData = kNaN;
  info.spikesDropped = true;
}

// A constant strip of 0 or the raster's minimum along a border, several
// cells wide, is likely padding, not terrain: warn and name dem.nodata.
void Dem::Impl::WarnOfBorderStrips(const CellScan& scan) {
  if (scan.colConst.empty()) return;
  struct Side {
    const char* name;
    const std::vector<uint8_t>& constant;
    const std::vector<double>& value;
    bool fromEnd;
    const char* unit;
  };
  const Side sides[] = {{"west", scan.colConst, scan.colValue, false, "columns"},
                        {"east", scan.colConst, scan.colValue, true, "columns"},
                        {"north", scan.rowConst, scan.rowValue, false, "rows"},
                        {"south", scan.rowConst, scan.rowValue, true, "rows"}};
  for (const Side& side : sides) {
    const int n = static_cast<int>(side.constant.size());
    auto at = [&](int k) { return side.fromEnd ? n - 1 - k : k; };
    if (!side.constant[at(0)]) continue;
    const double raw = side.value[at(0)];
    const double z = ToMetres(raw);
    if (!(z == 0.0 || z == scan.allMin)) continue;
    int width = 0;
    while (width < n && side.constant[at(width)] && side.value[at(width)] == raw) ++width;
    // Padding is a narrow frame; a plateau or a lake filling a quarter of the raster is terrain.
    if (width < kBorderStripCells || 4 * width > n) continue;
    const double full =
        scan.sampled ? static_cast<double>(side.unit[0] == 'c' ? info.width : info.height) / n
                     : 1.0;
    info.warnings.push_back(info.path + ": the " + side.name + " border is a strip of " + Num(raw) +
                            " (" + (z == 0.0 ? "zero" : "the raster's minimum") + "), " +
                            std::to_string(static_cast<int>(width * full)) + " " + side.unit +
                            " wide, that looks like padding rather than terrain; if it is, set "
                            "dem.nodata = " +
                            Num(raw));
  }
}

Dem::Dem() : impl_(std::make_unique<Impl>()) {}
Dem::Dem(Dem&&) noexcept = default;
Dem& Dem::operator=(Dem&&) noexcept = default;
Dem::~Dem() = default;

const DemInfo& Dem::info() const {
  return impl_->info;
}

Dem Dem::Open(const DemSource& source) {
  EnsureGdalRegistered();
  const std::string& path = source.path;
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) ThrowData(path + ": no such file");
  if (S_ISDIR(st.st_mode)) ThrowData(path + ": is a folder, not a DEM file");

  Dem dem;
  Impl& m = *dem.impl_;
  DemInfo& info = m.info;
  info.path = path;
  GdalErrorScope errors;
  m.ds = GDALDataset::FromHandle(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!m.ds) {
    std::string why = errors.Message();
    ThrowData(path + ": not a raster GDAL can read" + (why.empty() ? "" : " (" + why + ")"));
  }
  info.driver = m.ds->GetDriverName();
  info.width = m.ds->GetRasterXSize();
  info.height = m.ds->GetRasterYSize();
  if (m.ds->GetRasterCount() < 1 || info.width < 1 || info.height < 1)
    ThrowData(path + ": the raster has no pixels");
  m.band = m.ds->GetRasterBand(1);
  GDALColorInterp ci = m.band->GetColorInterpretation();
  if (ci == GCI_PaletteIndex || ((ci == GCI_RedBand || ci == GCI_GreenBand || ci == GCI_BlueBand) &&
                                 m.ds->GetRasterCount() >= 3))
    ThrowData(path + ": looks like a colour image (" + GDALGetColorInterpretationName(ci) +
              " band), not an elevation raster");
  if (GDALDataTypeIsComplex(m.band->GetRasterDataType()))
    ThrowData(path + ": has complex-valued pixels, not elevations");

  // Scaling and nodata.
  int ok = 0;
  double nd = m.band->GetNoDataValue(&ok);
  if (ok) m.noData = nd;
  if (source.noData) m.noData = *source.noData;
  m.scale = m.band->GetScale(&ok);
  if (!ok || m.scale == 0.0) m.scale = 1.0;
  m.offset = m.band->GetOffset(&ok);
  if (!ok) m.offset = 0.0;
  // Horizontal placement.
  const OGRSpatialReference* srs = m.ds->GetSpatialRef();
  OGRSpatialReference assigned;
  if (source.crs) {
    if (assigned.SetFromUserInput(source.crs->c_str()) != OGRERR_NONE || assigned.IsEmpty())
      ThrowUsage(path + ": dem.crs = \"" + *source.crs + "\" is not a CRS GDAL knows");
    srs = &assigned;
  }
  m.hasSourceSrs = srs && !srs->IsEmpty();
  bool hasGt = m.ds->GetGeoTransform(m.gt) == CE_None;
  if (source.crs && !hasGt)
    ThrowData(path +
              ": has no geotransform, so dem.crs cannot place it; set dem.cell_size_m "
              "instead");
  if (!m.hasSourceSrs) {
    if (!source.cellSizeM)
      ThrowData(path +
                ": the raster has no coordinate reference system; set dem.crs (for example "
                "\"EPSG:4326\" for longitude and latitude) or dem.cell_size_m (and dem.origin_m) "
                "in the scene");
    if (source.epsg)
      ThrowUsage(path + ": dem.epsg cannot reproject a raster that has no CRS of its own");
    glm::dvec2 o = source.originM.value_or(hasGt ? glm::dvec2(m.gt[0], m.gt[3]) : glm::dvec2(0.0));
    double cs = *source.cellSizeM;
    double localGt[6] = {o.x, cs, 0.0, o.y, 0.0, -cs};
    std::copy(localGt, localGt + 6, m.gt);
    info.crsName = "local metric frame (the raster has no CRS)";
  } else {
    if (source.cellSizeM || source.originM)
      ThrowUsage(path +
                 ": dem.cell_size_m and dem.origin_m are only for rasters without a CRS; "
                 "this one is in " +
                 CrsName(*srs) + (source.crs ? " (dem.crs)" : ""));
    if (!hasGt)
      ThrowData(path + ": has a CRS but no geotransform (GCP-only rasters are not supported)");
    m.sourceSrs = *srs;
    m.sourceSrs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    info.sourceCrsName = CrsName(m.sourceSrs);
    if (source.epsg) {
      if (m.targetSrs.importFromEPSG(*source.epsg) != OGRERR_NONE)
        ThrowUsage("dem.epsg = " + std::to_string(*source.epsg) + " is not a known EPSG code");
      if (!m.targetSrs.IsProjected() || std::abs(m.targetSrs.GetLinearUnits(nullptr) - 1.0) > 1e-9)
        ThrowUsage("dem.epsg = " + std::to_string(*source.epsg) +
                   " is not a projected CRS in metres");
    } else if (m.sourceSrs.IsProjected() &&
               std::abs(m.sourceSrs.GetLinearUnits(nullptr) - 1.0) < 1e-9) {
      m.targetSrs = m.sourceSrs;
    } else {
      // Geographic (or projected in feet): the UTM zone of the raster's centre on WGS 84.
      OGRSpatialReference wgs84;
      wgs84.SetWellKnownGeogCS("WGS84");
      wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
      std::unique_ptr<OGRCoordinateTransformation> toLonLat(
          OGRCreateCoordinateTransformation(&m.sourceSrs, &wgs84));
      glm::dvec2 c = ApplyGeoTransform(m.gt, info.width / 2.0, info.height / 2.0);
      double x = c.x, y = c.y;
      if (!toLonLat || !toLonLat->Transform(1, &x, &y))
        ThrowData(path + ": cannot place the raster's centre on the globe (" + errors.Message() +
                  ")");
      int zone = UtmZone(x, y);
      int code = (y >= 0 ? 32600 : 32700) + zone;
      m.targetSrs.importFromEPSG(code);
    }
    m.targetSrs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    info.reprojected = !m.targetSrs.IsSame(&m.sourceSrs);
    info.crsName = CrsName(m.targetSrs);
    const char* code = m.targetSrs.GetAuthorityCode(nullptr);
    info.epsg = code ? std::atoi(code) : 0;
    char* wkt = nullptr;
    m.targetSrs.exportToWkt(&wkt);
    info.crsWkt = wkt ? wkt : "";
    CPLFree(wkt);
  }

  // Footprint: the raster outline (pixel edges), densified, in the metric CRS.
  std::vector<double> xs, ys;
  auto addEdge = [&](double x0, double y0, double x1, double y1) {
    for (int k = 0; k < kFootprintSamplesPerSide; ++k) {
      double t = static_cast<double>(k) / kFootprintSamplesPerSide;
      glm::dvec2 p = ApplyGeoTransform(m.gt, x0 + t * (x1 - x0), y0 + t * (y1 - y0));
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
  };
  double w = info.width, h = info.height;
  addEdge(0, 0, w, 0);
  addEdge(w, 0, w, h);
  addEdge(w, h, 0, h);
  addEdge(0, h, 0, 0);
  // Three more points give the pixel size at the centre.
  for (auto [px, py] :
       {std::pair{w / 2, h / 2}, std::pair{w / 2 + 1, h / 2}, std::pair{w / 2, h / 2 + 1}}) {
    glm::dvec2 p = ApplyGeoTransform(m.gt, px, py);
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  if (info.reprojected) {
    std::unique_ptr<OGRCoordinateTransformation> ct(
        OGRCreateCoordinateTransformation(&m.sourceSrs, &m.targetSrs));
    std::vector<int> success(xs.size(), 0);
    if (!ct ||
        !ct->Transform(static_cast<int>(xs.size()), xs.data(), ys.data(), nullptr,
                       success.data()) ||
        std::find(success.begin(), success.end(), 0) != success.end())
      ThrowData(path + ": cannot reproject the raster's outline to " + info.crsName);
  }
  size_t n = xs.size() - 3;
  for (size_t k = 0; k < n; ++k) {
    info.footprint.push_back({xs[k], ys[k]});
    info.footprintBox.Extend({xs[k], ys[k]});
  }
  glm::dvec2 c0(xs[n], ys[n]), cx(xs[n + 1], ys[n + 1]), cy(xs[n + 2], ys[n + 2]);
  info.resolutionM = std::sqrt(glm::length(cx - c0) * glm::length(cy - c0));

  m.SetVerticalUnit(source, m.hasSourceSrs ? srs : nullptr);
  m.CheckRawSize();

  // Elevation range, spikes and border strips: reading every cell also proves
  // the pixels are readable.
  CellScan scan = m.ScanCells(errors);
  if (scan.valid == 0) ThrowData(path + ": has no elevation data: every cell is void (nodata)");
  info.spikeCells = scan.spikes;
  if (scan.spikes > 0) {
    std::string cells;
    for (const auto& [cell, z] : scan.firstSpikes)
      cells += (cells.empty() ? "" : ", ") + Num(z) + " m at column " + std::to_string(cell.x) +
               ", row " + std::to_string(cell.y);
    if (scan.spikes > scan.firstSpikes.size()) cells += ", ...";
    std::string what = path + ": " + std::to_string(scan.spikes) +
                       (scan.spikes == 1 ? " cell lies" : " cells lie") +
                       " far outside the elevation range of the rest (" + Num(scan.zMin) + " to " +
                       Num(scan.zMax) + " m" + (scan.sampled ? ", in a sample" : "") +
                       "): " + cells;
    if (source.dropSpikes) {
      m.DropSpikes(scan, errors);
      info.warnings.push_back(what + "; dem.drop_spikes treats them as voids");
    } else {
      info.warnings.push_back(what + "; set dem.drop_spikes = true to treat them as voids");
    }
  }
  info.zMinM = info.spikesDropped ? scan.zMin : scan.allMin;
  info.zMaxM = info.spikesDropped ? scan.zMax : scan.allMax;
  info.zRangeApproximate = scan.sampled;
  m.WarnOfBorderStrips(scan);
  return dem;
}

ControlGrid Dem::Resample(glm::dvec2 origin, int nx, int ny, double spacing) const {
  const Impl& m = *impl_;
  GdalErrorScope errors;
  ControlGrid grid;
  grid.nx = nx;
  grid.ny = ny;
  grid.spacing = spacing;
  grid.origin = origin;
  grid.z.assign(static_cast<size_t>(nx) * ny, kNaN);

  // Pixel centres sit on the nodes; GDAL's row 0 is the northern row.
  double top = origin.y + (ny - 1) * spacing;
  double dstGt[6] = {origin.x - spacing / 2, spacing, 0.0, top + spacing / 2, 0.0, -spacing};

  // Empty SRS on both sides means geotransforms only (same CRS, or no CRS at all).
  OGRSpatialReference none;
  const OGRSpatialReference* srcSrs = m.info.reprojected ? &m.sourceSrs : &none;
  const OGRSpatialReference* dstSrs = m.info.reprojected ? &m.targetSrs : &none;
  void* transformer = GDALCreateGenImgProjTransformer4(
      OGRSpatialReference::ToHandle(const_cast<OGRSpatialReference*>(srcSrs)), m.gt,
      OGRSpatialReference::ToHandle(const_cast<OGRSpatialReference*>(dstSrs)), dstGt, nullptr);
  if (!transformer)
    ThrowData(m.info.path + ": cannot set up resampling (" + errors.Message() + ")");
  // A reprojection goes through PROJ for every node unless approximated:
  // linear along rows wherever the exact mapping stays within kApproxErrorPx.
  GDALTransformerFunc transform = GDALGenImgProjTransform;
  void* transformArg = transformer;
  if (m.info.reprojected) {
    transformArg =
        GDALCreateApproxTransformer(GDALGenImgProjTransform, transformer, kApproxErrorPx);
    GDALApproxTransformerOwnsSubtransformer(transformArg, TRUE);
    transform = GDALApproxTransform;
  }

  GDALWarpOptions* wo = GDALCreateWarpOptions();
  wo->hSrcDS = GDALDataset::ToHandle(m.source());
  wo->nBandCount = 1;
  wo->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panSrcBands[0] = 1;
  wo->eWorkingDataType = GDT_Float64;
  wo->eResampleAlg = spacing > m.info.resolutionM * 1.0001 ? GRA_Average : GRA_Bilinear;
  wo->padfSrcNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  bool floatData = GDALDataTypeIsFloating(m.band->GetRasterDataType());
  wo->padfSrcNoDataReal[0] = m.noData ? *m.noData : kNaN;
  if (!m.noData && !floatData) {
    CPLFree(wo->padfSrcNoDataReal);
    wo->padfSrcNoDataReal = nullptr;
  }
  wo->padfDstNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  wo->padfDstNoDataReal[0] = kNaN;
  // GDAL's own threads split the rows; each node is computed alone, so the
  // grid is the same for any thread count.
  wo->papszWarpOptions = CSLSetNameValue(wo->papszWarpOptions, "NUM_THREADS", "ALL_CPUS");
  wo->pfnTransformer = transform;
  wo->pTransformerArg = transformArg;

  // Warped straight into the grid (NaN where no data reaches), in one region:
  // GDAL scales its kernel by each region's source window, so bands of rows
  // moved N57E011's heights by up to 47 m.
  GDALWarpOperation op;
  CPLErr err = op.Initialize(wo);
  if (err == CE_None) err = op.WarpRegionToBuffer(0, 0, nx, ny, grid.z.data(), GDT_Float64);
  GDALDestroyTransformer(transformArg);
  wo->pTransformerArg = nullptr;
  GDALDestroyWarpOptions(wo);
  std::string why = errors.Message();
  if (err != CE_None || !why.empty())
    ThrowData(m.info.path + ": cannot read elevations: the file is truncated or damaged" +
              (why.empty() ? "" : " (" + why + ")"));

  // North-first rows to the grid's south-first ones, raw values to metres.
  for (int r = 0; r < ny / 2; ++r)
    std::swap_ranges(grid.z.begin() + static_cast<long>(r) * nx,
                     grid.z.begin() + static_cast<long>(r + 1) * nx,
                     grid.z.begin() + static_cast<long>(ny - 1 - r) * nx);
  for (double& z : grid.z)
    if (!std::isnan(z)) z = m.ToMetres(z);
  return grid;
}

std::optional<double> Dem::ElevationAt(glm::dvec2 xy) const {
  const Impl& m = *impl_;
  GdalErrorScope errors;
  double x = xy.x, y = xy.y;
  if (m.info.reprojected) {
    std::unique_ptr<OGRCoordinateTransformation> ct(
        OGRCreateCoordinateTransformation(&m.targetSrs, &m.sourceSrs));
    if (!ct || !ct->Transform(1, &x, &y)) return std::nullopt;
  }
  double inv[6];
  if (!GDALInvGeoTransform(const_cast<double*>(m.gt), inv)) return std::nullopt;
  double px = inv[0] + x * inv[1] + y * inv[2] - 0.5;
  double py = inv[3] + x * inv[4] + y * inv[5] - 0.5;
  int x0 = static_cast<int>(std::floor(px)), y0 = static_cast<int>(std::floor(py));
  x0 = std::clamp(x0, 0, std::max(0, m.info.width - 2));
  y0 = std::clamp(y0, 0, std::max(0, m.info.height - 2));
  if (px < -0.5 || py < -0.5 || px > m.info.width - 0.5 || py > m.info.height - 0.5)
    return std::nullopt;
  if (m.info.width < 2 || m.info.height < 2) return std::nullopt;
  double v[4] = {0, 0, 0, 0};
  if (m.band->RasterIO(GF_Read, x0, y0, 2, 2, v, 2, 2, GDT_Float64, 0, 0) != CE_None)
    return std::nullopt;
  for (double raw : v)
    if (m.IsVoid(raw)) return std::nullopt;
  double fx = std::clamp(px - x0, 0.0, 1.0), fy = std::clamp(py - y0, 0.0, 1.0);
  double raw = (v[0] * (1 - fx) + v[1] * fx) * (1 - fy) + (v[2] * (1 - fx) + v[3] * fx) * fy;
  return m.ToMetres(raw);
}

}  // namespace penrelief::terrain
