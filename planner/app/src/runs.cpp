#include "apiary/app/runs.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "apiary/app/progress.hpp"

namespace apiary::app {

void ParallelRuns(int total, int jobs, const std::string& label, const std::string& progress,
                  const std::function<std::string(int)>& task) {
  const int threads =
      jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;
  ProgressBar bar(label, total, progress);
  auto work = [&] {
    for (int t = next++; t < total && !failed; t = next++) {
      try {
        const std::string detail = task(t);
        std::lock_guard<std::mutex> lock(mutex);
        bar.Update(++done, detail);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < std::min(threads, std::max(total, 1)); ++w) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  bar.Finish();
  if (error) std::rethrow_exception(error);
}

void MakeDirectories(const std::string& dir, const std::string& flag) {
  for (std::size_t i = 1; i <= dir.size(); ++i) {
    if (i < dir.size() && dir[i] != '/') continue;
    const std::string path = dir.substr(0, i);
    struct stat st {};
    if (stat(path.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode))
        throw std::runtime_error(flag + ": '" + path + "' exists and is not a directory");
    } else if (mkdir(path.c_str(), 0777) != 0 && errno != EEXIST) {
      throw std::runtime_error(flag + ": cannot create '" + path + "': " + std::strerror(errno));
    }
  }
}

PerCycle BestPerCycle(const RunResult& r, int cycles) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  PerCycle out{std::vector<double>(cycles + 1, nan), std::vector<double>(cycles + 1, nan)};
  std::size_t k = 0;
  double j = nan, e = nan;
  for (int c = 0; c <= cycles; ++c) {
    for (; k < r.trace.size() && r.trace[k].cycle <= c; ++k) {
      j = r.trace[k].best.J;
      e = static_cast<double>(r.trace[k].evaluations);
    }
    out.J[c] = j;
    out.evaluations[c] = e;
  }
  return out;
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Std(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace apiary::app
