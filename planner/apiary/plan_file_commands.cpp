// `apiary export` and `apiary plot`: a plan file turned into CSV tables and PNG figures
// (docs/plan-format.md, "Export and plot"). Both read the file through one checker, so a
// file that is not a plan, lacks a key, has arrays of the wrong length or a non-finite
// number fails before anything is written, with the file, the field and the rule.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "apiary/app/result_json.hpp"
#include "apiary/app/runs.hpp"
#include "apiary/check.hpp"
#include "apiary/config.hpp"
#include "commands.hpp"

namespace apiary::cli {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "apiary.plan/1";

// ---- the plan file, checked ----

struct Track {
  int uav = 0;
  std::vector<double> t_s, x_m, y_m, z_m, v_mps, gamma_rad, chi_rad;
};
struct Segment {
  double start_s, duration_s, thrust_n, load_factor, roll_rad;
};
struct UavControls {
  int uav = 0;
  std::vector<Segment> segments;
};
struct TerminalError {
  int uav = 0;
  double error_m = 0;
  std::optional<double> velocity_error_mps;
};
struct CertificateInfo {
  bool passed = false;
  std::string failure;
  double max_terminal_error_m = 0, tolerance_m = 0;
  std::optional<double> min_pair_m, max_pair_m, min_pair_time_s;
  std::optional<int> min_pair_a, min_pair_b;
  std::vector<TerminalError> terminal;
};
struct PlanFile {
  std::string path;
  json doc;
  std::string scenario;
  std::vector<int> uavs;
  int centre_uav = 0;
  double dt_p_s = 0;
  std::vector<Track> tracks;  // one per UAV, in the order of `uavs`, on one time grid
  std::vector<UavControls> controls;
  double T = 0, J = 0, J1 = 0, J2 = 0, J3 = 0, formation_error_m = 0;
  std::optional<CertificateInfo> certificate;  // none in an uncertified plan
  std::size_t samples() const { return tracks.front().t_s.size(); }
};

// A value for an error message: scalars as written (cut short), containers by kind.
std::string Shown(const json& v) {
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " values";
  if (v.is_object()) return "an object";
  return Abbreviate(v.dump());
}

std::string Field(const std::string& at, const std::string& key) {
  return at.empty() ? key : at + "." + key;
}
std::string Index(const std::string& at, std::size_t i) {
  return at + "[" + std::to_string(i) + "]";
}

// Errors name the file, the field (as a dotted path with indices) and the rule.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(file_ + ": " + what);
  }
  const json& Key(const json& obj, const std::string& at, const std::string& key) const {
    const auto it = obj.find(key);
    if (it == obj.end()) Fail(Field(at, key) + " is missing: an apiary.plan/1 file has it");
    return *it;
  }
  const json* Optional(const json& obj, const std::string& key) const {
    const auto it = obj.find(key);
    return it == obj.end() || it->is_null() ? nullptr : &*it;
  }
  const json& Object(const json& v, const std::string& field) const {
    if (!v.is_object()) Fail(field + " = " + Shown(v) + ": must be a JSON object");
    return v;
  }
  const json& Array(const json& v, const std::string& field) const {
    if (!v.is_array()) Fail(field + " = " + Shown(v) + ": must be an array");
    return v;
  }
  const json& Array(const json& v, const std::string& field, std::size_t want,
                    const std::string& why) const {
    Array(v, field);
    if (v.size() != want) {
      Fail(field + " has " + std::to_string(v.size()) + " entries: must have " +
           std::to_string(want) + " (" + why + ")");
    }
    return v;
  }
  double Number(const json& v, const std::string& field) const {
    if (!v.is_number()) Fail(field + " = " + Shown(v) + ": must be a finite number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(field + " = " + FormatNumber(d) + ": must be a finite number");
    return d;
  }
  int Id(const json& v, const std::string& field) const {
    if (!v.is_number_integer() || v.get<long long>() < 1 ||
        v.get<long long>() > std::numeric_limits<int>::max()) {
      Fail(field + " = " + Shown(v) + ": must be a UAV id (an integer >= 1)");
    }
    return v.get<int>();
  }
  bool Bool(const json& v, const std::string& field) const {
    if (!v.is_boolean()) Fail(field + " = " + Shown(v) + ": must be true or false");
    return v.get<bool>();
  }
  std::string String(const json& v, const std::string& field) const {
    if (!v.is_string()) Fail(field + " = " + Shown(v) + ": must be a string");
    return v.get<std::string>();
  }
  std::vector<double> Numbers(const json& v, const std::string& field) const {
    Array(v, field);
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) out.push_back(Number(v[k], Index(field, k)));
    return out;
  }

 private:
  std::string file_;
};

