// The console's pages, embedded into pmf-console at build time
// (embed_web.cmake writes EmbeddedWebFiles from console/web/).
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace pmf::console {

struct EmbeddedFile {
  std::string_view path;  // "/console.js": its path under console/web/
  std::string_view body;
};

// Every file of console/web/, generated.
std::span<const EmbeddedFile> EmbeddedWebFiles();

struct WebAsset {
  std::string_view body;
  std::string_view content_type;  // "text/html; charset=utf-8", ...
};

// The file served at a URL path: "/" is index.html; nullopt for any path
// that is not one of the embedded files.
std::optional<WebAsset> FindWebAsset(std::string_view url_path);

}  // namespace pmf::console
