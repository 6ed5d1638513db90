// Child processes for the demo launcher and the integration tests: spawn with output to
// a log file, stop with SIGTERM then SIGKILL, never leave one running.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace apiary::service {

class ChildProcess {
 public:
  ChildProcess(std::string name, const std::vector<std::string>& argv, const std::string& log_file);
  ~ChildProcess();  // Stop()
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  const std::string& name() const { return name_; }
  pid_t pid() const { return pid_; }
  // True once the process has exited; exit_code() is then its status (128 + signal if killed).
  bool Exited();
  int exit_code() const { return code_; }
  // SIGTERM, wait up to grace_s, then SIGKILL; returns the exit code.
  int Stop(double grace_s = 3.0);

 private:
  std::string name_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

// The directory holding the running executable (to find its sibling binaries).
std::string ExecutableDir();

}  // namespace apiary::service
