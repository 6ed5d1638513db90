// `apiary-station serve`: the live view (docs/live-view.md).
//
// An HTTP server (Boost.Beast) on --bind (127.0.0.1 by default) serves one self-contained
// page (planner/apiary-station/web/live.html, compiled into the binary: no external
// resources) and a WebSocket at /ws that streams the domain tap's records as JSON: first a
// snapshot of what the station has seen (the header, the latest status and plans, every
// planned track and report, the flown tracks thinned to at most 1,000 states per UAV), then
// every 100 ms a batch of the new records (states thinned to the newest per UAV and batch).
// One I/O thread serves every client; a client is dropped, never waited for: a request that
// is not HTTP or is not complete within 10 s, a WebSocket silent for 20 s to the server's
// pings (half-open), or one whose unsent queue grows past --client-queue-kb (a slow reader).
// While nothing comes from the domain the station explains why on stderr and on the page
// (SilenceWatch, a "station" message).
#pragma once

#include <atomic>
#include <cstddef>
#include <string>

#include "tap.hpp"

namespace apiary::service {

struct ServeOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::size_t client_queue_bytes = 4u << 20;  // a client's unsent bytes at most
  int max_clients = 32;                       // connections at once (HTTP and WebSocket)
  double seconds = 0;                         // 0: until stopped
};

// The page, as compiled in.
const std::string& LivePage();

// What the WebSocket's "station" message and the snapshot's "station" say about the
// station itself: {"silent": true while a silence hint is out, "since_s": the seconds without
// a sample when it was said (null when not silent), "hint": its text ("" when not silent)}.
Json StationJson(const SilenceWatch& silence, double elapsed_s);

// Serves until `stop` or `seconds`; 0, or throws (the address cannot be bound, ...).
int Serve(TapOptions tap, const ServeOptions& o, const std::atomic<bool>& stop);

}  // namespace apiary::service
