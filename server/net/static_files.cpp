#include "server/net/static_files.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "server/api/api_error.h"
#include "server/api/json_input.h"

namespace affmap::server::net {
namespace fs = std::filesystem;

StaticFiles::StaticFiles(std::string root) {
  std::error_code ec;
  const fs::path canonical = fs::canonical(root, ec);
  if (!ec && fs::is_directory(canonical)) root_ = canonical.string();
}

std::string StaticFiles::mime_type(std::string_view name) {
  static const std::map<std::string, std::string, std::less<>> types{
      {".html", "text/html; charset=utf-8"},  {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"}, {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},          {".map", "application/json"},
      {".svg", "image/svg+xml"},              {".png", "image/png"},
      {".jpg", "image/jpeg"},                 {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},          {".txt", "text/plain; charset=utf-8"},
      {".md", "text/markdown; charset=utf-8"}, {".woff2", "font/woff2"}};
  const std::size_t dot = name.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  std::string ext(name.substr(dot));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  auto it = types.find(ext);
  return it == types.end() ? "application/octet-stream" : it->second;
}

std::optional<StaticFile> StaticFiles::get(std::string_view raw_path) {
  if (root_.empty()) return std::nullopt;
  const std::optional<std::string> decoded = api::percent_decode(raw_path);
  if (!decoded) throw api::ApiError(400, "malformed path", "bad percent escape or NUL in the path");
  std::string path = *decoded;
  if (path.empty() || path[0] != '/' || path.find('\\') != std::string::npos) return std::nullopt;
  // Every segment must be a plain name: no "..", no ".", no empty one inside.
  std::vector<std::string> segments;
  std::size_t start = 1;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    const std::string segment = path.substr(start, end - start);
    if (segment == ".." || segment == ".") return std::nullopt;
    if (!segment.empty()) segments.push_back(segment);
    else if (end != path.size()) return std::nullopt;  // "//" inside the path
    start = end + 1;
  }
  fs::path file = root_;
  for (const auto& s : segments) file /= s;
  std::error_code ec;
  if (segments.empty() || fs::is_directory(file, ec)) file /= "index.html";
  const fs::path canonical = fs::canonical(file, ec);
  if (ec) return std::nullopt;
  const std::string c = canonical.string();
  if (c.size() <= root_.size() || c.compare(0, root_.size(), root_) != 0 || c[root_.size()] != '/') {
    return std::nullopt;  // a link leading out of the root
  }
  if (!fs::is_regular_file(canonical, ec)) return std::nullopt;
  const std::uintmax_t size = fs::file_size(canonical, ec);
  if (ec) return std::nullopt;
  const auto mtime = static_cast<std::int64_t>(fs::last_write_time(canonical, ec).time_since_epoch().count());
  if (ec) return std::nullopt;
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = cache_.find(c);
  if (it != cache_.end() && it->second.mtime == mtime && it->second.size == size) return it->second.file;
  std::ifstream in(canonical, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  Cached cached;
  cached.mtime = mtime;
  cached.size = size;
  cached.file.body = std::make_shared<const std::string>(text.str());
  cached.file.content_type = mime_type(canonical.filename().string());
  std::ostringstream etag;
  etag << '"' << std::hex << size << '-' << mtime << '"';
  cached.file.etag = etag.str();
  cache_[c] = cached;
  return cached.file;
}

}  // namespace affmap::server::net
