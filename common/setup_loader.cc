#include "common/setup_loader.h"

#include <algorithm>
#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <span>
#include <sstream>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

namespace simloid {
namespace internal {
extern const char kDefaultSetupText[];
}

namespace {

namespace pb = google::protobuf;
namespace fs = std::filesystem;

// Collects the text parser's complaints as "origin:line:col: message" (1-based, as editors
// count), and rewrites the parser's unknown-field wording into one that names the path.
class CollectingErrors : public pb::io::ErrorCollector {
 public:
  explicit CollectingErrors(std::string origin) : origin_(std::move(origin)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (!first_.empty()) return;
    first_ = origin_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
             Explain(message);
  }
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  static std::string Explain(const std::string& message);
  std::string origin_;
  std::string first_;
};

// Path (e.g. "simulation.floor") of the first field of Setup whose type is `type_name`.
std::string PathOfType(const pb::Descriptor* root, const std::string& type_name,
                       const std::string& prefix, int depth = 0) {
  if (root->full_name() == type_name) return prefix.empty() ? "(top level)" : prefix;
  if (depth > 6) return "";
  for (int i = 0; i < root->field_count(); ++i) {
    const pb::FieldDescriptor* f = root->field(i);
    if (f->type() != pb::FieldDescriptor::TYPE_MESSAGE || f->is_map()) continue;
    std::string p = prefix.empty() ? f->name() : prefix + "." + f->name();
    std::string found = PathOfType(f->message_type(), type_name, p, depth + 1);
    if (!found.empty()) return found;
  }
  return "";
}

std::string FieldList(const pb::Descriptor* d) {
  std::string out;
  for (int i = 0; i < d->field_count(); ++i) {
    if (i) out += ", ";
    out += d->field(i)->name();
  }
  return out;
}

std::string CollectingErrors::Explain(const std::string& message) {
  // protobuf says: Message type "simloid.Task" has no field named "episode_secs".
  const std::string marker = "Message type \"";
  const std::string middle = "\" has no field named \"";
  auto a = message.find(marker);
  auto b = message.find(middle);
  if (a == std::string::npos || b == std::string::npos) return message;
  std::string type = message.substr(a + marker.size(), b - a - marker.size());
  std::string field = message.substr(b + middle.size());
  if (auto q = field.find('"'); q != std::string::npos) field.resize(q);
  const pb::Descriptor* d = pb::DescriptorPool::generated_pool()->FindMessageTypeByName(type);
  if (d == nullptr) return message;
  std::string path = PathOfType(Setup::descriptor(), type, "");
  std::string full = (path.empty() || path == "(top level)") ? field : path + "." + field;
  return full + ": unknown field; expected one of: " + FieldList(d);
}

Result<std::string> ReadFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return MakeError(path + ": no such file");
  if (fs::is_directory(path, ec))
    return MakeError(path + ": is a directory, expected a setup file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Where each field of the parsed file came from, for range errors that point into the file.
struct Locations {
  pb::TextFormat::ParseInfoTree tree;
  std::string origin;
};

std::string LocateInTree(const pb::TextFormat::ParseInfoTree* tree, const pb::Descriptor* root,
                         const std::string& path) {
  const pb::Descriptor* d = root;
  std::stringstream parts(path);
  std::string part;
  std::vector<std::string> names;
  while (std::getline(parts, part, '.')) names.push_back(part);
  for (size_t i = 0; i < names.size() && tree != nullptr && d != nullptr; ++i) {
    const pb::FieldDescriptor* f = d->FindFieldByName(names[i]);
    if (f == nullptr) return "";
    if (i + 1 == names.size()) {
      auto loc = tree->GetLocation(f, f->is_repeated() ? 0 : -1);
      if (loc.line < 0) return "";
      return std::to_string(loc.line + 1) + ":" + std::to_string(loc.column + 1);
    }
    if (f->type() != pb::FieldDescriptor::TYPE_MESSAGE) return "";
    tree = tree->GetTreeForNested(f, f->is_repeated() ? 0 : -1);
    d = f->message_type();
  }
  return "";
}

// ---- range checks ------------------------------------------------------------------------

std::string FormatNumber(double v) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec != std::errc()) return "?";
  return std::string(buf, end);
}

double NumericValue(const pb::Message& m, const pb::FieldDescriptor* f) {
  const pb::Reflection* r = m.GetReflection();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: return r->GetDouble(m, f);
    case pb::FieldDescriptor::CPPTYPE_FLOAT: return r->GetFloat(m, f);
    case pb::FieldDescriptor::CPPTYPE_INT32: return r->GetInt32(m, f);
    case pb::FieldDescriptor::CPPTYPE_INT64: return static_cast<double>(r->GetInt64(m, f));
    case pb::FieldDescriptor::CPPTYPE_UINT32: return r->GetUInt32(m, f);
    case pb::FieldDescriptor::CPPTYPE_UINT64: return static_cast<double>(r->GetUInt64(m, f));
    default: return 0;
  }
}

