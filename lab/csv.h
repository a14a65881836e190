#pragma once
// Reading the lab's own CSV files (progress.csv of a run).
#include <filesystem>
#include <string>
#include <vector>

namespace sparring::lab {

// Non-empty fields of text separated by sep.
std::vector<std::string> splitFields(const std::string& text, char sep);

// Column `name` of every row of a progress.csv (NaN where empty); with steps, also
// the second column (environment steps) of every row. Throws naming the file.
std::vector<double> csvColumn(const std::filesystem::path& file, const std::string& name,
                              std::vector<double>* steps = nullptr);

}  // namespace sparring::lab
