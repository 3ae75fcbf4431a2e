// Files a setup names travel by content (issue 13, items 1 and 2): SHA-256 names, the bundle
// that rewrites a setup's paths, and the cache that never hands out a damaged copy.
#include "common/setup_files.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <gtest/gtest.h>

#include "common/setup_loader.h"
#include "tests/scratch_dir.h"

namespace simloid {
namespace {

namespace fs = std::filesystem;

std::string Write(const std::string& name, const std::string& content) {
  const std::string path = (fs::path(testing_support::ScratchDir::Path()) / name).string();
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

TEST(SetupFiles, Sha256MatchesTheStandardVectors) {
  // FIPS 180-2 appendix B.1 and the empty message.
  EXPECT_EQ(Sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_TRUE(IsFileRef(FileRef(Sha256Hex("abc"))));
  EXPECT_FALSE(IsFileRef("bioloid.urdf"));
  EXPECT_FALSE(IsFileRef("sha256:abc"));
}

TEST(SetupFiles, BundleNamesEveryFileByItsContent) {
  simloid::Setup s = DefaultSetup();
  const std::string keyframes = Write("walk.keyframes", "servos a\n");
  s.mutable_controller()->mutable_keyframe()->set_file(keyframes);
  auto files = BundleSetupFiles(s);
  ASSERT_TRUE(files.ok()) << files.error().message;
  // The shipped model travels like any other file.
  EXPECT_EQ(files->size(), 2u);
  EXPECT_TRUE(IsFileRef(s.robot().model())) << s.robot().model();
  EXPECT_EQ(s.controller().keyframe().file(), FileRef(Sha256Hex("servos a\n")));
  EXPECT_EQ(files->at(Sha256Hex("servos a\n")), "servos a\n");

  // Two setups that differ only in a file's content hash differently.
  simloid::Setup t = DefaultSetup();
  t.mutable_controller()->mutable_keyframe()->set_file(Write("walk2.keyframes", "servos b\n"));
  ASSERT_TRUE(BundleSetupFiles(t).ok());
  EXPECT_NE(SetupHash(s), SetupHash(t));
}

TEST(SetupFiles, MissingAndOversizedFilesNameFieldAndPath) {
  simloid::Setup s = DefaultSetup();
  s.mutable_controller()->mutable_keyframe()->set_file("/nonexistent/walk.keyframes");
  auto missing = BundleSetupFiles(s);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(
                "controller.keyframe.file: /nonexistent/walk.keyframes: cannot read"),
            std::string::npos)
      << missing.error().message;

  simloid::Setup big = DefaultSetup();
  const std::string path = Write("big.urdf", std::string(kMaxSetupFileBytes + 1, ' '));
  big.mutable_robot()->set_model(path);
  auto over = BundleSetupFiles(big);
  ASSERT_FALSE(over.ok());
  EXPECT_NE(
      over.error().message.find("robot.model: " + path + ": " +
                                std::to_string(kMaxSetupFileBytes + 1) + " bytes, more than the"),
      std::string::npos)
      << over.error().message;
}

TEST(SetupFiles, CacheRefusesADamagedCopy) {
  const std::string content = "<robot name=\"r\"/>";
  const std::string hash = Sha256Hex(content);
  const Status damaged = PutSetupFile(hash, content + " ");
  ASSERT_FALSE(damaged.ok());
  EXPECT_NE(damaged.error().message.find("damaged copy, not used"), std::string::npos);
  EXPECT_FALSE(HasSetupFile(hash));
  EXPECT_FALSE(ReadSetupFile(FileRef(hash), "robot.model").ok());
  ASSERT_TRUE(PutSetupFile(hash, content).ok());
  auto back = ReadSetupFile(FileRef(hash), "robot.model");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, content);
}

// Sets every singular string field whose name says it names a file, and collects its path.
void SetFileLikeFields(google::protobuf::Message& m, const std::string& prefix,
                       std::set<std::string>& paths, int depth = 0) {
  using google::protobuf::FieldDescriptor;
  ASSERT_LT(depth, 8) << "setup messages nest deeper than expected at " << prefix;
  const auto* d = m.GetDescriptor();
  const auto* r = m.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const FieldDescriptor* f = d->field(i);
    if (f->is_repeated()) continue;
    const std::string path = prefix + std::string(f->name());
    if (f->cpp_type() == FieldDescriptor::CPPTYPE_MESSAGE) {
      SetFileLikeFields(*r->MutableMessage(&m, f), path + ".", paths, depth + 1);
    } else if (f->cpp_type() == FieldDescriptor::CPPTYPE_STRING) {
      const std::string name(f->name());
      if (name == "model" || name.ends_with("file") || name.find("path") != std::string::npos) {
        r->SetString(&m, f, "x");
        paths.insert(path);
      }
    }
  }
}

// A field added later that names a file must travel too (issue 13, item 1), or workers would
// read it from their own disks: every string field named like a file is one SetupFileFields
// knows.
TEST(SetupFiles, EveryFieldNamingAFileTravels) {
  simloid::Setup s;
  std::set<std::string> file_like;
  SetFileLikeFields(s, "", file_like);
  std::set<std::string> travelling;
  for (const auto& f : SetupFileFields(s)) travelling.insert(f.field);
  EXPECT_EQ(travelling, file_like);
  EXPECT_EQ(file_like.size(), 3u);
}

}  // namespace
}  // namespace simloid
