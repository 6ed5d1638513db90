// Round-trip latency of a ~9.7 KB plain sample (PlainBatch_) between two processes on one host.
//   pingpong --role ping|pong --mode shm|ds|udp --reply listener|waitset [--n 2000] [--domain 60]
// mode shm: Apiary's participant (SHM + UDPv4 127.0.0.1), data sharing OFF, write(&sample)
//      ds : the same participant, data sharing ON, DataWriter::loan_sample + write, and
//           DataReader::take with a loaned sequence (zero-copy)
//      udp: UDPv4 127.0.0.1 only, data sharing OFF
// Writers: RELIABLE, VOLATILE, KEEP_LAST 4, heartbeat 100 ms (Apiary's state_writer profile).
// The ping prints: LAT mode=.. reply=.. n=.. median_us=.. p90_us=.. p99_us=.. max_us=..
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <mutex>
#include <thread>
#include "common.hpp"
#include "ds_repro.h"
#include "ds_reproPubSubTypes.h"

using namespace repro;
using apiary_msgs::msg::dds_::PlainBatch_;
using apiary_msgs::msg::dds_::PlainBatch_PubSubType;
static constexpr uint64_t kQuit = ~0ull;

struct Ctx {
  std::string role, mode, reply;
  DataWriter* w = nullptr;
  DataReader* r = nullptr;
  PlainBatch_ out;  // preallocated sample for non-loan writes
  std::mutex m;
  std::condition_variable cv;
  uint64_t last_seen = 0;
  std::atomic<bool> quit{false};

  bool send(uint64_t seq) {
    if (mode == "ds") {
      void* p = nullptr;
      if (w->loan_sample(p) != ReturnCode_t::RETCODE_OK) return false;
      auto* s = static_cast<PlainBatch_*>(p);
      s->ping_seq(seq);
      s->count(16);
      if (role == "ping" && seq == 1)
        for (int i = 0; i < 1216; ++i) s->candidates()[i] = i;
      return w->write(p);
    }
    out.ping_seq(seq);
    return w->write(&out);
  }
  // Takes everything available; returns the last ping_seq seen (0 if none).
  uint64_t drain() {
    uint64_t last = 0;
    if (mode == "ds") {
      LoanableSequence<PlainBatch_> data;
      SampleInfoSeq infos;
      while (r->take(data, infos) == ReturnCode_t::RETCODE_OK) {
        for (LoanableCollection::size_type i = 0; i < data.length(); ++i)
          if (infos[i].valid_data) last = data[i].ping_seq();
        r->return_loan(data, infos);
      }
    } else {
      static thread_local PlainBatch_ in;
      SampleInfo info;
      while (r->take_next_sample(&in, &info) == ReturnCode_t::RETCODE_OK)
        if (info.valid_data) last = in.ping_seq();
    }
    return last;
  }
  void handle(uint64_t seq) {
    if (seq == 0) return;
    if (role == "pong") {
      if (seq == kQuit) {
        quit = true;
        cv.notify_all();
        return;
      }
      send(seq);
    } else {
      std::lock_guard<std::mutex> l(m);
      last_seen = seq;
      cv.notify_all();
    }
  }
};

struct L : DataReaderListener {
  Ctx* c;
  void on_data_available(DataReader*) override { c->handle(c->drain()); }
};

