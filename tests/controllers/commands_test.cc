// evo-worker genome / controller / export-keyframes, run as users and scripts run them.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/json_io.h"
#include "common/setup_loader.h"
#include "tests/scratch_dir.h"
#include "worker/robot/robot_model.h"

namespace simloid {
namespace {

const std::string kSetups = std::string(SIMLOID_SOURCE_DIR) + "/deploy/setups/";

struct Output {
  int exit_code = -1;
  std::string out;
  std::string err;
};

Output RunWorker(const std::string& args) {
  const std::string err_path = testing_support::ScratchPath("evo_worker_stderr.txt");
  const std::string command = std::string(EVO_WORKER) + " " + args + " 2>" + err_path;
  Output o;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return o;
  char buffer[65536];
  for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) o.out.append(buffer, n);
  const int status = pclose(pipe);
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  std::stringstream ss;
  ss << err.rdbuf();
  o.err = ss.str();
  return o;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = testing_support::ScratchPath(name);
  std::ofstream(path) << text;
  return path;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

Csv ParseCsv(const std::string& text) {
  Csv csv;
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  std::istringstream h(line);
  for (std::string cell; std::getline(h, cell, ',');) csv.header.push_back(cell);
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::istringstream r(line);
    for (std::string cell; std::getline(r, cell, ',');) row.push_back(std::stod(cell));
    csv.rows.push_back(row);
  }
  return csv;
}

TEST(GenomeCommand, JsonLayoutOfTheThesisSetups) {
  struct Case {
    const char* setup;
    double size;
  } cases[] = {{"a1-sine-n1.pbtxt", 31},
               {"a1-sine-n2.pbtxt", 51},
               {"a1-sine-n3.pbtxt", 71},
               {"a3-neural.pbtxt", 61},
               {"a3-neural-symmetric.pbtxt", 34}};
  for (const Case& c : cases) {
    Output o = RunWorker("genome --setup " + kSetups + c.setup + " --json");
    ASSERT_EQ(o.exit_code, 0) << c.setup << ": " << o.err;
    auto v = ParseJson(o.out);
    ASSERT_TRUE(v.ok()) << v.error().message;
    ASSERT_TRUE(v->contains("size"));
    EXPECT_EQ(v->at("size").get<double>(), c.size) << c.setup;
    const Json& genes = v->at("genes");
    ASSERT_EQ(genes.size(), static_cast<size_t>(c.size));
    for (const Json& g : genes)
      for (const char* key : {"name", "min", "max", "init"}) EXPECT_TRUE(g.contains(key));
  }
  Output neural = RunWorker("genome --setup " + kSetups + "a3-neural.pbtxt --json");
  auto v = ParseJson(neural.out);
  const Json& genes = v->at("genes");
  EXPECT_EQ(genes[1].at("name").get<std::string>(), "osc.w12");
  EXPECT_EQ(genes[1].at("init").get<double>(), 0.7);
  EXPECT_EQ(genes[1].at("min").get<double>(), -4);
  // The human-readable table names genes too.
  Output table = RunWorker("genome --setup " + kSetups + "a1-sine-n2.pbtxt");
  EXPECT_EQ(table.exit_code, 0);
  EXPECT_NE(table.out.find("hip_pitch.b2"), std::string::npos);
}

// Periods per 100 rows from the upward zero crossings of one CSV column (rows begin..end).
double PeriodsPer100(const Csv& csv, int column, size_t begin, size_t end) {
  std::vector<double> up;
  for (size_t k = begin + 1; k < end; ++k) {
    const double a = csv.rows[k - 1][column], b = csv.rows[k][column];
    if (a < 0 && b >= 0) up.push_back(k - 1 + (-a) / (b - a));
  }
  if (up.size() < 2) return 0;
  return 100.0 * (up.size() - 1) / (up.back() - up.front());
}

std::string So2Genome() {
  // SO(2): alpha 1.1, phi 0.5; r_knee (servo index 12) reads tanh(a1).
  const double a = 1.1, phi = 0.5;
  std::vector<double> g(61, 0.0);
  g[0] = a * std::cos(phi), g[1] = a * std::sin(phi), g[2] = -a * std::sin(phi),
  g[3] = a * std::cos(phi);
  g[4 + 3 * 12] = 1.0;
  std::ostringstream out;
  out.precision(17);
  out << "# SO(2) alpha 1.1 phi 0.5\n";
  for (double x : g) out << x << "\n";
  return WriteFile("so2.genome", out.str());
}

TEST(ControllerCommand, So2PeriodAndHarmonicSynchronizationFromTheCsv) {
  const std::string genome = So2Genome();
  Output alone = RunWorker("controller --setup " + kSetups + "a3-neural.pbtxt --genome " + genome +
                           " --seconds 30 --csv");
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  Csv csv = ParseCsv(alone.out);
  ASSERT_EQ(csv.header.size(), 20u);
  EXPECT_EQ(csv.header[0], "t");
  EXPECT_EQ(csv.header[1], "r_shoulder_pitch");
  EXPECT_EQ(csv.header[19], "waist");
  ASSERT_EQ(csv.rows.size(), 601u);  // one row per net update at 20 Hz, t = 0..30
  EXPECT_NEAR(csv.rows[1][0], 0.05, 1e-12);
  const int knee = csv.Column("r_knee");
  EXPECT_NEAR(PeriodsPer100(csv, knee, 100, 601), 8.0, 0.25);

  Output coupled =
      RunWorker("controller --setup " + kSetups + "a3-neural.pbtxt --genome " + genome +
                " --seconds 30 --csv --set controller.neural.coupling=HARMONIC"
                " --set controller.neural.coupling_weight=0.2"
                " --set controller.neural.coupling_periods_per_update=0.05");
  ASSERT_EQ(coupled.exit_code, 0) << coupled.err;
  EXPECT_NEAR(PeriodsPer100(ParseCsv(coupled.out), knee, 200, 601), 5.0, 0.05);
}

TEST(ControllerCommand, ContinuousControllersPrintEveryPhysicsStep) {
  Output o = RunWorker("controller --setup " + kSetups + "a1-sine-n2.pbtxt --seconds 1 --csv");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  Csv csv = ParseCsv(o.out);
  ASSERT_EQ(csv.rows.size(), 51u);  // step_seconds 0.02 in a1-sine-n2
  EXPECT_NEAR(csv.rows[50][0], 1.0, 1e-12);
}

TEST(ControllerCommand, BadInputExitsTwo) {
  Output missing = RunWorker("controller --setup " + kSetups +
                             "a1-sine-n2.pbtxt --genome /no/such.genome --seconds 1");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/no/such.genome"), std::string::npos) << missing.err;
  const std::string short_genome = WriteFile("short.genome", "0 1 2\n");
  Output wrong = RunWorker("controller --setup " + kSetups + "a1-sine-n2.pbtxt --genome " +
                           short_genome + " --seconds 1");
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find("expected 51 genes for controller 'sine', got 3"), std::string::npos)
      << wrong.err;
  Output bad_type =
      RunWorker("genome --setup " + kSetups + "a1-sine-n2.pbtxt --set controller.type=tcp");
  EXPECT_EQ(bad_type.exit_code, 2);
  EXPECT_NE(bad_type.err.find("neural_oscillator"), std::string::npos) << bad_type.err;
}

