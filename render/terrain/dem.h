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
};

class Dem {
 public:
  // Opens and inspects a DEM. Missing, unreadable, damaged, truncated (raw
  // formats are checked against their headers) or all-void files are data
  // Errors; contradictory scene settings are usage Errors. Every cell is
  // scanned once (a sample of very large rasters): cells more than
  // kSpikeIqrFactor interquartile ranges beyond the quartiles are reported
  // (dropped with dropSpikes), and a constant strip of 0 or the minimum along
  // a border, kBorderStripCells or more wide, is reported.
  static Dem Open(const DemSource& source);

  Dem(Dem&&) noexcept;
  Dem& operator=(Dem&&) noexcept;
  ~Dem();

  const DemInfo& info() const;

  // Resamples onto nx x ny nodes at `spacing` metres from the south-west node
  // `origin` (CRS coordinates): area-averaging when the spacing is coarser than
  // the source, bilinear otherwise. Nodes without data are NaN; elevations are
  // true metres. Throws a data Error when the file cannot be read.
  ControlGrid Resample(glm::dvec2 origin, int nx, int ny, double spacing) const;

  // Elevation in metres at a CRS point, bilinear over source pixels; nullopt
  // outside the raster or next to a void.
  std::optional<double> ElevationAt(glm::dvec2 xy) const;

 private:
  Dem();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The UTM zone number (1-60) for a longitude and latitude, with the Norway and
// Svalbard exceptions.
int UtmZone(double lonDeg, double latDeg);

// Spike and border-strip thresholds of Dem::Open.
inline constexpr double kSpikeIqrFactor = 10.0;
inline constexpr int kBorderStripCells = 3;

// A point in WGS 84 degrees (longitude, latitude) in the DEM's metric CRS.
// Throws a data Error when the DEM has only a local metric frame.
glm::dvec2 LonLatToCrs(const DemInfo& info, glm::dvec2 lonLat);

}  // namespace penrelief::terrain
