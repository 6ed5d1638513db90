// The command-line options every DDS process shares (header-only; CLI11).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "apiary/dds/node.hpp"
#include "apiary/flight.hpp"

namespace apiary::dds {

// --network, --qos and --security. `security` starts as APIARY_SECURITY_DIR (empty: plain).
inline void AddConnectionOptions(CLI::App& app, std::string& network, std::string& qos,
                                 std::string& security) {
  app.add_option("--network", network, "loopback or default")->capture_default_str();
  app.add_option("--qos", qos, "QoS profiles XML (default: config/dds/apiary_qos.xml)");
  security = DefaultSecurityDir();
  app.add_option("--security", security,
                 "DDS Security identity directory made by scripts/apiary-security.sh "
                 "(default: $APIARY_SECURITY_DIR; none: plain mode, logged as insecure)")
      ->check(CLI::ExistingDirectory);
}

// --sim-epoch and --time-scale: the swarm's one simulated clock (docs/closed-loop.md).
inline void AddClockOptions(CLI::App& app, SimClock& clock) {
  // The default as a whole number of seconds (CLI11's own text would be 1.76723e+09).
  char epoch[64];
  std::snprintf(
      epoch, sizeof epoch, "%.15g%s", clock.epoch_unix_s,
      clock.epoch_unix_s == SimClock::kDefaultEpochUnixS ? " (2026-01-01T00:00:00Z)" : "");
  app.add_option("--sim-epoch", clock.epoch_unix_s,
                 "The swarm clock's epoch (UNIX s): simulated time = (now - epoch) x "
                 "time scale. Every process of a swarm must use the same.")
      ->check(CLI::Range(0.0, 1e11))
      ->default_str(epoch);
  app.add_option("--time-scale", clock.time_scale,
                 "The swarm clock's simulated seconds per wall second (the same everywhere)")
      ->check(CLI::Range(0.01, 10000.0))
      ->capture_default_str();
}

}  // namespace apiary::dds
