// Inside the DEM reader (dem.cc opens and inspects, dem_levels.cc reads at the
// resolution asked for, dem_vrt.cc mends mosaics): the opened raster, its
// placement and its overview levels. Not for use outside render/terrain/dem*.cc.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <cpl_error.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include "core/big_vector.h"

#include "render/terrain/dem.h"

namespace penrelief::terrain {

// Collects GDAL's messages instead of letting it print, for the duration of a scope.
class GdalErrorScope {
 public:
  GdalErrorScope();
  ~GdalErrorScope();
  GdalErrorScope(const GdalErrorScope&) = delete;
  GdalErrorScope& operator=(const GdalErrorScope&) = delete;

  // The first error GDAL reported, as "GDAL: message", or empty.
  std::string Message() const { return first_.empty() ? std::string() : "GDAL: " + first_; }
  // Forgets what was reported so far.
  void Reset();

 private:
  static void CPL_STDCALL Handler(CPLErr level, CPLErrorNum, const char* msg);
  std::string first_;
};

// Registers GDAL's drivers once, silences its printing (errors reach the user
// through GdalErrorScope) and bounds its block cache (kGdalCacheBytes, unless
// GDAL_CACHEMAX is set), so reading a large raster does not fill memory.
void EnsureGdalRegistered();
inline constexpr long long kGdalCacheBytes = 16ll << 20;

// A window of source pixels on one level: columns [x0, x0 + w), rows [y0, y0 + h).
struct PixelWindow {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  size_t Cells() const { return static_cast<size_t>(w) * static_cast<size_t>(h); }
};

// One level of the raster: the full-resolution band (overview -1) or an overview.
struct SourceLevel {
  int overview = -1;
  int width = 0, height = 0;
  double resolutionM = 0.0;  // pixel size in the metric CRS (geometric mean)
};

std::string Num(double v);

// A VRT that only places whole tiles, as gdalbuildvrt writes a mosaic: each
// source a same-size window of one band of a file, no scaling, no overlaps
// (a source's NODATA pixels show the mosaic's nodata). Its rows are read from the tiles
// themselves, so the values are the mosaic's, pixel for pixel: GDAL's VRT
// reads a source with NODATA pixel by pixel (+29% on 16 tiles of a 5 m DEM),
// and its own decimation picks other pixels at the seams than one file does.
class Mosaic {
 public:
  // Null when `ds` is not such a mosaic (GDAL then reads it as any raster).
  static std::unique_ptr<Mosaic> Of(GDALDataset* ds, const std::string& path);
  Mosaic() = default;
  Mosaic(const Mosaic&) = delete;
  Mosaic& operator=(const Mosaic&) = delete;
  ~Mosaic();

  // Pixels x0 + step k (k < n) of each full-resolution row ys[r] into out[r n + k],
  // raw values as GDAL gives them for the mosaic (its nodata where no tile
  // is); false, with GDAL's message, when a tile cannot be read. The tiles are
  // read on StageThreads() threads, each its own tiles. Adds the pixels read to `cells`.
  bool ReadRows(const std::vector<int>& ys, int x0, int step, int n, double* out, size_t& cells,
                std::string& why);

  size_t Tiles() const { return tiles_.size(); }

 private:
  struct Tile {
    std::string path;
    int band = 1;
    int dstX = 0, dstY = 0, w = 0, h = 0;  // where it lies on the mosaic
    int srcX = 0, srcY = 0;                // its window's corner in the file
    std::optional<double> noData;          // the source's NODATA
    bool opened = false;                   // on first read
    bool direct = false;                   // read from the file itself, else through the VRT
    GDALDataset* ds = nullptr;             // when direct
  };
  // Opens a tile; it is read directly only where that gives the VRT's own
  // values: the same type, a NODATA compared exactly, the window inside the file.
  void Open(Tile& t);
  // Reads tile t's part of ReadRows' rows through `buf`.
  bool ReadTile(Tile& t, const std::vector<int>& ys, int x0, int step, int n, double* out,
                std::vector<unsigned char>& buf, size_t& cells, std::string& why);

