#include "common/setup_files.h"

#include <unistd.h>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include <openssl/evp.h>

#include "common/setup_loader.h"

namespace simloid {
namespace {

constexpr std::string_view kPrefix = "sha256:";

std::mutex& CacheMutex() {
  static std::mutex m;
  return m;
}

std::map<std::string, std::string>& Cache() {
  static auto* cache = new std::map<std::string, std::string>();
  return *cache;
}

Result<std::string> ReadFromDisk(const std::string& path, const std::string& field) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return MakeError(field + ": " + path + ": cannot read (" + std::strerror(errno) + ")");
  }
  const auto size = static_cast<size_t>(in.tellg());
  if (size > kMaxSetupFileBytes) {
    return MakeError(field + ": " + path + ": " + std::to_string(size) + " bytes, more than the " +
                     std::to_string(kMaxSetupFileBytes) + " a setup file may have");
  }
  std::string content(size, '\0');
  in.seekg(0);
  if (!in.read(content.data(), static_cast<std::streamsize>(size))) {
    return MakeError(field + ": " + path + ": read failed");
  }
  return content;
}

}  // namespace

bool IsFileRef(std::string_view value) {
  if (!value.starts_with(kPrefix) || value.size() != kPrefix.size() + 64) return false;
  for (char c : value.substr(kPrefix.size()))
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

std::string FileRef(std::string_view sha256_hex) {
  return std::string(kPrefix) + std::string(sha256_hex);
}

std::string Sha256Hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &n, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < n; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

std::vector<SetupFileField> SetupFileFields(Setup& setup) {
  std::vector<SetupFileField> all = {
      {"robot.model", setup.mutable_robot()->mutable_model()},
      {"controller.keyframe.file", setup.mutable_controller()->mutable_keyframe()->mutable_file()},
      {"evolution.init.genome_file",
       setup.mutable_evolution()->mutable_init()->mutable_genome_file()},
  };
  std::vector<SetupFileField> set;
  for (auto& f : all)
    if (!f.value->empty()) set.push_back(f);
  return set;
}

std::vector<std::string> SetupFileRefs(const Setup& setup) {
  Setup copy = setup;
  std::vector<std::string> hashes;
  for (const auto& f : SetupFileFields(copy))
    if (IsFileRef(*f.value)) hashes.push_back(f.value->substr(kPrefix.size()));
  return hashes;
}

Result<std::map<std::string, std::string>> BundleSetupFiles(Setup& setup) {
  std::map<std::string, std::string> files;
  for (auto& f : SetupFileFields(setup)) {
    if (IsFileRef(*f.value)) {
      // Already by content (a setup exported from a run): its file must be at hand.
      auto content = ReadSetupFile(*f.value, f.field);
      if (!content) return content.error();
      files[f.value->substr(kPrefix.size())] = std::move(*content);
      continue;
    }
    const std::string path = f.field == "robot.model" ? ResolveModelPath(*f.value) : *f.value;
    auto content = ReadFromDisk(path, f.field);
    if (!content) return content.error();
    const std::string hash = Sha256Hex(*content);
    files[hash] = std::move(*content);
    *f.value = FileRef(hash);
  }
  return files;
}

Status PutSetupFile(const std::string& sha256_hex, std::string content) {
  if (content.size() > kMaxSetupFileBytes) {
    return MakeError("file sha256:" + sha256_hex + ": " + std::to_string(content.size()) +
                     " bytes, more than the " + std::to_string(kMaxSetupFileBytes) + " allowed");
  }
  const std::string actual = Sha256Hex(content);
  if (actual != sha256_hex) {
    return MakeError("file sha256:" + sha256_hex + ": content hashes to " + actual +
                     " (damaged copy, not used)");
  }
  std::lock_guard lock(CacheMutex());
  Cache().emplace(sha256_hex, std::move(content));
  return Status::Ok();
}

bool HasSetupFile(const std::string& sha256_hex) {
  std::lock_guard lock(CacheMutex());
  return Cache().count(sha256_hex) > 0;
}

Result<std::string> ReadSetupFile(const std::string& value, const std::string& field) {
  if (IsFileRef(value)) {
    std::lock_guard lock(CacheMutex());
    auto it = Cache().find(value.substr(kPrefix.size()));
    if (it == Cache().end()) {
      return MakeError(field + ": " + value + ": not among the files sent with the setup");
    }
    return it->second;
  }
  return ReadFromDisk(field == "robot.model" ? ResolveModelPath(value) : value, field);
}

Result<int> WriteSetupFilesInto(Setup& setup, const std::string& dir,
                                const SetupFileSource& content_of) {
  namespace fs = std::filesystem;
  const fs::path files = fs::path(dir) / "files";
  int written = 0;
  for (auto& f : SetupFileFields(setup)) {
    if (!IsFileRef(*f.value)) continue;
    const std::string hash = f.value->substr(kPrefix.size());
    auto content = content_of(hash);
    if (!content.ok()) return MakeError(f.field + ": " + content.error().message);
    if (Sha256Hex(*content) != hash) {
      return MakeError(f.field + ": file sha256:" + hash + " is damaged (its content hashes to " +
                       Sha256Hex(*content) + ")");
    }
    std::error_code ec;
    fs::create_directories(files, ec);
    if (ec) return MakeError(files.string() + ": cannot create: " + ec.message());
    // Named by content: a file already there is this one. Written under a temporary name and
    // renamed, so a concurrent reader never sees half a file.
    const fs::path target = files / hash;
    if (!fs::exists(target)) {
      const fs::path tmp = files / (hash + ".tmp" + std::to_string(getpid()));
      {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << *content;
        if (!out.flush()) return MakeError(tmp.string() + ": cannot write");
      }
      fs::rename(tmp, target, ec);
      if (ec) return MakeError(target.string() + ": cannot write: " + ec.message());
    }
    *f.value = (fs::path("files") / hash).string();
    ++written;
  }
  return written;
}

}  // namespace simloid
