#include "recorder.hpp"

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace apiary::service {

using namespace std::chrono_literals;

namespace {

class LineFile {
 public:
  explicit LineFile(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "w")) {
    if (!f_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  }
  ~LineFile() {
    if (f_) std::fclose(f_);
  }
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;
  // One record, one line, in one write.
  void Write(const Json& record) {
    std::string line = record.dump(-1, ' ', false, Json::error_handler_t::replace);
    line += '\n';
    if (std::fwrite(line.data(), 1, line.size(), f_) != line.size()) Fail();
  }
  void Flush() {
    if (std::fflush(f_) != 0) Fail();
  }
  void Close() {
    const int rc = std::fclose(f_);
    f_ = nullptr;
    if (rc != 0) Fail();
  }

 private:
  [[noreturn]] void Fail() {
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  }
  std::string path_;
  std::FILE* f_;
};

}  // namespace

int Record(TapOptions o, const std::string& file, double seconds, const std::atomic<bool>& stop) {
  LineFile out(file);
  SilenceWatch silence(o.connection, DomainTap::Reads(o));
  DomainTap tap(std::move(o));
  out.Write(tap.Header());
  out.Flush();
  std::fprintf(stderr, "apiary-station: recording %zu topics to %s\n", tap.topics().size(),
               file.c_str());
  const auto sink = [&](const Json& r) { out.Write(r); };
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  while (!stop && (seconds <= 0 || elapsed() < seconds)) {
    if (tap.Drain(sink) > 0) out.Flush();
    SilenceWatch::Log(silence.Update(elapsed(), tap.samples(), [&] { return tap.Sight(); }));
    std::this_thread::sleep_for(50ms);
  }
  tap.Drain(sink);
  Json end;
  end["record"] = "end";
  end["t_recv_ns"] = UnixNowNs();
  end["samples"] = tap.samples();
  end["flagged"] = tap.flagged();
  end["dropped"] = tap.dropped();
  out.Write(end);
  out.Close();
  std::fprintf(stderr,
               "apiary-station: recorded %ld samples (%ld flagged, %ld dropped) from %zu UAVs "
               "to %s\n",
               tap.samples(), tap.flagged(), tap.dropped(), tap.uavs().size(), file.c_str());
  return 0;
}

}  // namespace apiary::service