std::string ReadText(const std::string& path) {
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw std::runtime_error(path + ": cannot open the file: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw std::runtime_error(path + ": is a directory, not a plan file");
  if (!S_ISREG(st.st_mode)) {  // a FIFO or a device would block or never end
    throw std::runtime_error(path + ": is not a regular file (a device, pipe or socket): refused");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the file");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<long long>(in.tellg());
  constexpr long long kMaxBytes = 1LL << 30;
  if (size < 0) throw std::runtime_error(path + ": cannot read the file");
  if (size > kMaxBytes) {
    throw std::runtime_error(path + ": " + std::to_string(size) +
                             " bytes: a plan file must be at most 1 GiB");
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  if (!in.read(text.data(), size)) throw std::runtime_error(path + ": cannot read the file");
  return text;
}

CertificateInfo ReadCertificate(const Checker& c, const json& doc, const PlanFile& p) {
  const std::string at = "certificate";
  const json& cj = c.Object(doc, at);
  CertificateInfo ci;
  ci.passed = c.Bool(c.Key(cj, at, "passed"), Field(at, "passed"));
  ci.failure = c.String(c.Key(cj, at, "failure"), Field(at, "failure"));
  if (!ci.passed && ci.failure.empty()) {
    c.Fail("certificate.failure is empty: a failed certificate says why it failed");
  }
  ci.max_terminal_error_m =
      c.Number(c.Key(cj, at, "max_terminal_error_m"), Field(at, "max_terminal_error_m"));
  ci.tolerance_m = c.Number(c.Key(cj, at, "tolerance_m"), Field(at, "tolerance_m"));
  // The pair bounds are null when there is no pair (written as infinities).
  if (const json* v = c.Optional(cj, "min_pair_distance_m"))
    ci.min_pair_m = c.Number(*v, Field(at, "min_pair_distance_m"));
  if (const json* v = c.Optional(cj, "max_pair_distance_m"))
    ci.max_pair_m = c.Number(*v, Field(at, "max_pair_distance_m"));
  if (const json* v = c.Optional(cj, "min_pair_time_s"))
    ci.min_pair_time_s = c.Number(*v, Field(at, "min_pair_time_s"));
  if (const json* v = c.Optional(cj, "min_pair_uavs")) {
    const json& pair = c.Array(*v, Field(at, "min_pair_uavs"), 2, "two UAV ids");
    ci.min_pair_a = c.Id(pair[0], Field(at, "min_pair_uavs[0]"));
    ci.min_pair_b = c.Id(pair[1], Field(at, "min_pair_uavs[1]"));
  }
  const std::string te = Field(at, "terminal_errors");
  const json& errors =
      c.Array(c.Key(cj, at, "terminal_errors"), te, p.uavs.size(), "one per UAV of `uavs`");
  for (std::size_t i = 0; i < errors.size(); ++i) {
    const std::string ei = Index(te, i);
    const json& e = c.Object(errors[i], ei);
    TerminalError t;
    t.uav = c.Id(c.Key(e, ei, "uav"), Field(ei, "uav"));
    if (t.uav != p.uavs[i]) {
      c.Fail(Field(ei, "uav") + " = " + std::to_string(t.uav) + ": must be uavs[" +
             std::to_string(i) + "] = " + std::to_string(p.uavs[i]));
    }
    t.error_m = c.Number(c.Key(e, ei, "terminal_error_m"), Field(ei, "terminal_error_m"));
    if (const json* v = c.Optional(e, "terminal_velocity_error_mps"))
      t.velocity_error_mps = c.Number(*v, Field(ei, "terminal_velocity_error_mps"));
    ci.terminal.push_back(t);
  }
  return ci;
}

PlanFile ReadPlanFile(const std::string& path) {
  PlanFile p;
  p.path = path;
  p.doc = app::ParsePlanJson(ReadText(path), path);
  const Checker c(path);
  const json& doc = p.doc;
  if (!doc.is_object()) {
    c.Fail("the top level is " + Shown(doc) + ": not an apiary plan file (a JSON object with " +
           "format \"" + kFormat + "\", written by apiary plan --output)");
  }
  const auto fmt = doc.find("format");
  if (fmt == doc.end()) {
    c.Fail(std::string("format is missing: not an apiary plan file (apiary plan --output ") +
           "writes one, with format \"" + kFormat + "\")");
  }
  if (!fmt->is_string() || fmt->get<std::string>() != kFormat) {
    c.Fail("format = " + Shown(*fmt) + ": must be \"" + kFormat +
           "\" (not an apiary plan file, or another version of it)");
  }
  p.scenario = c.String(c.Key(doc, "", "scenario"), "scenario");

  const json& ids = c.Array(c.Key(doc, "", "uavs"), "uavs");
  if (ids.empty()) c.Fail("uavs is empty: a plan has at least one UAV");
  std::set<int> seen;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const int id = c.Id(ids[i], Index("uavs", i));
    if (!seen.insert(id).second) {
      c.Fail(Index("uavs", i) + " = " + std::to_string(id) + ": each UAV id must appear once");
    }
    p.uavs.push_back(id);
  }
  const std::size_t n = p.uavs.size();
  p.centre_uav = c.Id(c.Key(doc, "", "centre_uav"), "centre_uav");
  if (!seen.count(p.centre_uav)) {
    c.Fail("centre_uav = " + std::to_string(p.centre_uav) + ": must be one of uavs");
  }
  p.dt_p_s = c.Number(c.Key(doc, "", "dt_p_s"), "dt_p_s");

  const json& tr = c.Array(c.Key(doc, "", "trajectories"), "trajectories", n, "one per UAV");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = Index("trajectories", i);
    const json& tj = c.Object(tr[i], at);
    Track t;
    t.uav = c.Id(c.Key(tj, at, "uav"), Field(at, "uav"));
    if (t.uav != p.uavs[i]) {
      c.Fail(Field(at, "uav") + " = " + std::to_string(t.uav) + ": must be uavs[" +
             std::to_string(i) + "] = " + std::to_string(p.uavs[i]) + " (scenario order)");
    }
    t.t_s = c.Numbers(c.Key(tj, at, "t_s"), Field(at, "t_s"));
    if (t.t_s.empty()) c.Fail(Field(at, "t_s") + " is empty: a trajectory has samples");
    for (std::size_t k = 1; k < t.t_s.size(); ++k) {
      if (!(t.t_s[k] > t.t_s[k - 1])) {
        c.Fail(Index(Field(at, "t_s"), k) + " = " + FormatNumber(t.t_s[k]) +
               ": must be greater than the sample before it (" + FormatNumber(t.t_s[k - 1]) + ")");
      }
    }
    const struct {
      const char* key;
      std::vector<double> Track::*values;
    } columns[] = {{"x_m", &Track::x_m},
                   {"y_m", &Track::y_m},
                   {"z_m", &Track::z_m},
                   {"v_mps", &Track::v_mps},
                   {"gamma_rad", &Track::gamma_rad},
                   {"chi_rad", &Track::chi_rad}};
    for (const auto& col : columns) {
      const std::string f = Field(at, col.key);
      const json& v = c.Key(tj, at, col.key);
      c.Array(v, f, t.t_s.size(), "one per sample of " + Field(at, "t_s"));
      t.*col.values = c.Numbers(v, f);
    }
    if (i > 0 && t.t_s != p.tracks.front().t_s) {
      c.Fail(Field(at, "t_s") + " differs from trajectories[0].t_s: the UAVs' samples must " +
             "share one time grid");
    }
    p.tracks.push_back(std::move(t));
  }

  const json& cs = c.Array(c.Key(doc, "", "controls"), "controls", n, "one per UAV");
  for (std::size_t i = 0; i < n; ++i) {
    const std::string at = Index("controls", i);
    const json& cj = c.Object(cs[i], at);
    UavControls u;
    u.uav = c.Id(c.Key(cj, at, "uav"), Field(at, "uav"));
    if (u.uav != p.uavs[i]) {
      c.Fail(Field(at, "uav") + " = " + std::to_string(u.uav) + ": must be uavs[" +
             std::to_string(i) + "] = " + std::to_string(p.uavs[i]) + " (scenario order)");
    }
    const std::string sf = Field(at, "segments");
    const json& segs = c.Array(c.Key(cj, at, "segments"), sf);
    if (segs.empty()) c.Fail(sf + " is empty: a plan has at least one segment per UAV");
    for (std::size_t k = 0; k < segs.size(); ++k) {
      const std::string sk = Index(sf, k);
      const json& s = c.Object(segs[k], sk);
      auto num = [&](const char* key) { return c.Number(c.Key(s, sk, key), Field(sk, key)); };
      const Segment seg{num("start_s"), num("duration_s"), num("thrust_n"), num("load_factor"),
                        num("roll_rad")};
      if (seg.duration_s < 0) {
        c.Fail(Field(sk, "duration_s") + " = " + FormatNumber(seg.duration_s) + ": must be >= 0");
      }
      u.segments.push_back(seg);
    }
    p.controls.push_back(std::move(u));
  }

  const json& obj = c.Object(c.Key(doc, "", "objective"), "objective");
  auto onum = [&](const char* key) {
    return c.Number(c.Key(obj, "objective", key), Field("objective", key));
  };
  p.J = onum("J");
  p.J1 = onum("J1");
  p.J2 = onum("J2");
  p.J3 = onum("J3");
  p.T = onum("T");
  p.formation_error_m = onum("formation_error_m");

  if (const json* cert = c.Optional(doc, "certificate"))
    p.certificate = ReadCertificate(c, *cert, p);
  return p;
}

// "certified" only for a plan whose certificate passed; every other plan says why not.
std::string Verdict(const PlanFile& p) {
  if (!p.certificate) return "NOT CERTIFIED: the plan file has no certificate";
  if (p.certificate->passed) return "certified";
  return "NOT CERTIFIED: " + p.certificate->failure;
}

// ---- output directories and files, written safely ----

// `dir` exists as a writable directory afterwards (created with its parents if missing);
// a path that names a file (or anything else) is refused.
void PrepareDirectory(const std::string& dir, const std::string& flag) {
  if (dir.empty()) throw std::runtime_error(flag + " = '': must name a directory");
  struct stat st {};
  if (stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode)) {
      throw std::runtime_error(flag + " = '" + dir +
                               "': " + (S_ISREG(st.st_mode) ? "is a file" : "is not a directory") +
                               ": must name a directory (created if missing)");
    }
  } else {
    app::MakeDirectories(dir, flag);
  }
  if (access(dir.c_str(), W_OK) != 0) {
    throw std::runtime_error(flag + " = '" + dir + "': the directory is not writable");
  }
}

