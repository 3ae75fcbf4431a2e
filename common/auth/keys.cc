#include "common/auth/keys.h"

#include <sys/stat.h>

#include <ctime>
#include <fstream>
#include <sstream>

#include <zmq.h>

namespace simloid::auth {
namespace {

namespace fs = std::filesystem;

bool ValidZ85Key(const std::string& z85) {
  if (z85.size() != kZ85KeyLength) return false;
  uint8_t bytes[32];
  return zmq_z85_decode(bytes, z85.c_str()) != nullptr;
}

// `name = "value"` inside the certificate's curve section.
std::optional<std::string> Field(const std::string& text, const std::string& name) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos || line.compare(start, name.size(), name) != 0) continue;
    const size_t eq = line.find('=', start + name.size());
    if (eq == std::string::npos) continue;
    if (line.find_first_not_of(" \t", start + name.size()) != eq) continue;
    const size_t open = line.find('"', eq);
    const size_t close = open == std::string::npos ? open : line.find('"', open + 1);
    if (close == std::string::npos) return std::string();
    return line.substr(open + 1, close - open - 1);
  }
  return std::nullopt;
}

std::string Certificate(const KeyPair& pair, bool with_secret) {
  std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S", std::gmtime(&now));
  std::string text =
      "#   ****  Generated on " + std::string(when) + " UTC by evo-ctl keygen  ****\n";
  text += with_secret ? "#   ZeroMQ CURVE **Secret** Certificate\n"
                        "#   DO NOT PROVIDE THIS FILE TO OTHER USERS nor change its permissions.\n"
                      : "#   ZeroMQ CURVE Public Certificate\n"
                        "#   Exchange securely, or use a secure mechanism to verify the contents\n"
                        "#   of this file after exchange. Store public certificates in your home\n"
                        "#   directory, in the .curve subdirectory.\n";
  text += "\nmetadata\ncurve\n    public-key = \"" + pair.public_z85 + "\"\n";
  if (with_secret) text += "    secret-key = \"" + pair.secret_z85 + "\"\n";
  return text;
}

Status WriteNew(const fs::path& path, const std::string& text, mode_t mode) {
  std::error_code ec;
  if (fs::exists(path, ec)) return MakeError(path.string() + ": exists; not overwriting a key");
  // Created with its final mode, so a secret is never readable by others, not even briefly.
  const mode_t old_mask = umask(0077 & ~mode & 0777);
  std::ofstream out(path, std::ios::trunc);
  umask(old_mask);
  out << text;
  out.close();
  if (!out) return MakeError(path.string() + ": cannot write");
  fs::permissions(path, static_cast<fs::perms>(mode), ec);
  return Status::Ok();
}

}  // namespace

const char* RoleName(Role role) { return role == Role::kOperator ? "operator" : "worker"; }

Result<KeyPair> GenerateKeyPair() {
  char pub[kZ85KeyLength + 1], sec[kZ85KeyLength + 1];
  if (zmq_curve_keypair(pub, sec) != 0)
    return MakeError(std::string("cannot make a CURVE key pair: ") + zmq_strerror(zmq_errno()) +
                     " (libzmq built without libsodium?)");
  return KeyPair{pub, sec};
}

Result<KeyPair> ReadKeyFile(const fs::path& path, bool need_secret) {
  std::ifstream in(path);
  if (!in) return MakeError(path.string() + ": cannot read the key file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  KeyPair pair;
  const auto pub = Field(text, "public-key");
  if (!pub || !ValidZ85Key(*pub))
    return MakeError(path.string() + ": public-key: expected 40 Z85 characters in quotes");
  pair.public_z85 = *pub;
  const auto sec = Field(text, "secret-key");
  if (sec) {
    if (!ValidZ85Key(*sec))
      return MakeError(path.string() + ": secret-key: expected 40 Z85 characters in quotes");
    char derived[kZ85KeyLength + 1];
    if (zmq_curve_public(derived, sec->c_str()) != 0 || pair.public_z85 != derived)
      return MakeError(path.string() + ": secret-key does not belong to its public-key");
    pair.secret_z85 = *sec;
  } else if (need_secret) {
    return MakeError(path.string() + ": secret-key: missing (this is a public certificate; " +
                     "give the NAME.key_secret file)");
  }
  return pair;
}

Status WritePublicKey(const fs::path& dir, const std::string& name, const std::string& public_z85) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return MakeError(dir.string() + ": cannot create: " + ec.message());
  return WriteNew(dir / (name + ".key"), Certificate({public_z85, ""}, false), 0644);
}

