#include "lifelong_nav/sim/occupancy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "lifelong_nav/exceptions.h"

namespace lifelong_nav
{
namespace sim
{
OccupancyRaster rasterizeBoxes(const std::vector<BoxSpec>& boxes, double resolution, double margin, size_t max_cells)
{
  if (!(resolution > 0.0) || !std::isfinite(resolution) || !(margin >= 0.0) || !std::isfinite(margin))
    throw ArgumentError("occupancy grid: resolution must be > 0 and margin >= 0");
  OccupancyRaster g;
  g.resolution = resolution;
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const BoxSpec& b : boxes)
  {
    // Half extents of the rotated box along x and y.
    const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
    const double hx = 0.5 * (b.size_x * c + b.size_y * s), hy = 0.5 * (b.size_x * s + b.size_y * c);
    x0 = std::min(x0, b.x - hx);
    x1 = std::max(x1, b.x + hx);
    y0 = std::min(y0, b.y - hy);
    y1 = std::max(y1, b.y + hy);
  }
  if (boxes.empty())
    x0 = y0 = x1 = y1 = 0.0;
  g.origin_x = std::floor((x0 - margin) / resolution) * resolution;
  g.origin_y = std::floor((y0 - margin) / resolution) * resolution;
  const double w = std::ceil((x1 + margin - g.origin_x) / resolution), h = std::ceil((y1 + margin - g.origin_y) / resolution);
  if (!(w * h <= static_cast<double>(max_cells)))
    throw ArgumentError("occupancy grid: " + std::to_string(w) + " x " + std::to_string(h) + " cells at " +
                        std::to_string(resolution) + " m is more than " + std::to_string(max_cells));
  g.width = std::max(1, static_cast<int>(w));
  g.height = std::max(1, static_cast<int>(h));
  g.cells.assign(static_cast<size_t>(g.width) * static_cast<size_t>(g.height), 0);
  for (const BoxSpec& b : boxes)
  {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const double ac = std::abs(c), as = std::abs(s);
    const double hx = 0.5 * (b.size_x * ac + b.size_y * as), hy = 0.5 * (b.size_x * as + b.size_y * ac);
    const int i0 = std::max(0, static_cast<int>(std::floor((b.x - hx - g.origin_x) / resolution)));
    const int i1 = std::min(g.width - 1, static_cast<int>(std::floor((b.x + hx - g.origin_x) / resolution)));
    const int j0 = std::max(0, static_cast<int>(std::floor((b.y - hy - g.origin_y) / resolution)));
    const int j1 = std::min(g.height - 1, static_cast<int>(std::floor((b.y + hy - g.origin_y) / resolution)));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
      {
        // The cell centre in the box's own frame.
        const double dx = g.origin_x + (i + 0.5) * resolution - b.x, dy = g.origin_y + (j + 0.5) * resolution - b.y;
        const double u = c * dx + s * dy, v = -s * dx + c * dy;
        if (std::abs(u) <= 0.5 * b.size_x && std::abs(v) <= 0.5 * b.size_y)
          g.cells[static_cast<size_t>(j) * static_cast<size_t>(g.width) + static_cast<size_t>(i)] = 100;
      }
  }
  return g;
}
}  // namespace sim
}  // namespace lifelong_nav