std::string Join(const std::string& dir, const std::string& name) {
  return !dir.empty() && dir.back() == '/' ? dir + name : dir + "/" + name;
}

// A file in an output directory: written to a fresh temporary beside it and renamed into
// place by Commit(), so a failed write leaves neither half a table nor a temporary. What
// already sits at the path must be a regular file (replaced) and not the plan file itself.
class SafeFile {
 public:
  // Refuses (throws) a path that must not be replaced; the constructor checks it again.
  static void Check(const std::string& path, const std::string& flag, const std::string& input) {
    auto fail = [&](const std::string& rule) {
      throw std::runtime_error(flag + ": '" + path + "' " + rule);
    };
    struct stat st {};
    if (lstat(path.c_str(), &st) != 0) return;
    if (S_ISDIR(st.st_mode)) fail("is a directory: refused");
    if (S_ISLNK(st.st_mode)) fail("is a symbolic link: refused");
    if (!S_ISREG(st.st_mode)) fail("is not a regular file (a device, pipe or socket): refused");
    struct stat si {};
    if (stat(input.c_str(), &si) == 0 && si.st_dev == st.st_dev && si.st_ino == st.st_ino) {
      fail("is the plan file being read: would overwrite it");
    }
  }
  SafeFile(std::string path, const std::string& flag, const std::string& input)
      : path_(std::move(path)), flag_(flag) {
    Check(path_, flag_, input);
    std::string tmpl = path_ + ".XXXXXX";
    std::vector<char> name(tmpl.begin(), tmpl.end());
    name.push_back('\0');
    const int fd = mkstemp(name.data());
    if (fd < 0) Fail(std::string("cannot create a file beside it: ") + std::strerror(errno));
    tmp_ = name.data();
    file_ = fdopen(fd, "w");
    if (!file_) {
      close(fd);
      std::remove(tmp_.c_str());
      Fail("cannot write");
    }
  }
  SafeFile(const SafeFile&) = delete;
  SafeFile& operator=(const SafeFile&) = delete;
  ~SafeFile() {
    if (file_) std::fclose(file_);
    if (!tmp_.empty()) std::remove(tmp_.c_str());
  }
  void Put(const std::string& s) {
    if (std::fwrite(s.data(), 1, s.size(), file_) != s.size()) ok_ = false;
  }
  void Commit() {
    ok_ = std::fflush(file_) == 0 && !std::ferror(file_) && ok_;
    ok_ = fchmod(fileno(file_), 0644) == 0 && ok_;
    ok_ = std::fclose(file_) == 0 && ok_;
    file_ = nullptr;
    if (!ok_ || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      Fail("write failed");  // the destructor removes the temporary
    }
    tmp_.clear();
  }
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void Fail(const std::string& rule) const {
    throw std::runtime_error(flag_ + ": '" + path_ + "' " + rule);
  }
  std::string path_, flag_, tmp_;
  std::FILE* file_ = nullptr;
  bool ok_ = true;
};

