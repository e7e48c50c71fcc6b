// The fuzz targets: one function per input reader, each taking the bytes of one input file.
// They are linked into the libFuzzer harnesses (tests/fuzz/fuzz_<name>.cpp, built with
// CDPR_FUZZ) and into tests/fuzz/test_fuzz_replay.cpp, which replays the seed corpus and every
// saved regression input in the normal and sanitizer builds.
//
// A target writes the bytes to a file in a per-process temporary directory and calls the
// reader's public loader, so the whole path (file read, parse, validation) is exercised. A
// ConfigError is a clean rejection; any other exception, a failed invariant on an accepted input
// or a sanitizer report is a finding: the target prints it and aborts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace cdpr::fuzz {

/// A target: returns 0, or -1 for an input it declines to run (libFuzzer then keeps it out of
/// the corpus); aborts on a finding.
using Target = int (*)(const std::uint8_t* data, std::size_t size);

struct TargetInfo {
  const char* name;  ///< as in tests/fuzz/corpus/<name>/ and tests/fuzz/regressions/<name>/
  Target run;
};

int robot(const std::uint8_t* data, std::size_t size);
int scenario(const std::uint8_t* data, std::size_t size);
int study_spec(const std::uint8_t* data, std::size_t size);
int trajectory_csv(const std::uint8_t* data, std::size_t size);
int ident_log(const std::uint8_t* data, std::size_t size);

const std::vector<TargetInfo>& targets();

/// The per-process directory the targets write into, with the fixture files that inputs may
/// reference by relative path (robots/kntu_cdrpm.json, trajectory.csv, estimates.json; see
/// fuzz_targets.cpp). Created on first use, removed at exit.
const std::string& work_dir();

}  // namespace cdpr::fuzz