Status WriteKeyPair(const fs::path& dir, const std::string& name, const KeyPair& pair,
                    bool write_secret) {
  if (Status s = WritePublicKey(dir, name, pair.public_z85); !s.ok()) return s;
  if (!write_secret) return Status::Ok();
  return WriteNew(dir / (name + ".key_secret"), Certificate(pair, true), 0600);
}

std::optional<Admitted> KeyRing::Find(const std::string& public_z85) {
  std::lock_guard lock(mu_);
  RefreshLocked();
  auto it = keys_.find(public_z85);
  if (it == keys_.end()) return std::nullopt;
  return it->second;
}

bool KeyRing::StillAdmitted(const Admitted& who) {
  std::lock_guard lock(mu_);
  RefreshLocked();
  for (const auto& [key, a] : keys_)
    if (a.role == who.role && a.name == who.name) return true;
  return false;
}

size_t KeyRing::Size() {
  std::lock_guard lock(mu_);
  RefreshLocked();
  return keys_.size();
}

void KeyRing::RefreshLocked() {
  std::error_code ec;
  const auto now = std::chrono::steady_clock::now();
  const auto workers = fs::last_write_time(dir_ / "workers", ec);
  const auto operators = fs::last_write_time(dir_ / "operators", ec);
  // A key edited in place leaves the folder's time alone: the one-second re-read catches it.
  if (read_once_ && workers == workers_mtime_ && operators == operators_mtime_ &&
      now - read_at_ < std::chrono::seconds(1))
    return;
  std::map<std::string, Admitted> keys;
  for (Role role : {Role::kWorker, Role::kOperator}) {
    const fs::path sub = dir_ / (role == Role::kWorker ? "workers" : "operators");
    for (fs::directory_iterator it(sub, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() != ".key") continue;
      auto pair = ReadKeyFile(it->path(), false);
      if (!pair.ok()) continue;  // a half-copied file is admitted on the next read
      keys[pair->public_z85] = Admitted{role, it->path().stem().string()};
    }
  }
  keys_ = std::move(keys);
  workers_mtime_ = workers;
  operators_mtime_ = operators;
  read_at_ = now;
  read_once_ = true;
}

Result<std::optional<ClientKeys>> LoadClientKeys(const std::string& keys_dir,
                                                 const std::string& server_key_file,
                                                 const std::string& key_file,
                                                 const std::string& default_name) {
  if (keys_dir.empty() && server_key_file.empty() && key_file.empty())
    return std::optional<ClientKeys>();
  const fs::path dir(keys_dir);
  const fs::path server = !server_key_file.empty() ? fs::path(server_key_file)
                          : !keys_dir.empty()      ? dir / "server.key"
                                                   : fs::path();
  const fs::path own = !key_file.empty()   ? fs::path(key_file)
                       : !keys_dir.empty() ? dir / (default_name + ".key_secret")
                                           : fs::path();
  if (server.empty()) return MakeError("--key needs the master's public key: --server-key FILE");
  if (own.empty()) return MakeError("--server-key needs this client's key pair: --key FILE");
  auto server_pair = ReadKeyFile(server, false);
  if (!server_pair.ok()) return server_pair.error();
  auto own_pair = ReadKeyFile(own, true);
  if (!own_pair.ok()) return own_pair.error();
  return std::optional<ClientKeys>(ClientKeys{server_pair->public_z85, *own_pair});
}

}  // namespace simloid::auth
