#include "common/genome/genome_layout.h"

#include <functional>

#include "common/genome/neural_layout.h"
#include "common/genome/servo_names.h"
#include "common/genome/sine_layout.h"
#include "common/genome_file.h"

namespace simloid {
namespace {

using Names = std::span<const std::string>;

struct Layout {
  const char* type;
  std::function<std::vector<Gene>(const Setup&, Names)> describe;
};

const std::vector<Layout>& Layouts() {
  static const std::vector<Layout> layouts = {
      {"pose", [](const Setup&, Names) { return std::vector<Gene>{}; }},
      {"keyframe", [](const Setup&, Names) { return std::vector<Gene>{}; }},
      {"sine",
       [](const Setup& s, Names n) { return DescribeSineGenome(s.controller().sine(), n); }},
      {"neural_oscillator",
       [](const Setup& s, Names n) { return DescribeNeuralGenome(s.controller().neural(), n); }},
  };
  return layouts;
}

Result<const Layout*> Find(const std::string& type) {
  for (const Layout& l : Layouts())
    if (type == l.type) return &l;
  std::string known;
  for (const std::string& n : ControllerTypesWithLayouts())
    known += (known.empty() ? "" : ", ") + n;
  return MakeError("controller.type: unknown controller '" + type + "', expected one of: " + known);
}

}  // namespace

std::vector<std::string> ControllerTypesWithLayouts() {
  std::vector<std::string> types;
  for (const Layout& l : Layouts()) types.push_back(l.type);
  return types;
}

Result<std::vector<Gene>> DescribeGenome(const Setup& setup, Names servo_names) {
  auto l = Find(setup.controller().type());
  if (!l.ok()) return l.error();
  // A steered function that does not exist would otherwise surface only when a worker builds
  // the controller; the master asks for the layout when it adds the run.
  if (setup.controller().type() == "sine")
    if (Status st = CheckSineSteer(setup.controller().sine(), servo_names); !st.ok())
      return st.error();
  return (*l)->describe(setup, servo_names);
}

Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome, Names servo_names) {
  if (to.controller().type() == "sine")
    return LiftSineGenome(to.controller().sine(), from_harmonics, servo_names, genome);
  auto layout = DescribeGenome(to, servo_names);
  if (!layout.ok()) return layout.error();
  if (layout->size() != genome.size()) {
    return MakeError("cannot use a genome of " + std::to_string(genome.size()) +
                     " genes for controller '" + to.controller().type() + "', which expects " +
                     std::to_string(layout->size()));
  }
  return std::vector<double>(genome.begin(), genome.end());
}

Result<std::vector<std::string>> ServoNamesForSetup(const Setup& setup) {
  return ServoNamesForModel(setup.robot().model());
}

Result<std::vector<Gene>> GenomeLayoutForSetup(const Setup& setup) {
  auto names = ServoNamesForSetup(setup);
  if (!names.ok()) return names.error();
  return DescribeGenome(setup, *names);
}

Result<std::vector<double>> LiftGenome(const Setup& to, uint32_t from_harmonics,
                                       std::span<const double> genome) {
  auto names = ServoNamesForSetup(to);
  if (!names.ok()) return names.error();
  return LiftGenome(to, from_harmonics, genome, *names);
}

Result<std::vector<double>> ReadGenomeForLayout(std::span<const Gene> layout,
                                                const std::string& controller_type,
                                                const std::string& path) {
  std::vector<double> genome;
  if (path.empty()) {
    for (const Gene& g : layout) genome.push_back(g.init);
    return genome;
  }
  auto read = ReadGenomeFile(path);
  if (!read.ok()) return read.error();
  if (read->size() != layout.size()) {
    return MakeError(path + ": expected " + std::to_string(layout.size()) +
                     " genes for controller '" + controller_type + "', got " +
                     std::to_string(read->size()));
  }
  return std::move(*read);
}

Result<std::vector<double>> ReadGenomeForSetup(const Setup& setup, const std::string& path) {
  auto layout = GenomeLayoutForSetup(setup);
  if (!layout) return layout.error();
  return ReadGenomeForLayout(*layout, setup.controller().type(), path);
}

}  // namespace simloid