void PrintScalar(const pb::Message& m, const pb::FieldDescriptor* f, int index, std::string& out);

struct Violation {
  std::string path;
  std::string expected;
  std::string got;
};

void CollectRangeViolations(const pb::Message& m, const std::string& prefix,
                            std::vector<Violation>& out) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
    if (f->is_repeated()) continue;
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      CollectRangeViolations(r->GetMessage(m, f), path, out);
      continue;
    }
    if (!f->options().HasExtension(range)) continue;
    const Range& bounds = f->options().GetExtension(range);
    double v = NumericValue(m, f);
    if (!(v >= bounds.min() && v <= bounds.max())) {  // also rejects NaN
      out.push_back(
          {path,
           "a value in [" + FormatNumber(bounds.min()) + ", " + FormatNumber(bounds.max()) + "]",
           FormatNumber(v)});
    }
  }
}

// Fields of one algorithm set on a run of the other would be silently ignored; a value that
// differs from the default is taken as set (a dumped setup, which writes every field, still
// loads).
bool DiffersFromDefault(const pb::Message& m, const pb::Message& d, const pb::FieldDescriptor* f) {
  const pb::Reflection* r = m.GetReflection();
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_ENUM: return r->GetEnumValue(m, f) != r->GetEnumValue(d, f);
    case pb::FieldDescriptor::CPPTYPE_BOOL: return r->GetBool(m, f) != r->GetBool(d, f);
    case pb::FieldDescriptor::CPPTYPE_STRING: return r->GetString(m, f) != r->GetString(d, f);
    case pb::FieldDescriptor::CPPTYPE_MESSAGE: return false;
    default: return NumericValue(m, f) != NumericValue(d, f);
  }
}

// The GA's breeding fields, which mean nothing to CMA-ES (the cma_es block sizes and breeds its
// generations), like the init spread that sigma0 replaces.
constexpr const char* kGaOnlyFields[] = {"population",
                                         "selection",
                                         "padding",
                                         "individual_mutation_probability",
                                         "gene_mutation_probability",
                                         "gene_mutation_sigma"};

void CollectAlgorithmViolations(const Setup& s, std::vector<Violation>& out) {
  const Evolution& e = s.evolution();
  const Evolution& defaults = DefaultSetup().evolution();
  if (e.algorithm() == Evolution::ALGORITHM_UNSPECIFIED) {
    out.push_back({"evolution.algorithm", "GA or CMA_ES", "ALGORITHM_UNSPECIFIED"});
    return;
  }
  if (e.algorithm() == Evolution::GA) {
    const pb::Descriptor* d = CmaEs::descriptor();
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      if (!DiffersFromDefault(e.cma_es(), defaults.cma_es(), f)) continue;
      std::string got;
      PrintScalar(e.cma_es(), f, -1, got);
      out.push_back({"evolution.cma_es." + f->name(),
                     "no CMA-ES field when evolution.algorithm is GA (set "
                     "evolution.algorithm: CMA_ES, or remove it)",
                     got});
    }
    return;
  }
  for (const char* name : kGaOnlyFields) {
    const pb::FieldDescriptor* f = Evolution::descriptor()->FindFieldByName(name);
    if (!DiffersFromDefault(e, defaults, f)) continue;
    std::string got;
    PrintScalar(e, f, -1, got);
    out.push_back({std::string("evolution.") + name,
                   "no GA field when evolution.algorithm is CMA_ES (the cma_es block sizes and "
                   "breeds the generations: lambda, mu, sigma0)",
                   got});
  }
  if (DiffersFromDefault(e.init(), defaults.init(), Init::descriptor()->FindFieldByName("sigma"))) {
    out.push_back({"evolution.init.sigma",
                   "no init.sigma when evolution.algorithm is CMA_ES (use evolution.cma_es.sigma0)",
                   FormatNumber(e.init().sigma())});
  }
  const CmaEs& c = e.cma_es();
  if (c.lambda() == 1)
    out.push_back({"evolution.cma_es.lambda", "0 (4 + floor(3 ln n)) or at least 2", "1"});
  if (!(c.sigma0() > 0))
    out.push_back({"evolution.cma_es.sigma0",
                   "a step size greater than 0 (in units of each "
                   "gene's range)",
                   FormatNumber(c.sigma0())});
  if (c.lambda() != 0 && c.mu() > c.lambda())
    out.push_back({"evolution.cma_es.mu",
                   "at most evolution.cma_es.lambda (" + std::to_string(c.lambda()) + ")",
                   std::to_string(c.mu())});
  if (c.restarts() == CmaEs::RESTARTS_UNSPECIFIED)
    out.push_back({"evolution.cma_es.restarts", "NONE, IPOP or BIPOP", "RESTARTS_UNSPECIFIED"});
  if (c.restart_mean() == CmaEs::RESTART_MEAN_UNSPECIFIED)
    out.push_back(
        {"evolution.cma_es.restart_mean", "INITIAL or UNIFORM", "RESTART_MEAN_UNSPECIFIED"});
}