// ---- export ----

// A CSV field (RFC 4180): quoted when it holds a comma, a quote or a line break.
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// Numbers in the shortest text that reads back as the same double: a table holds the
// plan file's values exactly.
std::string Num(double v) { return FormatNumber(v); }

// A JSON scalar as a table cell: strings bare, doubles like every other number here.
std::string ScalarText(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return Num(v.get<double>());
  return v.dump();
}

class Row {
 public:
  Row& operator<<(const std::string& s) { return Add(s); }
  Row& operator<<(double v) { return Add(Num(v)); }
  Row& operator<<(int v) { return Add(std::to_string(v)); }
  Row& operator<<(std::size_t v) { return Add(std::to_string(v)); }
  std::string str() const { return line_ + "\n"; }

 private:
  Row& Add(const std::string& s) {
    if (!first_) line_ += ',';
    line_ += s;
    first_ = false;
    return *this;
  }
  std::string line_;
  bool first_ = true;
};

struct ExportArgs {
  std::string plan;
  std::string dir;
  std::string pairs = "all";
};

struct Written {
  std::string path;
  std::size_t rows;
  std::string what;
};

Written WriteTrajectories(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "trajectories.csv"), "--csv", p.path);
  f.Put("uav,t_s,x_m,y_m,z_m,v_mps,gamma_rad,chi_rad\n");
  std::size_t rows = 0;
  for (const Track& t : p.tracks) {
    for (std::size_t k = 0; k < t.t_s.size(); ++k, ++rows) {
      Row r;
      r << t.uav << t.t_s[k] << t.x_m[k] << t.y_m[k] << t.z_m[k] << t.v_mps[k] << t.gamma_rad[k]
        << t.chi_rad[k];
      f.Put(r.str());
    }
  }
  f.Commit();
  return {f.path(), rows,
          std::to_string(p.uavs.size()) + " UAVs x " + std::to_string(p.samples()) + " samples"};
}

