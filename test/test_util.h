// Shared test helpers: where the real datasets are, a scratch directory per test, the seed.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace trailpatch::test {

// ../shared/datasets (CI lays it beside the checkout). A test that needs it FAILS when it is
// missing: a silently skipped cross-check is worse than a red one.
std::string SharedDatasets();
// Asserts (gtest fatal failure) that the path exists and returns it.
std::string RequireShared(const std::string& relative);
// A fresh empty directory $TMPDIR/trailpatch_test/PID/NAME, private to this test process (ctest
// runs cases in parallel): kept after the test for inspection.
std::string ScratchDir(const std::string& name);
// Base seed for property tests (TRAILPATCH_TEST_SEED or 20140531).
uint64_t BaseSeed();
// The trailpatch CLI binary (for end-to-end tests).
std::string CliPath();
// The message of the trailpatch::Error that `fn` throws; "" when it throws none.
std::string ErrorOf(const std::function<void()>& fn);
// Runs a shell command, returns its exit status; stdout+stderr go to *output when given.
int RunCommand(const std::string& command, std::string* output = nullptr);

}  // namespace trailpatch::test
