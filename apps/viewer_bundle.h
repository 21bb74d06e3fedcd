// apps/viewer_bundle.h — the playback page's script and style sheet (viewer/src bundled by esbuild
// into one minified IIFE and its CSS), embedded into the binary at build time by
// viewer/embed.cmake so that `contactplan view` works from any directory and without network.
#pragma once

#include <string_view>

namespace contactplan::cli {

std::string_view ViewerScript();
std::string_view ViewerStyle();

}  // namespace contactplan::cli
