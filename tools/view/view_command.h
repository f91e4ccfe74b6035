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
// hold node_modules/three/build/three.module.js (`npm ci --prefix DIR`).
//
// Routes: / and /index.html the page; /config.json
//   {"baked": ROLE|null, "original": ROLE|null, "stream": ROLE|null},
//   ROLE = {"url": "/files/ROLE/NAME", "name": "NAME", "kind": "glb"|"gltf"|"plod"}
// (NAME the file's base name, percent-encoded in the url); /files/baked/..., /files/original/...
// and /files/stream/... the folder holding that role's file (so a .gltf's relative buffers and
// images load), restricted to it; anything else the viewer directory, restricted to it.
//
// Once listening it prints one line on stdout, "poselod: viewer at http://127.0.0.1:PORT/
// (Ctrl-C to stop)"; requests are not logged unless --verbose. Exit codes: 1 for a missing or
// unreadable file, no viewer page, or a port that cannot be bound; 2 for bad usage.

namespace poselod {

class ArgReader;

int view_main(ArgReader& args);

}  // namespace poselod
