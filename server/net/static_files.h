#pragma once
/// @file
/// The dashboard's files (web/): GET of a path under the web root, with its
/// MIME type and an ETag; nothing outside the root is ever read (`..`,
/// encoded or not, symbolic links leading out, NUL bytes and backslashes are
/// refused).

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>

namespace affmap::server::net {

struct StaticFile {
  std::shared_ptr<const std::string> body;
  std::string content_type;
  std::string etag;
};

class StaticFiles {
 public:
  /// @param root the web root; missing: every request is a 404
  explicit StaticFiles(std::string root);

  /// @param raw_path the request target's path, still percent-encoded
  /// @return the file, or nullopt (404)
  /// @throw api::ApiError 400 on a malformed escape
  std::optional<StaticFile> get(std::string_view raw_path);

  /// The MIME type of a file name ("application/octet-stream" when unknown).
  static std::string mime_type(std::string_view name);
  const std::string& root() const { return root_; }

 private:
  struct Cached {
    std::int64_t mtime = 0;
    std::uintmax_t size = 0;
    StaticFile file;
  };
  std::string root_;  // canonical, empty when absent
  std::mutex mutex_;  // guards cache_ (HTTP threads read files concurrently)
  std::map<std::string, Cached> cache_;
};

}  // namespace affmap::server::net