Written WriteControls(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "controls.csv"), "--csv", p.path);
  f.Put("uav,segment,start_s,duration_s,thrust_n,load_factor,roll_rad\n");
  std::size_t rows = 0;
  for (const UavControls& u : p.controls) {
    for (std::size_t k = 0; k < u.segments.size(); ++k, ++rows) {
      const Segment& s = u.segments[k];
      Row r;
      r << u.uav << (k + 1) << s.start_s << s.duration_s << s.thrust_n << s.load_factor
        << s.roll_rad;
      f.Put(r.str());
    }
  }
  f.Commit();
  return {f.path(), rows, "segments of every UAV"};
}

double PairDistance(const PlanFile& p, std::size_t i, std::size_t j, std::size_t k) {
  const Track& a = p.tracks[i];
  const Track& b = p.tracks[j];
  return std::sqrt((a.x_m[k] - b.x_m[k]) * (a.x_m[k] - b.x_m[k]) +
                   (a.y_m[k] - b.y_m[k]) * (a.y_m[k] - b.y_m[k]) +
                   (a.z_m[k] - b.z_m[k]) * (a.z_m[k] - b.z_m[k]));
}

Written WritePairs(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "pairs.csv"), "--csv", p.path);
  f.Put("t_s,uav_a,uav_b,distance_m\n");
  const std::size_t n = p.uavs.size();
  std::size_t rows = 0;
  for (std::size_t k = 0; k < p.samples(); ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = i + 1; j < n; ++j, ++rows) {
        Row r;
        r << p.tracks[0].t_s[k] << p.uavs[i] << p.uavs[j] << PairDistance(p, i, j, k);
        f.Put(r.str());
      }
    }
  }
  f.Commit();
  return {f.path(), rows,
          std::to_string(n * (n - 1) / 2) + " pairs x " + std::to_string(p.samples()) + " samples"};
}

Written WritePairExtremes(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "pair_extremes.csv"), "--csv", p.path);
  f.Put("t_s,min_distance_m,min_uav_a,min_uav_b,max_distance_m,max_uav_a,max_uav_b\n");
  const std::size_t n = p.uavs.size();
  std::size_t rows = 0;
  if (n >= 2) {
    for (std::size_t k = 0; k < p.samples(); ++k, ++rows) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      std::size_t la = 0, lb = 1, ha = 0, hb = 1;
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
          const double d = PairDistance(p, i, j, k);
          if (d < lo) lo = d, la = i, lb = j;
          if (d > hi) hi = d, ha = i, hb = j;
        }
      }
      Row r;
      r << p.tracks[0].t_s[k] << lo << p.uavs[la] << p.uavs[lb] << hi << p.uavs[ha] << p.uavs[hb];
      f.Put(r.str());
    }
  }
  f.Commit();
  return {f.path(), rows, "the closest and the furthest pair at each sample"};
}

Written WriteTerminal(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "terminal.csv"), "--csv", p.path);
  f.Put("uav,terminal_error_m,terminal_velocity_error_mps\n");
  for (const TerminalError& e : p.certificate->terminal) {
    Row r;
    r << e.uav << e.error_m << (e.velocity_error_mps ? Num(*e.velocity_error_mps) : "");
    f.Put(r.str());
  }
  f.Commit();
  return {f.path(), p.certificate->terminal.size(), "certified terminal errors per UAV"};
}

