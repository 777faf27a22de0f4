// The page and everything it loads, embedded into the program at build time
// (cmake/embed_files.cmake): the page's own files and the JavaScript libraries npm installed.
#pragma once

#include <span>
#include <string_view>

namespace bytewrist::view {

struct PageAsset {
  std::string_view url;   // e.g. "/view.js"
  std::string_view body;  // the file's bytes
};

std::span<const PageAsset> page_assets();

// The Content-Type of a URL by its extension.
std::string_view content_type(std::string_view url);

}  // namespace bytewrist::view
