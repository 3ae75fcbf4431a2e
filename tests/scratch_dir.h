#pragma once
// A temp folder of this test process's own. ctest -j runs the tests of one binary as parallel
// processes, so fixed names in the shared temp dir collide: one test reads another's file.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace simloid::testing_support {

class ScratchDir {
 public:
  static const std::string& Path() {
    static ScratchDir dir;
    return dir.path_;
  }

 private:
  ScratchDir() {
    path_ = (std::filesystem::temp_directory_path() / ("simloid_test_" + std::to_string(getpid())))
                .string();
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string path_;
};

// `name` inside the process's scratch folder.
inline std::string ScratchPath(const std::string& name) { return ScratchDir::Path() + "/" + name; }

}  // namespace simloid::testing_support