void CollectRuleViolations(const Setup& s, std::vector<Violation>& out) {
  if (s.evolution().selection() > s.evolution().population())
    out.push_back(
        {"evolution.selection",
         "at most evolution.population (" + std::to_string(s.evolution().population()) + ")",
         std::to_string(s.evolution().selection())});
  if (s.controller().sine().min_frequency_hz() >= s.controller().sine().max_frequency_hz())
    out.push_back({"controller.sine.min_frequency_hz",
                   "less than controller.sine.max_frequency_hz (" +
                       FormatNumber(s.controller().sine().max_frequency_hz()) + ")",
                   FormatNumber(s.controller().sine().min_frequency_hz())});
  if (s.controller().sine().half_period_mirror() && !s.controller().sine().symmetric())
    out.push_back({"controller.sine.half_period_mirror",
                   "false unless controller.sine.symmetric is true (it says how a pair's right "
                   "servo follows the left one)",
                   "true"});
  if (s.controller().type().empty())
    out.push_back({"controller.type", "a controller name", "\"\""});
  if (s.task().type().empty()) out.push_back({"task.type", "a task name", "\"\""});
  if (s.robot().model().empty()) out.push_back({"robot.model", "a URDF file", "\"\""});
  if (s.simulation().solver() == Simulation::SOLVER_UNSPECIFIED)
    out.push_back({"simulation.solver", "STEP or QUICKSTEP", "SOLVER_UNSPECIFIED"});
  if (s.simulation().floor().type() == Floor::TYPE_UNSPECIFIED)
    out.push_back({"simulation.floor.type", "FLAT or ROUGH", "TYPE_UNSPECIFIED"});
  if (s.simulation().floor().friction_model() == Floor::FRICTION_MODEL_UNSPECIFIED)
    out.push_back(
        {"simulation.floor.friction_model", "PYRAMID or BOX", "FRICTION_MODEL_UNSPECIFIED"});
  if (s.evolution().padding() == Evolution::PADDING_UNSPECIFIED)
    out.push_back({"evolution.padding", "CROSSOVER or COPY", "PADDING_UNSPECIFIED"});
  if (s.evolution().init().type() == Init::TYPE_UNSPECIFIED)
    out.push_back({"evolution.init.type", "GAUSSIAN, CONTROLLER, GENOME_FILE or RUN_BEST",
                   "TYPE_UNSPECIFIED"});
  if (s.evolution().init().type() == Init::GENOME_FILE &&
      s.evolution().init().genome_file().empty())
    out.push_back(
        {"evolution.init.genome_file", "a genome file when init.type is GENOME_FILE", "\"\""});
  if (s.evolution().init().type() == Init::RUN_BEST && s.evolution().init().run().empty())
    out.push_back(
        {"evolution.init.run", "a run name or number when init.type is RUN_BEST", "\"\""});
  CollectAlgorithmViolations(s, out);
  // Randomization ranges: every Interval that is set must have min <= max.
  if (s.has_randomization()) {
    const pb::Message& r = s.randomization();
    const pb::Descriptor* d = r.GetDescriptor();
    for (int i = 0; i < d->field_count(); ++i) {
      const pb::FieldDescriptor* f = d->field(i);
      if (f->is_repeated() || f->message_type() != Interval::descriptor()) continue;
      if (!r.GetReflection()->HasField(r, f)) continue;
      const auto& range = static_cast<const Interval&>(r.GetReflection()->GetMessage(r, f));
      if (!(range.min() <= range.max()))
        out.push_back(
            {"randomization." + f->name() + ".min",
             "at most randomization." + f->name() + ".max (" + FormatNumber(range.max()) + ")",
             FormatNumber(range.min())});
    }
    if (s.randomization().has_sine_start_phase()) {
      const Interval& phase = s.randomization().sine_start_phase();
      if (!(phase.min() >= -1 && phase.max() <= 1))
        out.push_back({"randomization.sine_start_phase", "a range within [-1, 1] cycles",
                       "[" + FormatNumber(phase.min()) + ", " + FormatNumber(phase.max()) + "]"});
    }
    if (s.randomization().has_gyro_noise_rad_s() &&
        !(s.randomization().gyro_noise_rad_s().min() >= 0))
      out.push_back({"randomization.gyro_noise_rad_s.min", "a standard deviation >= 0",
                     FormatNumber(s.randomization().gyro_noise_rad_s().min())});
    for (double step : s.randomization().step_seconds())
      if (!(step >= 0.005 && step <= 0.02))
        out.push_back(
            {"randomization.step_seconds", "steps in [0.005, 0.02] (§3.4.5)", FormatNumber(step)});
  }
  if (s.evaluation().aggregate() == Evaluation::AGGREGATE_UNSPECIFIED)
    out.push_back({"evaluation.aggregate", "MEAN, MIN or QUANTILE", "AGGREGATE_UNSPECIFIED"});
  if (s.servo().model() == ServoModel::MODEL_UNSPECIFIED)
    out.push_back({"servo.model", "IDEAL or AX12", "MODEL_UNSPECIFIED"});
  if (s.controller().neural().coupling() == NeuralParams::COUPLING_UNSPECIFIED)
    out.push_back(
        {"controller.neural.coupling", "NONE, HARMONIC or FOOT_CONTACT", "COUPLING_UNSPECIFIED"});
}

