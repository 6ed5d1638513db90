// The command-line options every DDS process shares (header-only; CLI11).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "apiary/dds/node.hpp"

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

}  // namespace apiary::dds
