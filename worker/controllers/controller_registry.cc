#include "worker/controllers/controller_registry.h"

#include <functional>

#include "worker/controllers/keyframe_controller.h"
#include "worker/controllers/neural_controller.h"
#include "worker/controllers/pose_controller.h"
#include "worker/controllers/sine_controller.h"

namespace simloid {
namespace {

using Names = std::span<const std::string>;

struct Registration {
  const char* name;
  std::function<Result<std::unique_ptr<Controller>>(const Setup&, Names, std::span<const double>)>
      create;
};

// Controllers without genes accept only the empty genome.
Status ExpectNoGenes(const char* name, std::span<const double> genome) {
  if (genome.empty()) return Status::Ok();
  return MakeError(std::string(name) + " controller: expected 0 genes, got " +
                   std::to_string(genome.size()));
}

const std::vector<Registration>& Registry() {
  static const std::vector<Registration> registry = {
      {"pose",
       [](const Setup& s, Names n,
          std::span<const double> g) -> Result<std::unique_ptr<Controller>> {
         if (Status st = ExpectNoGenes("pose", g); !st.ok()) return st.error();
         return CreatePoseController(s.controller().pose(), n);
       }},
      {"keyframe",
       [](const Setup& s, Names n,
          std::span<const double> g) -> Result<std::unique_ptr<Controller>> {
         if (Status st = ExpectNoGenes("keyframe", g); !st.ok()) return st.error();
         return CreateKeyframeController(s.controller().keyframe(), n);
       }},
      {"sine",
       [](const Setup& s, Names n, std::span<const double> g) {
         return CreateSineController(s.controller().sine(), n, g);
       }},
      {"neural_oscillator",
       [](const Setup& s, Names n, std::span<const double> g) {
         return CreateNeuralController(s.controller().neural(), n, g);
       }},
  };
  return registry;
}

Result<const Registration*> Find(const std::string& type) {
  for (const Registration& r : Registry())
    if (type == r.name) return &r;
  std::string known;
  for (const std::string& n : ControllerNames()) known += (known.empty() ? "" : ", ") + n;
  return MakeError("controller.type: unknown controller '" + type + "', expected one of: " + known);
}

}  // namespace

std::vector<std::string> ControllerNames() {
  std::vector<std::string> names;
  for (const Registration& r : Registry()) names.push_back(r.name);
  return names;
}

Result<std::unique_ptr<Controller>> CreateController(const Setup& setup, Names servo_names,
                                                     std::span<const double> genome) {
  auto r = Find(setup.controller().type());
  if (!r.ok()) return r.error();
  return (*r)->create(setup, servo_names, genome);
}

}  // namespace simloid