Written WriteSummary(const PlanFile& p, const std::string& dir) {
  SafeFile f(Join(dir, "summary.csv"), "--csv", p.path);
  f.Put("key,value,unit\n");
  std::size_t rows = 0;
  auto put = [&](const std::string& key, const std::string& value, const std::string& unit) {
    f.Put(Csv(key) + "," + Csv(value) + "," + Csv(unit) + "\n");
    ++rows;
  };
  // Scalars the file holds, written as they are (absent keys are left out).
  auto scalar = [&](const char* key, const std::string& unit) {
    const auto it = p.doc.find(key);
    if (it == p.doc.end() || it->is_null() || it->is_structured()) return;
    put(key, ScalarText(*it), unit);
  };
  scalar("format", "");
  put("scenario", p.scenario, "");
  scalar("scenario_file", "");
  put("uavs", std::to_string(p.uavs.size()), "");
  put("centre_uav", std::to_string(p.centre_uav), "");
  scalar("optimizer", "");
  scalar("seed", "");
  scalar("status", "");
  const CertificateInfo* c = p.certificate ? &*p.certificate : nullptr;
  put("certificate", !c ? "absent" : c->passed ? "passed" : "failed", "");
  put("certificate_failure", !c ? "the plan file has no certificate" : c->failure, "");
  put("verdict", Verdict(p), "");
  put("T", Num(p.T), "s");
  put("J", Num(p.J), "");
  put("J1", Num(p.J1), "km*s");
  put("J2", Num(p.J2), "km*s");
  put("J3", Num(p.J3), "km^2");
  put("formation_error_m", Num(p.formation_error_m), "m");
  if (c) {
    put("max_terminal_error_m", Num(c->max_terminal_error_m), "m");
    put("terminal_tolerance_m", Num(c->tolerance_m), "m");
    if (c->min_pair_m) put("min_pair_distance_m", Num(*c->min_pair_m), "m");
    if (c->min_pair_a && c->min_pair_b)
      put("min_pair_uavs", std::to_string(*c->min_pair_a) + "-" + std::to_string(*c->min_pair_b),
          "");
    if (c->min_pair_time_s) put("min_pair_time_s", Num(*c->min_pair_time_s), "s");
    if (c->max_pair_m) put("max_pair_distance_m", Num(*c->max_pair_m), "m");
  }
  if (const auto it = p.doc.find("min_pair_distance_m"); it != p.doc.end() && it->is_number())
    put("grid_min_pair_distance_m", Num(it->get<double>()), "m");
  if (const auto it = p.doc.find("max_pair_distance_m"); it != p.doc.end() && it->is_number())
    put("grid_max_pair_distance_m", Num(it->get<double>()), "m");
  put("dt_p_s", Num(p.dt_p_s), "s");
  put("segments", std::to_string(p.controls.front().segments.size()), "");
  put("trajectory_samples", std::to_string(p.samples()), "");
  scalar("trajectory_step_s", "s");
  double step = 0;
  const std::vector<double>& t = p.tracks.front().t_s;
  for (std::size_t k = 1; k < t.size(); ++k) step = std::max(step, t[k] - t[k - 1]);
  put("trajectory_max_step_s", Num(step), "s");
  scalar("trajectory_grid_step_s", "s");
  scalar("d_safe_m", "m");
  scalar("d_comm_m", "m");
  scalar("formation_tolerance_m", "m");
  scalar("scenario_digest", "");
  scalar("evaluations", "");
  scalar("cycles", "");
  scalar("wall_s", "s");
  scalar("threads", "");
  // The run's options (`run`, where the file records them): its scalars as run.KEY.
  if (const auto run = p.doc.find("run"); run != p.doc.end() && run->is_object()) {
    for (const auto& [key, v] : run->items()) {
      if (v.is_null() || v.is_structured()) continue;
      put("run." + key, ScalarText(v), "");
    }
  }
  f.Commit();
  return {f.path(), rows, "T, J, the certificate, the run"};
}

void RunExport(const ExportArgs& a) {
  const PlanFile p = ReadPlanFile(a.plan);  // every check before anything is written
  PrepareDirectory(a.dir, "--csv");
  for (const char* name : {"summary.csv", "trajectories.csv", "controls.csv", "pairs.csv",
                           "pair_extremes.csv", "terminal.csv"}) {
    SafeFile::Check(Join(a.dir, name), "--csv", a.plan);  // all refusals before any write
  }
  std::vector<Written> out;
  out.push_back(WriteSummary(p, a.dir));
  out.push_back(WriteTrajectories(p, a.dir));
  out.push_back(WriteControls(p, a.dir));
  if (a.pairs == "all") out.push_back(WritePairs(p, a.dir));
  out.push_back(WritePairExtremes(p, a.dir));
  if (p.certificate) out.push_back(WriteTerminal(p, a.dir));
  std::printf("plan %s: scenario %s, %zu UAVs, T = %.3f s, %s\n", a.plan.c_str(),
              p.scenario.c_str(), p.uavs.size(), p.T, Verdict(p).c_str());
  for (const Written& w : out) {
    std::printf("wrote %s (%zu rows: %s)\n", w.path.c_str(), w.rows, w.what.c_str());
  }
}

// ---- plot ----

struct PlotArgs {
  std::string plan;
  std::string out;
  std::string scenario;
};

// What the figures draw beside the plan: d_safe and d_comm, the target formation and the
// control bounds, with where they came from.
struct PlotLimits {
  std::optional<double> d_safe_m, d_comm_m;
  std::vector<std::pair<int, std::array<double, 3>>> target_offsets;  // uav, offset (m)
  std::optional<ControlBounds> bounds;
  std::string source;
};

