#include "render/dem.h"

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

namespace penrelief {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Rasters larger than this get approximate (overview or sampled) min/max statistics.
constexpr double kExactStatsPixels = 16e6;
constexpr int kFootprintSamplesPerSide = 64;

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

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Metres per vertical unit for the unit names GDAL drivers report; nullopt when unknown.
std::optional<double> MetresPerVerticalUnit(const std::string& unit) {
  std::string u = Lower(unit);
  if (u.empty() || u == "m" || u == "metre" || u == "meter" || u == "metres" || u == "meters")
    return 1.0;
  if (u == "ft" || u == "foot" || u == "feet" || u == "international foot") return 0.3048;
  if (u == "us survey foot" || u == "ftus" || u == "us-ft" || u == "foot_us" ||
      u == "us_survey_foot" || u == "survey foot")
    return 1200.0 / 3937.0;
  if (u == "cm") return 0.01;
  if (u == "dm") return 0.1;
  if (u == "km") return 1000.0;
  return std::nullopt;
}

std::string CrsName(const OGRSpatialReference& srs) {
  const char* name = srs.GetName();
  std::string s = name ? name : "";
  const char* code = srs.GetAuthorityCode(nullptr);
  const char* auth = srs.GetAuthorityName(nullptr);
  if (code && auth) s += std::string(" (") + auth + ":" + code + ")";
  return s.empty() ? "unnamed CRS" : s;
}

glm::dvec2 ApplyGeoTransform(const double* gt, double px, double py) {
  return {gt[0] + px * gt[1] + py * gt[2], gt[3] + px * gt[4] + py * gt[5]};
}

}  // namespace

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
  GDALRasterBand* band = nullptr;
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
    GDALClose(ds);
  }

  // Converts raw band values to metres in place (NaN stays NaN).
  double ToMetres(double raw) const { return (raw * scale + offset) * info.metresPerUnit; }
  bool IsVoid(double raw) const {
    return std::isnan(raw) ||
           (noData && (raw == *noData || (std::isnan(*noData) && std::isnan(raw))));
  }
};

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

  // Vertical units and scaling.
  int ok = 0;
  double nd = m.band->GetNoDataValue(&ok);
  if (ok) m.noData = nd;
  m.scale = m.band->GetScale(&ok);
  if (!ok || m.scale == 0.0) m.scale = 1.0;
  m.offset = m.band->GetOffset(&ok);
  if (!ok) m.offset = 0.0;
  info.verticalUnit = m.band->GetUnitType() ? m.band->GetUnitType() : "";
  std::optional<double> mpu = MetresPerVerticalUnit(info.verticalUnit);
  if (!mpu) ThrowData(path + ": unknown vertical unit '" + info.verticalUnit + "'");
  info.metresPerUnit = *mpu;

  // Horizontal placement.
  const OGRSpatialReference* srs = m.ds->GetSpatialRef();
  m.hasSourceSrs = srs && !srs->IsEmpty();
  bool hasGt = m.ds->GetGeoTransform(m.gt) == CE_None;
  if (!m.hasSourceSrs) {
    if (!source.cellSizeM)
      ThrowData(path +
                ": the raster has no coordinate reference system; set dem.cell_size_m "
                "(and dem.origin_m if needed) in the scene");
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
                 CrsName(*srs));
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

  // Elevation range: reading it also proves the pixels are readable.
  bool approx = static_cast<double>(info.width) * info.height > kExactStatsPixels;
  double minMax[2] = {0, 0};
  errors.Reset();
  CPLErr err = GDALComputeRasterMinMax(GDALRasterBand::ToHandle(m.band), approx, minMax);
  std::string why = errors.Message();
  if (err != CE_None || !why.empty()) {
    if (why.find("no valid pixels") != std::string::npos ||
        why.find("valid pixel") != std::string::npos)
      ThrowData(path + ": has no elevation data: every cell is void (nodata)");
    ThrowData(path + ": cannot read elevations: the file is truncated or damaged" +
              (why.empty() ? "" : " (" + why + ")"));
  }
  double a = m.ToMetres(minMax[0]), b = m.ToMetres(minMax[1]);
  if (!std::isfinite(a) || !std::isfinite(b))
    ThrowData(path + ": has no elevation data: every cell is void (nodata)");
  info.zMinM = std::min(a, b);
  info.zMaxM = std::max(a, b);
  info.zRangeApproximate = approx;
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

  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  std::unique_ptr<GDALDataset> dst(mem->Create("", nx, ny, 1, GDT_Float64, nullptr));
  // Pixel centres sit on the nodes; row 0 is the northern row.
  double top = origin.y + (ny - 1) * spacing;
  double dstGt[6] = {origin.x - spacing / 2, spacing, 0.0, top + spacing / 2, 0.0, -spacing};
  dst->SetGeoTransform(dstGt);
  GDALRasterBand* dstBand = dst->GetRasterBand(1);
  dstBand->SetNoDataValue(kNaN);

  // Empty SRS on both sides means geotransforms only (same CRS, or no CRS at all).
  OGRSpatialReference none;
  const OGRSpatialReference* srcSrs = m.info.reprojected ? &m.sourceSrs : &none;
  const OGRSpatialReference* dstSrs = m.info.reprojected ? &m.targetSrs : &none;
  void* transformer = GDALCreateGenImgProjTransformer4(
      OGRSpatialReference::ToHandle(const_cast<OGRSpatialReference*>(srcSrs)), m.gt,
      OGRSpatialReference::ToHandle(const_cast<OGRSpatialReference*>(dstSrs)), dstGt, nullptr);
  if (!transformer)
    ThrowData(m.info.path + ": cannot set up resampling (" + errors.Message() + ")");

  GDALWarpOptions* wo = GDALCreateWarpOptions();
  wo->hSrcDS = GDALDataset::ToHandle(m.ds);
  wo->hDstDS = GDALDataset::ToHandle(dst.get());
  wo->nBandCount = 1;
  wo->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panSrcBands[0] = 1;
  wo->panDstBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panDstBands[0] = 1;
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
  wo->papszWarpOptions = CSLSetNameValue(wo->papszWarpOptions, "INIT_DEST", "NO_DATA");
  wo->pfnTransformer = GDALGenImgProjTransform;
  wo->pTransformerArg = transformer;

  GDALWarpOperation op;
  CPLErr err = op.Initialize(wo);
  if (err == CE_None) err = op.ChunkAndWarpImage(0, 0, nx, ny);
  GDALDestroyGenImgProjTransformer(transformer);
  wo->pTransformerArg = nullptr;
  GDALDestroyWarpOptions(wo);
  std::string why = errors.Message();
  if (err != CE_None || !why.empty())
    ThrowData(m.info.path + ": cannot read elevations: the file is truncated or damaged" +
              (why.empty() ? "" : " (" + why + ")"));

  std::vector<double> rows(static_cast<size_t>(nx) * ny);
  if (dstBand->RasterIO(GF_Read, 0, 0, nx, ny, rows.data(), nx, ny, GDT_Float64, 0, 0) != CE_None)
    ThrowData(m.info.path + ": resampling failed (" + errors.Message() + ")");
  for (int r = 0; r < ny; ++r) {
    int j = ny - 1 - r;
    for (int i = 0; i < nx; ++i) {
      double raw = rows[static_cast<size_t>(r) * nx + i];
      grid.at(i, j) = std::isnan(raw) ? kNaN : m.ToMetres(raw);
    }
  }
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

}  // namespace penrelief
