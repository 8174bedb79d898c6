#include "web_assets.h"

#include <string_view>

namespace pmf::console {
namespace {

std::string_view ContentTypeOf(std::string_view path) {
  if (path.ends_with(".html")) return "text/html; charset=utf-8";
  if (path.ends_with(".css")) return "text/css; charset=utf-8";
  if (path.ends_with(".js")) return "text/javascript; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

std::optional<WebAsset> FindWebAsset(std::string_view url_path) {
  const std::string_view path = url_path == "/" ? "/index.html" : url_path;
  for (const EmbeddedFile& file : EmbeddedWebFiles()) {
    if (file.path == path) return WebAsset{file.body, ContentTypeOf(path)};
  }
  return std::nullopt;
}

}  // namespace pmf::console
