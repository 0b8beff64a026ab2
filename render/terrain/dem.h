// DEM ingest through GDAL: any raster GDAL reads (GeoTIFF, USGS native DEM,
// SRTM HGT, ESRI ASCII grid, ...) is opened, placed in a metric CRS, and
// resampled onto a control grid. This is the I/O edge: errors are thrown as
// penrelief::Error with the file named; everything after it is pure.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "render/terrain/control_grid.h"
#include "render/terrain/geometry.h"
#include "render/terrain/vertical_units.h"

namespace penrelief::terrain {

// Where the elevations come from, as the scene states it.
struct DemSource {
  std::string path;
  std::optional<int> epsg;            // metric CRS to work in; default below
  std::optional<double> cellSizeM;    // required for rasters without a CRS
  std::optional<glm::dvec2> originM;  // upper-left corner for rasters without a CRS
  std::optional<std::string> crs;     // dem.crs: the raster's CRS (any GDAL accepts), assigned
  std::optional<double> noData;       // dem.nodata: overrides the file's nodata value
  std::optional<std::string> verticalUnit;  // dem.vertical_unit: overrides what the file states
  bool dropSpikes = false;                  // dem.drop_spikes: implausible cells become voids
};

// Facts about an opened DEM, in the metric CRS the scene works in.
struct DemInfo {
  std::string path;
  std::string driver;         // GDAL's short driver name
  int width = 0, height = 0;  // source pixels
  std::string sourceCrsName;  // empty when the raster has none
  std::string crsName;        // the metric CRS of the control grid
  std::string crsWkt;         // empty for a local metric frame
  int epsg = 0;               // 0 when the CRS has no EPSG code
  bool reprojected = false;
  std::string verticalUnit;        // as the file (or dem.vertical_unit) states it
  std::string verticalUnitSource;  // where the unit came from, e.g. "band unit", "metadata UNITS"
  double metresPerUnit = 1.0;      // vertical unit conversion applied
  size_t spikeCells = 0;           // cells far outside the robust range (see Dem::Open)
  bool spikesDropped = false;      // dem.drop_spikes made them voids
  std::vector<std::string> warnings;  // ingest warnings: assumed units, border strips, spikes
  double zMinM = 0.0, zMaxM = 0.0;    // elevation range over valid cells, metres
  bool zRangeApproximate = false;     // sampled from a large raster (GDAL approximate statistics)
  double resolutionM = 0.0;           // source pixel size in the metric CRS (geometric mean)
  std::vector<glm::dvec2> footprint;  // the raster's outline in the metric CRS
  Box2 footprintBox;
  std::vector<double> overviewResolutionsM;  // the file's overviews, fine to coarse
  std::vector<std::string> missingFiles;     // tiles of a mosaic that are not there
  int mosaicTiles = 0;  // tiles of a plain VRT mosaic, read directly (0: GDAL reads the raster)
};

// What one Dem::Resample read, and from which level of the file.
struct ReadReport {
  int overview = -1;                  // -1: the full-resolution raster
  std::string level;                  // as messages name it: "overview 2 (3204 x 5679, 20 m)"
  double levelResolutionM = 0.0;      // pixel size of that level
  double readResolutionM = 0.0;       // after decimation, what the warp averaged
  size_t cellsRead = 0;               // source pixels read
  std::vector<std::string> warnings;  // damaged overviews passed over
};

// Source pixels per node spacing that a resample reads (per axis), at least.
inline constexpr double kReadSamplesPerNode = 2.0;

class Dem {
 public:
  // Opens and inspects a DEM: a file or any GDAL virtual file system path
  // (/vsicurl/, /vsizip/, /vsimem/, ...). Missing, unreadable, damaged,
  // truncated (raw formats are checked against their headers) or all-void
  // files are data Errors; contradictory scene settings are usage Errors. A
  // VRT mosaic with missing tiles opens without them, each named in a
  // warning. Every cell is scanned once, or a sample of about
  // kSampleScanCells from the coarsest overview that holds it: cells more than
  // kSpikeIqrFactor interquartile ranges beyond the quartiles are reported
  // (voids wherever read with dropSpikes), and a constant strip of 0 or the
  // minimum along a border, kBorderStripCells or more wide, is reported.
  static Dem Open(const DemSource& source);

  Dem(Dem&&) noexcept;
  Dem& operator=(Dem&&) noexcept;
  ~Dem();

  const DemInfo& info() const;

  // Resamples onto nx x ny nodes at `spacing` metres from the south-west node
  // `origin` (CRS coordinates): area-averaging when a spacing holds 3 source
  // pixels or more, bilinear otherwise. Only the window under the nodes is read,
  // at about kReadSamplesPerNode pixels per spacing: from the coarsest
  // overview that fine, else decimated (nearest pixel) from a finer level. An
  // overview GDAL cannot read is passed over for a finer level, with a
  // warning in `report`. Nodes without data are NaN; elevations are true
  // metres. Throws a data Error when the full-resolution raster cannot be read.
  ControlGrid Resample(glm::dvec2 origin, int nx, int ny, double spacing,
                       ReadReport* report = nullptr) const;

  // Elevation in metres at a CRS point, bilinear over source pixels; nullopt
  // outside the raster or next to a void.
  std::optional<double> ElevationAt(glm::dvec2 xy) const;

  // The reader's insides (render/terrain/dem_impl.h), for its own files only.
  struct Impl;

 private:
  Dem();
  std::unique_ptr<Impl> impl_;
};

// The UTM zone number (1-60) for a longitude and latitude, with the Norway and
// Svalbard exceptions.
int UtmZone(double lonDeg, double latDeg);

// Spike and border-strip thresholds of Dem::Open.
inline constexpr double kSpikeIqrFactor = 10.0;
inline constexpr int kBorderStripCells = 3;
// Rasters with more cells than kExactScanCells are scanned in a sample of
// about kSampleScanCells (whole rows are read, so a sample of S cells of a W x
// H raster reads about sqrt(W H S) of them).
inline constexpr double kExactScanCells = 4e6;
inline constexpr double kSampleScanCells = 1e6;

// A point in WGS 84 degrees (longitude, latitude) in the DEM's metric CRS.
// Throws a data Error when the DEM has only a local metric frame.
glm::dvec2 LonLatToCrs(const DemInfo& info, glm::dvec2 lonLat);

}  // namespace penrelief::terrain
