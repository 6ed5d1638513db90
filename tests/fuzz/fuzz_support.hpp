// Shared pieces of the libFuzzer targets (tests/fuzz/README.md).
//
// The contract every target checks: the project's documented errors (ConfigError,
// ValidationError, std::invalid_argument, std::runtime_error; a non-empty string from a
// Check* function) are a clean rejection. Any other exception escaping, a crash, a
// sanitizer report, a hang or running out of memory is a finding: Finding() prints what
// escaped and aborts, so libFuzzer keeps the input.
#pragma once

#include <cxxabi.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#ifndef APIARY_SOURCE_DIR
#error "APIARY_SOURCE_DIR must name the source tree (tests/fuzz/CMakeLists.txt sets it)"
#endif

namespace apiary::fuzz {

inline std::string TypeName(const std::type_info& t) {
  int status = 0;
  std::unique_ptr<char, void (*)(void*)> name(
      abi::__cxa_demangle(t.name(), nullptr, nullptr, &status), std::free);
  return status == 0 && name ? name.get() : t.name();
}

[[noreturn]] inline void Finding(const char* surface, const std::string& detail) {
  std::fprintf(stderr, "\n==apiary-fuzz== FINDING in %s: %s\n", surface,
               detail.substr(0, 2000).c_str());
  std::fflush(stderr);
  std::abort();
}

// APIARY_FUZZ_VERBOSE=1: print each rejection (for running a target on one file by hand).
inline bool Verbose() {
  static const bool verbose = [] {
    const char* v = std::getenv("APIARY_FUZZ_VERBOSE");
    return v && *v && std::string(v) != "0";
  }();
  return verbose;
}
inline void Rejected(const char* surface, const std::string& why) {
  if (Verbose()) std::fprintf(stderr, "fuzz: %s rejected: %s\n", surface, why.c_str());
}
inline void Accepted(const char* surface) {
  if (Verbose()) std::fprintf(stderr, "fuzz: %s accepted\n", surface);
}

// Runs f(). True if it returned; false for a documented rejection (std::invalid_argument,
// which ValidationError is, or std::runtime_error, which ConfigError is); a finding for
// anything else (std::bad_alloc, std::length_error, std::out_of_range, nlohmann or YAML
// exceptions, non-std exceptions, ...).
template <class F>
bool Guard(const char* surface, F&& f) {
  try {
    f();
    Accepted(surface);
    return true;
  } catch (const std::invalid_argument& e) {
    Rejected(surface, e.what());
    return false;
  } catch (const std::runtime_error& e) {
    Rejected(surface, e.what());
    return false;
  } catch (const std::exception& e) {
    Finding(surface, "escaped " + TypeName(typeid(e)) + ": " + e.what());
  } catch (...) {
    Finding(surface, "escaped an exception not derived from std::exception");
  }
}

// Runs f(), which is documented never to throw (Check*, Worker::OnBatch,
// ApplyFormationRequest, the station's formatters): any exception is a finding, since the
// role that calls it has no handler around it.
template <class F>
void NoThrow(const char* surface, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    Finding(surface, "documented not to throw, but threw " + TypeName(typeid(e)) + ": " + e.what());
  } catch (...) {
    Finding(surface, "documented not to throw, but threw a non-std exception");
  }
}

// APIARY_FUZZ_STRICT=1: also hold error messages to the letter of their docs (see the
// loader and plan-file targets). Off by default: the contract above is the default.
inline bool Strict() {
  static const bool strict = [] {
    const char* v = std::getenv("APIARY_FUZZ_STRICT");
    return v && *v && std::string(v) != "0";
  }();
  return strict;
}

// A loader (config.hpp): documented to throw ConfigError naming the file first
// ("source:line: field = value: rule"). By default any documented error type is a clean
// rejection; in strict mode only a ConfigError that starts with "source:" is.
template <class ConfigErrorT, class F>
bool GuardLoader(const char* surface, const std::string& source, F&& f) {
  try {
    f();
    Accepted(surface);
    return true;
  } catch (const ConfigErrorT& e) {
    Rejected(surface, e.what());
    if (Strict() && std::string(e.what()).rfind(source + ":", 0) != 0)
      Finding(surface,
              std::string("(strict) ConfigError does not name the file first: ") + e.what());
    return false;
  } catch (const std::invalid_argument& e) {
    Rejected(surface, e.what());
    if (Strict())
      Finding(surface,
              "(strict) escaped " + TypeName(typeid(e)) + ", not ConfigError: " + e.what());
    return false;
  } catch (const std::runtime_error& e) {
    Rejected(surface, e.what());
    if (Strict())
      Finding(surface,
              "(strict) escaped " + TypeName(typeid(e)) + ", not ConfigError: " + e.what());
    return false;
  } catch (const std::exception& e) {
    Finding(surface, "escaped " + TypeName(typeid(e)) + ": " + e.what());
  } catch (...) {
    Finding(surface, "escaped an exception not derived from std::exception");
  }
}

// A Check* function's verdict (documented never to throw): true if the sample is valid.
template <class F>
bool Check(const char* surface, F&& check) {
  std::string why;
  NoThrow(surface, [&] { why = check(); });
  if (!why.empty()) {
    Rejected(surface, why);
    return false;
  }
  Accepted(surface);
  return true;
}

inline std::string ReadSourceFile(const std::string& relative) {
  const std::string path = std::string(APIARY_SOURCE_DIR) + "/" + relative;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "fuzz: cannot read %s\n", path.c_str());
    std::abort();
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Deserializes a CDR payload (4-byte encapsulation header, then the sample) with the
// IDL-generated PubSubType, exactly as a DataReader does. False if the type rejected it:
// it returned false (too short) or fastcdr threw (bad encapsulation, a bool not 0 or 1).
// Either way the DataReader drops the sample (checked with Debian's Fast DDS 2.9.1: a
// truncated ControlPlan_ and one with a bool of 2 never reach the agent), so the targets
// stop there. The payload buffer is exactly `size` bytes: AddressSanitizer sees over-reads.
template <class PubSubType, class Msg>
bool Deserialize(const std::uint8_t* data, std::size_t size, Msg& out) {
  static PubSubType type;  // its constructor allocates a key buffer: once, not per input
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  try {
    if (type.deserialize(&payload, &out)) return true;
    Rejected(type.getName(), "CDR payload too short");
  } catch (const eprosima::fastcdr::exception::Exception& e) {
    Rejected(type.getName(), std::string("fastcdr threw: ") + e.what());
  }
  return false;
}

// Serializes a sample into its CDR payload (for the seed generator).
template <class PubSubType, class Msg>
std::string Serialize(Msg& sample) {
  PubSubType type;
  const std::uint32_t size = type.getSerializedSizeProvider(&sample)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!type.serialize(&sample, &payload)) {
    std::fprintf(stderr, "fuzz: cannot serialize a %s\n", type.getName());
    std::abort();
  }
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

}  // namespace apiary::fuzz
