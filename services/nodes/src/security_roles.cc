#include "satsim/nodes/security_roles.h"

#include <map>

#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

std::vector<security::RoleTopics> SecurityRoles(const runtime::Scenario& scenario) {
  const std::vector<runtime::NodeDeclaration> declarations = ValidateWiring(scenario);
  const std::vector<std::string> processes = scenario.Processes();
  const std::string clock_process = scenario.ClockNode().process;
  const auto done_topic = [](const std::string& p) { return std::string(topics::kStepDone) + "/" + p; };
  // (Frames, docs/runtime.md: a process writes its own and reads the others'; what may be inside a frame is the
  // process's own topics, which its readers check against the scenario.)
  const auto frame_topic = [](const std::string& p) { return std::string(topics::kFrame) + "/" + p; };
  std::map<std::string, security::RoleTopics> by_process;
  std::set<std::string> every_topic = {topics::kStepBegin, topics::kRecorderReady};
  for (const auto& p : processes) {
    if (p == "recorder" || p == "operator" || p == "observer" || p == "console") {
      throw runtime::ScenarioError(scenario.file + ": process '" + p + "' has the name of a satsim security role "
                                   "(recorder, operator, observer, console): rename it");
    }
    security::RoleTopics& r = by_process[p];
    r.role = p;
    r.publish = {done_topic(p), std::string(topics::kRecordTap) + "/" + p, frame_topic(p)};
    if (p == clock_process) r.publish.insert(topics::kStepBegin);
    // The clock topics: step_begin, and the step_done topics (the host reads those it needs, the clock's
    // process its own too).
    r.subscribe.insert(topics::kStepBegin);
    for (const auto& q : processes) {
      r.subscribe.insert(done_topic(q));
      if (q != p) r.subscribe.insert(frame_topic(q));
    }
    if (p == clock_process) r.subscribe.insert(topics::kRecorderReady);
    every_topic.insert(r.publish.begin(), r.publish.end());
  }
  for (size_t i = 0; i < declarations.size(); ++i) {
    const runtime::NodeSpec& spec = scenario.nodes[i];
    security::RoleTopics& r = by_process[spec.process];
    r.description += (r.description.empty() ? "process " + spec.process + ": nodes " : ", ") + spec.name;
    for (const auto& port : declarations[i].ports) {
      (port.direction == runtime::PortDecl::kOut ? r.publish : r.subscribe).insert(port.topic);
      every_topic.insert(port.topic);
    }
  }
  // A fleet spacecraft's process (docs/security.md "Fleets"): every node of it belongs to one spacecraft and it
  // is not the clock's (which writes StepDones for every spacecraft): its endpoints live in that spacecraft's
  // partition (runtime: DdsBus::PublisherFor), so that is all its grant allows, but for its tap and the clock's
  // step_begin, which it reaches through its shared publisher and subscriber.
  std::map<std::string, std::set<uint16_t>> spacecraft_of;
  for (const auto& spec : scenario.nodes) spacecraft_of[spec.process].insert(spec.spacecraft.empty() ? 0 : spec.spacecraft_id);
  std::vector<security::RoleTopics> roles;
  for (const auto& p : processes) {
    security::RoleTopics r = by_process[p];
    const std::set<uint16_t>& of = spacecraft_of[p];
    if (p != clock_process && of.size() == 1 && *of.begin() != 0) {
      r.spacecraft = *of.begin();
      r.run_wide = {std::string(topics::kRecordTap) + "/" + p, topics::kStepBegin};
    }
    roles.push_back(r);
  }
  security::RoleTopics recorder{"recorder", "satsim-record: reads every topic, writes only its READY",
                                {topics::kRecorderReady}, every_topic, 0, {}};
  security::RoleTopics op{"operator", "a person uplinking telecommands (satsim-ground uplink)",
                          {topics::kTelecommand, topics::kGroundUplink, topics::kGroundUplinkImmediate}, every_topic, 0, {}};
  security::RoleTopics observer{"observer", "a person or tool that reads every topic and writes nothing", {}, every_topic, 0, {}};
  roles.push_back(recorder);
  roles.push_back(op);
  // The live console of `satsim run --console` (docs/console.md): reads like the observer; its page can
  // uplink in a secured run only when the console is started with the operator's identity instead.
  security::RoleTopics console{"console", "satsim-console: reads every topic, writes nothing", {}, every_topic, 0, {}};
  roles.push_back(observer);
  roles.push_back(console);
  return roles;
}

}  // namespace satsim::nodes
