#include "render/terrain/dem.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstring>
#include <future>
#include <limits>
#include <utility>

#include <cpl_conv.h>
#include <cpl_vsi.h>

#include "core/big_vector.h"
#include "core/error.h"
#include "render/terrain/dem_impl.h"

namespace penrelief::terrain {

GdalErrorScope::GdalErrorScope() {
  CPLPushErrorHandlerEx(&GdalErrorScope::Handler, this);
  CPLErrorReset();
}

GdalErrorScope::~GdalErrorScope() {
  CPLPopErrorHandler();
}

void GdalErrorScope::Reset() {
  first_.clear();
  CPLErrorReset();
}

void CPL_STDCALL GdalErrorScope::Handler(CPLErr level, CPLErrorNum, const char* msg) {
  auto* self = static_cast<GdalErrorScope*>(CPLGetErrorHandlerUserData());
  if (self && level >= CE_Failure && self->first_.empty() && msg) self->first_ = msg;
}

void EnsureGdalRegistered() {
  static const bool registered = [] {
    CPLSetErrorHandler(CPLQuietErrorHandler);
    if (!CPLGetConfigOption("GDAL_CACHEMAX", nullptr)) GDALSetCacheMax64(kGdalCacheBytes);
    GDALAllRegister();
    return true;
  }();
  (void)registered;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kFootprintSamplesPerSide = 64;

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

// What one pass over every (sampled) cell finds (see Dem::Open).
struct CellScan {
  double zMin = std::numeric_limits<double>::infinity();  // metres, spikes excluded
  double zMax = -std::numeric_limits<double>::infinity();
  double allMin = std::numeric_limits<double>::infinity();  // metres, spikes included
  double allMax = -std::numeric_limits<double>::infinity();
  double spikeBelow = 0.0, spikeAbove = 0.0;  // metres: cells outside are spikes
  size_t valid = 0;
  size_t spikes = 0;
  std::vector<std::pair<glm::ivec2, double>> firstSpikes;  // (column, row), metres
  bool sampled = false;                                    // a decimated sample, not every cell
  // Per column and row: whether every cell holds the same valid value, and that value.
  std::vector<uint8_t> colConst, rowConst;
  std::vector<double> colValue, rowValue;
};

// The rows of one scan: output row r of `rows` at `at`, or a failure with
// GDAL's message. Both passes read every row, so they are read from the
// raster once, into `all`.
struct ScanRows {
  explicit ScanRows(DecimatedRows r) : rows(std::move(r)) {
    all.reserve(static_cast<size_t>(rows.outW()) * rows.outH());
  }
  // Every row, read before.
  ScanRows(DecimatedRows r, BigVector<double>&& cells) : rows(std::move(r)), all(std::move(cells)) {
    held = rows.outH();
  }
  DecimatedRows rows;
  const double* at = nullptr;
  std::string why;
  BigVector<double> all;
  int held = 0;  // rows in `all`

  bool Read(int r) {
    const size_t w = static_cast<size_t>(rows.outW());
    for (; held <= r; ++held) {
      const double* row = rows.Row(held, why);
      if (!row) return false;
      all.insert(all.end(), row, row + w);
    }
    at = all.data() + static_cast<size_t>(r) * w;
    return true;
  }
};

// Pass 1: the thresholds beyond which cells are spikes, from the quartiles of
// at most about a quarter of a million cells (N57E011's 1.4M cells give the
// same quartiles). The spread is the interquartile range, or a quarter of the
// 1-99% range where most cells are equal (sea), and at least a metre. False
// on a read failure; true with no thresholds set when every cell is void.
bool SpikeThresholds(const Dem::Impl& m, ScanRows& s, CellScan& scan) {
  const int w = s.rows.outW(), h = s.rows.outH();
  BigVector<double> sample;
  const int stride = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(w) * h / 2.5e5)));
  for (int pass = 0; pass < 2 && sample.empty(); ++pass) {
    // A sparse raster: the second pass takes every cell for the quartiles.
    const int step = pass == 0 ? stride : 1;
    sample.reserve(static_cast<size_t>((w + step - 1) / step) * ((h + step - 1) / step));
    for (int r = 0; r < h; r += step) {
      if (!s.Read(r)) return false;
      for (int c = 0; c < w; c += step)
        if (!m.IsVoid(s.at[c])) sample.push_back(m.ToMetres(s.at[c]));
    }
  }
  if (sample.empty()) return true;
  auto quantile = [&](double q) {
    size_t k = static_cast<size_t>(q * static_cast<double>(sample.size() - 1));
    std::nth_element(sample.begin(), sample.begin() + static_cast<long>(k), sample.end());
    return sample[k];
  };
  const double p01 = quantile(0.01), q1 = quantile(0.25), q3 = quantile(0.75), p99 = quantile(0.99);
  const double spread = std::max({q3 - q1, (p99 - p01) / 4.0, 1.0});
  scan.spikeBelow = q1 - kSpikeIqrFactor * spread;
  scan.spikeAbove = q3 + kSpikeIqrFactor * spread;
  return true;
}

