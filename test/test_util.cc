#include "test_util.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sys/wait.h>
#include <unistd.h>

#include "trailpatch/util/error.h"

namespace trailpatch::test {

std::string SharedDatasets() {
  if (const char* env = std::getenv("TRAILPATCH_SHARED_DATASETS")) return env;
  return TRAILPATCH_SHARED_DATASETS;
}

std::string RequireShared(const std::string& relative) {
  const std::string p = SharedDatasets() + "/" + relative;
  if (!std::filesystem::exists(p))
    ADD_FAILURE() << "shared test data missing: " << p
                  << " (tests need ../shared/datasets beside the checkout)";
  return p;
}

std::string ScratchDir(const std::string& name) {
  // ctest runs every test case as its own process, several at once (-j): a directory per
  // process keeps two cases of one suite from wiping each other's files.
  const auto base = std::filesystem::temp_directory_path() / "trailpatch_test" /
                    std::to_string(static_cast<long>(getpid()));
  const auto dir = base / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

uint64_t BaseSeed() {
  if (const char* env = std::getenv("TRAILPATCH_TEST_SEED")) return std::strtoull(env, nullptr, 10);
  return 20140531ull;
}

std::string CliPath() {
  if (const char* env = std::getenv("TRAILPATCH_BIN")) return std::string(env) + "/trailpatch";
  return std::string(TRAILPATCH_SOURCE_DIR) + "/build/bin/trailpatch";
}

int RunCommand(const std::string& command, std::string* output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buf;
  std::string out;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace trailpatch::test
