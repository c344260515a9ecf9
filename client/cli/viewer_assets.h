// The viewer page's files (client/viewer/ and the three.js files it imports), embedded in
// mpmctl at build time (client/cli/embed_assets.cc writes viewer_assets.cc), so that
// `mpmctl view` needs nothing on disk and works offline.
#pragma once

#include <cstddef>
#include <string_view>

namespace mpm::cli {

struct ViewerAsset {
  const char* path;          // URL path, e.g. "/index.html"
  const char* content_type;  // e.g. "text/html; charset=utf-8"
  const unsigned char* data;
  std::size_t size;
};

// The file served at `path`, or nullptr.
const ViewerAsset* FindViewerAsset(std::string_view path);

}  // namespace mpm::cli
