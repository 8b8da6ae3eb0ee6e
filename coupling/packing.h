// Packings (ball centres and radii, m) in CSV (header x_m,y_m,z_m,radius_m) or HDF5 (datasets centers
// N x 3 and radii N). The format follows the extension: .csv, or .h5/.hdf5.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "dem/config.h"

namespace rockcreep::coupling {

// A bad packing file. what() is "<file>:<line>: <message>" for CSV (line 1 is the header) and
// "<file>: row <i>: <message>" for HDF5 (row 0 is the first ball); line/row is -1 for file-wide problems.
class PackingError : public std::runtime_error {
 public:
  PackingError(std::string file, long line, std::string message, bool is_row = false);
  const std::string &file() const { return file_; }
  long line() const { return line_; }
  const std::string &message() const { return message_; }

 private:
  std::string file_;
  long line_;
  std::string message_;
};

dem::Packing read_packing(const std::filesystem::path &path);
// Written atomically (temporary name, then rename).
void write_packing(const std::filesystem::path &path, const dem::Packing &packing);

dem::Packing read_packing_csv(const std::filesystem::path &path);
dem::Packing read_packing_hdf5(const std::filesystem::path &path);
void write_packing_csv(const std::filesystem::path &path, const dem::Packing &packing);
void write_packing_hdf5(const std::filesystem::path &path, const dem::Packing &packing);

// Throws PackingError (naming `file`) unless `packing` can become a specimen of `specimen`'s size: at
// least two balls (a specimen is balls bonded to each other), and balls that fill at least 20% of the
// specimen's volume (a porosity below 0.8, the loosest dem.genesis.target_porosity): genesis grows the
// balls of an imported packing by a few percent at most, so sparser balls never touch, and every one of
// them would be removed as a floater. (The engine's own checks, dem::validate, refuse balls outside the
// specimen, balls wider than half of it, nested or coincident balls, and more ball volume than the
// specimen holds.)
void check_packing_fills(const dem::Packing &packing, const dem::Specimen &specimen, const std::string &file);

// True for .csv, .h5 and .hdf5.
bool is_packing_extension(const std::filesystem::path &path);

}  // namespace rockcreep::coupling
