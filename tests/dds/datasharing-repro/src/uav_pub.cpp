// One UAV agent stand-in: writes UavState_ on rt/apiary/uav<ID>/state at --hz with Apiary's
// state_writer profile (data sharing overridden by --ds). Optionally also reads the other
// UAVs' state topics (--others 1,2,...) as Apiary's agents do.
#include <unistd.h>
#include <atomic>
#include <csignal>
#include <fastdds/dds/log/Log.hpp>
#include <mutex>
#include <sstream>
#include <thread>
#include "common.hpp"
#include "ds_repro.h"
#include "ds_reproPubSubTypes.h"

using namespace repro;
using apiary_msgs::msg::dds_::UavState_;
using apiary_msgs::msg::dds_::UavState_PubSubType;

static std::atomic<bool> g_stop{false};
static void on_sig(int) { g_stop = true; }

struct WListener : DataWriterListener {
  std::atomic<uint64_t>* seq;
  void on_publication_matched(DataWriter*, const PublicationMatchedStatus& s) override {
    std::printf("PUBMATCH t=%.3f current=%d change=%d seq=%llu\n", now_s(), s.current_count,
                s.current_count_change, (unsigned long long)seq->load());
    std::fflush(stdout);
  }
  void on_offered_incompatible_qos(DataWriter*, const OfferedIncompatibleQosStatus& s) override {
    std::printf("PUBINCOMPAT policy=%u\n", (unsigned)s.last_policy_id);
    std::fflush(stdout);
  }
};

struct OthersListener : DataReaderListener {
  std::atomic<uint64_t> n{0};
  void on_data_available(DataReader* r) override {
    UavState_ s;
    SampleInfo i;
    while (r->take_next_sample(&s, &i) == ReturnCode_t::RETCODE_OK)
      if (i.valid_data) ++n;
  }
};

int main(int argc, char** argv) {
  Args a(argc, argv);
  const int id = a.geti("--id", 1), domain = a.geti("--domain", 42);
  const double hz = a.getd("--hz", 20), secs = a.getd("--secs", 1e9);
  const std::string ds = a.get("--ds", "auto"), tr = a.get("--transport", "shm");
  const std::string others = a.get("--others", "");
  if (a.get("--verbose", std::getenv("REPRO_VERBOSE") ? "1" : "0") == "1")
    eprosima::fastdds::dds::Log::SetVerbosity(eprosima::fastdds::dds::Log::Warning);
  std::signal(SIGTERM, on_sig);
  std::signal(SIGINT, on_sig);
  const double t0 = now_s();
  std::printf("PUBSTART id=%d pid=%d t=%.3f ds=%s transport=%s hz=%g\n", id, getpid(), t0,
              ds.c_str(), tr.c_str(), hz);
  std::fflush(stdout);
  auto* p = make_participant(domain, "agent" + std::to_string(id), tr);
  TypeSupport type(new UavState_PubSubType());
  Topic* t = make_topic(p, type, state_topic(id));
  Publisher* pub = p->create_publisher(PUBLISHER_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  std::atomic<uint64_t> seq{0};
  WListener wl;
  wl.seq = &seq;
  DataWriterQos wq = writer_qos(pub, "state_writer", ds);
  DataWriter* w = pub->create_datawriter(t, wq, &wl);
  if (!w) {
    std::printf("PUBERROR create_datawriter failed\n");
    return 2;
  }
  std::ostringstream g;
  g << w->guid();
  std::printf("PUBWRITER id=%d guid=%s ds_qos=%s t=%.3f\n", id, g.str().c_str(),
              ds_kind_name(w->get_qos().data_sharing()), now_s());
  std::fflush(stdout);
  std::vector<std::unique_ptr<OthersListener>> ols;
  std::vector<DataReader*> ors;
  if (!others.empty()) {
    std::stringstream ss(others);
    std::string tok;
    while (std::getline(ss, tok, ',')) {
      int o = std::stoi(tok);
      if (o == id) continue;
      Topic* ot = make_topic(p, type, state_topic(o));
      ols.emplace_back(new OthersListener);
      ors.push_back(
          sub->create_datareader(ot, reader_qos(sub, "state_reader", ds), ols.back().get()));
    }
  }
  // --wait-match N: write nothing until N readers have matched (at most 10 s).
  const int wait_match = a.geti("--wait-match", 0);
  if (wait_match > 0) {
    PublicationMatchedStatus pm;
    do {
      w->get_publication_matched_status(pm);
      if (pm.current_count >= wait_match) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    } while (!g_stop && now_s() - t0 < 10);
    std::printf("PUBWAITED matched=%d t=%.3f\n", pm.current_count, now_s());
    std::fflush(stdout);
  }
  UavState_ s;
  s.uav_id(id);
  uint64_t fails = 0;
  auto next = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(1.0 / hz);
  while (!g_stop && now_s() - t0 < secs) {
    s.seq(seq + 1);
    s.sim_time_s(now_s() - t0);
    s.x_m(1.0 * id);
    s.y_m(2.0);
    s.z_m(3.0);
    s.v_mps(20.0);
    s.phase(1);
    if (w->write(&s)) {
      ++seq;
    } else if (++fails == 1) {
      std::printf("PUBFAIL first_fail t=%.3f after_seq=%llu\n", now_s(),
                  (unsigned long long)seq.load());
      std::fflush(stdout);
    }
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  uint64_t others_n = 0;
  for (auto& l : ols) others_n += l->n;
  std::printf("PUBEND id=%d guid=%s sent=%llu write_fail=%llu others_recv=%llu t=%.3f\n", id,
              g.str().c_str(), (unsigned long long)seq.load(), (unsigned long long)fails,
              (unsigned long long)others_n, now_s());
  std::fflush(stdout);
  for (auto* r : ors) {
    r->set_listener(nullptr);
    sub->delete_datareader(r);
  }
  pub->delete_datawriter(w);
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