// The scenario's numbers for this plan; a scenario of other UAVs is refused.
PlotLimits FromScenario(const PlanFile& p, const std::string& path, const std::string& source) {
  const Scenario s = LoadScenarioFile(path);
  std::vector<int> ids;
  for (const UavSpec& u : s.uavs) ids.push_back(u.id);
  if (ids != p.uavs) {
    auto list = [](const std::vector<int>& v) {
      std::string t;
      for (int id : v) t += (t.empty() ? "" : ",") + std::to_string(id);
      return "[" + t + "]";
    };
    throw std::runtime_error("--scenario = '" + path + "': UAVs " + list(ids) +
                             " differ from the plan's " + list(p.uavs) + " (" + p.path +
                             "): not this plan's scenario");
  }
  if (s.uavs[s.centre_index].id != p.centre_uav) {
    throw std::runtime_error("--scenario = '" + path + "': centre UAV " +
                             std::to_string(s.uavs[s.centre_index].id) + " differs from the " +
                             "plan's centre_uav " + std::to_string(p.centre_uav) +
                             ": not this plan's scenario");
  }
  if (s.name != p.scenario) {
    std::fprintf(stderr,
                 "apiary: warning: --scenario = '%s' is scenario '%s'; the plan was made for "
                 "'%s' (same UAVs: drawing its limits anyway)\n",
                 path.c_str(), s.name.c_str(), p.scenario.c_str());
  }
  PlotLimits l;
  l.d_safe_m = s.d_safe_m;
  l.d_comm_m = s.d_comm_m;
  for (const UavSpec& u : s.uavs) l.target_offsets.push_back({u.id, u.target_offset_m});
  l.bounds = s.bounds;
  l.source = source;
  return l;
}

// What the plan file records of its scenario: d_safe_m, d_comm_m (top level, or under
// `constraints`) and target_offsets_m (one [x, y, z] per UAV of `uavs`). Files written
// before these keys existed hold none of them.
PlotLimits FromPlanFile(const PlanFile& p) {
  PlotLimits l;
  const Checker c(p.path);
  auto read = [&](const json& holder, const std::string& at) {
    if (const json* v = c.Optional(holder, "d_safe_m"))
      l.d_safe_m = c.Number(*v, Field(at, "d_safe_m"));
    if (const json* v = c.Optional(holder, "d_comm_m"))
      l.d_comm_m = c.Number(*v, Field(at, "d_comm_m"));
  };
  read(p.doc, "");
  if (const json* constraints = c.Optional(p.doc, "constraints"))
    read(c.Object(*constraints, "constraints"), "constraints");
  if (const json* t = c.Optional(p.doc, "target_offsets_m")) {
    c.Array(*t, "target_offsets_m", p.uavs.size(), "one [x, y, z] per UAV of `uavs`");
    for (std::size_t i = 0; i < p.uavs.size(); ++i) {
      const std::string at = Index("target_offsets_m", i);
      const json& o = c.Array((*t)[i], at, 3, "x, y, z in m");
      l.target_offsets.push_back({p.uavs[i],
                                  {c.Number(o[0], Index(at, 0)), c.Number(o[1], Index(at, 1)),
                                   c.Number(o[2], Index(at, 2))}});
    }
  }
  if (l.d_safe_m || l.d_comm_m || !l.target_offsets.empty()) l.source = "the plan file";
  return l;
}

// --scenario (checked against what the plan file records), else the plan file's own
// d_safe, d_comm and targets, else the plan's scenario_file when it can still be read and
// has the plan's UAVs. Control bounds come from a scenario only.
PlotLimits ResolveLimits(const PlanFile& p, const std::string& scenario) {
  const PlotLimits recorded = FromPlanFile(p);
  if (!scenario.empty()) {
    PlotLimits l = FromScenario(p, scenario, "scenario " + scenario);
    auto differs = [&](const char* name, const std::optional<double>& file, double given) {
      if (file && *file != given) {
        std::fprintf(stderr,
                     "apiary: warning: the plan file records %s = %s m; --scenario = '%s' says "
                     "%s m: drawing the scenario's\n",
                     name, Num(*file).c_str(), scenario.c_str(), Num(given).c_str());
      }
    };
    differs("d_safe_m", recorded.d_safe_m, *l.d_safe_m);
    differs("d_comm_m", recorded.d_comm_m, *l.d_comm_m);
    return l;
  }
  if (recorded.d_safe_m || recorded.d_comm_m) return recorded;
  const auto sf = p.doc.find("scenario_file");
  if (sf != p.doc.end() && sf->is_string() && !sf->get<std::string>().empty()) {
    const std::string path = sf->get<std::string>();
    try {
      PlotLimits from = FromScenario(p, path, "scenario_file " + path);
      std::printf(
          "d_safe, d_comm, targets and control bounds from the plan's scenario_file %s "
          "(--scenario to name another)\n",
          path.c_str());
      return from;
    } catch (const std::exception& e) {
      std::fprintf(stderr,
                   "apiary: warning: the plan file records no d_safe or d_comm and its "
                   "scenario_file could not be used (%s): the figures go without them; pass "
                   "--scenario FILE\n",
                   e.what());
    }
  } else {
    std::fprintf(stderr,
                 "apiary: warning: the plan file records no d_safe, d_comm or scenario_file: "
                 "the figures go without them; pass --scenario FILE\n");
  }
  return recorded;
}