  GDALRasterBand* vrtBand_ = nullptr;  // reads a tile of another type, exactly as the VRT does
  GDALDataType type_ = GDT_Unknown;
  double fill_ = 0.0;        // what GDAL gives where no tile lies
  std::vector<Tile> tiles_;  // by dstY, then dstX
};

struct Dem::Impl {
  GDALDataset* ds = nullptr;  // the raster (for a mended VRT, the mended copy)
  GDALRasterBand* band = nullptr;
  DemInfo info;
  double gt[6] = {0, 1, 0, 0, 0, 1};  // full-resolution pixel -> source coordinates
  bool hasSourceSrs = false;
  OGRSpatialReference sourceSrs;
  OGRSpatialReference targetSrs;  // meaningful when hasSourceSrs
  std::optional<double> noData;
  double scale = 1.0, offset = 0.0;
  // dem.drop_spikes: cells outside [keepMinM, keepMaxM] metres are voids wherever they are read.
  bool dropSpikes = false;
  double keepMinM = 0.0, keepMaxM = 0.0;
  std::vector<SourceLevel> levels;  // the full band first, then overviews from fine to coarse
  // Overviews found damaged while reading, so later reads skip them.
  mutable std::vector<uint8_t> damaged;
  // The full-resolution band read tile by tile, for a plain VRT mosaic.
  std::unique_ptr<Mosaic> mosaic;
  // Every cell of a raster scanned whole, read by Dem::Open while PROJ opens
  // on its own thread; the scan takes them (empty: it reads them itself).
  BigVector<double> prefetchedCells;

  ~Impl();

  void SetVerticalUnit(const DemSource& src, const OGRSpatialReference* srs);
  void CheckRawSize() const;
  void ListLevels();

  // Converts raw band values to metres (NaN stays NaN).
  double ToMetres(double raw) const { return (raw * scale + offset) * info.metresPerUnit; }
  bool IsVoid(double raw) const;
  // Void, or a spike dem.drop_spikes removes.
  bool IsDropped(double raw) const;

  // The band of a level, and its pixel -> source coordinates transform.
  GDALRasterBand* BandOf(const SourceLevel& level) const;
  void GeoTransformOf(const SourceLevel& level, double out[6]) const;
  // The coarsest level (not found damaged) whose pixels are at most `resolutionM`;
  // the full band when none is that fine.
  const SourceLevel& LevelFor(double resolutionM) const;
  // The coarsest level (not found damaged) with at least `cells` pixels; the full band when none.
  const SourceLevel& LevelWithCells(double cells) const;
  // Marks an overview damaged and says so, naming it and GDAL's message.
  std::string MarkDamaged(const SourceLevel& level, const std::string& why) const;
  std::string LevelName(const SourceLevel& level) const;
};

// Reads a window of one level, every `step`-th row and column: output pixel c
// is source pixel x0 + step c + step / 2, whose centre is the output pixel's
// when it is `step` source pixels wide with its origin offset by Offset()
// (the last partial step is left out). A band without overviews of its own
// (an overview, or a raster that has none) is decimated by GDAL in chunks of
// rows; any other is read one source row at a time at full width, so GDAL
// never chooses an overview on its own and a damaged one is read only where
// it was chosen.
class DecimatedRows {
 public:
  // With `mosaic` (the full-resolution level of a plain mosaic), rows are read from its tiles.
  DecimatedRows(GDALRasterBand* band, PixelWindow window, int step, Mosaic* mosaic = nullptr);
  int outW() const { return outW_; }
  int outH() const { return outH_; }
  int step() const { return step_; }
  // Source pixels from the window's corner to the output grid's origin: 0 for odd steps, 0.5 for
  // even.
  double Offset() const { return step_ / 2 + 0.5 - 0.5 * step_; }
  // The source column and row of output column c and row r.
  int SourceCol(int c) const { return win_.x0 + std::min(win_.w - 1, step_ * c + step_ / 2); }
  int SourceRow(int r) const { return win_.y0 + std::min(win_.h - 1, step_ * r + step_ / 2); }
  // Output row r (outW raw values), valid until the next call; null, with GDAL's message, on
  // failure.
  const double* Row(int r, std::string& why);
  // Source pixels in the rows read, at full width.
  size_t cellsRead() const { return cellsRead_; }

 private:
  bool ReadChunk(int r0, std::string& why);

  GDALRasterBand* band_;
  Mosaic* mosaic_;
  PixelWindow win_;
  int step_, outW_, outH_;
  bool gdalDecimates_;
  int chunkRows_, chunk0_ = -1;
  std::vector<double> chunk_, row_;
  size_t cellsRead_ = 0;
};

// Dem::Open's mosaic step: a VRT whose tiles are not all there is reopened
// without them (voids where they were), the missing files listed in
// `missing` and named in one warning. Returns the dataset to use (`ds`
// itself when nothing is missing; else `ds` is closed). A VRT none of whose
// tiles is there is a data Error.
GDALDataset* MendVrt(GDALDataset* ds, const std::string& path, std::vector<std::string>& warnings,
                     std::vector<std::string>& missing);

}  // namespace penrelief::terrain