// The frequency gene for exactly 1 Hz on 0.3..10 Hz (logarithmic mapping, sine_controller.h),
// so keyframe times of a 10 Hz export fall on the 0.02 s rows of the CSV.
double OneHertzGene() { return 2 * M_PI * std::log(1 / 0.3) / std::log(10 / 0.3) - M_PI; }

std::string SineGenome() {
  std::ostringstream out;
  out.precision(17);
  out << OneHertzGene() << "\n";
  for (int i = 1; i < 51; ++i) out << 0.4 * std::sin(i * 1.7) << "\n";
  return WriteFile("sine.genome", out.str());
}

// The exported file is played by the keyframe controller through the same commands: the
// targets at the keyframe times agree with the sine controller's, as the servos see them
// (clipped to the joint stops, which the export applies too), within one AX-12 step.
void ExpectExportPlaysBack(bool period) {
  const std::string genome = SineGenome();
  const std::string out = testing_support::ScratchPath(period ? "loop.kf" : "walk.kf");
  Output e = RunWorker("export-keyframes --setup " + kSetups + "a1-sine-n2.pbtxt --genome " +
                       genome + " --hz 10 --seconds 4 --out " + out + (period ? " --period" : ""));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string setup = WriteFile(period ? "loop.pbtxt" : "walk.pbtxt",
                                      "controller { type: \"keyframe\" keyframe { file: \"" + out +
                                          "\" } }\nsimulation { step_seconds: 0.02 }\n");
  Output played = RunWorker("controller --setup " + setup + " --seconds 4 --csv");
  ASSERT_EQ(played.exit_code, 0) << played.err;
  Output original = RunWorker("controller --setup " + kSetups + "a1-sine-n2.pbtxt --genome " +
                              genome + " --seconds 4 --csv");
  ASSERT_EQ(original.exit_code, 0) << original.err;
  Csv a = ParseCsv(original.out), b = ParseCsv(played.out);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  ASSERT_EQ(a.header, b.header);
  const double step = 300.0 / 1024 * M_PI / 180 * (1 + 1e-9);
  auto model = sim::LoadRobotModel(ResolveModelPath("bioloid.urdf"));
  ASSERT_TRUE(model.ok()) << model.error().message;
  const auto& servos = (*model)->servos();
  ASSERT_EQ(servos.size() + 1, a.header.size());
  const double loop = 1.0;  // seconds: the genome's 1 Hz
  const long n = 10;
  int compared = 0;
  for (size_t k = 0; k < a.rows.size(); ++k) {
    const double t = a.rows[k][0];
    // Keyframe times: multiples of 0.1 s, or of period / n within the loop.
    const double unit = period ? loop / n : 0.1;
    const double phase = t / unit;
    if (std::abs(phase - std::round(phase)) > 1e-6) continue;
    ++compared;
    for (size_t j = 1; j < a.header.size(); ++j) {
      const double clipped = std::clamp(a.rows[k][j], servos[j - 1].lower, servos[j - 1].upper);
      ASSERT_LE(std::abs(clipped - b.rows[k][j]), step) << a.header[j] << " t=" << t;
    }
  }
  EXPECT_GE(compared, 40);
}

