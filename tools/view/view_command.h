// SPDX-License-Identifier: MIT
#pragma once

// `poselod view BAKED [--original IN.glb] [--stream S.plod] [--port N] [--viewer-dir DIR]`:
// serves the browser viewer page and the named files on http://127.0.0.1:PORT/ until the process
// is interrupted (Ctrl-C, SIGTERM).
//
// BAKED is a .glb/.gltf (a single-level bake or an MSFT_lod chain) or a .plod stream (kind by
// extension, case-insensitive); a .plod BAKED is the stream, and needs --original (the stream
// carries no node hierarchy or animation). The viewer page directory is the first that holds an
// index.html of: --viewer-dir (when given, the only one looked at), $POSELOD_VIEWER_DIR,
// <executable's folder>/../share/poselod/viewer, and the source tree's tools/viewer; it must also
// hold node_modules/three/build/three.module.js and node_modules/fzstd/esm/index.mjs (`npm ci --prefix DIR`).
//
// Only the named files and the page's own files are served, all under a random token that the
// printed address carries (http_server.h: requests without it are 403), so other local users,
// who cannot see the address, read nothing:
//   /TOKEN/ and /TOKEN/index.html the page, /TOKEN/viewer.css, /TOKEN/src/... (the page's
//   scripts) and /TOKEN/node_modules/three/build/... and .../examples/jsm/... (three.js);
//   /TOKEN/config.json
//     {"baked": ROLE|null, "original": ROLE|null, "stream": ROLE|null},
//     ROLE = {"url": "files/ROLE/NAME", "name": "NAME", "kind": "glb"|"gltf"|"plod"}
//   (NAME the file's base name, percent-encoded in the url, which is relative to the page);
//   /TOKEN/files/ROLE/NAME the role's file, and /TOKEN/files/ROLE/URI each relative buffer and
//   image URI the role's glTF names (read from its JSON at start), when it resolves inside the
//   glTF's folder (no "..", no absolute path, a symlink only when its target stays inside).
// A named file is opened by name in its folder at each request without following a symlink
// (a file baked anew is served anew; one swapped for a symlink is not served).
//
// Once listening it prints one line on stdout, "poselod: viewer at http://127.0.0.1:PORT/TOKEN/
// (Ctrl-C to stop)"; requests are not logged unless --verbose. Exit codes: 1 for a missing or
// unreadable file, no viewer page, or a port that cannot be bound; 2 for bad usage.

#include <string>
#include <vector>

namespace poselod {

// The command line after "view"; the exit code.
int view_main(const std::vector<std::string>& args);

}  // namespace poselod
