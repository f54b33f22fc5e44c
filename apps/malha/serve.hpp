#pragma once
// `malha view DIR --serve`: the viewer page and its chunks over HTTP on 127.0.0.1, for a
// browser that should not (or cannot) open files from disk, e.g. through an SSH tunnel.
#include <functional>
#include <string>

namespace malha::app {

/// Serves the files of `dir` whose names `allowed` admits (top-level names only: no '/', no
/// leading '.'), GET and HEAD, on 127.0.0.1:`port` (0: a free port the system picks), until
/// SIGINT or SIGTERM; then returns 0. Prints `http://127.0.0.1:PORT/` + `page` on stdout once
/// listening, and one line per request on stderr ("GET /name 200"). Each connection gets its
/// own thread (a browser holds idle connections open); a request must arrive whole within 10 s.
/// Files are read by name in `dir` (a symlink there is followed, as a browser opening the page
/// from disk would).
/// Throws Error when the port cannot be bound.
int serve_directory(const std::string& dir, const std::string& page, int port,
                    const std::function<bool(const std::string&)>& allowed);

}  // namespace malha::app
