#include "lab/csv.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sparring::lab {

namespace fs = std::filesystem;

std::vector<std::string> splitFields(const std::string& text, char sep) {
  std::vector<std::string> out;
  std::stringstream in(text);
  std::string part;
  while (std::getline(in, part, sep))
    if (!part.empty()) out.push_back(part);
  return out;
}

std::vector<double> csvColumn(const fs::path& file, const std::string& name, std::vector<double>* steps) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::string line;
  std::getline(in, line);
  const auto header = splitFields(line, ',');
  const auto at = std::find(header.begin(), header.end(), name);
  if (at == header.end()) throw std::runtime_error(file.string() + ": no column '" + name + "'");
  const size_t col = at - header.begin();
  std::vector<double> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) cells.push_back(cell);
    out.push_back(col < cells.size() && !cells[col].empty() ? std::strtod(cells[col].c_str(), nullptr) : std::nan(""));
    if (steps) steps->push_back(cells.size() > 1 ? std::strtod(cells[1].c_str(), nullptr) : std::nan(""));
  }
  return out;
}

}  // namespace sparring::lab