// Pass 2: range, spikes and constant columns and rows over every scanned cell.
bool TallyCells(const Dem::Impl& m, const SourceLevel& level, ScanRows& s, CellScan& scan) {
  const int w = s.rows.outW(), h = s.rows.outH();
  scan.colConst.assign(w, 1);
  scan.colValue.assign(w, kNaN);
  scan.rowConst.assign(h, 1);
  scan.rowValue.assign(h, kNaN);
  const double toFullX = static_cast<double>(m.info.width) / level.width;
  const double toFullY = static_cast<double>(m.info.height) / level.height;
  for (int row = 0; row < h; ++row) {
    if (!s.Read(row)) return false;
    for (int c = 0; c < w; ++c) {
      const double raw = s.at[c];
      if (m.IsVoid(raw)) {
        scan.colConst[c] = 0;
        scan.rowConst[row] = 0;
        continue;
      }
      const double z = m.ToMetres(raw);
      ++scan.valid;
      scan.allMin = std::min(scan.allMin, z);
      scan.allMax = std::max(scan.allMax, z);
      if (z < scan.spikeBelow || z > scan.spikeAbove) {
        if (scan.firstSpikes.size() < 3)
          scan.firstSpikes.push_back({{static_cast<int>(s.rows.SourceCol(c) * toFullX),
                                       static_cast<int>(s.rows.SourceRow(row) * toFullY)},
                                      z});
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
  if (scan.spikes == scan.valid) {  // nothing is plausible: report nothing as a spike
    scan.spikes = 0;
    scan.firstSpikes.clear();
    scan.zMin = scan.allMin;
    scan.zMax = scan.allMax;
  }
  return true;
}

// Every cell of a raster up to kExactScanCells, else a decimated sample of
// about kSampleScanCells from the coarsest level that holds it; a level GDAL cannot read
// is passed over with a warning, the full raster's failure is a data Error.
CellScan ScanCells(Dem::Impl& m) {
  const double cells = static_cast<double>(m.info.width) * m.info.height;
  const bool sampled = cells > kExactScanCells;
  for (;;) {
    const SourceLevel& level = sampled ? m.LevelWithCells(kSampleScanCells) : m.levels[0];
    const int step = sampled
                         ? static_cast<int>(std::ceil(std::sqrt(static_cast<double>(level.width) *
                                                                level.height / kSampleScanCells)))
                         : 1;
    DecimatedRows rows(m.BandOf(level), {0, 0, level.width, level.height}, step,
                       level.overview < 0 ? m.mosaic.get() : nullptr);
    ScanRows s = !sampled && !m.prefetchedCells.empty()
                     ? ScanRows(std::move(rows), std::move(m.prefetchedCells))
                     : ScanRows(std::move(rows));
    CellScan scan;
    scan.sampled = sampled;
    if (SpikeThresholds(m, s, scan) && TallyCells(m, level, s, scan)) return scan;
    if (level.overview < 0)
      ThrowData(m.info.path + ": cannot read elevations: the file is truncated or damaged" +
                (s.why.empty() ? "" : " (" + s.why + ")"));
    m.info.warnings.push_back(m.MarkDamaged(level, s.why));
  }
}

// A constant strip of 0 or the raster's minimum along a border, several
// cells wide, is likely padding, not terrain: warn and name dem.nodata.
void WarnOfBorderStrips(Dem::Impl& m, const CellScan& scan) {
  DemInfo& info = m.info;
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
    const double z = m.ToMetres(raw);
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

// The steps of Dem::Open, in order.

// Checks that the path exists (through GDAL's virtual file systems too) and
// opens it as a raster; a VRT mosaic is mended when tiles are missing.
void OpenRaster(Dem::Impl& m) {
  const std::string& path = m.info.path;
  VSIStatBufL st;
  if (VSIStatL(path.c_str(), &st) != 0) ThrowData(path + ": no such file");
  if (VSI_ISDIR(st.st_mode)) ThrowData(path + ": is a folder, not a DEM file");
  GdalErrorScope errors;
  m.ds = GDALDataset::FromHandle(
      GDALOpenEx(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr));
  if (!m.ds) {
    std::string why = errors.Message();
    ThrowData(path + ": not a raster GDAL can read" + (why.empty() ? "" : " (" + why + ")"));
  }
  m.info.driver = m.ds->GetDriverName();
  if (m.info.driver == "VRT") m.ds = MendVrt(m.ds, path, m.info.warnings, m.info.missingFiles);
  m.info.width = m.ds->GetRasterXSize();
  m.info.height = m.ds->GetRasterYSize();
  if (m.ds->GetRasterCount() < 1 || m.info.width < 1 || m.info.height < 1)
    ThrowData(path + ": the raster has no pixels");
  m.band = m.ds->GetRasterBand(1);
  if (m.info.driver == "VRT") m.mosaic = Mosaic::Of(m.ds, path);
  if (m.mosaic) m.info.mosaicTiles = static_cast<int>(m.mosaic->Tiles());
}

// Refuses colour images and complex pixels; reads nodata, scale and offset.
void ReadElevationBand(Dem::Impl& m, const DemSource& source) {
  const std::string& path = m.info.path;
  GDALColorInterp ci = m.band->GetColorInterpretation();
  if (ci == GCI_PaletteIndex || ((ci == GCI_RedBand || ci == GCI_GreenBand || ci == GCI_BlueBand) &&
                                 m.ds->GetRasterCount() >= 3))
    ThrowData(path + ": looks like a colour image (" + GDALGetColorInterpretationName(ci) +
              " band), not an elevation raster");
  if (GDALDataTypeIsComplex(m.band->GetRasterDataType()))
    ThrowData(path + ": has complex-valued pixels, not elevations");
  int ok = 0;
  double nd = m.band->GetNoDataValue(&ok);
  if (ok) m.noData = nd;
  if (source.noData) m.noData = *source.noData;
  m.scale = m.band->GetScale(&ok);
  if (!ok || m.scale == 0.0) m.scale = 1.0;
  m.offset = m.band->GetOffset(&ok);
  if (!ok) m.offset = 0.0;
}

// A raster without a CRS, placed by dem.cell_size_m and dem.origin_m.
void PlaceInLocalFrame(Dem::Impl& m, const DemSource& source, bool hasGt) {
  const std::string& path = m.info.path;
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
  m.info.crsName = "local metric frame (the raster has no CRS)";
}

// The metric CRS to work in: dem.epsg, the raster's own when projected in
// metres, else the UTM zone of the raster's centre on WGS 84.
void ChooseTargetCrs(Dem::Impl& m, const DemSource& source) {
  const std::string& path = m.info.path;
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
    GdalErrorScope errors;
    OGRSpatialReference wgs84;
    wgs84.SetWellKnownGeogCS("WGS84");
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    glm::dvec2 c = ApplyGeoTransform(m.gt, m.info.width / 2.0, m.info.height / 2.0);
    double x = c.x, y = c.y;
    // A raster in WGS 84 longitude and latitude (SRTM's) is on the globe already.
    if (!m.sourceSrs.IsSame(&wgs84)) {
      std::unique_ptr<OGRCoordinateTransformation> toLonLat(
          OGRCreateCoordinateTransformation(&m.sourceSrs, &wgs84));
      if (!toLonLat || !toLonLat->Transform(1, &x, &y))
        ThrowData(path + ": cannot place the raster's centre on the globe (" + errors.Message() +
                  ")");
    }
    m.targetSrs.importFromEPSG((y >= 0 ? 32600 : 32700) + UtmZone(x, y));
  }
  m.targetSrs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  m.info.reprojected = !m.targetSrs.IsSame(&m.sourceSrs);
  m.info.crsName = CrsName(m.targetSrs);
  const char* code = m.targetSrs.GetAuthorityCode(nullptr);
  m.info.epsg = code ? std::atoi(code) : 0;
  char* wkt = nullptr;
  m.targetSrs.exportToWkt(&wkt);
  m.info.crsWkt = wkt ? wkt : "";
  CPLFree(wkt);
}

// Horizontal placement: the source CRS (the file's or dem.crs) and geotransform,
// or a local metric frame; then the CRS the control grid is in.
void PlaceHorizontally(Dem::Impl& m, const DemSource& source) {
  const std::string& path = m.info.path;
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
  if (!m.hasSourceSrs) return PlaceInLocalFrame(m, source, hasGt);
  if (source.cellSizeM || source.originM)
    ThrowUsage(path +
               ": dem.cell_size_m and dem.origin_m are only for rasters without a CRS; "
               "this one is in " +
               CrsName(*srs) + (source.crs ? " (dem.crs)" : ""));
  if (!hasGt)
    ThrowData(path + ": has a CRS but no geotransform (GCP-only rasters are not supported)");
  m.sourceSrs = *srs;
  m.sourceSrs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  m.info.sourceCrsName = CrsName(m.sourceSrs);
  ChooseTargetCrs(m, source);
}

// The raster's outline (pixel edges), densified, in the metric CRS, and the
// pixel size at its centre.
void TraceFootprint(Dem::Impl& m) {
  DemInfo& info = m.info;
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
      ThrowData(info.path + ": cannot reproject the raster's outline to " + info.crsName);
  }
  size_t n = xs.size() - 3;
  for (size_t k = 0; k < n; ++k) {
    info.footprint.push_back({xs[k], ys[k]});
    info.footprintBox.Extend({xs[k], ys[k]});
  }
  glm::dvec2 c0(xs[n], ys[n]), cx(xs[n + 1], ys[n + 1]), cy(xs[n + 2], ys[n + 2]);
  info.resolutionM = std::sqrt(glm::length(cx - c0) * glm::length(cy - c0));
}

// The cells of a plain raster the scan reads whole, read now; a failure is
// left for the scan to meet, in its turn.
void PrefetchCells(Dem::Impl& m) {
  if (m.mosaic || static_cast<double>(m.info.width) * m.info.height > kExactScanCells) return;
  ScanRows s(DecimatedRows(m.band, {0, 0, m.info.width, m.info.height}, 1));
  if (s.Read(m.info.height - 1)) m.prefetchedCells = std::move(s.all);
}

// Elevation range, spikes and border strips; reading the cells also proves
// the pixels are readable.
void InspectCells(Dem::Impl& m, const DemSource& source) {
  DemInfo& info = m.info;
  CellScan scan = ScanCells(m);
  m.ds->FlushCache(false);
  if (scan.valid == 0)
    ThrowData(info.path + ": has no elevation data: every cell is void (nodata)");
  info.spikeCells = scan.spikes;
  if (scan.spikes > 0) {
    std::string cells;
    for (const auto& [cell, z] : scan.firstSpikes)
      cells += (cells.empty() ? "" : ", ") + Num(z) + " m at column " + std::to_string(cell.x) +
               ", row " + std::to_string(cell.y);
    if (scan.spikes > scan.firstSpikes.size()) cells += ", ...";
    std::string what = info.path + ": " + std::to_string(scan.spikes) +
                       (scan.spikes == 1 ? " cell lies" : " cells lie") +
                       " far outside the elevation range of the rest (" + Num(scan.zMin) + " to " +
                       Num(scan.zMax) + " m" + (scan.sampled ? ", in a sample" : "") +
                       "): " + cells;
    if (source.dropSpikes) {
      m.dropSpikes = true;
      m.keepMinM = scan.spikeBelow;
      m.keepMaxM = scan.spikeAbove;
      info.spikesDropped = true;
      info.warnings.push_back(what + "; dem.drop_spikes treats them as voids");
    } else {
      info.warnings.push_back(what + "; set dem.drop_spikes = true to treat them as voids");
    }
  }
  info.zMinM = info.spikesDropped ? scan.zMin : scan.allMin;
  info.zMaxM = info.spikesDropped ? scan.zMax : scan.allMax;
  info.zRangeApproximate = scan.sampled;
  WarnOfBorderStrips(m, scan);
}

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

Dem::Impl::~Impl() {
  if (!ds) return;
  GdalErrorScope quiet;
  GDALClose(GDALDataset::ToHandle(ds));
}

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

Dem::Dem() : impl_(std::make_unique<Impl>()) {}
Dem::Dem(Dem&&) noexcept = default;
Dem& Dem::operator=(Dem&&) noexcept = default;
Dem::~Dem() = default;

const DemInfo& Dem::info() const {
  return impl_->info;
}

Dem Dem::Open(const DemSource& source) {
  // PROJ's first use in a process (its database opened, about 13 ms on any
  // thread, once) runs beside the drivers' registration and the cells' reading.
  static std::atomic<bool> projStarted{false};
  std::future<void> proj;
  if (!projStarted.exchange(true))
    proj = std::async(std::launch::async | std::launch::deferred, [] {
      CPLPushErrorHandler(CPLQuietErrorHandler);  // a broken PROJ is reported where it is used
      OGRSpatialReference wgs84;
      wgs84.importFromEPSG(4326);
      CPLPopErrorHandler();
    });
  EnsureGdalRegistered();
  Dem dem;
  Dem::Impl& m = *dem.impl_;
  m.info.path = source.path;
  OpenRaster(m);
  ReadElevationBand(m, source);
  PrefetchCells(m);
  if (proj.valid()) proj.get();
  PlaceHorizontally(m, source);
  TraceFootprint(m);
  m.SetVerticalUnit(source, m.hasSourceSrs ? &m.sourceSrs : nullptr);
  m.CheckRawSize();
  m.ListLevels();
  InspectCells(m, source);
  return dem;
}

}  // namespace penrelief::terrain
