/// @file occupancy.h
/// A world's walls and obstacles as an occupancy grid (ROS-free): the floor plan that amcl or move_base users
/// expect on `map` (nav_msgs/OccupancyGrid conventions: row-major from the origin, 100 occupied, 0 free).
#pragma once

#include <cstdint>
#include <vector>

#include "lifelong_nav/sim/world_file.h"

namespace lifelong_nav
{
namespace sim
{
struct OccupancyRaster
{
  double resolution = 0.05;  ///< m per cell
  double origin_x = 0.0;     ///< m, world position of cell (0, 0)'s corner
  double origin_y = 0.0;     ///< m
  int width = 0;             ///< cells along x
  int height = 0;            ///< cells along y
  std::vector<int8_t> cells; ///< width × height, row-major (y rows), 100 = occupied, 0 = free
};

/// Rasterise `boxes` (walls and obstacles) at `resolution` metres, with `margin` metres of free floor around their
/// bounding box. A cell is occupied when its centre lies inside a box. Throws ArgumentError for a resolution that is
/// not positive, or a grid of more than `max_cells` cells.
OccupancyRaster rasterizeBoxes(const std::vector<BoxSpec>& boxes, double resolution, double margin = 0.5,
                               size_t max_cells = 64u * 1024u * 1024u);
}  // namespace sim
}  // namespace lifelong_nav