TEST(ExportKeyframesCommand, RecordingPlaysBackInTheKeyframeController) {
  ExpectExportPlaysBack(false);
}

TEST(ExportKeyframesCommand, OnePeriodLoopPlaysBack) { ExpectExportPlaysBack(true); }

TEST(ExportKeyframesCommand, WritesMtn) {
  const std::string out = testing_support::ScratchPath("walk.mtn");
  Output e = RunWorker("export-keyframes --setup " + kSetups + "a1-sine-n2.pbtxt --genome " +
                       SineGenome() + " --hz 10 --period --format mtn --out " + out);
  ASSERT_EQ(e.exit_code, 0) << e.err;
  std::ifstream in(out);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first, "type=motion");
  Output bad = RunWorker("export-keyframes --setup " + kSetups +
                         "a1-sine-n2.pbtxt --format xml --out " + out);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--format"), std::string::npos);
  Output inv = RunWorker("export-keyframes --setup " + kSetups +
                         "a1-sine-n2.pbtxt --format mtn --invert r_tail --out " + out);
  EXPECT_EQ(inv.exit_code, 2);
  EXPECT_NE(inv.err.find("r_tail"), std::string::npos);
}

// A steered gait played open loop is another gait, so it is refused by name, not exported.
TEST(ExportKeyframesCommand, RefusesASteeredGait) {
  const std::string out = testing_support::ScratchPath("steer.kf");
  Output e =
      RunWorker("export-keyframes --setup " + kSetups + "steer-sine-n2.pbtxt --genome " +
                std::string(SIMLOID_SOURCE_DIR) + "/deploy/gaits/forward-sine-n2-steer.genome" +
                " --hz 10 --period --out " + out);
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("steer-sine-n2.pbtxt: controller.sine.steer: a steered gait"),
            std::string::npos)
      << e.err;
  EXPECT_FALSE(std::ifstream(out).good());
}

}  // namespace
}  // namespace simloid
