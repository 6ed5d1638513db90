// Command-line parsing shared by every binary: a bad command line is one line on stderr,
//   apiary-agent: error: --rate-hz: Value nan not in range [0.1 - 1000] (see apiary-agent --help)
// and exit code 2 (app/exit_codes.hpp); --help and --version print and exit 0.
#pragma once

#include <cstdio>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace apiary::process {

constexpr int kExitUsage = 2;  // the same as app::kExitUsage

// Parses argv into `app`. Returns the exit code to leave with at once (help, version, a
// bad command line), or nothing to go on. `name` is the binary's name for the message.
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv,
                                           const std::string& name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", name.c_str(), what.c_str(),
                 name.c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

}  // namespace apiary::process
