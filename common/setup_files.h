#pragma once
// The files a setup refers to (robot.model, controller.keyframe.file,
// evolution.init.genome_file) travel with it by content. When a run is added the master reads
// each file once, stores it by its SHA-256 and rewrites the field to "sha256:HEX", so the
// setup text (and SetupHash) covers the files' contents and a run never depends on what a
// worker finds on its own disk. Processes keep the contents they were given in one cache by
// hash; readers of a file field go through ReadSetupFile.
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/status.h"
#include "proto/setup.pb.h"

namespace simloid {

// Largest file a setup may refer to (the Bioloid URDF is 30 KiB); larger ones are refused
// when the run is added. Three such files and the setup text fit one SetupReply under
// wire::kMaxMessageBytes (4 MiB).
inline constexpr size_t kMaxSetupFileBytes = size_t{1} << 20;

// "sha256:" + 64 lowercase hex digits.
bool IsFileRef(std::string_view value);
std::string FileRef(std::string_view sha256_hex);
std::string Sha256Hex(std::string_view bytes);

// A setup's file fields that are set, by field path ("robot.model").
struct SetupFileField {
  std::string field;
  std::string* value;
};
std::vector<SetupFileField> SetupFileFields(Setup& setup);
std::vector<std::string> SetupFileRefs(const Setup& setup);  // the hashes of fields by hash

// Reads every file the setup names (robot.model through ResolveModelPath), refuses files over
// kMaxSetupFileBytes, and rewrites each field to FileRef(hash). Returns contents by hash.
// Errors read "robot.model: PATH: why".
Result<std::map<std::string, std::string>> BundleSetupFiles(Setup& setup);

// The process's cache of file contents by hash. Put refuses content that does not hash to
// `sha256_hex` (a damaged copy is never used) or is over the limit.
Status PutSetupFile(const std::string& sha256_hex, std::string content);
bool HasSetupFile(const std::string& sha256_hex);

// The content a file field names: a FileRef from the cache, a path from disk (setups loaded
// from a local file by evo-worker eval and friends). `field` names errors.
Result<std::string> ReadSetupFile(const std::string& value, const std::string& field);

// The way back out of the database, for programs that run a stored setup elsewhere (evo-ctl
// export-setup, the web view's replays): writes each file the setup names by hash to
// DIR/files/HEX (content from `content_of`, refused unless it hashes to its name) and points the
// field at "files/HEX", relative, so the setup written as DIR/NAME.pbtxt runs with evo-worker
// eval anywhere. Fields naming paths stay as they are. Returns how many files it wrote.
using SetupFileSource = std::function<Result<std::string>(const std::string& sha256_hex)>;
Result<int> WriteSetupFilesInto(Setup& setup, const std::string& dir,
                                const SetupFileSource& content_of);

}  // namespace simloid
