// Reading a DEM at the resolution asked for: the coarsest overview fine
// enough, else rows and columns decimated from a finer level, never the whole
// raster at full resolution when the grid is coarser; then GDAL's warp.
#include <algorithm>
#include <cmath>
#include <limits>

#include <gdal_alg.h>
#include <gdalwarper.h>

#include "core/error.h"
#include "render/terrain/dem_impl.h"

namespace penrelief::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Largest error of the approximate reprojection, in source pixels (gdalwarp's
// default is 0.125): a thousandth of a cell moves a bilinear height by at most
// a thousandth of the step between neighbouring cells, far under SRTM's 1 m.
constexpr double kApproxErrorPx = 1e-3;
// Source pixels per node spacing from which nodes take an area average.
constexpr double kAverageCells = 3.0;
// Source pixels around the grid's outline read beyond it, for the warp's
// kernel, besides two node spacings.
constexpr int kWindowMarginPx = 8;
// Cells per chunk of decimated rows; of a mosaic's rows, whose tiles are read in parallel.
constexpr int kChunkCells = 1 << 16;
constexpr int kMosaicChunkCells = 1 << 18;

struct GdalDatasetCloser {
  void operator()(GDALDataset* ds) const {
    if (ds) GDALClose(GDALDataset::ToHandle(ds));
  }
};
using OwnedDataset = std::unique_ptr<GDALDataset, GdalDatasetCloser>;

// What the warp reads from: a dataset, its pixel -> source transform, its nodata.
struct WarpSource {
  GDALDataset* ds = nullptr;
  double gt[6] = {0, 1, 0, 0, 0, 1};
  std::optional<double> noData;
  bool floatData = false;
  double resolutionM = 0.0;
};

}  // namespace

GDALRasterBand* Dem::Impl::BandOf(const SourceLevel& level) const {
  return level.overview < 0 ? band : band->GetOverview(level.overview);
}

void Dem::Impl::GeoTransformOf(const SourceLevel& level, double out[6]) const {
  const double sx = static_cast<double>(info.width) / level.width;
  const double sy = static_cast<double>(info.height) / level.height;
  const double g[6] = {gt[0], gt[1] * sx, gt[2] * sy, gt[3], gt[4] * sx, gt[5] * sy};
  std::copy(g, g + 6, out);
}

void Dem::Impl::ListLevels() {
  levels.assign(1, SourceLevel{-1, info.width, info.height, info.resolutionM});
  const int n = band->GetOverviewCount();
  for (int k = 0; k < n; ++k) {
    GDALRasterBand* ov = band->GetOverview(k);
    if (!ov || ov->GetXSize() < 1 || ov->GetYSize() < 1 || ov->GetXSize() >= info.width) continue;
    const double f = std::sqrt(static_cast<double>(info.width) / ov->GetXSize() *
                               static_cast<double>(info.height) / ov->GetYSize());
    levels.push_back({k, ov->GetXSize(), ov->GetYSize(), info.resolutionM * f});
  }
  std::stable_sort(
      levels.begin() + 1, levels.end(),
      [](const SourceLevel& a, const SourceLevel& b) { return a.resolutionM < b.resolutionM; });
  damaged.assign(levels.size(), 0);
  info.overviewResolutionsM.clear();
  for (size_t k = 1; k < levels.size(); ++k)
    info.overviewResolutionsM.push_back(levels[k].resolutionM);
}

const SourceLevel& Dem::Impl::LevelFor(double resolutionM) const {
  for (size_t k = levels.size(); k-- > 1;)
    if (!damaged[k] && levels[k].resolutionM <= resolutionM * (1.0 + 1e-9)) return levels[k];
  return levels[0];
}

const SourceLevel& Dem::Impl::LevelWithCells(double cells) const {
  for (size_t k = levels.size(); k-- > 1;)
    if (!damaged[k] && static_cast<double>(levels[k].width) * levels[k].height >= cells)
      return levels[k];
  return levels[0];
}