int main(int argc, char** argv) {
  Args a(argc, argv);
  Ctx c;
  c.role = a.get("--role", "ping");
  c.mode = a.get("--mode", "shm");
  c.reply = a.get("--reply", "listener");
  const int n = a.geti("--n", 2000), warm = a.geti("--warmup", 200);
  const double secs = a.getd("--secs", 55);
  auto* p = make_participant(a.geti("--domain", 60), c.role, c.mode == "udp" ? "udp" : "shm");
  TypeSupport type(new PlainBatch_PubSubType());
  Topic* tping = make_topic(p, type, "lat/ping");
  Topic* tpong = make_topic(p, type, "lat/pong");
  Publisher* pub = p->create_publisher(PUBLISHER_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  const std::string ds = c.mode == "ds" ? "on" : "off";
  c.w =
      pub->create_datawriter(c.role == "ping" ? tping : tpong, writer_qos(pub, "state_writer", ds));
  L l;
  l.c = &c;
  const bool use_listener = c.reply == "listener";
  c.r = sub->create_datareader(c.role == "ping" ? tpong : tping,
                               reader_qos(sub, "state_reader", ds), use_listener ? &l : nullptr);
  if (!c.w || !c.r) {
    std::printf("ERROR entity creation (mode %s)\n", c.mode.c_str());
    return 2;
  }
  for (int i = 0; i < 1216; ++i) c.out.candidates()[i] = i;
  c.out.count(16);
  const double t0 = mono_s();
  // WaitSet thread (reply=waitset): waits for DATA_AVAILABLE on the reader.
  std::thread ws_thread;
  if (!use_listener) {
    ws_thread = std::thread([&] {
      WaitSet ws;
      StatusCondition& cond = c.r->get_statuscondition();
      cond.set_enabled_statuses(StatusMask::data_available());
      ws.attach_condition(cond);
      ConditionSeq active;
      while (!c.quit && mono_s() - t0 < secs) {
        if (ws.wait(active, eprosima::fastrtps::Duration_t(0, 200000000)) ==
            ReturnCode_t::RETCODE_OK)
          c.handle(c.drain());
      }
    });
  }
  // Wait for both directions to match.
  PublicationMatchedStatus pm;
  SubscriptionMatchedStatus sm;
  while (mono_s() - t0 < 20) {
    c.w->get_publication_matched_status(pm);
    c.r->get_subscription_matched_status(sm);
    if (pm.current_count >= 1 && sm.current_count >= 1) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (pm.current_count < 1 || sm.current_count < 1) {
    std::printf("ERROR no match\n");
    c.quit = true;
  }
  int rc = 0;
  if (c.role == "ping" && !c.quit) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::vector<double> us;
    us.reserve(n);
    uint64_t timeouts = 0;
    for (int k = 1; k <= warm + n && !c.quit; ++k) {
      const auto s = std::chrono::steady_clock::now();
      if (!c.send(k)) {
        std::printf("ERROR write failed at %d\n", k);
        rc = 3;
        break;
      }
      std::unique_lock<std::mutex> lk(c.m);
      if (!c.cv.wait_for(lk, std::chrono::seconds(2), [&] { return c.last_seen >= (uint64_t)k; })) {
        ++timeouts;
        continue;
      }
      const auto e = std::chrono::steady_clock::now();
      if (k > warm) us.push_back(std::chrono::duration<double, std::micro>(e - s).count());
    }
    std::sort(us.begin(), us.end());
    auto q = [&](double f) {
      return us.empty() ? -1.0 : us[std::min(us.size() - 1, (size_t)(f * us.size()))];
    };
    std::printf(
        "LAT mode=%s reply=%s n=%zu timeouts=%llu sample_bytes=%u median_us=%.1f p90_us=%.1f "
        "p99_us=%.1f max_us=%.1f\n",
        c.mode.c_str(), c.reply.c_str(), us.size(), (unsigned long long)timeouts, type->m_typeSize,
        q(0.5), q(0.9), q(0.99), us.empty() ? -1.0 : us.back());
    std::fflush(stdout);
    for (int i = 0; i < 3; ++i) {
      c.send(kQuit);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    c.quit = true;
  } else {
    std::unique_lock<std::mutex> lk(c.m);
    c.cv.wait_for(lk, std::chrono::duration<double>(secs), [&] { return c.quit.load(); });
    c.quit = true;
  }
  if (ws_thread.joinable()) ws_thread.join();
  c.r->set_listener(nullptr);
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return rc;
}
