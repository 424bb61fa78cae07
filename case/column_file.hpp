// A column read from a grain list (case parameter column.from_file) instead of deposited. Three layouts,
// told apart by their first lines:
//   - CSV: a header naming the columns x, y and r (any order, other columns ignored), then one grain per
//     line, metres;
//   - the authors' grain state (cb-geo/2d-lbm-dem, src/main.c, write_DEM): 28 whitespace-separated columns
//     "i r x1 x2 x3 v1 v2 v3 ...", SI units; r, x1 and x2 are read, velocities are not (the column starts at
//     rest);
//   - the authors' sample file (the same code's read_sample): a comment line, the grain count, then one line
//     "r x y;" per grain in units of their length scale r = 1e-3 m.
// Every bad file is an InputError on column.from_file naming the file, the line and the value. LAMMPS-free.
#pragma once

#include <string>
#include <vector>

#include "case/measure.hpp"

namespace runout {

/// Discs may overlap each other, and their edges pass below the base or left of the left wall, by at most
/// this fraction of the smaller radius (resting contacts overlap by ~1e-4 r; more is an ill-formed column).
inline constexpr double kColumnFileOverlapTolerance = 0.01;

/// The authors' length unit of a sample file (their `real r = 1e-3`, read_sample multiplies by it).
inline constexpr double kAuthorsSampleUnit_m = 1e-3;

struct ColumnFile {
  std::string format;                // "csv", "authors_state" or "authors_sample"
  std::vector<measure::Disc> discs;  // centres and radii [m], in the file's order
  std::vector<int> lines;            // the file line of each disc (1-based)
  std::string sha256;                // of the file's bytes
  double length = 0.0;               // max(x + r): the column's L_i, from the left wall at x = 0 [m]
  double height = 0.0;               // max(y + r): H_i, from the base at y = 0 [m]
};

/// Reads and checks `path`: every line parsed, r > 0, no disc beyond the base or the left wall and no pair
/// overlapping by more than kColumnFileOverlapTolerance, at least one grain. Throws InputError naming
/// column.from_file, "PATH line N: VALUE" and what was expected.
ColumnFile read_column_file(const std::string& path);

}  // namespace runout