std::string Dem::Impl::LevelName(const SourceLevel& level) const {
  if (level.overview < 0) return "the full-resolution raster (" + Num(level.resolutionM) + " m)";
  return "overview " + std::to_string(level.overview + 1) + " (" + std::to_string(level.width) +
         " x " + std::to_string(level.height) + ", " + Num(level.resolutionM) + " m)";
}

std::string Dem::Impl::MarkDamaged(const SourceLevel& level, const std::string& why) const {
  for (size_t k = 1; k < levels.size(); ++k)
    if (levels[k].overview == level.overview) damaged[k] = 1;
  return info.path + ": " + LevelName(level) + " cannot be read" +
         (why.empty() ? "" : " (" + why + ")") + "; read from a finer level, decimated, instead";
}

bool Dem::Impl::IsVoid(double raw) const {
  return std::isnan(raw) ||
         (noData && (raw == *noData || (std::isnan(*noData) && std::isnan(raw))));
}

bool Dem::Impl::IsDropped(double raw) const {
  if (IsVoid(raw)) return true;
  if (!dropSpikes) return false;
  const double z = ToMetres(raw);
  return z < keepMinM || z > keepMaxM;
}

DecimatedRows::DecimatedRows(GDALRasterBand* band, PixelWindow window, int step, Mosaic* mosaic)
    : band_(band),
      mosaic_(mosaic),
      win_(window),
      step_(std::max(1, step)),
      outW_(std::max(1, window.w / step_)),
      outH_(std::max(1, window.h / step_)),
      gdalDecimates_(!mosaic && band->GetOverviewCount() == 0 && window.w >= step_ &&
                     window.h >= step_),
      chunkRows_(std::max(1, (mosaic ? kMosaicChunkCells : kChunkCells) / outW_)) {}

bool DecimatedRows::ReadChunk(int r0, std::string& why) {
  GdalErrorScope errors;
  const int rows = std::min(chunkRows_, outH_ - r0);
  chunk_.resize(static_cast<size_t>(rows) * outW_);
  CPLErr err = CE_None;
  if (gdalDecimates_) {
    // Nearest pixel centres: GDAL's output pixel c is source x0 + step c + step / 2.
    err = band_->RasterIO(GF_Read, win_.x0, win_.y0 + step_ * r0, outW_ * step_, rows * step_,
                          chunk_.data(), outW_, rows, GDT_Float64, 0, 0);
    cellsRead_ += static_cast<size_t>(rows) * outW_ * step_;
  } else if (mosaic_) {
    std::vector<int> ys(static_cast<size_t>(rows));
    for (int r = 0; r < rows; ++r) ys[r] = SourceRow(r0 + r);
    if (!mosaic_->ReadRows(ys, SourceCol(0), step_, outW_, chunk_.data(), cellsRead_, why)) {
      chunk0_ = -1;
      return false;
    }
  } else {
    row_.resize(static_cast<size_t>(win_.w));
    for (int r = 0; r < rows && err == CE_None; ++r) {
      err = band_->RasterIO(GF_Read, win_.x0, SourceRow(r0 + r), win_.w, 1, row_.data(), win_.w, 1,
                            GDT_Float64, 0, 0);
      cellsRead_ += static_cast<size_t>(win_.w);
      for (int c = 0; c < outW_; ++c)
        chunk_[static_cast<size_t>(r) * outW_ + c] =
            row_[static_cast<size_t>(SourceCol(c) - win_.x0)];
    }
  }
  if (err != CE_None || !errors.Message().empty()) {
    why = errors.Message();
    chunk0_ = -1;
    return false;
  }
  chunk0_ = r0;
  return true;
}

const double* DecimatedRows::Row(int r, std::string& why) {
  if (chunk0_ < 0 || r < chunk0_ || r >= chunk0_ + chunkRows_)
    if (!ReadChunk(r, why)) return nullptr;
  return chunk_.data() + static_cast<size_t>(r - chunk0_) * outW_;
}

