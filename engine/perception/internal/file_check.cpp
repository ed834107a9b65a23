#include "engine/perception/internal/file_check.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "engine/core/error.h"

namespace affmap::engine::perception::internal {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error("cannot read cloud file \"" + path + "\": " + what);
}

std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

long long number(const std::string& path, const std::string& key, const std::string& text) {
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used != text.size() || v < 0) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    fail(path, "malformed PCD header: " + key + " is not a count (\"" + text + "\")");
  }
}

}  // namespace

void check_pcd_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  std::map<std::string, std::vector<std::string>> header;
  std::string line;
  std::streamoff body = 0;
  while (std::getline(in, line)) {
    const auto w = words(line);
    if (w.empty() || w[0][0] == '#') continue;
    header[w[0]] = std::vector<std::string>(w.begin() + 1, w.end());
    if (w[0] == "DATA") {
      body = in.tellg();
      break;
    }
    if (header.size() > 16 || line.size() > 4096) break;
  }
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"}) {
    if (!header.count(key)) fail(path, std::string("malformed PCD header: no ") + key + " line");
  }
  const std::size_t fields = header["FIELDS"].size();
  if (fields == 0) fail(path, "malformed PCD header: FIELDS is empty");
  if (header["SIZE"].size() != fields || header["TYPE"].size() != fields ||
      (header.count("COUNT") && header["COUNT"].size() != fields)) {
    fail(path, "malformed PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths");
  }
  long long point_step = 0;
  for (std::size_t i = 0; i < fields; ++i) {
    const long long size = number(path, "SIZE", header["SIZE"][i]);
    const long long count = header.count("COUNT") ? number(path, "COUNT", header["COUNT"][i]) : 1;
    point_step += size * count;
  }
  const long long points = number(path, "POINTS", header["POINTS"].empty() ? "" : header["POINTS"][0]);
  const std::string data = header["DATA"].empty() ? "" : header["DATA"][0];
  if (data != "ascii" && data != "binary" && data != "binary_compressed") {
    fail(path, "malformed PCD header: DATA must be ascii, binary or binary_compressed, got \"" +
                   data + "\"");
  }
  if (points == 0) fail(path, "the cloud has no points");
  const auto file_size = static_cast<long long>(std::filesystem::file_size(path));
  const long long rest = file_size - static_cast<long long>(body);
  if (data == "binary" && rest < points * point_step) {
    fail(path, "truncated binary data: " + std::to_string(points) + " points need " +
                   std::to_string(points * point_step) + " bytes, the file has " +
                   std::to_string(rest));
  }
  if (data == "binary_compressed" && rest < 8) fail(path, "truncated binary_compressed data");
}

void check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the file");
  std::string line;
  std::getline(in, line);
  if (line != "ply" && line != "ply\r") fail(path, "malformed PLY header: the first line is not \"ply\"");
  for (int i = 0; i < 1000 && std::getline(in, line); ++i) {
    if (line == "end_header" || line == "end_header\r") return;
  }
  fail(path, "malformed PLY header: no end_header line");
}

}  // namespace affmap::engine::perception::internal
