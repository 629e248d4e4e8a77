#include "satsim/runtime/node.h"

#include <algorithm>
#include <stdexcept>
#include <tuple>

namespace satsim::runtime {

std::string PortDecl::ToString() const {
  std::string s = std::string(direction == kIn ? "in " : "out ") + port + " " + topic + " " +
                  (ops ? ops->type_name : "?") + " " + QosKindName(qos);
  if (direction == kOut && rate == OutputRate::kEveryStep) s += " every-step";
  return s;
}

PortTable Join(PortTable a, const PortTable& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

namespace {
PortTable Sorted(PortTable t) {
  std::sort(t.begin(), t.end(), [](const PortDecl& a, const PortDecl& b) {
    return std::tie(a.direction, a.port) < std::tie(b.direction, b.port);
  });
  return t;
}
}  // namespace

std::string NodeDeclaration::Difference(const NodeDeclaration& o) const {
  const PortTable mine = Sorted(ports), theirs = Sorted(o.ports);
  if (name != o.name) return "name '" + name + "' vs '" + o.name + "'";
  if (every_step != o.every_step) return std::string("every_step ") + (every_step ? "true" : "false") + " vs " +
                                         (o.every_step ? "true" : "false");
  if (fixed_interval != o.fixed_interval) {
    return std::string("fixed_interval ") + (fixed_interval ? "true" : "false") + " vs " + (o.fixed_interval ? "true" : "false");
  }
  for (size_t i = 0; i < std::max(mine.size(), theirs.size()); ++i) {
    const std::string a = i < mine.size() ? mine[i].ToString() : "(none)";
    const std::string b = i < theirs.size() ? theirs[i].ToString() : "(none)";
    if (a != b || (i < mine.size() && i < theirs.size() && mine[i] != theirs[i])) return a + " vs " + b;
  }
  return "";
}

NodeDeclaration Node::Declaration() const {
  NodeDeclaration d;
  d.name = name_;
  d.every_step = every_step_;
  d.fixed_interval = fixed_interval_;
  for (const auto& in : inputs_) {
    d.ports.push_back({in->port(), PortDecl::kIn, in->topic(), &in->ops(), in->qos(), OutputRate::kAsWritten});
  }
  for (const auto& out : outputs_) {
    d.ports.push_back({out->port(), PortDecl::kOut, out->topic(), &out->ops(), out->qos(), out->rate()});
  }
  return d;
}

const PortDecl& Node::FindDecl(const PortTable& table, const std::string& port, PortDecl::Direction direction,
                               const TypeOps& ops) {
  for (const auto& d : table) {
    if (d.port != port) continue;
    if (d.direction != direction || d.ops != &ops) {
      throw std::logic_error("port '" + port + "' is declared as '" + d.ToString() + "', not as an " +
                             (direction == PortDecl::kIn ? "input" : "output") + " of " + ops.type_name);
    }
    return d;
  }
  throw std::logic_error("port '" + port + "' is not in its kind's port table");
}

}  // namespace satsim::runtime