namespace {

// The full-resolution pixels under the grid's nodes, one spacing out and a
// margin for the warp's kernel, clamped to the raster; empty when off it.
PixelWindow WindowAround(const Dem::Impl& m, const ControlGrid& grid) {
  const double s = grid.spacing;
  const glm::dvec2 lo = grid.origin - s, hi = grid.NodeXY(grid.nx - 1, grid.ny - 1) + s;
  std::vector<double> xs, ys;
  constexpr int kPerSide = 16;
  for (int k = 0; k <= kPerSide; ++k) {
    const double t = static_cast<double>(k) / kPerSide;
    for (glm::dvec2 p :
         {glm::dvec2(lo.x + t * (hi.x - lo.x), lo.y), glm::dvec2(lo.x + t * (hi.x - lo.x), hi.y),
          glm::dvec2(lo.x, lo.y + t * (hi.y - lo.y)), glm::dvec2(hi.x, lo.y + t * (hi.y - lo.y))}) {
      xs.push_back(p.x);
      ys.push_back(p.y);
    }
  }
  if (m.info.reprojected) {
    std::unique_ptr<OGRCoordinateTransformation> ct(
        OGRCreateCoordinateTransformation(const_cast<OGRSpatialReference*>(&m.targetSrs),
                                          const_cast<OGRSpatialReference*>(&m.sourceSrs)));
    std::vector<int> ok(xs.size(), 0);
    // Points that do not transform are left out; with none, the whole raster.
    if (!ct ||
        !ct->Transform(static_cast<int>(xs.size()), xs.data(), ys.data(), nullptr, ok.data()))
      return {0, 0, m.info.width, m.info.height};
    size_t kept = 0;
    for (size_t k = 0; k < xs.size(); ++k)
      if (ok[k]) xs[kept] = xs[k], ys[kept] = ys[k], ++kept;
    if (kept == 0) return {0, 0, m.info.width, m.info.height};
    xs.resize(kept);
    ys.resize(kept);
  }
  double inv[6];
  if (!GDALInvGeoTransform(const_cast<double*>(m.gt), inv))
    return {0, 0, m.info.width, m.info.height};
  double px0 = std::numeric_limits<double>::infinity(), py0 = px0, px1 = -px0, py1 = -px0;
  for (size_t k = 0; k < xs.size(); ++k) {
    const double px = inv[0] + xs[k] * inv[1] + ys[k] * inv[2];
    const double py = inv[3] + xs[k] * inv[4] + ys[k] * inv[5];
    px0 = std::min(px0, px), px1 = std::max(px1, px);
    py0 = std::min(py0, py), py1 = std::max(py1, py);
  }
  // Two node spacings (a reprojected outline bends between its samples, and
  // a decimated read drops its last partial step), and the kernel's pixels.
  const double margin = kWindowMarginPx + 2.0 * s / std::max(1e-9, m.info.resolutionM);
  const int x0 = static_cast<int>(std::clamp(std::floor(px0 - margin), 0.0, 1.0 * m.info.width));
  const int x1 = static_cast<int>(std::clamp(std::ceil(px1 + margin), 0.0, 1.0 * m.info.width));
  const int y0 = static_cast<int>(std::clamp(std::floor(py0 - margin), 0.0, 1.0 * m.info.height));
  const int y1 = static_cast<int>(std::clamp(std::ceil(py1 + margin), 0.0, 1.0 * m.info.height));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

// The window of full-resolution pixels on `level`, grown outward to whole pixels there.
PixelWindow OnLevel(const PixelWindow& w, const Dem::Impl& m, const SourceLevel& level) {
  const double sx = static_cast<double>(level.width) / m.info.width;
  const double sy = static_cast<double>(level.height) / m.info.height;
  const int x0 = static_cast<int>(std::floor(w.x0 * sx)),
            y0 = static_cast<int>(std::floor(w.y0 * sy));
  const int x1 = std::min(level.width, static_cast<int>(std::ceil((w.x0 + w.w) * sx)));
  const int y1 = std::min(level.height, static_cast<int>(std::ceil((w.y0 + w.h) * sy)));
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

// Copies a window of `level`, every `step`-th pixel, into a MEM raster: raw
// values in the band's type with its nodata, or, when spikes are dropped,
// Float64 with NaN for voids and spikes. Null with `why` when GDAL cannot read it.
OwnedDataset CopyWindow(const Dem::Impl& m, const SourceLevel& level, const PixelWindow& win,
                        int step, WarpSource& source, size_t& cellsRead, std::string& why) {
  DecimatedRows rows(m.BandOf(level), win, step, level.overview < 0 ? m.mosaic.get() : nullptr);
  const int outW = rows.outW(), outH = rows.outH();
  const GDALDataType type = m.dropSpikes ? GDT_Float64 : m.band->GetRasterDataType();
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  OwnedDataset copy(mem->Create("", outW, outH, 1, type, nullptr));
  if (!copy)
    ThrowData(m.info.path + ": out of memory for a " + std::to_string(outW) + " x " +
              std::to_string(outH) + " window of the DEM");
  GDALRasterBand* out = copy->GetRasterBand(1);
  std::vector<double> row(static_cast<size_t>(outW));
  for (int r = 0; r < outH; ++r) {
    const double* in = rows.Row(r, why);
    if (!in) {
      cellsRead += rows.cellsRead();
      return nullptr;
    }
    for (int c = 0; c < outW; ++c) row[c] = m.dropSpikes && m.IsDropped(in[c]) ? kNaN : in[c];
    if (out->RasterIO(GF_Write, 0, r, outW, 1, row.data(), outW, 1, GDT_Float64, 0, 0) != CE_None)
      ThrowData(m.info.path + ": cannot copy elevations into memory");
  }
  cellsRead += rows.cellsRead();
  double lg[6];
  m.GeoTransformOf(level, lg);
  const double x = win.x0 + rows.Offset(), y = win.y0 + rows.Offset();
  const double g[6] = {lg[0] + x * lg[1] + y * lg[2], lg[1] * step, lg[2] * step,
                       lg[3] + x * lg[4] + y * lg[5], lg[4] * step, lg[5] * step};
  std::copy(g, g + 6, source.gt);
  source.ds = copy.get();
  source.noData = m.dropSpikes ? std::optional<double>(kNaN) : m.noData;
  source.floatData = m.dropSpikes || GDALDataTypeIsFloating(type);
  source.resolutionM = level.resolutionM * step;
  return copy;
}

// Warps `source` onto the grid's nodes (NaN where no data reaches): area
// averaging when a node spacing holds kAverageCells source pixels or more,
// bilinear otherwise (exact on a plane; an average over fewer, partly covered
// pixels is off by the slope times a fraction of a pixel).
// False, with GDAL's message, when the source cannot be read.
bool WarpInto(const Dem::Impl& m, const WarpSource& source, ControlGrid& grid, std::string& why) {
  GdalErrorScope errors;
  const int nx = grid.nx, ny = grid.ny;
  const double spacing = grid.spacing;
  // Pixel centres sit on the nodes; GDAL's row 0 is the northern row.
  const double top = grid.origin.y + (ny - 1) * spacing;
  double dstGt[6] = {grid.origin.x - spacing / 2, spacing, 0.0, top + spacing / 2, 0.0, -spacing};
  // Empty SRS on both sides means geotransforms only (same CRS, or no CRS at all).
  OGRSpatialReference none;
  const OGRSpatialReference* srcSrs = m.info.reprojected ? &m.sourceSrs : &none;
  const OGRSpatialReference* dstSrs = m.info.reprojected ? &m.targetSrs : &none;
  void* transformer = GDALCreateGenImgProjTransformer4(
      OGRSpatialReference::ToHandle(const_cast<OGRSpatialReference*>(srcSrs)), source.gt,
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
  wo->hSrcDS = GDALDataset::ToHandle(source.ds);
  wo->nBandCount = 1;
  wo->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panSrcBands[0] = 1;
  wo->eWorkingDataType = GDT_Float64;
  wo->eResampleAlg = spacing >= kAverageCells * source.resolutionM ? GRA_Average : GRA_Bilinear;
  if (source.noData || source.floatData) {
    wo->padfSrcNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
    wo->padfSrcNoDataReal[0] = source.noData.value_or(kNaN);
  }
  wo->padfDstNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  wo->padfDstNoDataReal[0] = kNaN;
  // GDAL's own threads split the rows; each node is computed alone, so the
  // grid is the same for any thread count.
  wo->papszWarpOptions = CSLSetNameValue(wo->papszWarpOptions, "NUM_THREADS", "ALL_CPUS");
  wo->pfnTransformer = transform;
  wo->pTransformerArg = transformArg;
  // Warped straight into the grid, in one region: GDAL scales its kernel by
  // each region's source window, so bands of rows moved N57E011's heights by up to 47 m.
  GDALWarpOperation op;
  CPLErr err = op.Initialize(wo);
  if (err == CE_None) err = op.WarpRegionToBuffer(0, 0, nx, ny, grid.z.data(), GDT_Float64);
  GDALDestroyTransformer(transformArg);
  wo->pTransformerArg = nullptr;
  GDALDestroyWarpOptions(wo);
  why = errors.Message();
  return err == CE_None && why.empty();
}

}  // namespace

ControlGrid Dem::Resample(glm::dvec2 origin, int nx, int ny, double spacing,
                          ReadReport* report) const {
  const Impl& m = *impl_;
  ControlGrid grid;
  grid.nx = nx;
  grid.ny = ny;
  grid.spacing = spacing;
  grid.origin = origin;
  grid.z.assign(static_cast<size_t>(nx) * ny, kNaN);
  ReadReport local;
  ReadReport& r = report ? *report : local;
  r = ReadReport{};
  const PixelWindow window = WindowAround(m, grid);
  if (window.Cells() == 0) return grid;

  // Two source pixels per node and axis are enough for the average the warp takes.
  const double wanted = spacing / kReadSamplesPerNode;
  for (;;) {
    const SourceLevel& level = m.LevelFor(wanted);
    const PixelWindow win = OnLevel(window, m, level);
    // Whole steps, so each sample sits at the centre of the pixel it stands for.
    const int step = static_cast<int>(std::floor(wanted / level.resolutionM + 1e-9));
    WarpSource source;
    OwnedDataset copy;
    std::string why;
    bool read = true;
    if (level.overview < 0 && step < 2 && !m.dropSpikes) {
      // The raster itself, at its own resolution: GDAL reads only the window it needs.
      source.ds = m.ds;
      std::copy(m.gt, m.gt + 6, source.gt);
      source.noData = m.noData;
      source.floatData = GDALDataTypeIsFloating(m.band->GetRasterDataType());
      source.resolutionM = level.resolutionM;
      r.cellsRead += win.Cells();
    } else {
      copy = CopyWindow(m, level, win, step, source, r.cellsRead, why);
      read = copy != nullptr;
    }
    if (read && WarpInto(m, source, grid, why)) {
      r.overview = level.overview;
      r.level = m.LevelName(level);
      r.levelResolutionM = level.resolutionM;
      r.readResolutionM = source.resolutionM;
      break;
    }
    if (level.overview < 0)
      ThrowData(m.info.path + ": cannot read elevations: the file is truncated or damaged" +
                (why.empty() ? "" : " (" + why + ")"));
    r.warnings.push_back(m.MarkDamaged(level, why));
    std::fill(grid.z.begin(), grid.z.end(), kNaN);
  }

  // The blocks read are not needed again: give their memory back.
  m.ds->FlushCache(false);
  // North-first rows to the grid's south-first ones, raw values to metres.
  for (int row = 0; row < ny / 2; ++row)
    std::swap_ranges(grid.z.begin() + static_cast<long>(row) * nx,
                     grid.z.begin() + static_cast<long>(row + 1) * nx,
                     grid.z.begin() + static_cast<long>(ny - 1 - row) * nx);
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
        OGRCreateCoordinateTransformation(const_cast<OGRSpatialReference*>(&m.targetSrs),
                                          const_cast<OGRSpatialReference*>(&m.sourceSrs)));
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
    if (m.IsDropped(raw)) return std::nullopt;
  double fx = std::clamp(px - x0, 0.0, 1.0), fy = std::clamp(py - y0, 0.0, 1.0);
  double raw = (v[0] * (1 - fx) + v[1] * fx) * (1 - fy) + (v[2] * (1 - fx) + v[3] * fx) * fy;
  return m.ToMetres(raw);
}

}  // namespace penrelief::terrain
