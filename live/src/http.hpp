#pragma once
/// The HTTP/1.1 side of the server without I/O: request heads, safe paths into the static
/// folder, content types and responses (always Connection: close).
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace auv::live::http {

/// Longest request head (request line and headers) accepted.
inline constexpr std::size_t kMaxHeaderBytes = 16u << 10;

/// A parsed request head.
struct Request {
  std::string method;   ///< e.g. "GET"
  std::string target;   ///< e.g. "/index.html?x=1"
  std::string version;  ///< e.g. "HTTP/1.1"
  std::vector<std::pair<std::string, std::string>> headers;  ///< names lower-cased, values trimmed

  /// The first header of that (lower-case) name, or "" when absent.
  std::string_view header(std::string_view name) const;
  /// Whether the comma-separated header contains token (case-insensitive).
  bool header_has_token(std::string_view name, std::string_view token) const;
};

/// Parses a head ending with "\r\n\r\n" (the terminator may be left out); nullopt when malformed.
std::optional<Request> parse_request(std::string_view head);

/// Where a request target points in the static folder.
struct PathResult {
  int status = 200;      ///< 200, 400 (malformed) or 403 (escapes the folder)
  std::string relative;  ///< the file under the folder when 200 ("index.html" for "/")
};
/// Maps a target ("/a/b.js?q") to a relative path: drops the query, percent-decodes, refuses ".."
/// segments, NUL and backslashes (403), and appends index.html to a folder ("/" or ending in '/').
PathResult resolve_path(std::string_view target);

/// The Content-Type of a file by its extension (.html .js .css .png .svg .json, else octet-stream).
std::string_view content_type(std::string_view path);

/// The reason phrase of a status code we send.
std::string_view reason(int status);
/// A whole response: status line, Content-Type, Content-Length, Connection: close, extra header
/// lines (each ending in \r\n), and body unless head_only.
std::string response(int status, std::string_view type, std::string_view body, bool head_only = false,
                     std::string_view extra_headers = {});

}  // namespace auv::live::http