Status Validate(const Setup& setup, const std::string& origin, const Locations* where,
                const std::vector<std::string>& override_paths) {
  std::vector<Violation> violations;
  CollectRangeViolations(setup, "", violations);
  CollectRuleViolations(setup, violations);
  if (violations.empty()) return Status::Ok();
  const Violation& v = violations.front();
  // Point at the place the offending value came from: a --set wins over the file.
  std::string place = origin;
  bool from_override = false;
  for (const auto& p : override_paths)
    if (p == v.path) from_override = true;
  if (from_override) {
    place = "--set " + v.path;
  } else if (where != nullptr) {
    std::string lc = LocateInTree(&where->tree, Setup::descriptor(), v.path);
    if (!lc.empty()) place = where->origin + ":" + lc;
  }
  std::string message = place + ": " + v.path + ": expected " + v.expected + ", got " + v.got;
  if (violations.size() > 1)
    message += " (and " + std::to_string(violations.size() - 1) + " more problem" +
               (violations.size() > 2 ? "s" : "") + ")";
  return MakeError(message);
}

// ---- overrides ---------------------------------------------------------------------------

template <typename T>
bool ParseInteger(const std::string& text, T& out) {
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size();
}

bool ParseDouble(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

// A repeated scalar field from a list in the setup file's own syntax, replacing what the file
// held: --set 'controller.sine.steer=["hip_yaw", "knee"]', --set randomization.step_seconds=[0.01];
// [] clears it, and one bare value is a list of one.
Status SetRepeated(pb::Message& m, const pb::FieldDescriptor* f, const std::string& value,
                   const std::string& assignment) {
  std::string list = value;
  list.erase(0, list.find_first_not_of(" \t"));
  if (list.empty() || list.front() != '[') list = "[" + list + "]";
  std::unique_ptr<pb::Message> parsed(m.New());
  // The parser's words without its position, which counts from a field name the user never typed.
  struct FirstError : pb::io::ErrorCollector {
    void AddError(int, pb::io::ColumnNumber, const std::string& message) override {
      if (first.empty()) first = message;
    }
    void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
    std::string first;
  } errors;
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(f->name() + ": " + list, parsed.get())) {
    const char* example = f->cpp_type() == pb::FieldDescriptor::CPPTYPE_STRING ? "[\"a\", \"b\"]"
                          : f->cpp_type() == pb::FieldDescriptor::CPPTYPE_ENUM ? "[NAME, NAME]"
                                                                               : "[1, 2]";
    return MakeError("--set " + assignment + ": expected a list such as " + example + " for " +
                     f->full_name().substr(f->full_name().find('.') + 1) + ", got \"" + value +
                     "\" (" + errors.first + ")");
  }
  m.GetReflection()->SwapFields(&m, parsed.get(), {f});
  return Status::Ok();
}

