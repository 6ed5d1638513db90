// Who may speak for what, when DDS Security is not there to say it (docs/security.md).
//
// A SenderBinding binds each key (a UAV whose state topic we read, the planner an agent
// flies for) to the participant that first sent a valid sample for it. Samples for that key
// from any other participant are refused while the bound one is alive; once it has left
// the domain (or its lease expired) the next sender takes the key over: a restarted agent
// or planner is accepted again. With security on, permissions already stop a participant
// writing a topic it has no grant for; the binding then stops two granted participants
// (two planners, say) from taking turns.
#pragma once

#include <map>
#include <string>

#include "apiary/dds/node.hpp"

namespace apiary::dds {

// Who sent a sample, as this node can know it: the certificate's CN with security on,
// the participant name in plain mode (which anyone can claim); "" if not discovered.
inline std::string IdentityOf(const Node& node,
                              const eprosima::fastrtps::rtps::GuidPrefix_t& from) {
  const std::optional<Peer> peer = node.PeerOf(from);
  if (!peer) return "";
  return node.secure() ? CommonName(peer->subject) : peer->name;
}

class SenderBinding {
 public:
  explicit SenderBinding(const Node& node) : node_(node) {}

  // True if `from` may speak for `key`: it is the bound participant, or nothing is bound,
  // or the bound one is gone (then `from` is bound).
  bool Accept(int key, const eprosima::fastrtps::rtps::GuidPrefix_t& from) {
    auto it = bound_.find(key);
    if (it == bound_.end()) {
      bound_.emplace(key, from);
      return true;
    }
    if (it->second == from) return true;
    const auto peer = node_.PeerOf(it->second);
    if (peer && !peer->alive) {
      it->second = from;
      return true;
    }
    return false;
  }
  // "" if `from` is named `expected` (IdentityOf) and may speak for `key` (Accept), else
  // why not.
  std::string Check(int key, const eprosima::fastrtps::rtps::GuidPrefix_t& from,
                    const std::string& expected) {
    const std::string who = IdentityOf(node_, from);
    if (who != expected) {
      return "sent by '" + who + "': only '" + expected + "' may send it" +
             (node_.secure() ? " (certificate CN)" : " (participant name)");
    }
    if (!Accept(key, from)) {
      return "sent by another participant named '" + expected +
             "' than the one bound to it (which is still alive)";
    }
    return "";
  }
  // Binds without checking (after a sample was accepted on other grounds).
  void Bind(int key, const eprosima::fastrtps::rtps::GuidPrefix_t& from) { bound_[key] = from; }
  bool Bound(int key) const { return bound_.count(key) != 0; }
  // Forgets the key's participant: the next valid sender binds it (an agent after its
  // manoeuvre: the next manoeuvre may come from another planner).
  void Release(int key) { bound_.erase(key); }

 private:
  const Node& node_;
  std::map<int, eprosima::fastrtps::rtps::GuidPrefix_t> bound_;
};

}  // namespace apiary::dds