std::string Python() {
  const char* env = std::getenv("APIARY_PYTHON");
  return env && *env ? env : "/usr/bin/python3";
}

// Runs argv[0] with argv (no shell) and returns its exit code; 127 when it could not be
// started, 128 + signal when a signal ended it. quiet: its output goes to /dev/null.
int RunProgram(const std::vector<std::string>& argv, bool quiet) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0)
    throw std::runtime_error(std::string("cannot start a process: ") + std::strerror(errno));
  if (pid == 0) {
    if (quiet) {
      const int null = open("/dev/null", O_WRONLY);
      if (null >= 0) {
        dup2(null, 1);
        dup2(null, 2);
      }
    }
    execvp(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waiting for " + argv[0] + " failed");
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

void CheckPython(const std::string& python) {
  const int rc = RunProgram({python, "-c", "import matplotlib, numpy"}, true);
  if (rc == 127) {
    throw std::runtime_error(
        "plot needs Python 3 with matplotlib: '" + python +
        "' cannot be run; install Debian's python3-matplotlib (apt-get install "
        "python3-matplotlib; it brings python3), or set APIARY_PYTHON to a Python 3 that has "
        "matplotlib");
  }
  if (rc != 0) {
    throw std::runtime_error("plot needs matplotlib and numpy for '" + python +
                             "' (import failed); install Debian's python3-matplotlib "
                             "(apt-get install python3-matplotlib), or set APIARY_PYTHON to a "
                             "Python 3 that has them");
  }
}

void RunPlot(const PlotArgs& a) {
  const PlanFile p = ReadPlanFile(a.plan);
  const std::string python = Python();
  CheckPython(python);
  const PlotLimits l = ResolveLimits(p, a.scenario);
  PrepareDirectory(a.out, "--out");
  for (const char* name : {"top_view.png", "altitude.png", "pair_distances.png", "controls.png"}) {
    SafeFile::Check(Join(a.out, name), "--out", a.plan);
  }
  const std::string script = APIARY_SCRIPTS_DIR "/plot_plan.py";
  std::vector<std::string> argv{python, script, a.plan, a.out};
  if (l.d_safe_m) argv.insert(argv.end(), {"--d-safe", Num(*l.d_safe_m)});
  if (l.d_comm_m) argv.insert(argv.end(), {"--d-comm", Num(*l.d_comm_m)});
  for (const auto& [uav, o] : l.target_offsets) {
    argv.insert(argv.end(),
                {"--target-offset", std::to_string(uav), Num(o[0]), Num(o[1]), Num(o[2])});
  }
  if (l.bounds) {
    const ControlBounds& b = *l.bounds;
    argv.insert(argv.end(),
                {"--bound", "thrust_n", Num(b.lower.thrust_n), Num(b.upper.thrust_n), "--bound",
                 "load_factor", Num(b.lower.load_factor), Num(b.upper.load_factor), "--bound",
                 "roll_rad", Num(b.lower.roll_rad), Num(b.upper.roll_rad)});
  }
  if (!l.source.empty()) argv.insert(argv.end(), {"--limits-source", l.source});
  const int rc = RunProgram(argv, false);
  if (rc != 0) {
    throw std::runtime_error("plotting " + a.plan + " failed: " + script + " exited with " +
                             std::to_string(rc) + " (its message is above)");
  }
}

}  // namespace

void AddExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export", "Write a plan file's trajectories, controls, pair distances and summary as CSV");
  cmd->add_option("plan", args->plan, "The plan file (written by apiary plan --output)")
      ->required();
  cmd->add_option("--csv", args->dir,
                  "Directory for the CSV tables (created if missing; existing tables in it "
                  "are replaced)")
      ->required();
  cmd->add_option("--pairs", args->pairs,
                  "all: pairs.csv (every pair at every sample) and pair_extremes.csv; "
                  "extremes: pair_extremes.csv only (for large swarms)")
      ->check(CLI::IsMember({"all", "extremes"}))
      ->capture_default_str();
  cmd->callback([args] { RunExport(*args); });
}

void AddPlotCommand(CLI::App& app) {
  auto args = std::make_shared<PlotArgs>();
  auto* cmd = app.add_subcommand(
      "plot",
      "Draw a plan file as PNG figures: top view, altitude, pair distances, controls "
      "(python3-matplotlib)");
  cmd->add_option("plan", args->plan, "The plan file (written by apiary plan --output)")
      ->required();
  cmd->add_option("--out", args->out, "Directory for the PNG figures (created if missing)")
      ->required();
  cmd->add_option("--scenario", args->scenario,
                  "The plan's scenario YAML, for d_safe, d_comm, the target formation and "
                  "the control bounds (default: what the plan file records, else its "
                  "scenario_file when that can still be read and has the plan's UAVs)");
  cmd->callback([args] { RunPlot(*args); });
}

}  // namespace apiary::cli
