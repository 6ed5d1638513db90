// The planner stand-in: one reader per rt/apiary/uav<ID>/state with a listener that calls
// take_next_sample (as Apiary's SampleQueue), state_reader profile, data sharing per --ds.
// At the end prints, per writer GUID: samples, first/last seq, seq gaps, first arrival time.
#include <unistd.h>
#include <atomic>
#include <csignal>
#include <map>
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

struct PerWriter {
  int uav = 0;
  uint64_t n = 0, first_seq = 0, last_seq = 0, gaps = 0, backwards = 0;
  double first_t = 0, last_t = 0;
};

struct RListener : DataReaderListener {
  int uav;
  std::mutex* m;
  std::map<std::string, PerWriter>* stats;
  void on_data_available(DataReader* r) override {
    UavState_ s;
    SampleInfo i;
    while (r->take_next_sample(&s, &i) == ReturnCode_t::RETCODE_OK) {
      if (!i.valid_data) continue;
      std::ostringstream g;
      g << eprosima::fastrtps::rtps::iHandle2GUID(i.publication_handle);
      const double t = now_s();
      std::lock_guard<std::mutex> l(*m);
      PerWriter& w = (*stats)[g.str()];
      if (w.n == 0) {
        w.uav = uav;
        w.first_seq = s.seq();
        w.first_t = t;
      } else if (s.seq() > w.last_seq + 1)
        w.gaps += s.seq() - w.last_seq - 1;
      else if (s.seq() <= w.last_seq)
        ++w.backwards;
      w.last_seq = s.seq();
      w.last_t = t;
      ++w.n;
    }
  }
  void on_subscription_matched(DataReader*, const SubscriptionMatchedStatus& s) override {
    std::ostringstream g;
    g << eprosima::fastrtps::rtps::iHandle2GUID(s.last_publication_handle);
    std::printf("SUBMATCH uav=%d t=%.3f current=%d change=%d writer=%s\n", uav, now_s(),
                s.current_count, s.current_count_change, g.str().c_str());
    std::fflush(stdout);
  }
  void on_requested_incompatible_qos(DataReader*,
                                     const RequestedIncompatibleQosStatus& s) override {
    std::printf("SUBINCOMPAT uav=%d policy=%u\n", uav, (unsigned)s.last_policy_id);
    std::fflush(stdout);
  }
  void on_sample_lost(DataReader*, const SampleLostStatus& s) override {
    std::printf("SUBLOST uav=%d total=%d\n", uav, s.total_count);
    std::fflush(stdout);
  }
};

int main(int argc, char** argv) {
  Args a(argc, argv);
  const int domain = a.geti("--domain", 42);
  const double secs = a.getd("--secs", 1e9);
  const std::string ds = a.get("--ds", "auto"), tr = a.get("--transport", "shm");
  std::vector<int> ids;
  {
    std::stringstream ss(a.get("--ids", "1,2,3,4,5"));
    std::string tok;
    while (std::getline(ss, tok, ',')) ids.push_back(std::stoi(tok));
  }
  std::signal(SIGTERM, on_sig);
  std::signal(SIGINT, on_sig);
  const double t0 = now_s();
  std::printf("SUBSTART pid=%d t=%.3f ds=%s transport=%s\n", getpid(), t0, ds.c_str(), tr.c_str());
  std::fflush(stdout);
  auto* p = make_participant(domain, "planner", tr);
  TypeSupport type(new UavState_PubSubType());
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  std::mutex m;
  std::map<std::string, PerWriter> stats;
  std::vector<std::unique_ptr<RListener>> ls;
  std::vector<DataReader*> rs;
  for (int id : ids) {
    Topic* t = make_topic(p, type, state_topic(id));
    ls.emplace_back(new RListener);
    ls.back()->uav = id;
    ls.back()->m = &m;
    ls.back()->stats = &stats;
    DataReader* r = sub->create_datareader(t, reader_qos(sub, "state_reader", ds), ls.back().get());
    if (!r) {
      std::printf("SUBERROR create_datareader failed uav=%d\n", id);
      return 2;
    }
    rs.push_back(r);
  }
  std::printf("SUBREADY t=%.3f ds_qos=%s\n", now_s(),
              ds_kind_name(rs[0]->get_qos().data_sharing()));
  std::fflush(stdout);
  while (!g_stop && now_s() - t0 < secs) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  for (auto* r : rs) r->set_listener(nullptr);
  {
    std::lock_guard<std::mutex> l(m);
    for (auto& [g, w] : stats)
      std::printf(
          "SUBWRITER uav=%d guid=%s n=%llu first_seq=%llu last_seq=%llu gaps=%llu backwards=%llu "
          "first_t=%.3f last_t=%.3f\n",
          w.uav, g.c_str(), (unsigned long long)w.n, (unsigned long long)w.first_seq,
          (unsigned long long)w.last_seq, (unsigned long long)w.gaps,
          (unsigned long long)w.backwards, w.first_t, w.last_t);
  }
  std::printf("SUBEND t=%.3f\n", now_s());
  std::fflush(stdout);
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
