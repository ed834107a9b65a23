#include "server/cli/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "engine/core/error.h"

namespace affmap::server::cli {
namespace {

struct Row {
  std::size_t line = 0;
  std::vector<std::string> cells;
};

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

bool parse_number(const std::string& cell, double& value) {
  if (cell.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(cell.c_str(), &end);
  return end == cell.c_str() + cell.size() && errno != ERANGE;
}

std::vector<Row> read_rows(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open for reading");
  std::vector<Row> rows;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    const std::string text = trim(line);
    if (text.empty() || text[0] == '#') continue;
    Row row{number, {}};
    std::stringstream cells(text);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.cells.push_back(trim(cell));
    if (text.back() == ',') row.cells.emplace_back();
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw Error(path + ": read error");
  // A header: a first row whose first cell is not a number.
  double ignored = 0.0;
  if (!rows.empty() && !parse_number(rows.front().cells.front(), ignored)) rows.erase(rows.begin());
  if (rows.empty()) throw Error(path + ": no data rows");
  return rows;
}

std::string where(const std::string& path, const Row& row, std::size_t column) {
  return path + ":" + std::to_string(row.line) + ": column " + std::to_string(column + 1);
}

core::Label parse_row_label(const std::string& path, const Row& row) {
  const std::string& cell = row.cells.front();
  if (cell == "0" || cell == "1") return cell == "1" ? core::Label::effect : core::Label::no_effect;
  throw Error(where(path, row, 0) + ": label must be 0 or 1, got \"" + cell + "\"");
}

core::Feature parse_features(const std::string& path, const Row& row, std::size_t first) {
  core::Feature feature(static_cast<Eigen::Index>(row.cells.size() - first));
  for (std::size_t c = first; c < row.cells.size(); ++c) {
    double value = 0.0;
    if (!parse_number(row.cells[c], value)) {
      throw Error(where(path, row, c) + ": \"" + row.cells[c] + "\" is not a number");
    }
    const auto f = static_cast<float>(value);
    if (!std::isfinite(f)) {
      throw Error(where(path, row, c) + ": value " + row.cells[c] +
                  " is not finite (or overflows float32)");
    }
    feature[static_cast<Eigen::Index>(c - first)] = f;
  }
  return feature;
}

}  // namespace

FeatureTable read_labelled_csv(const std::string& path, std::optional<std::size_t> dimension) {
  const std::vector<Row> rows = read_rows(path);
  FeatureTable table;
  table.dimension = dimension.value_or(rows.front().cells.size() - 1);
  if (table.dimension == 0) {
    throw Error(path + ":" + std::to_string(rows.front().line) +
                ": a row needs a label and at least one feature value");
  }
  for (const Row& row : rows) {
    if (row.cells.size() != table.dimension + 1) {
      throw Error(path + ":" + std::to_string(row.line) + ": expected " +
                  std::to_string(table.dimension + 1) + " columns (label and " +
                  std::to_string(table.dimension) + " values), got " +
                  std::to_string(row.cells.size()));
    }
    table.labels.push_back(parse_row_label(path, row));
    table.features.push_back(parse_features(path, row, 1));
  }
  return table;
}

FeatureTable read_feature_csv(const std::string& path, std::size_t dimension) {
  const std::vector<Row> rows = read_rows(path);
  const bool labelled = rows.front().cells.size() == dimension + 1;
  FeatureTable table;
  table.dimension = dimension;
  for (const Row& row : rows) {
    const std::size_t width = dimension + (labelled ? 1 : 0);
    if (row.cells.size() != width) {
      throw Error(path + ":" + std::to_string(row.line) + ": expected " + std::to_string(width) +
                  " columns (" + (labelled ? "label and " : "") + std::to_string(dimension) +
                  " values, as the model), got " + std::to_string(row.cells.size()));
    }
    if (labelled) table.labels.push_back(parse_row_label(path, row));
    table.features.push_back(parse_features(path, row, labelled ? 1 : 0));
  }
  return table;
}

}  // namespace affmap::server::cli