Status SetScalar(pb::Message& m, const pb::FieldDescriptor* f, const std::string& value,
                 const std::string& assignment) {
  const pb::Reflection* r = m.GetReflection();
  auto bad = [&](const std::string& expected) {
    return Status(MakeError("--set " + assignment + ": expected " + expected + " for " +
                            f->full_name().substr(f->full_name().find('.') + 1) + ", got \"" +
                            value + "\""));
  };
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
      double v;
      if (!ParseDouble(value, v)) return bad("a number");
      r->SetDouble(&m, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_FLOAT: {
      double v;
      if (!ParseDouble(value, v)) return bad("a number");
      r->SetFloat(&m, f, static_cast<float>(v));
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_INT32: {
      int32_t v;
      if (!ParseInteger(value, v)) return bad("an integer");
      r->SetInt32(&m, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_INT64: {
      int64_t v;
      if (!ParseInteger(value, v)) return bad("an integer");
      r->SetInt64(&m, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_UINT32: {
      uint32_t v;
      if (!ParseInteger(value, v)) return bad("a non-negative integer");
      r->SetUInt32(&m, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_UINT64: {
      uint64_t v;
      if (!ParseInteger(value, v)) return bad("a non-negative integer");
      r->SetUInt64(&m, f, v);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_BOOL: {
      if (value == "true" || value == "1") {
        r->SetBool(&m, f, true);
      } else if (value == "false" || value == "0") {
        r->SetBool(&m, f, false);
      } else {
        return bad("true or false");
      }
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_ENUM: {
      const pb::EnumValueDescriptor* e = f->enum_type()->FindValueByName(value);
      if (e == nullptr || e->number() == 0) {
        std::string names;
        for (int i = 1; i < f->enum_type()->value_count(); ++i) {
          if (i > 1) names += ", ";
          names += f->enum_type()->value(i)->name();
        }
        return bad("one of " + names);
      }
      r->SetEnum(&m, f, e);
      return Status::Ok();
    }
    case pb::FieldDescriptor::CPPTYPE_STRING: r->SetString(&m, f, value); return Status::Ok();
    case pb::FieldDescriptor::CPPTYPE_MESSAGE: break;
  }
  return bad("a scalar field");
}

std::vector<std::string> OverridePaths(const std::vector<std::string>& overrides) {
  std::vector<std::string> paths;
  for (const auto& o : overrides) paths.push_back(o.substr(0, o.find('=')));
  return paths;
}

// ---- printing ----------------------------------------------------------------------------

void PrintScalar(const pb::Message& m, const pb::FieldDescriptor* f, int index, std::string& out) {
  const pb::Reflection* r = m.GetReflection();
  bool rep = index >= 0;
  switch (f->cpp_type()) {
    case pb::FieldDescriptor::CPPTYPE_DOUBLE:
      out += FormatNumber(rep ? r->GetRepeatedDouble(m, f, index) : r->GetDouble(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_FLOAT:
      out += FormatNumber(rep ? r->GetRepeatedFloat(m, f, index) : r->GetFloat(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_INT32:
      out += std::to_string(rep ? r->GetRepeatedInt32(m, f, index) : r->GetInt32(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_INT64:
      out += std::to_string(rep ? r->GetRepeatedInt64(m, f, index) : r->GetInt64(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_UINT32:
      out += std::to_string(rep ? r->GetRepeatedUInt32(m, f, index) : r->GetUInt32(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_UINT64:
      out += std::to_string(rep ? r->GetRepeatedUInt64(m, f, index) : r->GetUInt64(m, f));
      break;
    case pb::FieldDescriptor::CPPTYPE_BOOL:
      out += (rep ? r->GetRepeatedBool(m, f, index) : r->GetBool(m, f)) ? "true" : "false";
      break;
    case pb::FieldDescriptor::CPPTYPE_ENUM:
      out += (rep ? r->GetRepeatedEnum(m, f, index) : r->GetEnum(m, f))->name();
      break;
    case pb::FieldDescriptor::CPPTYPE_STRING: {
      std::string s = rep ? r->GetRepeatedString(m, f, index) : r->GetString(m, f);
      out += '"';
      for (char c : s) {
        switch (c) {
          case '"': out += "\\\""; break;
          case '\\': out += "\\\\"; break;
          case '\n': out += "\\n"; break;
          case '\t': out += "\\t"; break;
          default: out += c;
        }
      }
      out += '"';
      break;
    }
    case pb::FieldDescriptor::CPPTYPE_MESSAGE: break;
  }
}

// Text format with every field written, defaults included, in declaration order; map entries
// sorted by key so the text (and so the setup hash) is canonical.
// `skip`: fields left out (EvolutionInForceText); a descriptor names one field of one message.
void PrintMessage(const pb::Message& m, int depth, std::string& out,
                  std::span<const pb::FieldDescriptor* const> skip = {}) {
  const pb::Descriptor* d = m.GetDescriptor();
  const pb::Reflection* r = m.GetReflection();
  std::string indent(static_cast<size_t>(depth) * 2, ' ');
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    if (std::find(skip.begin(), skip.end(), f) != skip.end()) continue;
    if (f->is_map()) {
      std::vector<std::pair<std::string, std::string>> entries;
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        const pb::Message& e = r->GetRepeatedMessage(m, f, k);
        std::string key, value;
        PrintScalar(e, e.GetDescriptor()->field(0), -1, key);
        PrintScalar(e, e.GetDescriptor()->field(1), -1, value);
        entries.emplace_back(key, value);
      }
      std::sort(entries.begin(), entries.end());
      for (const auto& [key, value] : entries)
        out += indent + f->name() + " { key: " + key + " value: " + value + " }\n";
      continue;
    }
    if (f->is_repeated()) {
      for (int k = 0; k < r->FieldSize(m, f); ++k) {
        if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
          out += indent + f->name() + " {\n";
          PrintMessage(r->GetRepeatedMessage(m, f, k), depth + 1, out, skip);
          out += indent + "}\n";
        } else {
          out += indent + f->name() + ": ";
          PrintScalar(m, f, k, out);
          out += "\n";
        }
      }
      continue;
    }
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      // Randomization ranges mean something by being present (absent = the fixed value), so
      // an unset one must stay unset through the text a master sends its workers.
      const pb::Descriptor* t = f->message_type();
      if ((t == Randomization::descriptor() || t == Interval::descriptor()) && !r->HasField(m, f))
        continue;
      out += indent + f->name() + " {\n";
      PrintMessage(r->GetMessage(m, f), depth + 1, out, skip);
      out += indent + "}\n";
    } else {
      out += indent + f->name() + ": ";
      PrintScalar(m, f, -1, out);
      out += "\n";
    }
  }
}

// FNV-1a 64 (Fowler/Noll/Vo). SetupHash runs it twice, from the standard offset basis and from
// its halves swapped, for 128 bits.
constexpr uint64_t kFnv1a64OffsetBasis = 0xcbf29ce484222325ULL;
constexpr uint64_t kSecondOffsetBasis = 0x84222325cbf29ce4ULL;
constexpr uint64_t kFnv1a64Prime = 0x100000001b3ULL;

uint64_t Fnv1a64(const std::string& text, uint64_t basis) {
  uint64_t h = basis;
  for (unsigned char c : text) {
    h ^= c;
    h *= kFnv1a64Prime;
  }
  return h;
}

// A relative path in the setup means "next to the setup file" when such a file exists; it is
// made absolute then. Otherwise it stays as written (robot.model then names a shipped model).
void ResolveRelative(std::string* path, const fs::path& setup_dir) {
  if (path->empty() || fs::path(*path).is_absolute()) return;
  std::error_code ec;
  fs::path candidate = setup_dir / *path;
  if (fs::exists(candidate, ec)) *path = fs::absolute(candidate, ec).lexically_normal().string();
}

}  // namespace

std::string EvolutionInForceText(const Evolution& evolution) {
  std::vector<const pb::FieldDescriptor*> skip;
  if (evolution.algorithm() == Evolution::CMA_ES) {
    for (const char* name : kGaOnlyFields)
      skip.push_back(Evolution::descriptor()->FindFieldByName(name));
    skip.push_back(Init::descriptor()->FindFieldByName("sigma"));
  } else {
    skip.push_back(Evolution::descriptor()->FindFieldByName("cma_es"));
  }
  std::string out = "evolution {\n";
  PrintMessage(evolution, 1, out, skip);
  return out + "}\n";
}

const Setup& DefaultSetup() {
  static const Setup* defaults = [] {
    auto* s = new Setup();
    if (!pb::TextFormat::ParseFromString(internal::kDefaultSetupText, s)) {
      // The defaults are compiled in; a parse failure is a build defect, not user input.
      std::fprintf(stderr, "internal error: common/default_setup.pbtxt does not parse\n");
      std::abort();
    }
    return s;
  }();
  return *defaults;
}

Status ApplyOverride(Setup& setup, const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    return MakeError("--set " + assignment + ": expected field.path=value");
  std::string path = assignment.substr(0, eq);
  std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) parts.push_back(part);
  pb::Message* m = &setup;
  std::string walked;
  for (size_t i = 0; i < parts.size(); ++i) {
    const pb::Descriptor* d = m->GetDescriptor();
    const pb::FieldDescriptor* f = d->FindFieldByName(parts[i]);
    std::string here = walked.empty() ? parts[i] : walked + "." + parts[i];
    if (f == nullptr)
      return MakeError("--set " + assignment + ": " + here +
                       ": unknown field; expected one of: " + FieldList(d));
    bool last = i + 1 == parts.size();
    if (f->is_map()) {
      // controller.pose.angles_rad.r_knee=0.3
      if (i + 2 != parts.size())
        return MakeError("--set " + assignment + ": " + here + " is a map; expected " + here +
                         ".KEY=value");
      const pb::Reflection* r = m->GetReflection();
      const std::string& key = parts[i + 1];
      pb::Message* entry = nullptr;
      for (int k = 0; k < r->FieldSize(*m, f); ++k) {
        pb::Message* e = r->MutableRepeatedMessage(m, f, k);
        if (e->GetReflection()->GetString(*e, e->GetDescriptor()->field(0)) == key) entry = e;
      }
      if (entry == nullptr) {
        entry = r->AddMessage(m, f);
        entry->GetReflection()->SetString(entry, entry->GetDescriptor()->field(0), key);
      }
      return SetScalar(*entry, entry->GetDescriptor()->field(1), value, assignment);
    }
    if (f->is_repeated()) {
      if (last && f->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE)
        return SetRepeated(*m, f, value, assignment);
      return MakeError(
          "--set " + assignment + ": " + here +
          " is a repeated field of messages and cannot be set with --set; edit the file");
    }
    if (f->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE) {
      if (last)
        return MakeError("--set " + assignment + ": " + here +
                         " is a message; expected a scalar field below it, one of: " +
                         FieldList(f->message_type()));
      m = m->GetReflection()->MutableMessage(m, f);
      walked = here;
      continue;
    }
    if (!last)
      return MakeError("--set " + assignment + ": " + here + " is not a message, so " + path +
                       " does not exist");
    return SetScalar(*m, f, value, assignment);
  }
  return MakeError("--set " + assignment + ": empty field path");
}

namespace {
// A range that only one controller reads. Checked on the setup as it will run, once a suite's
// ranges are in: a suite file is read for its ranges alone and names no controller.
Status ValidateRangesFitController(const Setup& setup, const std::string& origin) {
  if (setup.randomization().has_sine_start_phase() && setup.controller().type() != "sine") {
    return MakeError(origin +
                     ": randomization.sine_start_phase: expected controller.type "
                     "\"sine\" (it shifts the sine controller's pattern), got controller.type \"" +
                     setup.controller().type() + "\"");
  }
  return Status::Ok();
}
}  // namespace

Status ValidateSetup(const Setup& setup, const std::string& origin) {
  if (Status s = Validate(setup, origin, nullptr, {}); !s) return s;
  return ValidateRangesFitController(setup, origin);
}

std::vector<std::string> SetupAdvisories(const Setup& setup) {
  std::vector<std::string> advice;
  const Evolution& e = setup.evolution();
  // The README's benchmark (a1-sine-n2 from a standing start, 3 seeds, 3,000 evaluations):
  // sigma0 0.01 walks 1.72 m, 0.05 walks 0.28 m and the default 0.3 walks 0.25 m. A step of a
  // twentieth of a sine gene's range throws the robot over in nearly every sample, so the
  // search sees no gradient. Keyed on the value, not on whether the field was set: the
  // compiled-in default is the textbook one and right for the analytic tasks.
  constexpr double kWidestSineSigma0Measured = 0.05;
  if (e.algorithm() == Evolution::CMA_ES && setup.controller().type() == "sine" &&
      e.cma_es().sigma0() >= kWidestSineSigma0Measured) {
    advice.push_back("evolution.cma_es.sigma0 " + FormatNumber(e.cma_es().sigma0()) +
                     " on the sine controller: measured to stay below 0.3 m where 0.01 walks "
                     "1.72 m (a1-sine-n2, 3,000 evaluations, README benchmark); every shipped "
                     "sine setup uses 0.004 to 0.01");
  }
  // A thesis setup switched to CMA-ES (--set evolution.algorithm=CMA_ES) keeps the thesis's
  // generation limit, sized for the GA: a1-sine-n2's 55,066 generations of lambda 15 are about
  // 826,000 evaluations, some 33 hours on a 2-core machine, and nothing else would say so.
  constexpr uint32_t kGenerationsWorthAWord = 1000;
  if (e.algorithm() == Evolution::CMA_ES && e.cma_es().max_evaluations() == 0 &&
      !e.has_target_fitness() && e.max_generations() >= kGenerationsWorthAWord) {
    advice.push_back(
        "evolution.cma_es.max_evaluations is not set, so this CMA-ES run stops only "
        "at evolution.max_generations " +
        std::to_string(e.max_generations()) +
        " (lambda samples each: about 826,000 evaluations for a1-sine-n2's 51 "
        "genes) or when its own stop rules end it; set "
        "evolution.cma_es.max_evaluations for a budget");
  }
  return advice;
}

Result<Setup> ParseSetupText(const std::string& text, const std::string& origin) {
  Setup setup = DefaultSetup();
  CollectingErrors errors(origin);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&errors);
  Locations where;
  where.origin = origin;
  parser.WriteLocationsTo(&where.tree);
  if (!parser.MergeFromString(text, &setup)) {
    if (!errors.first().empty()) return MakeError(errors.first());
    return MakeError(origin + ": not a valid setup (protobuf text format)");
  }
  Status valid = Validate(setup, origin, &where, {});
  if (!valid) return valid.error();
  return setup;
}

namespace {
Result<Setup> LoadSetupFile(const SetupSource& source, bool read_suite);
}  // namespace

Result<Setup> LoadSetup(const SetupSource& source) { return LoadSetupFile(source, true); }

namespace {

// read_suite false: a suite file itself, whose own randomization_suite would be a chain (or a
// loop back to itself) and is refused below instead of followed.
Result<Setup> LoadSetupFile(const SetupSource& source, bool read_suite) {
  Setup setup = DefaultSetup();
  Locations where;
  fs::path setup_dir = fs::current_path();
  if (!source.path.empty()) {
    auto text = ReadFile(source.path);
    if (!text) return text.error();
    CollectingErrors errors(source.path);
    pb::TextFormat::Parser parser;
    parser.RecordErrorsTo(&errors);
    where.origin = source.path;
    parser.WriteLocationsTo(&where.tree);
    if (!parser.MergeFromString(*text, &setup)) {
      if (!errors.first().empty()) return MakeError(errors.first());
      return MakeError(source.path + ": not a valid setup (protobuf text format)");
    }
    setup_dir = fs::absolute(fs::path(source.path)).parent_path();
    if (setup.name().empty()) setup.set_name(fs::path(source.path).stem().string());
  }
  for (const auto& o : source.overrides) {
    Status s = ApplyOverride(setup, o);
    if (!s) return s.error();
  }
  Status valid = Validate(setup, source.path.empty() ? "(defaults)" : source.path,
                          source.path.empty() ? nullptr : &where, OverridePaths(source.overrides));
  if (!valid) return valid.error();
  ResolveRelative(setup.mutable_robot()->mutable_model(), setup_dir);
  ResolveRelative(setup.mutable_controller()->mutable_keyframe()->mutable_file(), setup_dir);
  ResolveRelative(setup.mutable_evolution()->mutable_init()->mutable_genome_file(), setup_dir);
  if (!setup.randomization_suite().empty() && !read_suite) {
    return MakeError((source.path.empty() ? std::string("(defaults)") : source.path) +
                     ": randomization_suite in a suite file: expected the ranges themselves (a "
                     "suite names no further suite)");
  }
  // Where a randomization range came from, for the checks that need the whole setup.
  std::string ranges_from = source.path.empty() ? "(defaults)" : source.path;
  if (!setup.randomization_suite().empty()) {
    const std::string origin = source.path.empty() ? "--set randomization_suite" : source.path;
    if (setup.randomization().ByteSizeLong() > 0) {
      return MakeError(origin + ": randomization_suite \"" + setup.randomization_suite() +
                       "\" and a randomization section: expected one of them (which ranges "
                       "hold would be a guess)");
    }
    std::string suite_path = setup.randomization_suite();
    ResolveRelative(&suite_path, setup_dir);
    std::error_code ec;
    if (!fs::exists(suite_path, ec)) {
      return MakeError(origin + ": randomization_suite: no file \"" + suite_path +
                       "\" (a relative path is read next to the setup file)");
    }
    auto suite = LoadSetupFile({suite_path, {}}, false);
    if (!suite) return MakeError(origin + ": randomization_suite: " + suite.error().message);
    if (suite->randomization().ByteSizeLong() == 0) {
      return MakeError(origin + ": randomization_suite: " + suite_path +
                       ": expected a randomization section of its own");
    }
    *setup.mutable_randomization() = suite->randomization();
    setup.clear_randomization_suite();
    ranges_from = origin + ", ranges from randomization_suite " + suite_path;
  }
  if (read_suite) {
    if (Status fits = ValidateRangesFitController(setup, ranges_from); !fits) return fits.error();
  }
  return setup;
}

}  // namespace

std::string SetupToText(const Setup& setup) {
  std::string out;
  // The loader clears randomization_suite once it has copied the ranges in; an empty one is
  // left out, so every setup keeps the text and hash it had before the field existed.
  std::vector<const pb::FieldDescriptor*> skip;
  if (setup.randomization_suite().empty())
    skip.push_back(Setup::descriptor()->FindFieldByName("randomization_suite"));
  PrintMessage(setup, 0, out, skip);
  return out;
}

std::string SetupHash(const Setup& setup) {
  std::string text = SetupToText(setup);
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%016" PRIx64 "%016" PRIx64, Fnv1a64(text, kFnv1a64OffsetBasis),
                Fnv1a64(text, kSecondOffsetBasis));
  return buf;
}

std::string ModelsDirectory() {
  if (const char* env = std::getenv("SIMLOID_MODELS_DIR"); env != nullptr && *env) return env;
  // Installed (cmake --install, the .deb, the container image): BINDIR/../share/simloid-evo/
  // models beside the executable, wherever the tree was put.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share/simloid-evo/models";
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  // Not installed: a binary of the build tree uses the source tree's models.
  return SIMLOID_MODELS_DIR;
}

std::string ResolveModelPath(const std::string& model) {
  if (model.empty() || fs::path(model).is_absolute()) return model;
  std::error_code ec;
  if (fs::exists(model, ec)) return model;
  return (fs::path(ModelsDirectory()) / model).string();
}

}  // namespace simloid
