// Study inputs by content (cdpr/io/input_files.hpp): SHA-256 against FIPS 180-4's examples and
// against coreutils' sha256sum, the log of the files a load reads, and a study whose robot file
// is edited between two invocations (refused, naming the file; --fresh starts over).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "cdpr/io/input_files.hpp"
#include "cdpr/io/robot_json.hpp"
#include "cli_util.hpp"

namespace cdpr {
namespace {

namespace fs = std::filesystem;

TEST(Sha256, FipsExamples) {
  // FIPS 180-4 / NIST CSRC examples: one block, two blocks, and the million 'a' (16k blocks).
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // 55 and 56 bytes: the padding's length field fits in the last block, or needs another.
  EXPECT_NE(sha256_hex(std::string(55, 'x')), sha256_hex(std::string(56, 'x')));
}

TEST(Sha256, FileAgreesWithSha256sum) {
  const fs::path p = test::process_temp_path("sha_file") += ".bin";
  {
    std::ofstream out(p, std::ios::binary);
    for (int i = 0; i < 200000; ++i) out.put(static_cast<char>((i * 7919) & 0xff));
  }
  const std::string cmd = "sha256sum '" + p.string() + "'";
  FILE* f = ::popen(cmd.c_str(), "r");
  ASSERT_NE(f, nullptr);
  char buf[65] = {};
  ASSERT_EQ(std::fread(buf, 1, 64, f), 64u);
  ::pclose(f);
  EXPECT_EQ(sha256_file(p.string()), std::string(buf, 64));
  fs::remove(p);
}

TEST(InputLog, NotesTheFilesALoadReadsOnlyWhileActive) {
  const std::string robot = std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json";
  {
    InputLog log;
    (void)load_robot(robot);
    (void)load_robot(robot);  // hashed once
    ASSERT_EQ(log.files().size(), 1u);
    const InputFile& f = log.files().begin()->second;
    EXPECT_EQ(f.path, robot);
    EXPECT_EQ(f.resolved, fs::canonical(robot).string());
    EXPECT_EQ(f.sha256, sha256_file(robot));
    {
      InputLog inner;  // the innermost log takes the reads
      (void)load_robot(robot);
      EXPECT_EQ(inner.files().size(), 1u);
    }
  }
  // Without a log nothing is noted (and nothing is hashed).
  InputLog after;
  EXPECT_TRUE(after.files().empty());
}

TEST(StudyInputs, AnEditedRobotFileIsAnotherStudy) {
  const fs::path dir = test::process_temp_path("study_inputs");
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(std::string(CDPR_SOURCE_DIR) + "/studies/robots/kntu_cdrpm.json",
                dir / "robot.json");
  std::ofstream(dir / "spec.json") << R"({"name": "inputs", "base": {"robot": "robot.json",
      "trajectory": {"type": "helix", "duration_s": 0.2, "radius_m": 0.05},
      "simulator": {"dt_s": 5e-5, "log_rate_hz": 0}},
      "axes": [{"path": "controller.type", "values": ["idc", "integrated"]}]})";
  test::CliResult r = test::run_cdpr("study spec.json --out out --threads 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string manifest = test::read_file(dir / "out" / "manifest.json");
  EXPECT_NE(manifest.find(sha256_file((dir / "robot.json").string())), std::string::npos);
  const std::string norms = test::read_file(dir / "out" / "norms.csv");

  // The same content again resumes (nothing to do); an edit of one number is refused.
  r = test::run_cdpr("study spec.json --out out --threads 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::string text = test::read_file(dir / "robot.json");
  const std::size_t at = text.find("\"mass_kg\"");
  ASSERT_NE(at, std::string::npos);
  text.insert(text.find_first_of("0123456789", at), "1");  // 5 kg -> 15 kg
  std::ofstream(dir / "robot.json", std::ios::trunc) << text;
  r = test::run_cdpr("study spec.json --out out --threads 1", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("robot.json changed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--fresh"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(dir / "out" / "norms.csv"), norms);  // nothing overwritten

  // --fresh runs the new robot: its tables differ from the old robot's.
  r = test::run_cdpr("study spec.json --out out --threads 1 --fresh", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(test::read_file(dir / "out" / "norms.csv"), norms);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace cdpr
