#pragma once
// Loading a Setup: built-in defaults, then the file (protobuf text format), then --set
// overrides, then the range checks declared in proto/setup.proto. Every failure names the file,
// line and column where there is one, the field path and what was expected.
#include <string>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid {

// The defaults every setup starts from (common/default_setup.pbtxt, compiled in).
const Setup& DefaultSetup();

struct SetupSource {
  // Path of the setup file; empty = defaults only.
  std::string path;
  // "field.path=value" overrides, applied in order after the file.
  std::vector<std::string> overrides;
};

// Loads, merges and validates. Relative file paths inside the setup (robot.model,
// controller.keyframe.file, evolution.init.genome_file) are resolved against the setup file's
// folder when a file exists there, otherwise robot.model against the installed models folder.
Result<Setup> LoadSetup(const SetupSource& source);

// Parses setup text (as stored in the database or sent over the network) without resolving
// paths; `origin` names the text in errors. Validates ranges.
Result<Setup> ParseSetupText(const std::string& text, const std::string& origin);

// Applies one "field.path=value" override; a repeated scalar field takes a list in the setup
// file's syntax ('controller.sine.steer=["hip_yaw", "knee"]') that replaces its values. Fails on
// unknown fields, messages, repeated fields of messages or values of the wrong type, naming the
// override.
Status ApplyOverride(Setup& setup, const std::string& assignment);

// Range checks from the (range) options and the cross-field rules (selection <= population,
// min frequency < max frequency...). `origin` prefixes the messages.
Status ValidateSetup(const Setup& setup, const std::string& origin);

// Settings that load and run but were measured to evolve badly, one line each naming the field
// and the measurement, for the master to print as a warning when it adds the run: a long run
// on them costs hours before its numbers show the mistake. Empty when nothing is known against
// the setup.
std::vector<std::string> SetupAdvisories(const Setup& setup);

// Fully resolved setup in text format, every field written (also the defaults).
std::string SetupToText(const Setup& setup);

// The evolution block as text without the fields its algorithm does not read (the GA's breeding
// fields and init.sigma on a CMA-ES run, the cma_es block on a GA run), for pages that show a
// run's parameters: the resolved setup holds every field's default, which would list a
// population of 50 on a CMA-ES run.
std::string EvolutionInForceText(const Evolution& evolution);

// Stable 128-bit hash of the canonical text (32 hex digits: two FNV-1a 64 hashes with different
// offset bases), identifying a setup across processes. Not cryptographic: it tells setups apart,
// it does not authenticate them.
std::string SetupHash(const Setup& setup);

// Folder with the robot models: $SIMLOID_MODELS_DIR if set; else share/simloid-evo/models
// beside the executable's bin/ folder (an installed copy); else the source tree's worker/models
// (a binary in the build tree).
std::string ModelsDirectory();

// Where to load robot.model from: absolute paths and paths that exist from the working folder
// as written, any other relative path inside ModelsDirectory(). Setups keep shipped model
// names relative so the same setup text works on every machine of a cluster.
std::string ResolveModelPath(const std::string& model);

}  // namespace simloid
