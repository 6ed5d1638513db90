// Reports, for every generated type: is_bounded(), is_plain(), m_typeSize; whether a writer
// and a reader can be created with data sharing ON (refused when Fast DDS cannot share);
// whether DataWriter::loan_sample succeeds with data sharing AUTO/ON/OFF; and an in-process
// loan write + DataReader::take with a loaned sequence.
// Built twice: type_probe (idl/ds_repro.idl) and type_probe_full (-DFULL, Apiary's IDL).
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <thread>
#include "common.hpp"
#ifdef FULL
#include "apiary_msgsPubSubTypes.h"
#else
#include "ds_reproPubSubTypes.h"
#endif

using namespace repro;
namespace m = apiary_msgs::msg::dds_;

static const char* rc(ReturnCode_t r) {
  switch (r()) {
    case ReturnCode_t::RETCODE_OK:
      return "OK";
    case ReturnCode_t::RETCODE_ERROR:
      return "ERROR";
    case ReturnCode_t::RETCODE_UNSUPPORTED:
      return "UNSUPPORTED";
    case ReturnCode_t::RETCODE_BAD_PARAMETER:
      return "BAD_PARAMETER";
    case ReturnCode_t::RETCODE_PRECONDITION_NOT_MET:
      return "PRECONDITION_NOT_MET";
    case ReturnCode_t::RETCODE_OUT_OF_RESOURCES:
      return "OUT_OF_RESOURCES";
    case ReturnCode_t::RETCODE_NOT_ENABLED:
      return "NOT_ENABLED";
    case ReturnCode_t::RETCODE_ILLEGAL_OPERATION:
      return "ILLEGAL_OPERATION";
    case ReturnCode_t::RETCODE_NO_DATA:
      return "NO_DATA";
    case ReturnCode_t::RETCODE_TIMEOUT:
      return "TIMEOUT";
    default:
      return "other";
  }
}

template <class PST>
void probe(DomainParticipant* p, Publisher* pub, Subscriber* sub, const char* label) {
  using T = typename PST::type;
  TypeSupport ts(new PST());
  std::printf("TYPE %-18s is_bounded=%d is_plain=%d m_typeSize=%u sizeof=%zu key=%d\n", label,
              (int)ts->is_bounded(), (int)ts->is_plain(), ts->m_typeSize, sizeof(T),
              (int)ts->m_isGetKeyDefined);
  Topic* t = make_topic(p, ts, std::string("probe/") + label);
  for (const char* ds : {"auto", "on", "off"}) {
    DataWriterQos wq = writer_qos(pub, "state_writer", ds);
    DataWriter* w = pub->create_datawriter(t, wq);
    DataReader* r = sub->create_datareader(t, reader_qos(sub, "state_reader", ds));
    std::printf("  ds=%-4s writer=%s reader=%s", ds, w ? "created" : "REFUSED",
                r ? "created" : "REFUSED");
    if (w) {
      void* s = nullptr;
      ReturnCode_t lr = w->loan_sample(s);
      std::printf(" loan_sample=%s", rc(lr));
      if (lr == ReturnCode_t::RETCODE_OK && r) {
        // In-process: write the loaned sample, take with a loaned sequence.
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        ReturnCode_t wr = w->write(s) ? ReturnCode_t::RETCODE_OK : ReturnCode_t::RETCODE_ERROR;
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        LoanableSequence<T> data;
        SampleInfoSeq infos;
        ReturnCode_t tr = r->take(data, infos);
        std::printf(" write(loan)=%s take(loaned seq)=%s n=%d", rc(wr), rc(tr),
                    tr == ReturnCode_t::RETCODE_OK ? (int)data.length() : 0);
        if (tr == ReturnCode_t::RETCODE_OK) r->return_loan(data, infos);
      } else if (lr == ReturnCode_t::RETCODE_OK) {
        w->discard_loan(s);
      }
    }
    std::printf("\n");
    if (r) sub->delete_datareader(r);
    if (w) pub->delete_datawriter(w);
  }
}

int main(int argc, char** argv) {
  Args a(argc, argv);
  auto* p = make_participant(a.geti("--domain", 43), "probe", a.get("--transport", "shm"));
  Publisher* pub = p->create_publisher(PUBLISHER_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
#ifdef FULL
  probe<m::UavState_PubSubType>(p, pub, sub, "UavState_");
  probe<m::ControlPlan_PubSubType>(p, pub, sub, "ControlPlan_");
  probe<m::AgentReport_PubSubType>(p, pub, sub, "AgentReport_");
  probe<m::PlannerStatus_PubSubType>(p, pub, sub, "PlannerStatus_");
  probe<m::FormationRequest_PubSubType>(p, pub, sub, "FormationRequest_");
  probe<m::EvalProblem_PubSubType>(p, pub, sub, "EvalProblem_");
  probe<m::EvalBatch_PubSubType>(p, pub, sub, "EvalBatch_");
  probe<m::EvalResult_PubSubType>(p, pub, sub, "EvalResult_");
  probe<m::WorkerAnnounce_PubSubType>(p, pub, sub, "WorkerAnnounce_");
#else
  probe<m::UavState_PubSubType>(p, pub, sub, "UavState_");
  probe<m::PlainBatch_PubSubType>(p, pub, sub, "PlainBatch_");
#endif
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
